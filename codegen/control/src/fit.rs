//! Least-squares polynomial fits, the form a gain schedule takes in firmware:
//! `y ≈ Σ c_k s^k` in the scaled variable `s = (x − center) / scale ∈ [−1, 1]`
//! over the fitted range, which keeps the coefficients the size of `y` (in powers
//! of `x` itself they would cancel to many digits over a range of centimetres).

use nalgebra::{DMatrix, DVector};

/// `Σ c_k ((x − center) / scale)^k`.
#[derive(Clone, Debug, PartialEq)]
pub struct Polynomial {
    pub center: f64,
    pub scale: f64,
    /// Constant first.
    pub c: Vec<f64>,
}

impl Polynomial {
    /// The value at `x`, by Horner's rule.
    pub fn eval(&self, x: f64) -> f64 {
        let s = (x - self.center) / self.scale;
        self.c.iter().rev().fold(0.0, |acc, &ck| acc * s + ck)
    }
}

/// The least-squares polynomial of degree `degree` through `(x, y)`, by an SVD of
/// the Vandermonde matrix in the scaled variable; `None` with fewer distinct
/// points than coefficients or mismatched lengths.
pub fn polyfit(x: &[f64], y: &[f64], degree: usize) -> Option<Polynomial> {
    if x.len() != y.len() || x.len() <= degree {
        return None;
    }
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if hi <= lo && degree > 0 {
        return None;
    }
    let (center, scale) = ((hi + lo) / 2.0, ((hi - lo) / 2.0).max(f64::MIN_POSITIVE));
    let v = DMatrix::from_fn(x.len(), degree + 1, |i, j| {
        ((x[i] - center) / scale).powi(j as i32)
    });
    let c = v
        .svd(true, true)
        .solve(&DVector::from_column_slice(y), 1e-14)
        .ok()?;
    Some(Polynomial {
        center,
        scale,
        c: c.iter().copied().collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cubic_is_recovered_exactly() {
        let cubic = |x: f64| 0.5 - 2.0 * x + 3.0 * x * x + 7.0 * x * x * x;
        let x: Vec<f64> = (0..9).map(|i| 0.08 + 0.03 * i as f64).collect();
        let y: Vec<f64> = x.iter().map(|&v| cubic(v)).collect();
        let p = polyfit(&x, &y, 3).unwrap();
        for v in [0.08, 0.1, 0.2, 0.31, 0.32] {
            assert!(
                (p.eval(v) - cubic(v)).abs() < 1e-12,
                "at {v}: {} vs {}",
                p.eval(v),
                cubic(v)
            );
        }
        assert!(
            (p.center - 0.2).abs() < 1e-15 && (p.scale - 0.12).abs() < 1e-15,
            "{p:?}"
        );
    }

    #[test]
    fn a_line_through_noisy_points_is_the_least_squares_line() {
        // By hand: x̄ = 1.5, ȳ = 4, slope = Σ(x−x̄)(y−ȳ)/Σ(x−x̄)² = 9.8/5 = 1.96,
        // intercept = ȳ − slope x̄ = 1.06.
        let p = polyfit(&[0.0, 1.0, 2.0, 3.0], &[1.1, 2.9, 5.1, 6.9], 1).unwrap();
        assert!(
            (p.eval(0.0) - 1.06).abs() < 1e-12 && (p.eval(1.0) - 3.02).abs() < 1e-12,
            "{p:?}"
        );
    }

    #[test]
    fn too_few_points_is_none() {
        assert_eq!(polyfit(&[1.0, 2.0], &[1.0, 2.0], 2), None);
        assert_eq!(polyfit(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0], 1), None);
    }
}
