//! Mechanics: a validated [`Model`] in, its [`Dynamics`] out, `tau = M q̈ + C + G a`
//! with `C = H(q) w²` in a velocity basis, every entry exact in the normal form.
//! `lagrange` does Euler–Lagrange in any coordinates, `basis` the same in a
//! chain's absolute angles (much cheaper) mapped back, and [`velocity_basis`]
//! solves for `H` and chooses `w` when the model declares none. `kinematics`
//! has the points' positions, Jacobians and bias accelerations and the energy,
//! and `forms` the equations in the velocity basis and the forms the forward
//! dynamics is solved in, for the programs that read them.

pub(crate) mod basis;
mod dynamics;
pub(crate) mod forms;
mod jacobian;
pub(crate) mod kinematics;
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
    // In the basis, M = B_qᵀ M̃ B_q with B_q invertible: M is positive definite
    // where M̃ is, so M̃ (a chain's has far fewer terms) answers for both checks,
    // and only a model that fails is mapped back, to name its coordinate.
    if let Some([mass, ..]) = &d.basis
        && positive_definite_somewhere(&d.model, mass)
    {
        return Ok(d);
    }
    check_every_coordinate_moves_something(&d)?;
    check_mass_matrix_positive_definite(&d)?;
    Ok(d)
}

/// Whether `M` (or `M̃`) is positive definite at the model's values at one of the probes.
fn positive_definite_somewhere(m: &Model, mass: &[Vec<crate::algebra::normal::Poly>]) -> bool {
    first_bad_pivot_at_every_probe(m, mass).is_none()
}

/// The smallest index of a bad pivot over the probes, or `None` when `M` is
/// positive definite at one of them.
fn first_bad_pivot_at_every_probe(
    m: &Model,
    mass: &[Vec<crate::algebra::normal::Poly>],
) -> Option<usize> {
    let mut values = vec![0.0; m.symbols.len()];
    for p in &m.parameters {
        values[p.symbol.index()] = p.value;
    }
    let mut worst: Option<usize> = None;
    for probe in 0..PROBES {
        for (i, &q) in m.generalized.iter().chain(&m.prescribed).enumerate() {
            values[q.index()] = ((i * 7 + probe * 13 + 3) % 19) as f64 / 6.0 - 1.5;
        }
        let at: Vec<Vec<f64>> = mass
            .iter()
            .map(|row| row.iter().map(|p| p.eval(&values)).collect())
            .collect();
        match first_bad_pivot(&at) {
            None => return None,
            Some(i) => worst = Some(worst.map_or(i, |j| j.min(i))),
        }
    }
    Some(worst.unwrap_or(0))
}

/// Configurations at which `M` is factored at the model's values: a few fixed,
/// irregular ones, so that a model singular only at special configurations
/// (a chain stretched straight) passes.
const PROBES: usize = 4;

/// `M` must be positive definite at the model's parameter values: the forward
/// dynamics divides by the pivots of its `LDLᵀ`. A zero or negative mass or
/// inertia, or a coordinate whose motion the others' already account for, is
/// refused here, naming the first coordinate whose pivot vanishes at every probe.
fn check_mass_matrix_positive_definite(d: &Dynamics) -> Result<(), Error> {
    let m = &d.model;
    let n = m.generalized.len();
    let Some(worst) = first_bad_pivot_at_every_probe(
        m,
        d.mass_matrix().map_err(|e| op_error(m, MAPPING_BACK, e))?,
    ) else {
        return Ok(());
    };
    let i = worst.min(n.saturating_sub(1));
    let span = coordinate_span(m, i);
    Err(Diagnostic::at(
        ErrorKind::Mechanics,
        format!(
            "M is not positive definite at the model's parameter values: the inertia that `{}` moves is zero or negative once the earlier coordinates' is taken out",
            m.symbols.name(m.generalized[i])
        ),
        &m.source,
        span,
    )
    .with_help("check the signs and values of the masses and inertias, and that no coordinate repeats another's motion")
    .into())
}

/// The index of the first pivot of `LDLᵀ` that is not positive (relative to the
/// diagonal), or `None` when the matrix is positive definite.
fn first_bad_pivot(m: &[Vec<f64>]) -> Option<usize> {
    let n = m.len();
    let scale = (0..n).map(|i| m[i][i].abs()).fold(0.0, f64::max);
    let mut l = vec![vec![0.0; n]; n];
    for j in 0..n {
        let d = m[j][j] - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f64>();
        if d.is_nan() || d <= 1e-12 * scale {
            return Some(j);
        }
        let root = d.sqrt();
        l[j][j] = root;
        for i in j + 1..n {
            l[i][j] = (m[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>()) / root;
        }
    }
    None
}

/// Where the `i`-th generalized coordinate is declared (or the bodies, for a
/// model built in code).
fn coordinate_span(m: &Model, i: usize) -> std::ops::Range<usize> {
    m.spans
        .generalized
        .get(i)
        .cloned()
        .unwrap_or(m.spans.bodies.clone())
}

/// A generalized coordinate that moves no mass and no inertia has a zero row in
/// `M`, which is then singular for every parameter set: refused, with its name.
fn check_every_coordinate_moves_something(d: &Dynamics) -> Result<(), Error> {
    let m = &d.model;
    let mass = d.mass_matrix().map_err(|e| op_error(m, MAPPING_BACK, e))?;
    for (i, &q) in m.generalized.iter().enumerate() {
        if mass[i][i].is_zero() {
            let span = coordinate_span(m, i);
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
            input_matrix: b.input_matrix,
            basis_choice,
            basis: Some(b.in_basis),
            joint: std::sync::OnceLock::new(),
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
        input_matrix: parts.input_matrix,
        basis_choice,
        basis: None,
        joint: std::sync::OnceLock::from(Ok(basis::Joint {
            mass_matrix: parts.mass_matrix,
            centrifugal,
        })),
    })
}

/// `B` (`nq × nu`): each actuator's column `∂d/∂q`, or without actuators the
/// identity on the independent coordinates (every coordinate but a loop's).
fn actuation(m: &Model) -> Vec<Vec<crate::algebra::normal::Poly>> {
    use crate::algebra::normal::Poly;
    use crate::algebra::rational::Rational;
    let nq = m.generalized.len();
    if m.actuators.is_empty() {
        return (0..nq)
            .map(|i| {
                (0..m.independent().len())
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

const MAPPING_BACK: &str = "mapping M back to the model's coordinates";

/// An error of the normal form while `doing` something with the model's
/// equations, at its bodies: mapping `M` back from the velocity basis here, the
/// programs' polynomials in the pipeline.
pub(crate) fn op_error(m: &Model, doing: &str, e: crate::algebra::normal::OpError) -> Error {
    let (kind, message) = op_message(m, doing, e);
    Diagnostic::at(kind, message, &m.source, m.spans.bodies.clone()).into()
}

/// What went wrong, in words, for [`op_error`] and for the Markdown, which says
/// why it leaves out what it cannot map back.
pub(crate) fn op_message(
    m: &Model,
    doing: &str,
    e: crate::algebra::normal::OpError,
) -> (ErrorKind, String) {
    use crate::algebra::normal::{MAX_TERMS, OpError};
    match e {
        OpError::TooLarge => (
            ErrorKind::Limit,
            format!("a polynomial has more than {MAX_TERMS} terms while {doing}"),
        ),
        OpError::Overflow => (
            ErrorKind::Overflow,
            format!("rational overflow while {doing}"),
        ),
        OpError::NoRate(x) => (
            ErrorKind::Mechanics,
            format!(
                "{doing} needs the time derivative of `{}`",
                m.symbols.name(x)
            ),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The checks' verdict on the basis route (`M̃`, mapping `M` back only to
    /// name a coordinate) and on the model's coordinates (`M` itself).
    fn verdicts(text: &str) -> (Result<(), String>, Result<(), String>) {
        let model = crate::front::load::load("chain.toml", text.as_bytes()).expect("parses");
        let fast = derive(model.clone()).map(|_| ()).map_err(|e| e.to_string());
        let reference = derive_in_model_coordinates(model)
            .and_then(|d| {
                check_every_coordinate_moves_something(&d)?;
                check_mass_matrix_positive_definite(&d)
            })
            .map_err(|e| e.to_string());
        (fast, reference)
    }

    /// A 6-link chain is accepted on both routes without mapping `M` back, and
    /// refused with the same message, naming the same coordinate, when `M` is
    /// singular at the model's values.
    #[test]
    fn checking_m_tilde_gives_the_verdict_of_m() {
        let chain = crate::front::catalog::planar_chain(6).expect("a chain");
        let (fast, reference) = verdicts(&chain);
        assert_eq!(fast, Ok(()));
        assert_eq!(reference, Ok(()));
        // The last link's mass at its joint with no inertia: `q6` moves nothing
        // for these values (M is singular), which only the numbers show.
        let text = chain
            .replace("d6 = { value = 0.22,", "d6 = { value = 0.0,")
            .replace("I6 = { value = 0.02743,", "I6 = { value = 0.0,");
        assert_ne!(text, chain);
        let (fast, reference) = verdicts(&text);
        let message = fast.expect_err("refused");
        assert!(
            message.contains("not positive definite") && message.contains("`q6`"),
            "{message}"
        );
        assert_eq!(Err(message), reference);
        let model = crate::front::load::load("chain.toml", chain.as_bytes()).expect("parses");
        let d = derive(model).expect("derives");
        assert!(d.derived_in_basis());
        assert!(d.joint.get().is_none(), "accepted without mapping M back");
        // Nor does building every emitted function need M in joint angles.
        let g = crate::generate("chain.toml", chain.as_bytes()).expect("generates");
        assert!(g.dynamics.joint.get().is_none(), "programs built without M");
        let m = g.dynamics.mass_matrix().expect("maps back on demand");
        assert_eq!(m.len(), 6);
    }
}
