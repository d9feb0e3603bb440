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
use std::collections::BTreeMap;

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

/// `a + c b`, `None` on overflow.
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
/// `None` when the exact reduction overflows.
pub(crate) fn reduce<K: Ord + Clone>(columns: &[Column<K>]) -> Option<Base> {
    // Echelon vectors, each with its pivot and its expression in base columns.
    let mut echelon: Vec<(Column<K>, K, Vec<Rational>)> = Vec::new();
    let mut base = Base::default();
    let mut expressions: Vec<Vec<Rational>> = Vec::new();
    for (j, column) in columns.iter().enumerate() {
        let mut v = column.clone();
        // v = column − Σ μ_t e_t; track −Σ μ_t λ_t as `minus`.
        let mut minus = vec![Rational::ZERO; base.columns.len()];
        for (e, pivot, lambda) in &echelon {
            if let Some(&x) = v.get(pivot) {
                let mu = x.checked_mul(e[pivot].recip().ok()?).ok()?;
                v = axpy(&v, mu.checked_neg().ok()?, e)?;
                for (m, l) in minus.iter_mut().zip(lambda) {
                    *m = m.checked_sub(mu.checked_mul(*l).ok()?).ok()?;
                }
            }
        }
        match v.keys().next().cloned() {
            Some(pivot) => {
                // Independent: a new base column; e = column − Σ μ e_t = Y_j − Σ (…) Y_b.
                let mut lambda = minus.clone();
                lambda.push(Rational::ONE);
                for e in &mut echelon {
                    e.2.push(Rational::ZERO);
                }
                for x in &mut expressions {
                    x.push(Rational::ZERO);
                }
                base.columns.push(j);
                echelon.push((v, pivot, lambda));
                let mut own = vec![Rational::ZERO; base.columns.len()];
                *own.last_mut().expect("just pushed") = Rational::ONE;
                expressions.push(own);
            }
            None => {
                // Y_j = −minus · Y_b.
                expressions.push(
                    minus
                        .iter()
                        .map(|m| m.checked_neg())
                        .collect::<Result<_, _>>()
                        .ok()?,
                );
            }
        }
    }
    // β_b = Σ_j (coefficient of Y_b in Y_j) k_j.
    base.combination = (0..base.columns.len())
        .map(|b| {
            expressions
                .iter()
                .enumerate()
                .filter_map(|(j, x)| x.get(b).filter(|c| !c.is_zero()).map(|&c| (j, c)))
                .collect()
        })
        .collect();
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
