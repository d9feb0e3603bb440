//! Mechanics: bodies → kinetic and potential energy → Euler–Lagrange →
//! `tau = M q̈ + C + G a`, and `C = H · w²` in the declared velocity basis.
//!
//! Every shape the result promises is checked, not assumed: `tau` is affine in
//! `q̈` and in the inputs, `M` and `G` depend on configuration and parameters
//! only, `M` is symmetric, and `C` has no cross terms left in the basis `w`.

use crate::diag::{Diagnostic, Error, ErrorKind};
use crate::model::Model;
use crate::normal::{Func, Key, Monomial, OpError, Poly};
use crate::rational::Rational;
use crate::symbols::{SymId, SymbolKind};
use std::collections::BTreeMap;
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
    /// `H` with `C = H · w²`, `nq × nw`.
    pub centrifugal: Vec<Vec<Poly>>,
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
    if let Some(b) = crate::basis::derive(&model) {
        return Ok(Dynamics {
            model,
            mass_matrix: b.mass_matrix,
            input_matrix: b.input_matrix,
            centrifugal: b.centrifugal,
            basis: Some(b.in_basis),
        });
    }
    derive_in_model_coordinates(model)
}

/// The reference route: Euler–Lagrange in the model's own coordinates.
pub fn derive_in_model_coordinates(model: Model) -> Result<Dynamics, Error> {
    let parts = lagrangian_parts(&model)?;
    check_shape(&model, &parts)?;
    let centrifugal = in_velocity_basis(&model, &parts.coriolis)?;
    Ok(assemble(model, parts, centrifugal))
}

fn assemble(model: Model, p: Parts, centrifugal: Vec<Vec<Poly>>) -> Dynamics {
    Dynamics {
        model,
        mass_matrix: p.mass_matrix,
        input_matrix: p.input_matrix,
        centrifugal,
        basis: None,
    }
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
        let row_what = format!("row {} of M", i + 1);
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
                        "M[{}][{}] (joint `{}`) depends on `{}`: {why}",
                        i + 1,
                        j + 1,
                        joint(i),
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
                        "G[{}][{}] (joint `{}`, input `{}`) depends on `{}`: tau is not affine in the inputs",
                        i + 1,
                        k + 1,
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
                    "C[{}] (joint `{}`) still depends on `{}`: {why}",
                    i + 1,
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
                        "M is not symmetric: M[{}][{}] differs from M[{}][{}]",
                        i + 1,
                        j + 1,
                        j + 1,
                        i + 1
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

/// Solves `C_i = Σ_k H_ik w_k²` exactly: each `C_i` is a quadratic form in the
/// velocities, each `w_k²` too, so matching the coefficient of every velocity
/// product gives a linear system with rational matrix and symbolic right-hand
/// side. Gaussian elimination solves it; equations left over after elimination
/// must hold with zero right-hand side, or a cross term remains.
pub(crate) fn in_velocity_basis(m: &Model, coriolis: &[Poly]) -> Result<Vec<Vec<Poly>>, Error> {
    let s = &m.symbols;
    let span = m.spans.velocity_basis.clone();
    let fail = |kind, message: String| -> Error {
        Diagnostic::at(kind, message, &m.source, span.clone()).into()
    };
    let overflow = |_| {
        fail(
            ErrorKind::Overflow,
            "rational overflow while expressing C in the velocity basis".into(),
        )
    };
    let is_velocity = |x: SymId| matches!(s.get(x).kind, SymbolKind::Velocity(_));
    type Pair = (SymId, SymId);

    // Split each term into (velocity pair, rest).
    let split = |p: &Poly, row: &str| -> Result<BTreeMap<Pair, Poly>, Error> {
        let mut out: BTreeMap<Pair, Vec<(Key, Rational)>> = BTreeMap::new();
        for (k, c) in p.terms() {
            let mut vel = Vec::new();
            let mut rest = Vec::new();
            for &(x, e) in &k.mono.0 {
                if is_velocity(x) {
                    vel.extend(std::iter::repeat_n(x, e as usize));
                } else {
                    rest.push((x, e));
                }
            }
            if vel.len() != 2 {
                return Err(fail(
                    ErrorKind::Mechanics,
                    format!(
                        "{row} has a term of degree {} in the velocities; C = H·w² needs every term quadratic",
                        vel.len()
                    ),
                ));
            }
            let key = Key {
                mono: Monomial(rest.into()),
                func: k.func,
                angle: k.angle.clone(),
            };
            out.entry((vel[0], vel[1])).or_default().push((key, c));
        }
        out.into_iter()
            .map(|(pair, terms)| Ok((pair, Poly::from_terms(terms).map_err(overflow)?)))
            .collect()
    };

    // Basis entries as rational coefficient maps over velocities.
    let basis: Vec<BTreeMap<SymId, Rational>> = m
        .velocity_basis
        .iter()
        .map(|w| {
            w.terms()
                .map(|(k, c)| {
                    debug_assert_eq!(k.func, Func::One);
                    (k.mono.0[0].0, c)
                })
                .collect()
        })
        .collect();
    let nw = basis.len();
    let mut pairs: Vec<Pair> = Vec::new();
    for w in &basis {
        for &a in w.keys() {
            for &b in w.keys() {
                if a <= b {
                    pairs.push((a, b));
                }
            }
        }
    }
    let rhs: Vec<BTreeMap<Pair, Poly>> = coriolis
        .iter()
        .enumerate()
        .map(|(i, c)| split(c, &format!("C[{}]", i + 1)))
        .collect::<Result<_, _>>()?;
    for r in &rhs {
        pairs.extend(r.keys().copied());
    }
    pairs.sort_unstable();
    pairs.dedup();

    // Rows: one equation per velocity pair; columns: H_k; right-hand sides: one per joint.
    let mut a: Vec<Vec<Rational>> = Vec::new();
    let mut b: Vec<Vec<Poly>> = Vec::new();
    for &(p, q) in &pairs {
        let row = basis
            .iter()
            .map(|w| {
                let (cp, cq) = (
                    w.get(&p).copied().unwrap_or(Rational::ZERO),
                    w.get(&q).copied().unwrap_or(Rational::ZERO),
                );
                let prod = cp.checked_mul(cq)?;
                if p == q {
                    Ok(prod)
                } else {
                    prod.checked_mul(Rational::int(2))
                }
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| {
                fail(
                    ErrorKind::Overflow,
                    "rational overflow in the velocity basis".into(),
                )
            })?;
        a.push(row);
        b.push(
            rhs.iter()
                .map(|r| r.get(&(p, q)).cloned().unwrap_or_default())
                .collect(),
        );
    }

    // Rows are swapped with their velocity pair, so a leftover row names its own term.
    let mut next = 0;
    for col in 0..nw {
        let Some(pr) = (next..a.len()).find(|&r| !a[r][col].is_zero()) else {
            return Err(fail(
                ErrorKind::Model,
                format!(
                    "the velocity basis is not independent: the square of entry {} is a combination of the others",
                    col + 1
                ),
            ));
        };
        a.swap(next, pr);
        b.swap(next, pr);
        pairs.swap(next, pr);
        let inv = a[next][col]
            .recip()
            .map_err(|_| fail(ErrorKind::Overflow, "rational overflow".into()))?;
        for x in a[next].iter_mut() {
            *x = x
                .checked_mul(inv)
                .map_err(|_| fail(ErrorKind::Overflow, "rational overflow".into()))?;
        }
        for x in b[next].iter_mut() {
            *x = x.scale(inv).map_err(overflow)?;
        }
        let (pivot_a, pivot_b) = (a[next].clone(), b[next].clone());
        for r in 0..a.len() {
            if r == next || a[r][col].is_zero() {
                continue;
            }
            let f = a[r][col];
            for (x, p) in a[r].iter_mut().zip(&pivot_a) {
                *x = f
                    .checked_mul(*p)
                    .and_then(|fp| x.checked_sub(fp))
                    .map_err(|_| fail(ErrorKind::Overflow, "rational overflow".into()))?;
            }
            for (x, p) in b[r].iter_mut().zip(&pivot_b) {
                *x = x.sub(&p.scale(f).map_err(overflow)?).map_err(overflow)?;
            }
        }
        next += 1;
    }
    for r in next..a.len() {
        for (i, leftover) in b[r].iter().enumerate() {
            if !leftover.is_zero() {
                let (p, q) = pairs[r];
                let term = if p == q {
                    format!("`{}²`", s.name(p))
                } else {
                    format!("`{}·{}`", s.name(p), s.name(q))
                };
                return Err(fail(
                    ErrorKind::Mechanics,
                    format!(
                        "C[{}] is not of the form H·w² in the declared velocity basis: a {term} term remains that no combination of the basis squares produces",
                        i + 1
                    ),
                ));
            }
        }
    }
    Ok((0..coriolis.len())
        .map(|i| (0..nw).map(|r| b[r][i].clone()).collect())
        .collect())
}
