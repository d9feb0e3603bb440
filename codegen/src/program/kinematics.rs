//! Points, their Jacobians and bias accelerations, and the energy: exact in the
//! normal form, computed once per model and built into programs like the rest.
//!
//! With `x = (q, r)` and `v = (q̇, ṙ)`, a point `p(x)` has `ṗ = J v` with
//! `J = ∂p/∂x` and `p̈ = J v̇ + J̇ v`; the bias `J̇ v = Σ_ij ∂²p/∂x_i∂x_j v_i v_j` is
//! the acceleration the point has when `q̈ = 0` and `r̈ = 0`. The energy is
//! `T = Σ ½ (m |ṗ|² + I θ̇²)` over the bodies and `V = Σ m (a1 x + a2 y)`, the
//! latter split by field component so that `a` enters as an argument.

use crate::algebra::normal::{OpError, Poly};
use crate::mechanics::Dynamics;

/// Everything the kinematic functions read, in the normal form.
pub(crate) struct Kinematics {
    /// Each point's `[x, y]`, `com` first.
    pub(crate) positions: Vec<[Poly; 2]>,
    /// `∂p_c/∂x_j`, rows `2 i + c`, columns `q` then `r`.
    pub(crate) jacobians: Vec<Vec<Poly>>,
    /// `J̇ v`, rows `2 i + c`.
    pub(crate) bias: Vec<Poly>,
    /// Each body's mass, inertia, centre-of-mass velocity `ṗ` and angular velocity
    /// `θ̇`: `T = Σ ½ (m |ṗ|² + I θ̇²)` is formed from them in the program rather
    /// than expanded (the expansion has O(N³) terms for an N-link chain).
    pub(crate) rates: Vec<BodyRates>,
    /// `∂V/∂a_c = Σ m p_c` for each input `a_c` that is a field component.
    pub(crate) potential: Vec<(usize, Poly)>,
}

/// One body's part of the kinetic energy.
pub(crate) struct BodyRates {
    pub(crate) mass: Poly,
    pub(crate) inertia: Poly,
    pub(crate) velocity: [Poly; 2],
    pub(crate) angular: Poly,
}

impl Kinematics {
    pub(crate) fn new(d: &Dynamics) -> Result<Kinematics, OpError> {
        let m = &d.model;
        let s = &m.symbols;
        let coordinates: Vec<_> = m.generalized.iter().chain(&m.prescribed).copied().collect();
        let positions: Vec<[Poly; 2]> = std::iter::once(m.com.clone())
            .chain(m.points.iter().map(|p| p.position.clone()))
            .collect();
        let mut jacobians = Vec::new();
        let mut bias = Vec::new();
        for p in &positions {
            for axis in p {
                let row: Vec<Poly> = coordinates
                    .iter()
                    .map(|&x| axis.diff(x))
                    .collect::<Result<_, _>>()?;
                // ṗ = Σ_j J_j v_j; J̇ v = Σ_i ∂ṗ/∂x_i v_i (ṗ's velocities are constants in x).
                let mut rate = Poly::zero();
                for (j, &x) in coordinates.iter().enumerate() {
                    rate = rate.add(&row[j].mul(&Poly::symbol(s.velocity(x)))?)?;
                }
                let mut b = Poly::zero();
                for &x in &coordinates {
                    b = b.add(&rate.diff(x)?.mul(&Poly::symbol(s.velocity(x)))?)?;
                }
                jacobians.push(row);
                bias.push(b);
            }
        }
        let mut rates = Vec::new();
        for b in &m.bodies {
            rates.push(BodyRates {
                mass: b.mass.clone(),
                inertia: b.inertia.clone(),
                velocity: [
                    b.position[0].time_derivative(s)?,
                    b.position[1].time_derivative(s)?,
                ],
                angular: b.angle.time_derivative(s)?,
            });
        }
        let mut potential = Vec::new();
        if let Some(field) = m.field {
            for (axis, component) in field.into_iter().enumerate() {
                if let Some(c) = m.inputs.iter().position(|&a| a == component) {
                    let mut moment = Poly::zero();
                    for b in &m.bodies {
                        moment = moment.add(&b.mass.mul(&b.position[axis])?)?;
                    }
                    potential.push((c, moment));
                }
            }
        }
        Ok(Kinematics {
            positions,
            jacobians,
            bias,
            rates,
            potential,
        })
    }
}
