//! The continuous-time algebraic Riccati equation
//! `Aᵀ P + P A − P B R⁻¹ Bᵀ P + Q = 0` and the LQR gain `K = R⁻¹ Bᵀ P`.
//!
//! Method: the matrix sign function of the Hamiltonian
//! `H = [[A, −B R⁻¹ Bᵀ], [−Q, −Aᵀ]]` by Newton's iteration with determinant
//! scaling (Roberts 1971; Byers 1987), whose stable invariant subspace
//! `[I; P]` is the null space of `sign(H) + I`, followed by Newton–Kleinman
//! steps (Kleinman 1968), each an exact Lyapunov solve, that take the residual to
//! rounding. Why this and not the Schur method: it needs only LU inverses and one
//! least-squares solve, which nalgebra has, where the Schur method needs an
//! ordered real Schur form, which it has not; for the sizes of a robot's state
//! (tens) both cost microseconds to milliseconds.

use nalgebra::DMatrix;

/// Why the Riccati equation could not be solved.
#[derive(Clone, Debug, PartialEq)]
pub enum RiccatiError {
    /// The sizes of `A`, `B`, `Q`, `R` do not fit together.
    Shapes(String),
    /// `R` is not invertible.
    SingularR,
    /// The Hamiltonian has eigenvalues on the imaginary axis (or the sign
    /// iteration does not converge): `(A, B)` is not stabilizable or `(Q, A)`
    /// not detectable.
    NoStabilizingSolution,
}

impl std::fmt::Display for RiccatiError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RiccatiError::Shapes(s) => write!(f, "matrix sizes do not fit: {s}"),
            RiccatiError::SingularR => write!(f, "R is singular"),
            RiccatiError::NoStabilizingSolution => write!(
                f,
                "no stabilizing solution: (A, B) is not stabilizable or (Q, A) not detectable"
            ),
        }
    }
}

impl std::error::Error for RiccatiError {}

/// The stabilizing solution `P` of the CARE.
pub fn care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, RiccatiError> {
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n || b.nrows() != n || q.shape() != (n, n) || r.shape() != (m, m) {
        return Err(RiccatiError::Shapes(format!(
            "A {:?}, B {:?}, Q {:?}, R {:?}",
            a.shape(),
            b.shape(),
            q.shape(),
            r.shape()
        )));
    }
    let r_inv = r.clone().try_inverse().ok_or(RiccatiError::SingularR)?;
    let g = b * &r_inv * b.transpose();
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&(-&g));
    h.view_mut((n, 0), (n, n)).copy_from(&(-q));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    let w = sign(h)?;
    // [W12; W22 + I] P = −[W11 + I; W21], least squares (it is consistent).
    let mut lhs = DMatrix::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n))
        .copy_from(&w.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n))
        .copy_from(&(w.view((n, n), (n, n)) + DMatrix::identity(n, n)));
    let mut rhs = DMatrix::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&(-(w.view((0, 0), (n, n)) + DMatrix::identity(n, n))));
    rhs.view_mut((n, 0), (n, n))
        .copy_from(&(-w.view((n, 0), (n, n))));
    let p = lhs
        .svd(true, true)
        .solve(&rhs, 1e-14)
        .map_err(|_| RiccatiError::NoStabilizingSolution)?;
    let mut p = (&p + p.transpose()) * 0.5;
    // Newton–Kleinman: P ← the solution of (A − B K)ᵀ P + P (A − B K) + Q + Kᵀ R K = 0.
    for _ in 0..3 {
        let k = &r_inv * b.transpose() * &p;
        let closed = a - b * &k;
        let constant = q + k.transpose() * r * &k;
        match lyapunov(&closed, &constant) {
            Some(next) => p = (&next + next.transpose()) * 0.5,
            None => break,
        }
    }
    if residual(a, b, q, r, &p) > 1e-8 * (1.0 + q.norm() + p.norm()) {
        return Err(RiccatiError::NoStabilizingSolution);
    }
    // A solution of the equation that does not stabilise (an uncontrollable
    // unstable mode leaves the Hamiltonian's spectrum off the axis, and the sign
    // iteration then finds one) is not the answer.
    let closed = a - b * (&r_inv * b.transpose() * &p);
    if closed.complex_eigenvalues().iter().any(|z| z.re >= 0.0) {
        return Err(RiccatiError::NoStabilizingSolution);
    }
    Ok(p)
}

/// The LQR gain `K = R⁻¹ Bᵀ P` with `P` from [`care`]: `u = −K x` minimises
/// `∫ xᵀ Q x + uᵀ R u dt` for `ẋ = A x + B u`.
pub fn lqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, RiccatiError> {
    let p = care(a, b, q, r)?;
    let r_inv = r.clone().try_inverse().ok_or(RiccatiError::SingularR)?;
    Ok(r_inv * b.transpose() * p)
}

/// `‖Aᵀ P + P A − P B R⁻¹ Bᵀ P + Q‖` (Frobenius).
pub fn residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    p: &DMatrix<f64>,
) -> f64 {
    let Some(r_inv) = r.clone().try_inverse() else {
        return f64::INFINITY;
    };
    (a.transpose() * p + p * a - p * b * r_inv * b.transpose() * p + q).norm()
}

/// `sign(H)` by the scaled Newton iteration `Z ← (Z/c + c Z⁻¹)/2`,
/// `c = |det Z|^{1/N}`.
fn sign(mut z: DMatrix<f64>) -> Result<DMatrix<f64>, RiccatiError> {
    let size = z.nrows() as f64;
    for _ in 0..100 {
        let lu = z.clone().lu();
        let det = lu.determinant();
        let inv = lu
            .try_inverse()
            .ok_or(RiccatiError::NoStabilizingSolution)?;
        if !det.is_finite() || det == 0.0 {
            return Err(RiccatiError::NoStabilizingSolution);
        }
        let c = det.abs().powf(1.0 / size);
        let next = (&z / c + inv * c) * 0.5;
        let change = (&next - &z).norm();
        z = next;
        if change <= 1e-13 * z.norm() {
            return Ok(z);
        }
    }
    Err(RiccatiError::NoStabilizingSolution)
}

/// `X` with `Aᵀ X + X A + C = 0`, by the Kronecker form (`n² × n²`; `n` is a
/// robot's state size, so this is small), or `None` when `A` has eigenvalues
/// `λᵢ + λⱼ = 0`.
fn lyapunov(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    // vec(Aᵀ X + X A) = (I ⊗ Aᵀ + Aᵀ ⊗ I) vec(X), column-major vec.
    let eye = DMatrix::<f64>::identity(n, n);
    let at = a.transpose();
    let big = eye.kronecker(&at) + at.kronecker(&eye);
    let rhs = -nalgebra::DVector::from_column_slice(c.as_slice());
    let x = big.lu().solve(&rhs)?;
    Some(DMatrix::from_column_slice(n, n, x.as_slice()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(rows: usize, cols: usize, v: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(rows, cols, v)
    }

    /// The scalar CARE `2 a p − b² p² / r + q = 0` by the quadratic formula.
    #[test]
    fn scalar_care_is_the_positive_root() {
        for (a, b, q, r) in [
            (1.0, 1.0, 1.0, 1.0),
            (-2.0, 0.5, 3.0, 0.1),
            (0.3, 2.0, 0.01, 4.0),
        ] {
            let p = care(
                &m(1, 1, &[a]),
                &m(1, 1, &[b]),
                &m(1, 1, &[q]),
                &m(1, 1, &[r]),
            )
            .unwrap();
            let want = (a + (a * a + b * b * q / r).sqrt()) * r / (b * b);
            assert!(
                (p[(0, 0)] - want).abs() <= 1e-12 * want.abs(),
                "{p} vs {want}"
            );
        }
    }

    /// The double integrator with `Q = I`, `R = 1`: `P = [[√3, 1], [1, √3]]`,
    /// `K = [1, √3]` (a textbook closed form).
    #[test]
    fn double_integrator_has_its_closed_form() {
        let a = m(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = m(2, 1, &[0.0, 1.0]);
        let k = lqr(&a, &b, &DMatrix::identity(2, 2), &m(1, 1, &[1.0])).unwrap();
        let s3 = 3f64.sqrt();
        assert!(
            (k[(0, 0)] - 1.0).abs() < 1e-12 && (k[(0, 1)] - s3).abs() < 1e-12,
            "{k}"
        );
    }

    /// Random unstable systems: the residual is at rounding, `P` is symmetric
    /// positive definite, and `A − B K` is stable.
    #[test]
    fn random_systems_get_a_stabilizing_solution() {
        let mut state = 0x1234_5678_u64;
        let mut uniform = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for n in [2, 4, 8] {
            let a = DMatrix::from_fn(n, n, |_, _| 2.0 * uniform());
            let b = DMatrix::from_fn(n, 2, |_, _| uniform());
            let q = DMatrix::identity(n, n);
            let r = DMatrix::identity(2, 2) * 0.5;
            let p = care(&a, &b, &q, &r).unwrap();
            assert!(residual(&a, &b, &q, &r, &p) < 1e-9 * p.norm(), "n = {n}");
            assert!((&p - p.transpose()).norm() < 1e-12 * p.norm());
            assert!(p.clone().symmetric_eigenvalues().min() > 0.0);
            let k = r.clone().try_inverse().unwrap() * b.transpose() * &p;
            let closed = &a - &b * k;
            let worst = closed
                .complex_eigenvalues()
                .iter()
                .map(|z| z.re)
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(
                worst < 0.0,
                "n = {n}: A − B K has an eigenvalue with real part {worst}"
            );
        }
    }

    /// An uncontrollable unstable mode has no stabilizing solution: an error, not
    /// a wrong answer.
    #[test]
    fn an_unstabilizable_pair_is_an_error() {
        let a = m(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        let b = m(2, 1, &[0.0, 1.0]);
        let got = care(&a, &b, &DMatrix::identity(2, 2), &m(1, 1, &[1.0]));
        assert_eq!(got, Err(RiccatiError::NoStabilizingSolution));
    }
}
