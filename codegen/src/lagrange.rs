//! Mechanics: bodies → kinetic and potential energy → Euler–Lagrange →
//! `tau = M q̈ + C + G a`, and `C = H · w²` in a velocity basis (see
//! [`crate::velocity_basis`]).
//!
//! Every shape the result promises is checked, not assumed: `tau` is affine in
//! `q̈` and in the inputs, `M` and `G` depend on configuration and parameters
//! only, `M` is symmetric, and `C` has no cross terms left in the basis `w`.

use crate::diag::{Diagnostic, Error, ErrorKind};
use crate::model::Model;
use crate::normal::{OpError, Poly};
use crate::rational::Rational;
use crate::symbols::{SymId, SymbolKind};
use std::ops::Range;

/// The derived equations of motion of a model, every entry in normal form.
#[derive(Clone, Debug)]
pub struct Dynamics {
    /// The model they were derived from.
    pub model: Model,
    /// `M = ∂tau/∂q̈`, `nq × nq`.
    pub mass_matrix: Vec<Vec<Poly>>,
    /// `G = ∂tau/∂a`, `nq × na` (joints × inputs).
    pub input_matrix: Vec<Vec<Poly>>,
    /// `H` with `C = H · w²`, `nq × nw`, in the basis `model.velocity_basis`.
    pub centrifugal: Vec<Vec<Poly>>,
    /// How that basis came about.
    pub basis_choice: crate::velocity_basis::BasisChoice,
    /// When derived in the velocity basis: `M̃`, `G̃`, `H̃` there (angles in the
    /// model's coordinates), which the program stage uses directly.
    pub(crate) basis: Option<[Vec<Vec<Poly>>; 3]>,
}

impl Dynamics {
    /// Number of generalized coordinates.
    pub fn nq(&self) -> usize {
        self.model.generalized.len()
    }

    /// Whether the derivation ran in the velocity basis (see [`derive`]) rather
    /// than in the model's coordinates.
    pub fn derived_in_basis(&self) -> bool {
        self.basis.is_some()
    }

    /// The kinetic energy `T` and the potential energy `V` of the field, in the
    /// model's coordinates. Computed on demand: no emitted function needs them,
    /// and the velocity-basis route would otherwise have to map `T` back.
    pub fn energies(&self) -> Result<(Poly, Poly), OpError> {
        energies(&self.model)
    }

    /// `C = H · w²` in the model's velocities, one entry per generalized coordinate
    /// (equal to `tau − M q̈ − G a` of the Euler–Lagrange equations: the derivation
    /// checks that exactly).
    pub fn coriolis(&self) -> Vec<Poly> {
        let squares: Vec<Poly> = self
            .model
            .velocity_basis
            .iter()
            .map(|w| w.mul(w).expect("squares of small combinations"))
            .collect();
        self.centrifugal
            .iter()
            .map(|row| {
                Poly::sum(
                    row.iter()
                        .zip(&squares)
                        .map(|(h, w2)| h.mul(w2).expect("derived entries multiply")),
                )
                .expect("derived entries add")
            })
            .collect()
    }

    /// `tau = M q̈ + C + G a`, one entry per generalized coordinate.
    pub fn tau(&self) -> Vec<Poly> {
        let s = &self.model.symbols;
        let qdd: Vec<Poly> = self
            .model
            .generalized
            .iter()
            .map(|&q| Poly::symbol(s.acceleration(q)))
            .collect();
        let a: Vec<Poly> = self.model.inputs.iter().map(|&x| Poly::symbol(x)).collect();
        self.coriolis()
            .into_iter()
            .enumerate()
            .map(|(i, c)| {
                let m = self.mass_matrix[i]
                    .iter()
                    .zip(&qdd)
                    .map(|(m, x)| m.mul(x).expect("one more symbol"));
                let g = self.input_matrix[i]
                    .iter()
                    .zip(&a)
                    .map(|(g, x)| g.mul(x).expect("one more symbol"));
                Poly::sum(std::iter::once(c).chain(m).chain(g)).expect("derived entries add")
            })
            .collect()
    }
}

/// The Euler–Lagrange equations of a model split into their parts.
pub(crate) struct Parts {
    pub mass_matrix: Vec<Vec<Poly>>,
    pub coriolis: Vec<Poly>,
    pub input_matrix: Vec<Vec<Poly>>,
}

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
    if let Some(b) = crate::basis::derive(&model) {
        let basis_choice = if model.velocity_basis_declared {
            crate::velocity_basis::BasisChoice::Declared
        } else {
            crate::velocity_basis::BasisChoice::Chosen {
                angular: model.velocity_basis.len(),
                needs: Vec::new(),
            }
        };
        return Ok(Dynamics {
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
    let parts = lagrangian_parts(&model)?;
    check_shape(&model, &parts)?;
    let (basis, basis_choice, centrifugal) =
        crate::velocity_basis::express(&model, &parts.coriolis)?;
    let mut model = model;
    model.velocity_basis = basis;
    Ok(Dynamics {
        model,
        mass_matrix: parts.mass_matrix,
        input_matrix: parts.input_matrix,
        centrifugal,
        basis_choice,
        basis: None,
    })
}

/// `T = Σ ½ m |v|² + ½ I ω²` and `V = Σ m (a1 x + a2 y)` of a model's bodies.
fn energies(m: &Model) -> Result<(Poly, Poly), OpError> {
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
                format!("{what} has more than {} terms", crate::normal::MAX_TERMS),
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
