//! `M`, `C` and `G` from the bodies' Jacobians, without expanding the Lagrangian,
//! for models whose bodies are functions of the generalized coordinates alone
//! (what a chain becomes in its absolute angles, see [`super::basis`]):
//!
//! ```text
//! M_ab = Σ m J_aᵀ J_b + I j_a j_b,     C_a = Σ_bc (∂M_ab/∂q_c − ½ ∂M_bc/∂q_a) q̇_b q̇_c,
//! G_a,c = ∂V/∂q_a / ∂a_c with V = Σ m (a1 x + a2 y)
//! ```
//!
//! with `J_a = ∂p/∂q_a` and `j_a = ∂θ/∂q_a`. These are the same functions as
//! Euler–Lagrange gives, so the same normal form; for a chain in its absolute
//! angles each `J_a` is one sine and one cosine, so `M` costs O(N³) small products
//! where the expansion of `T` costs far more.

use super::lagrange::Parts;
use crate::algebra::normal::{OpError, Poly};
use crate::algebra::rational::Rational;
use crate::algebra::symbols::SymbolKind;
use crate::front::model::Model;

/// The parts, or `None` when a body depends on anything but the generalized
/// coordinates and parameters (then Euler–Lagrange runs as usual).
pub(crate) fn parts(m: &Model) -> Option<Parts> {
    let s = &m.symbols;
    let allowed = |p: &Poly| {
        p.symbols()
            .iter()
            .all(|&x| matches!(s.get(x).kind, SymbolKind::Parameter) || m.generalized.contains(&x))
    };
    if !m
        .bodies
        .iter()
        .all(|b| allowed(&b.angle) && b.position.iter().all(allowed))
    {
        return None;
    }
    compute(m).ok()
}

// Indices read best as indices in this matrix code.
#[allow(clippy::needless_range_loop)]
fn compute(m: &Model) -> Result<Parts, OpError> {
    let s = &m.symbols;
    let n = m.generalized.len();
    // Per body: J (2 × n), j (n).
    let mut jacobians = Vec::with_capacity(m.bodies.len());
    for b in &m.bodies {
        let mut jx = Vec::with_capacity(n);
        let mut jy = Vec::with_capacity(n);
        let mut ja = Vec::with_capacity(n);
        for &q in &m.generalized {
            jx.push(b.position[0].diff(q)?);
            jy.push(b.position[1].diff(q)?);
            ja.push(b.angle.diff(q)?);
        }
        jacobians.push((jx, jy, ja));
    }
    // m·J and I·j once per body and coordinate, so each entry of M is one
    // product per part, summed once.
    let weighted: Vec<(Vec<Poly>, Vec<Poly>, Vec<Poly>)> = m
        .bodies
        .iter()
        .zip(&jacobians)
        .map(|(b, (jx, jy, ja))| {
            let times = |factor: &Poly, column: &[Poly]| {
                column
                    .iter()
                    .map(|j| factor.mul(j))
                    .collect::<Result<Vec<_>, _>>()
            };
            Ok((
                times(&b.mass, jx)?,
                times(&b.mass, jy)?,
                times(&b.inertia, ja)?,
            ))
        })
        .collect::<Result<_, OpError>>()?;
    let mut mass = vec![vec![Poly::zero(); n]; n];
    for a in 0..n {
        for c in a..n {
            let mut parts = Vec::new();
            for ((jx, jy, ja), (mjx, mjy, ija)) in jacobians.iter().zip(&weighted) {
                for (weighted, plain) in [(mjx, jx), (mjy, jy), (ija, ja)] {
                    if !weighted[a].is_zero() && !plain[c].is_zero() {
                        parts.push(weighted[a].mul(&plain[c])?);
                    }
                }
            }
            let sum = Poly::sum(parts)?;
            mass[c][a] = sum.clone();
            mass[a][c] = sum;
        }
    }
    // ∂M_ab/∂q_c, once each.
    let derivative: Vec<Vec<Vec<Poly>>> = (0..n)
        .map(|a| {
            (0..n)
                .map(|b| {
                    m.generalized
                        .iter()
                        .map(|&q| mass[a][b].diff(q))
                        .collect::<Result<Vec<_>, _>>()
                })
                .collect::<Result<Vec<_>, _>>()
        })
        .collect::<Result<_, _>>()?;
    let half = Rational::new(1, 2)?;
    let velocity: Vec<Poly> = m
        .generalized
        .iter()
        .map(|&q| Poly::symbol(s.velocity(q)))
        .collect();
    // C_a = Σ_bc Γ_abc q̇_b q̇_c with Γ_abc = ∂M_ab/∂q_c − ½ ∂M_bc/∂q_a; the
    // pairs (b, c) and (c, b) share q̇_b q̇_c, and M is symmetric, so each
    // unordered pair is one product: (Γ_abc + Γ_acb) = ∂M_ab/∂q_c + ∂M_ac/∂q_b − ∂M_bc/∂q_a.
    let mut coriolis = Vec::with_capacity(n);
    for a in 0..n {
        let mut parts = Vec::new();
        for b in 0..n {
            for c in b..n {
                let gamma = if b == c {
                    derivative[a][b][b].sub(&derivative[b][b][a].scale(half)?)?
                } else {
                    derivative[a][b][c]
                        .add(&derivative[a][c][b])?
                        .sub(&derivative[b][c][a])?
                };
                if gamma.is_zero() {
                    continue;
                }
                parts.push(gamma.mul(&velocity[b].mul(&velocity[c])?)?);
            }
        }
        coriolis.push(Poly::sum(parts)?);
    }
    // G: ∂V/∂q_a per field component that is an input; other inputs (prescribed
    // accelerations) do not reach bodies of the generalized coordinates alone.
    let mut input = vec![vec![Poly::zero(); m.inputs.len()]; n];
    if let Some(field) = m.field {
        for (axis, component) in field.into_iter().enumerate() {
            let Some(col) = m.inputs.iter().position(|&x| x == component) else {
                continue;
            };
            let mut moment = Poly::zero();
            for b in &m.bodies {
                moment = moment.add(&b.mass.mul(&b.position[axis])?)?;
            }
            for (a, &q) in m.generalized.iter().enumerate() {
                input[a][col] = moment.diff(q)?;
            }
        }
    }
    Ok(Parts {
        mass_matrix: mass,
        coriolis,
        input_matrix: input,
    })
}
