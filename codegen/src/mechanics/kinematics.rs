//! Points, their Jacobians and bias accelerations, and the energy: exact in the
//! normal form, computed once per model (the program stage builds them into the
//! `points`, `point_jacobians`, `point_bias` and `energy` functions).
//!
//! With `x = (q, r)` and `v = (q̇, ṙ)`, a point `p(x)` has `ṗ = J v` with
//! `J = ∂p/∂x` and `p̈ = J v̇ + J̇ v`; the bias `J̇ v = Σ_ij ∂²p/∂x_i∂x_j v_i v_j` is
//! the acceleration the point has when `q̈ = 0` and `r̈ = 0`. The energy is
//! `T = Σ ½ (m |ṗ|² + I θ̇²)` over the bodies and `V = Σ m (a1 x + a2 y)`, the
//! latter split by field component so that `a` enters as an argument.

use super::dynamics::Dynamics;
use crate::algebra::normal::{Func, Key, OpError, Poly};
use crate::algebra::rational::Rational;
use crate::algebra::symbols::{SymId, Symbols};
use rustc_hash::FxHashMap as FxMap;

/// Everything the kinematic functions read, in the normal form.
pub(crate) struct Kinematics {
    /// Each point's `[x, y]`, `com` first.
    pub(crate) positions: Vec<[Poly; 2]>,
    /// `∂p_c/∂x_j`, rows `2 i + c`, columns `q` then `r`.
    pub(crate) jacobians: Vec<Vec<Poly>>,
    /// `J̇ v`, rows `2 i + c`, each a sum of parts `P · w_j²` (`Some(j)`) over the
    /// squares of the velocity basis where the row allows it (see
    /// [`by_basis_squares`]), else one part `(P, None)`, the expansion in the velocities.
    pub(crate) bias: Vec<BiasParts>,
    /// Each body's mass, inertia, centre-of-mass velocity `ṗ` and angular velocity
    /// `θ̇`: `T = Σ ½ (m |ṗ|² + I θ̇²)` is formed from them in the program rather
    /// than expanded (the expansion has O(N³) terms for an N-link chain).
    pub(crate) rates: Vec<BodyRates>,
    /// `∂V/∂a_c = Σ m p_c` for each input `a_c` that is a field component.
    pub(crate) potential: Vec<(usize, Poly)>,
}

/// One coordinate's `J̇ v` as parts `(P, Some(j))` = `P · w_j²`, or `(P, None)` = `P`.
pub(crate) type BiasParts = Vec<(Poly, Option<usize>)>;

/// One body's part of the kinetic energy.
pub(crate) struct BodyRates {
    pub(crate) mass: Poly,
    pub(crate) inertia: Poly,
    pub(crate) velocity: [Poly; 2],
    pub(crate) angular: Poly,
}

impl Kinematics {
    /// The kinematics of a model's points and bodies; an error when an exact
    /// derivative overflows.
    pub(crate) fn new(d: &Dynamics) -> Result<Kinematics, OpError> {
        let m = &d.model;
        let s = &m.symbols;
        let coordinates: Vec<_> = m.generalized.iter().chain(&m.prescribed).copied().collect();
        // A loop's rows follow the model's points: what its closure reads
        // (`program::closure`), never emitted as points of their own.
        let loop_rows = m.loops.iter().flat_map(|l| {
            l.sides
                .iter()
                .flat_map(|s| [s.pivot.clone(), s.arm.clone(), s.point.clone()])
        });
        let positions: Vec<[Poly; 2]> = std::iter::once(m.com.clone())
            .chain(m.points.iter().map(|p| p.position.clone()))
            .chain(loop_rows)
            .collect();
        // Which velocity-basis entry each rate is (either sign), for the bias.
        let mut rates_of_basis: FxMap<Poly, usize> = FxMap::default();
        for (j, w) in m.velocity_basis.iter().enumerate() {
            rates_of_basis.entry(w.neg()?).or_insert(j);
            rates_of_basis.entry(w.clone()).or_insert(j);
        }
        let mut jacobians = Vec::new();
        let mut bias = Vec::new();
        for p in &positions {
            for axis in p {
                let row: Vec<Poly> = coordinates
                    .iter()
                    .map(|&x| axis.diff(x))
                    .collect::<Result<_, _>>()?;
                let b = match by_basis_squares(axis, s, &rates_of_basis)? {
                    Some(parts) => parts,
                    None => vec![(expanded_bias(&row, &coordinates, s)?, None)],
                };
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

/// `J̇ v = Σ_i ∂(J v)/∂x_i v_i`, expanded in the velocities (`J v`'s velocities are
/// constants in `x`): for a point of an N-link chain, O(N²) products of rates.
fn expanded_bias(row: &[Poly], coordinates: &[SymId], s: &Symbols) -> Result<Poly, OpError> {
    let mut rate = Poly::zero();
    for (j, &x) in coordinates.iter().enumerate() {
        rate = rate.add(&row[j].mul(&Poly::symbol(s.velocity(x)))?)?;
    }
    let mut b = Poly::zero();
    for &x in coordinates {
        b = b.add(&rate.diff(x)?.mul(&Poly::symbol(s.velocity(x)))?)?;
    }
    Ok(b)
}

/// `J̇ v` of one coordinate as `Σ_j P_j(x) w_j²`, when every term of the position is
/// `c · f(θ)` with `c` free of coordinates and `θ̇ = ±w_j` an entry of the velocity
/// basis (or, with no trigonometric factor, at most linear in the coordinates):
/// then `d²/dt² c f(θ) = −c f(θ) θ̇²` once `ẍ = 0`. For a chain's points every
/// angle is a body's, whose rate is a basis entry, and this has one part per body
/// instead of the expansion's O(N²) products. `None` when a term does not allow it.
fn by_basis_squares(
    position: &Poly,
    s: &Symbols,
    rates_of_basis: &FxMap<Poly, usize>,
) -> Result<Option<BiasParts>, OpError> {
    let mut parts: Vec<Vec<(Key, Rational)>> = Vec::new();
    for (key, c) in position.terms() {
        let degree: u32 = key
            .mono
            .0
            .iter()
            .filter(|(x, _)| s.is_coordinate(*x))
            .map(|&(_, e)| e)
            .sum();
        match (key.func, degree) {
            // Constant or linear in the coordinates: no second derivative.
            (Func::One, 0 | 1) => continue,
            (Func::One, _) | (_, 1..) => return Ok(None),
            _ => {}
        }
        let mut rate = Poly::zero();
        for &(x, n) in key.angle.0.iter() {
            rate = rate.add(&Poly::symbol(s.velocity(x)).scale(Rational::int(n.into()))?)?;
        }
        let Some(&j) = rates_of_basis.get(&rate) else {
            return Ok(None);
        };
        if parts.len() <= j {
            parts.resize_with(j + 1, Vec::new);
        }
        // The sign of the rate does not matter once squared.
        parts[j].push((key.clone(), c.checked_neg()?));
    }
    parts
        .into_iter()
        .enumerate()
        .filter(|(_, terms)| !terms.is_empty())
        .map(|(j, terms)| Ok((Poly::from_terms(terms)?, Some(j))))
        .collect::<Result<Vec<_>, OpError>>()
        .map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chain's points (and the biped's, in its absolute angles) take the
    /// route by the basis squares, with at most one part per body; a point whose
    /// angle's rate is no basis entry is expanded instead.
    #[test]
    fn chain_points_take_the_basis_squares() {
        for (text, bodies) in [
            (crate::front::catalog::planar_chain(8).expect("a chain"), 8),
            (
                include_str!("../../../tests/fixtures/wheeled_biped.toml").to_string(),
                4,
            ),
        ] {
            let g = crate::generate("m.toml", text.as_bytes()).expect("derives");
            let k = Kinematics::new(&g.dynamics).expect("kinematics");
            for row in &k.bias {
                assert!(row.len() <= bodies);
                assert!(row.iter().all(|(_, s)| s.is_some()), "{row:?}");
            }
        }
        // The cart-pole's basis is (x_dot, th_dot): the pole's angle th qualifies,
        // and so does the cart's x (linear). A point at angle 2 th does not.
        let text = include_str!("../../../tests/fixtures/cart_pole.toml").replace(
            "[[body]]\nname = \"cart\"",
            "[[point]]\nname = \"tip\"\nposition = [\"x + lc*sin(2*th)\", \"0\"]\n\n[[body]]\nname = \"cart\"",
        );
        let g = crate::generate("cart_pole.toml", text.as_bytes()).expect("derives");
        let k = Kinematics::new(&g.dynamics).expect("kinematics");
        assert!(k.bias[0].iter().all(|(_, s)| s.is_some()));
        assert!(matches!(k.bias[2][..], [(_, None)]), "{:?}", k.bias[2]);
    }
}
