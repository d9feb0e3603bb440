//! Mechanics: a validated [`Model`] in, its [`Dynamics`] out, `tau = M q̈ + C + G a`
//! with `C = H(q) w²` in a velocity basis, every entry exact in the normal form.
//! `lagrange` does Euler–Lagrange in any coordinates, `basis` the same in a
//! chain's absolute angles (much cheaper) mapped back, and [`velocity_basis`]
//! solves for `H` and chooses `w` when the model declares none.

pub(crate) mod basis;
mod dynamics;
pub(crate) mod lagrange;
pub mod velocity_basis;

pub use dynamics::Dynamics;

use crate::front::diag::{Diagnostic, Error, ErrorKind};
use crate::front::model::Model;

/// Derives the dynamics of a validated model. When the velocity basis is a
/// linear change of coordinates (a chain's absolute angles), the derivation runs
/// in those coordinates, where the kinetic energy has one term per pair of
/// bodies instead of one per pair of joint-velocity products, and is mapped back
/// exactly (see the `basis` module); else, and on any failure there, it runs in
/// the model's coordinates, which gives the diagnostics their names.
pub fn derive(model: Model) -> Result<Dynamics, Error> {
    let d = derive_on_either_route(model)?;
    check_every_coordinate_moves_something(&d)?;
    Ok(d)
}

/// A generalized coordinate that moves no mass and no inertia has a zero row in
/// `M`, which is then singular for every parameter set: refused, with its name.
fn check_every_coordinate_moves_something(d: &Dynamics) -> Result<(), Error> {
    let m = &d.model;
    for (i, &q) in m.generalized.iter().enumerate() {
        if d.mass_matrix[i][i].is_zero() {
            let span = m
                .spans
                .generalized
                .get(i)
                .cloned()
                .unwrap_or(m.spans.bodies.clone());
            return Err(Diagnostic::at(
                ErrorKind::Mechanics,
                format!(
                    "the generalized coordinate `{}` moves no mass and no inertia, so M is singular",
                    m.symbols.name(q)
                ),
                &m.source,
                span,
            )
            .with_help("use it in a body's position or angle (or a chain's joint), or remove it")
            .into());
        }
    }
    Ok(())
}

fn derive_on_either_route(model: Model) -> Result<Dynamics, Error> {
    if let Some(b) = basis::derive(&model) {
        let basis_choice = if model.velocity_basis_declared {
            velocity_basis::BasisChoice::Declared
        } else {
            velocity_basis::BasisChoice::Chosen {
                angular: model.velocity_basis.len(),
                needs: Vec::new(),
            }
        };
        return Ok(Dynamics {
            actuation: actuation(&model),
            model,
            mass_matrix: b.mass_matrix,
            input_matrix: b.input_matrix,
            centrifugal: b.centrifugal,
            basis_choice,
            basis: Some(b.in_basis),
        });
    }
    derive_in_model_coordinates(model)
}

/// The reference route: Euler–Lagrange in the model's own coordinates.
pub fn derive_in_model_coordinates(model: Model) -> Result<Dynamics, Error> {
    let parts = lagrange::lagrangian_parts(&model)?;
    lagrange::check_shape(&model, &parts)?;
    let (basis, basis_choice, centrifugal) = velocity_basis::express(&model, &parts.coriolis)?;
    let mut model = model;
    model.velocity_basis = basis;
    Ok(Dynamics {
        actuation: actuation(&model),
        model,
        mass_matrix: parts.mass_matrix,
        input_matrix: parts.input_matrix,
        centrifugal,
        basis_choice,
        basis: None,
    })
}

/// `B` (`nq × nu`): each actuator's column `∂d/∂q`, or the identity without actuators.
fn actuation(m: &Model) -> Vec<Vec<crate::algebra::normal::Poly>> {
    use crate::algebra::normal::Poly;
    use crate::algebra::rational::Rational;
    let nq = m.generalized.len();
    if m.actuators.is_empty() {
        return (0..nq)
            .map(|i| {
                (0..nq)
                    .map(|j| {
                        if i == j {
                            Poly::constant(Rational::ONE)
                        } else {
                            Poly::zero()
                        }
                    })
                    .collect()
            })
            .collect();
    }
    (0..nq)
        .map(|i| m.actuators.iter().map(|a| a.column[i].clone()).collect())
        .collect()
}
