//! Euler–Lagrange: bodies → kinetic and potential energy → `tau` split into
//! `M q̈ + C + G a`, in whichever coordinates the model gives.
//!
//! Every shape the result promises is checked, not assumed: `tau` is affine in
//! `q̈` and in the inputs, `M` and `G` depend on configuration and parameters
//! only, `M` is symmetric, and `C` holds no acceleration or input.

use crate::algebra::normal::{OpError, Poly};
use crate::algebra::rational::Rational;
use crate::algebra::symbols::{SymId, SymbolKind};
use crate::front::diag::{Diagnostic, Error, ErrorKind};
use crate::front::model::Model;
use std::ops::Range;

/// The Euler–Lagrange equations of a model split into their parts.
pub(crate) struct Parts {
    pub mass_matrix: Vec<Vec<Poly>>,
    pub coriolis: Vec<Poly>,
    pub input_matrix: Vec<Vec<Poly>>,
}

/// `T = Σ ½ m |v|² + ½ I ω²` and `V = Σ m (a1 x + a2 y)` of a model's bodies.
pub(crate) fn energies(m: &Model) -> Result<(Poly, Poly), OpError> {
    let s = &m.symbols;
    let half = Rational::new(1, 2)?;
    let mut kinetic = Poly::zero();
    let mut potential = Poly::zero();
    for b in &m.bodies {
        let vx = b.position[0].time_derivative(s)?;
        let vy = b.position[1].time_derivative(s)?;
        let w = b.angle.time_derivative(s)?;
        let t = b
            .mass
            .mul(&vx.mul(&vx)?.add(&vy.mul(&vy)?)?)?
            .add(&b.inertia.mul(&w.mul(&w)?)?)?;
        kinetic = kinetic.add(&t.scale(half)?)?;
        if let Some([a1, a2]) = m.field {
            let v = Poly::symbol(a1)
                .mul(&b.position[0])?
                .add(&Poly::symbol(a2).mul(&b.position[1])?)?;
            potential = potential.add(&b.mass.mul(&v)?)?;
        }
    }
    Ok((kinetic, potential))
}

/// Kinetic and potential energy, Euler–Lagrange, and the split of `tau` into
/// `M q̈ + C + G a`.
pub(crate) fn lagrangian_parts(model: &Model) -> Result<Parts, Error> {
    let m = model;
    let s = &m.symbols;
    let fail = |span: Range<usize>, kind: ErrorKind, message: String| -> Error {
        Diagnostic::at(kind, message, &m.source, span).into()
    };
    let op = |span: Range<usize>, what: &str| {
        let span = span.clone();
        let what = what.to_string();
        move |e: OpError| match e {
            OpError::Overflow => fail(
                span.clone(),
                ErrorKind::Overflow,
                format!("rational overflow while deriving {what}"),
            ),
            OpError::TooLarge => fail(
                span.clone(),
                ErrorKind::Limit,
                format!(
                    "{what} has more than {} terms",
                    crate::algebra::normal::MAX_TERMS
                ),
            ),
            OpError::NoRate(x) => fail(
                span.clone(),
                ErrorKind::Mechanics,
                format!(
                    "{what} needs the time derivative of `{}`, which is not a symbol of the model",
                    s.name(x)
                ),
            ),
        }
    };
    let bodies_span = m.spans.bodies.clone();

    let (kinetic, potential) =
        energies(m).map_err(op(bodies_span.clone(), "the kinetic energy"))?;

    // Euler–Lagrange: tau_i = d/dt ∂T/∂q̇_i − ∂T/∂q_i + ∂V/∂q_i.
    let mut tau = Vec::new();
    for &q in &m.generalized {
        let qd = s.velocity(q);
        let what = format!("the equation of `{}`", s.name(q));
        let t = (|| -> Result<Poly, OpError> {
            kinetic
                .diff(qd)?
                .time_derivative(s)?
                .sub(&kinetic.diff(q)?)?
                .add(&potential.diff(q)?)
        })()
        .map_err(op(bodies_span.clone(), &what))?;
        tau.push(t);
    }

    let accelerations: Vec<SymId> = m.generalized.iter().map(|&q| s.acceleration(q)).collect();
    let mut mass_matrix = Vec::new();
    let mut input_matrix = Vec::new();
    let mut coriolis = Vec::new();
    for (i, t) in tau.iter().enumerate() {
        let row_what = format!("the row of `{}` of M", s.name(m.generalized[i]));
        let row: Vec<Poly> = accelerations
            .iter()
            .map(|&a| t.diff(a))
            .collect::<Result<_, _>>()
            .map_err(op(bodies_span.clone(), &row_what))?;
        let g_row: Vec<Poly> = m
            .inputs
            .iter()
            .map(|&a| t.diff(a))
            .collect::<Result<_, _>>()
            .map_err(op(m.spans.inputs.clone(), "G"))?;
        let mut c = t.clone();
        for (mij, &a) in row
            .iter()
            .zip(&accelerations)
            .chain(g_row.iter().zip(&m.inputs))
        {
            c = c
                .sub(
                    &mij.mul(&Poly::symbol(a))
                        .map_err(op(bodies_span.clone(), "C"))?,
                )
                .map_err(op(bodies_span.clone(), "C"))?;
        }
        mass_matrix.push(row);
        input_matrix.push(g_row);
        coriolis.push(c);
    }

    Ok(Parts {
        mass_matrix,
        coriolis,
        input_matrix,
    })
}

/// Checks the shape of the parts: `M` and `G` depend on configuration and
/// parameters only, `C` holds no acceleration or input, `M` is symmetric.
pub(crate) fn check_shape(m: &Model, p: &Parts) -> Result<(), Error> {
    let s = &m.symbols;
    let fail = |span: Range<usize>, kind: ErrorKind, message: String| -> Error {
        Diagnostic::at(kind, message, &m.source, span).into()
    };
    let bodies_span = m.spans.bodies.clone();
    let accelerations: Vec<SymId> = m.generalized.iter().map(|&q| s.acceleration(q)).collect();
    let (mass_matrix, input_matrix, coriolis) = (&p.mass_matrix, &p.input_matrix, &p.coriolis);
    let joint = |i: usize| s.name(m.generalized[i]).to_string();
    for (i, row) in mass_matrix.iter().enumerate() {
        for (j, e) in row.iter().enumerate() {
            if let Some(bad) = e.symbols().into_iter().find(|&x| !is_configuration(m, x)) {
                let why = if is_affine_input(m, bad) {
                    "tau is not affine in the accelerations and inputs"
                } else {
                    "the kinetic energy must be quadratic in the velocities with coefficients that depend on coordinates and parameters only"
                };
                return Err(fail(
                    bodies_span.clone(),
                    ErrorKind::Mechanics,
                    format!(
                        "M (row of `{}`, column of `{}`) depends on `{}`: {why}",
                        joint(i),
                        joint(j),
                        s.name(bad)
                    ),
                ));
            }
        }
    }
    for (i, row) in input_matrix.iter().enumerate() {
        for (k, e) in row.iter().enumerate() {
            if let Some(bad) = e.symbols().into_iter().find(|&x| !is_configuration(m, x)) {
                return Err(fail(
                    m.spans.inputs.clone(),
                    ErrorKind::Mechanics,
                    format!(
                        "G (row of `{}`, column of input `{}`) depends on `{}`: tau is not affine in the inputs",
                        joint(i),
                        s.name(m.inputs[k]),
                        s.name(bad)
                    ),
                ));
            }
        }
    }
    for (i, c) in coriolis.iter().enumerate() {
        if let Some(bad) = c.symbols().into_iter().find(|&x| is_affine_input(m, x)) {
            let declared = m.inputs.contains(&bad) || accelerations.contains(&bad);
            let why = if declared {
                "tau is not affine in the accelerations and inputs".to_string()
            } else {
                format!(
                    "`{}` is not a declared input; add it to `inputs` under [dynamics]",
                    s.name(bad)
                )
            };
            return Err(fail(
                m.spans.inputs.clone(),
                ErrorKind::Mechanics,
                format!(
                    "C (row of `{}`) still depends on `{}`: {why}",
                    joint(i),
                    s.name(bad)
                ),
            ));
        }
    }
    for (i, row) in mass_matrix.iter().enumerate() {
        for (j, entry) in row.iter().enumerate().take(i) {
            if *entry != mass_matrix[j][i] {
                return Err(fail(
                    bodies_span.clone(),
                    ErrorKind::Mechanics,
                    format!(
                        "M is not symmetric: its entries at (`{0}`, `{1}`) and (`{1}`, `{0}`) differ",
                        joint(i),
                        joint(j)
                    ),
                ));
            }
        }
    }

    Ok(())
}

/// Parameters and coordinates: what `M` and `G` may depend on.
fn is_configuration(m: &Model, x: SymId) -> bool {
    matches!(
        m.symbols.get(x).kind,
        SymbolKind::Parameter | SymbolKind::Coordinate(_)
    )
}

fn is_affine_input(m: &Model, x: SymId) -> bool {
    matches!(
        m.symbols.get(x).kind,
        SymbolKind::Acceleration(_) | SymbolKind::Field
    )
}
