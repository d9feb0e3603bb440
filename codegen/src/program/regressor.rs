//! The regressor: `tau = Y(q, q̇, q̈, r, ṙ, a) k`, exactly, with the lumped
//! coefficients `k` as the regression parameters, and the base parameters.
//!
//! `tau`'s terms are `±k_j · config · state`, so `Y_ij` is the sum of `±config ·
//! state` over the terms with `k_j`. Two columns of `Y` can be the same function
//! (or one a combination of others), and then no data tells their `k` apart:
//! the columns are reduced exactly, as vectors of normal-form polynomials (whose
//! distinct terms are independent functions), keeping each column that is not a
//! rational combination of the earlier kept ones. Those are the base columns
//! `Y_b`, and `tau = Y_b β` with `β_b = k_b + Σ_j c_jb k_j` over the columns `j`
//! that are combinations `Y_j = Σ_b c_jb Y_b`.

use crate::algebra::normal::Key;
use crate::algebra::rational::Rational;
use std::collections::{BTreeMap, BTreeSet};

/// The identifiable combinations of `k`.
#[derive(Clone, Debug, Default)]
pub(crate) struct Base {
    /// The base columns, as indices into `k`, in order.
    pub(crate) columns: Vec<usize>,
    /// For each base column, `β_b = Σ (j, c) c k_j`.
    pub(crate) combination: Vec<Vec<(usize, Rational)>>,
}

/// A column of `Y` as a sparse vector over independent functions: `(row, term)`
/// of the expanded normal form, or any other key naming independent functions.
pub(crate) type Column<K = (usize, Key)> = BTreeMap<K, Rational>;

/// `a + c b`, `None` on overflow (for the tests' columns).
#[cfg(test)]
fn axpy<K: Ord + Clone>(a: &Column<K>, c: Rational, b: &Column<K>) -> Option<Column<K>> {
    let mut out = a.clone();
    for (k, &v) in b {
        let e = out.entry(k.clone()).or_insert(Rational::ZERO);
        *e = e.checked_add(c.checked_mul(v).ok()?).ok()?;
        if e.is_zero() {
            out.remove(k);
        }
    }
    Some(out)
}

/// The base columns of `columns` and how every column is a combination of them;
/// `None` when the exact reduction overflows. Sparse throughout: each echelon
/// vector and each expression is a map, and a column is reduced only by the
/// echelon vectors whose pivots it holds (in order of creation: an echelon vector
/// holds no earlier one's pivot, so one pass in that order is exact).
pub(crate) fn reduce<K: Ord + Clone>(columns: &[Column<K>]) -> Option<Base> {
    type Sparse = BTreeMap<usize, Rational>;
    // Echelon vectors e_t, their pivots, and e_t in the base columns (λ_t).
    let mut echelon: Vec<(Column<K>, K, Sparse)> = Vec::new();
    let mut pivot_of: BTreeMap<K, usize> = BTreeMap::new();
    let mut base = Base::default();
    let mut expressions: Vec<Sparse> = Vec::new();
    for (j, column) in columns.iter().enumerate() {
        let mut v = column.clone();
        // v = column − Σ μ_t e_t; track −Σ μ_t λ_t as `minus`.
        let mut minus = Sparse::new();
        let mut pending: BTreeSet<usize> =
            v.keys().filter_map(|k| pivot_of.get(k).copied()).collect();
        while let Some(t) = pending.pop_first() {
            let (e, pivot, lambda) = &echelon[t];
            let Some(&x) = v.get(pivot) else {
                continue;
            };
            let mu = x.checked_mul(e[pivot].recip().ok()?).ok()?;
            for (k, &c) in e {
                let entry = v.entry(k.clone()).or_insert(Rational::ZERO);
                *entry = entry.checked_sub(mu.checked_mul(c).ok()?).ok()?;
                if entry.is_zero() {
                    v.remove(k);
                } else if let Some(&s) = pivot_of.get(k)
                    && s > t
                {
                    pending.insert(s);
                }
            }
            for (&b, &l) in lambda {
                let m = minus.entry(b).or_insert(Rational::ZERO);
                *m = m.checked_sub(mu.checked_mul(l).ok()?).ok()?;
                if m.is_zero() {
                    minus.remove(&b);
                }
            }
        }
        match v.keys().next().cloned() {
            Some(pivot) => {
                // Independent: a new base column; e = column − Σ μ e_t = Y_j − Σ (…) Y_b.
                let b = base.columns.len();
                let mut lambda = minus;
                lambda.insert(b, Rational::ONE);
                base.columns.push(j);
                pivot_of.insert(pivot.clone(), echelon.len());
                echelon.push((v, pivot, lambda));
                expressions.push(Sparse::from([(b, Rational::ONE)]));
            }
            None => {
                // Y_j = −minus · Y_b.
                let mut own = Sparse::new();
                for (b, m) in minus {
                    own.insert(b, m.checked_neg().ok()?);
                }
                expressions.push(own);
            }
        }
    }
    // β_b = Σ_j (coefficient of Y_b in Y_j) k_j.
    let mut combination = vec![Vec::new(); base.columns.len()];
    for (j, x) in expressions.iter().enumerate() {
        for (&b, &c) in x {
            combination[b].push((j, c));
        }
    }
    base.combination = combination;
    Some(base)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algebra::normal::Monomial;

    fn column(entries: &[(usize, i128)]) -> Column {
        entries
            .iter()
            .map(|&(k, v)| {
                (
                    (
                        0,
                        Key {
                            mono: Monomial(
                                vec![(crate::algebra::symbols::SymId(k as u32), 1)].into(),
                            ),
                            func: crate::algebra::normal::Func::One,
                            angle: Default::default(),
                        },
                    ),
                    Rational::int(v),
                )
            })
            .collect()
    }

    /// Columns a, b, a + 2b, 0, −b: two base columns, and β = (k0 + k2, k1 + 2 k2 − k4).
    #[test]
    fn dependent_columns_fold_into_the_base_parameters() {
        let (a, b) = (column(&[(0, 1), (1, 3)]), column(&[(1, 1), (2, 1)]));
        let a2b = axpy(&a, Rational::int(2), &b).unwrap();
        let minus_b = axpy(&Column::new(), Rational::int(-1), &b).unwrap();
        let base = reduce(&[a, b, a2b, Column::new(), minus_b]).unwrap();
        assert_eq!(base.columns, vec![0, 1]);
        assert_eq!(
            base.combination[0],
            vec![(0, Rational::ONE), (2, Rational::ONE)]
        );
        assert_eq!(
            base.combination[1],
            vec![
                (1, Rational::ONE),
                (2, Rational::int(2)),
                (4, Rational::int(-1))
            ]
        );
    }
}
