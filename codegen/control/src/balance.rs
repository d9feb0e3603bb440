//! Balanced equilibria of a robot with one unactuated degree of freedom, and
//! the LQR gains there.
//!
//! At rest (`q̇ = 0`, `q̈ = 0`) the dynamics ask for `B u = G(q) a`. With
//! `nu = nq − 1` actuators, `B` has a one-dimensional left null space `n(q)`
//! (the direction no motor can push: for a wheel-legged robot, rolling the whole
//! robot about its contact point), so a configuration can be held if and only if
//! `nᵀ G(q) a = 0` — the whole robot's centre of mass over the contact point.
//! The motors then hold it with `u = (BᵀB)⁻¹ Bᵀ G a`.

use crate::riccati::{RiccatiError, lqr};
use crate::robot::Robot;
use nalgebra::{DMatrix, DVector};

/// A configuration the robot can hold at rest, and the inputs that hold it.
#[derive(Clone, Debug)]
pub struct Equilibrium {
    pub q: DVector<f64>,
    pub u: DVector<f64>,
}

/// Why no balanced equilibrium or gain was found.
#[derive(Clone, Debug, PartialEq)]
pub enum BalanceError {
    /// The robot does not have exactly one unactuated degree of freedom.
    NotOneUnactuated { nq: usize, nu: usize },
    /// `nᵀ G a` has no sign change on the family's interval.
    NoBalance { lo: f64, hi: f64 },
    /// The Riccati equation at the equilibrium.
    Riccati(RiccatiError),
    /// The schedule cannot be fitted.
    Schedule(&'static str),
    /// The model cannot be evaluated as the design needs it.
    Model(crate::evaluated::EvaluationError),
}

impl std::fmt::Display for BalanceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BalanceError::NotOneUnactuated { nq, nu } => write!(
                f,
                "{nq} coordinates and {nu} actuators: balancing here needs exactly one unactuated degree of freedom"
            ),
            BalanceError::NoBalance { lo, hi } => write!(
                f,
                "the field's force on the unactuated direction does not change sign for t in [{lo}, {hi}]: no balanced configuration there"
            ),
            BalanceError::Riccati(e) => write!(f, "LQR at the equilibrium: {e}"),
            BalanceError::Schedule(e) => write!(f, "{e}"),
            BalanceError::Model(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for BalanceError {}

/// The left null vector of an `n × (n − 1)` matrix by cofactors (the generalized
/// cross product): continuous in the matrix, with no sign flips, which a root
/// finder needs.
fn left_null(b: &DMatrix<f64>) -> DVector<f64> {
    let n = b.nrows();
    DVector::from_fn(n, |i, _| {
        let minor = b.clone().remove_row(i);
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        sign * minor.determinant()
    })
}

/// The field's force on the unactuated direction at `q`.
fn imbalance(robot: &dyn Robot, q: &DVector<f64>) -> f64 {
    left_null(&robot.actuation(q)).dot(&robot.field_force(q))
}

/// The balanced configuration on the family `shape(t)`, `t ∈ [lo, hi]`: the first
/// sign change of the imbalance on a scan of 64 intervals, refined by bisection
/// to the last bit of `t`; then the holding inputs.
pub fn balance_on(
    robot: &dyn Robot,
    shape: &dyn Fn(f64) -> DVector<f64>,
    lo: f64,
    hi: f64,
) -> Result<(f64, Equilibrium), BalanceError> {
    let (nq, nu) = (robot.nq(), robot.nu());
    if nu + 1 != nq {
        return Err(BalanceError::NotOneUnactuated { nq, nu });
    }
    let f = |t: f64| imbalance(robot, &shape(t));
    let steps = 64;
    let at = |i: usize| lo + (hi - lo) * i as f64 / steps as f64;
    let (mut a, mut b) = (0..steps)
        .map(|i| (at(i), at(i + 1)))
        .find(|&(a, b)| f(a).signum() != f(b).signum() || f(a) == 0.0)
        .ok_or(BalanceError::NoBalance { lo, hi })?;
    let fa_negative = f(a) < 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (a + b);
        if mid <= a || mid >= b {
            break;
        }
        if (f(mid) < 0.0) == fa_negative {
            a = mid;
        } else {
            b = mid;
        }
    }
    let t = if f(a).abs() <= f(b).abs() { a } else { b };
    let q = shape(t);
    let bq = robot.actuation(&q);
    let force = robot.field_force(&q);
    let scale = force.amax();
    let u = (bq.transpose() * &bq)
        .try_inverse()
        .map(|inv| inv * bq.transpose() * force)
        .unwrap_or_else(|| DVector::zeros(nu))
        // What rounding leaves of an input that holds nothing is zero.
        .map(|x| if x.abs() <= 1e-12 * scale { 0.0 } else { x });
    Ok((t, Equilibrium { q, u }))
}

/// The LQR gain `K` (`nu × 2nq`) at an equilibrium: `u = u_eq − K (x − x_eq)`.
pub fn gain_at(
    robot: &dyn Robot,
    eq: &Equilibrium,
    q_weight: &DMatrix<f64>,
    r_weight: &DMatrix<f64>,
) -> Result<DMatrix<f64>, BalanceError> {
    let rest = DVector::zeros(robot.nq());
    let (a, b) = robot.linearize(&eq.q, &rest, &eq.u);
    lqr(&a, &b, q_weight, r_weight).map_err(BalanceError::Riccati)
}
