//! Small exact linear algebra over the rationals: the span of a set of vectors, kept
//! in reduced row-echelon form, for rank and membership tests.

use crate::algebra::rational::{Overflow, Rational};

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

#[cfg(test)]
mod tests {
    use super::*;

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
}
