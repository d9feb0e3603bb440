//! Small exact linear algebra over the rationals: the span of a set of vectors, kept
//! in reduced row-echelon form, for rank and membership tests; inverses; and the
//! independent columns of a sparse matrix with every column as a combination of
//! them, which is how the regressor's base parameters are found.
//!
//! `tau`'s terms are `±k_j · config · state`, so the regressor's `Y_ij` is the
//! sum of `±config · state` over the terms with `k_j`. Two columns of `Y` can be
//! the same function (or one a combination of others), and then no data tells
//! their `k` apart: the columns are reduced exactly, as vectors of normal-form
//! polynomials (whose distinct terms are independent functions), keeping each
//! column that is not a rational combination of the earlier kept ones. Those are
//! the base columns `Y_b`, and `tau = Y_b β` with `β_b = k_b + Σ_j c_jb k_j` over
//! the columns `j` that are combinations `Y_j = Σ_b c_jb Y_b`.

use crate::algebra::normal::Key;
use crate::algebra::rational::{Overflow, Rational};
use std::collections::{BTreeMap, BTreeSet};

/// The span of the vectors inserted so far, in reduced row-echelon form.
#[derive(Clone, Debug)]
pub(crate) struct Span {
    width: usize,
    /// Each row has a 1 in its pivot column and 0 in every other row's pivot column.
    rows: Vec<(usize, Vec<Rational>)>,
}

impl Span {
    /// The span of nothing, in vectors of `width` entries.
    pub(crate) fn new(width: usize) -> Span {
        Span {
            width,
            rows: Vec::new(),
        }
    }

    /// `v` minus its component in the span (zero exactly when `v` is in it).
    fn reduce(&self, v: &[Rational]) -> Result<Vec<Rational>, Overflow> {
        debug_assert_eq!(v.len(), self.width);
        let mut v = v.to_vec();
        for (pivot, row) in &self.rows {
            let f = v[*pivot];
            if f.is_zero() {
                continue;
            }
            for (x, r) in v.iter_mut().zip(row) {
                *x = x.checked_sub(f.checked_mul(*r)?)?;
            }
        }
        Ok(v)
    }

    /// Whether `v` is in the span.
    pub(crate) fn contains(&self, v: &[Rational]) -> Result<bool, Overflow> {
        Ok(self.reduce(v)?.iter().all(|x| x.is_zero()))
    }

    /// Adds `v`; `true` when it was not in the span already (the rank grew).
    pub(crate) fn insert(&mut self, v: &[Rational]) -> Result<bool, Overflow> {
        let mut r = self.reduce(v)?;
        let Some(pivot) = r.iter().position(|x| !x.is_zero()) else {
            return Ok(false);
        };
        let inv = r[pivot].recip()?;
        for x in r.iter_mut() {
            *x = x.checked_mul(inv)?;
        }
        for (_, row) in &mut self.rows {
            let f = row[pivot];
            if f.is_zero() {
                continue;
            }
            for (x, y) in row.iter_mut().zip(&r) {
                *x = x.checked_sub(f.checked_mul(*y)?)?;
            }
        }
        self.rows.push((pivot, r));
        Ok(true)
    }

    /// The basis vectors of the span.
    pub(crate) fn basis(&self) -> impl Iterator<Item = &[Rational]> {
        self.rows.iter().map(|(_, r)| r.as_slice())
    }
}

/// The inverse of a square rational matrix by Gauss–Jordan elimination.
pub(crate) fn invert(a: &[Vec<Rational>]) -> Option<Vec<Vec<Rational>>> {
    let n = a.len();
    let mut m: Vec<Vec<Rational>> = a
        .iter()
        .enumerate()
        .map(|(i, row)| {
            row.iter()
                .copied()
                .chain((0..n).map(|j| {
                    if i == j {
                        Rational::ONE
                    } else {
                        Rational::ZERO
                    }
                }))
                .collect()
        })
        .collect();
    for col in 0..n {
        let pivot = (col..n).find(|&r| !m[r][col].is_zero())?;
        m.swap(col, pivot);
        let inv = m[col][col].recip().ok()?;
        for x in m[col].iter_mut() {
            *x = x.checked_mul(inv).ok()?;
        }
        let pivot_row = m[col].clone();
        for (r, row) in m.iter_mut().enumerate() {
            let f = row[col];
            if r == col || f.is_zero() {
                continue;
            }
            for (x, p) in row.iter_mut().zip(&pivot_row) {
                *x = x.checked_sub(f.checked_mul(*p).ok()?).ok()?;
            }
        }
    }
    Some(m.into_iter().map(|row| row[n..].to_vec()).collect())
}

/// The independent columns of a matrix and every column as a combination of
/// them (for the regressor, the base parameters: which lumped coefficients `k`
/// data can tell apart, and `β_b = Σ c k_j`).
#[derive(Clone, Debug, Default)]
pub(crate) struct ColumnBasis {
    /// The independent columns, as indices, in order: each is no rational
    /// combination of the ones before it.
    pub(crate) columns: Vec<usize>,
    /// For each independent column `b`, `(j, c)` for every column `j` whose
    /// combination has `c` times column `b` (`β_b = Σ c k_j`).
    pub(crate) combination: Vec<Vec<(usize, Rational)>>,
}

/// A column as a sparse vector over independent functions (for the regressor,
/// `(row, term)` of the expanded normal form, or any other key naming
/// independent functions).
pub(crate) type Column<K = (usize, Key)> = BTreeMap<K, Rational>;

/// The independent columns of `columns` and how every column is a combination
/// of them; `None` when the exact reduction overflows. Sparse throughout: each echelon
/// vector and each expression is a map, and a column is reduced only by the
/// echelon vectors whose pivots it holds (in order of creation: an echelon vector
/// holds no earlier one's pivot, so one pass in that order is exact).
pub(crate) fn column_basis<K: Ord + Clone>(columns: &[Column<K>]) -> Option<ColumnBasis> {
    type Sparse = BTreeMap<usize, Rational>;
    // Echelon vectors e_t, their pivots, and e_t in the base columns (λ_t).
    let mut echelon: Vec<(Column<K>, K, Sparse)> = Vec::new();
    let mut pivot_of: BTreeMap<K, usize> = BTreeMap::new();
    let mut base = ColumnBasis::default();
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

    fn v(xs: &[i128]) -> Vec<Rational> {
        xs.iter().map(|&x| Rational::int(x)).collect()
    }

    #[test]
    fn rank_and_membership() {
        let mut s = Span::new(3);
        assert!(s.insert(&v(&[1, 1, 0])).unwrap());
        assert!(s.insert(&v(&[0, 2, 2])).unwrap());
        assert!(!s.insert(&v(&[1, 3, 2])).unwrap(), "the sum of the two");
        assert_eq!(s.basis().count(), 2);
        assert!(s.contains(&v(&[2, 0, -2])).unwrap());
        assert!(!s.contains(&v(&[0, 0, 1])).unwrap());
        assert!(!s.insert(&v(&[0, 0, 0])).unwrap());
    }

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
        let base = column_basis(&[a, b, a2b, Column::new(), minus_b]).unwrap();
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
