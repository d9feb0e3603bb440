//! The emitted functions as data: one table ([`FUNCTIONS`]) says each function's
//! name, arguments in the contract's order, outputs with their shapes, doc line and
//! how its program is made; the emitters, the operation-count listing and the tests
//! iterate it. Adding a function is one entry and its builder (below).

use super::arena::{Arg, FxMap, Id, Node, Output, Program, Signed};
use super::builder::{Builder, Built, ChainForm};
use super::choice::{cheapest, cost_text};
use super::factor::{Combine, Entries, OutSpec};
use super::terms::State;
use crate::algebra::normal::{OpError, Poly};
use crate::algebra::rational::Rational;
use crate::algebra::symbols::SymId;
use crate::mechanics::Dynamics;

/// An array dimension, named as in the contract (`P_NQ` in C, `NQ` in Rust).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Dim {
    /// The generalized coordinates, `NQ`.
    Nq,
    /// The prescribed coordinates, `NR`.
    Nr,
    /// The inputs `a`, `NA`.
    Na,
    /// The actuator inputs `u`, `NU`.
    Nu,
    /// The state `x = (q, qd)`, `2 NQ` (`NX` in Rust).
    Nx,
    /// The points, `NP`: `com` first, then the model's in file order.
    Np,
    /// The points' coordinates, `2 NP` (`NP2` in Rust).
    Np2,
    /// The velocities `(q̇, ṙ)`, `NQ + NR` (`NV` in Rust).
    Nv,
    /// The lumped coefficients, `NK`.
    Nk,
    /// The base parameters, `NB`: the identifiable combinations of `k`.
    Nb,
    /// A point's two coordinates, `x` and `y`.
    Two,
}

impl Dim {
    /// `NQ`, `NR`, `NA`.
    pub fn name(self) -> &'static str {
        match self {
            Dim::Nq => "NQ",
            Dim::Nr => "NR",
            Dim::Na => "NA",
            Dim::Nu => "NU",
            Dim::Nx => "NX",
            Dim::Np => "NP",
            Dim::Np2 => "NP2",
            Dim::Nv => "NV",
            Dim::Nk => "NK",
            Dim::Nb => "NB",
            Dim::Two => "2",
        }
    }
}

impl Arg {
    /// The dimension of an argument array (`None` for the parameters and coefficients).
    pub fn dim(self) -> Option<Dim> {
        match self {
            Arg::Q | Arg::Qd | Arg::Qdd => Some(Dim::Nq),
            Arg::R | Arg::Rd => Some(Dim::Nr),
            Arg::A => Some(Dim::Na),
            Arg::U => Some(Dim::Nu),
            Arg::Param | Arg::Coeff | Arg::Solved => None,
        }
    }
}

/// The shape of an output array.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Shape {
    /// A vector of this length.
    Vector(Dim),
    /// A matrix, row-major in C.
    Matrix(Dim, Dim),
    /// One number (a `T *` in C, a `T` in Rust).
    Scalar,
}

/// One output array of an emitted function.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct OutputSpec {
    /// Its name (`M`, `tau`).
    pub name: &'static str,
    /// Its shape.
    pub shape: Shape,
}

/// A builder of one function's program: the program with its note, or why it
/// could not be built.
pub(crate) type BuildFn = fn(&mut Builder<'_>) -> Result<Built, OpError>;

/// How a function's program is made.
pub(crate) enum Recipe {
    /// Built by the builder; lower `order` first, because the first functions built
    /// number the lumped coefficients (so they read in the order of `M`, `G`, `H`).
    Build(u8, BuildFn),
    /// Cut out of another function's program ([`Program::restrict`]): built alone
    /// it would cost the same, and the sharing found there carries over.
    Cut(&'static str),
}

impl std::fmt::Debug for Recipe {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Recipe::Build(rank, _) => write!(f, "Build({rank})"),
            Recipe::Cut(from) => write!(f, "Cut({from:?})"),
        }
    }
}

/// One emitted hot function.
#[derive(Debug)]
pub struct FunctionSpec {
    /// Its name without the model prefix (`mass_matrix`).
    pub name: &'static str,
    /// Whether its first argument is the lumped coefficients `k` (not so for the
    /// regressor, which is what multiplies them).
    pub takes_coeffs: bool,
    /// Argument arrays after `k`, in the C contract's order.
    pub inputs: &'static [Arg],
    /// Output arrays, after the inputs in C, the return value in Rust.
    pub outputs: &'static [OutputSpec],
    /// A one-line description.
    pub doc: &'static str,
    pub(crate) recipe: Recipe,
}

const M: OutputSpec = OutputSpec {
    name: "M",
    shape: Shape::Matrix(Dim::Nq, Dim::Nq),
};
const C: OutputSpec = OutputSpec {
    name: "C",
    shape: Shape::Vector(Dim::Nq),
};
const G: OutputSpec = OutputSpec {
    name: "G",
    shape: Shape::Matrix(Dim::Nq, Dim::Na),
};
const TAU: OutputSpec = OutputSpec {
    name: "tau",
    shape: Shape::Vector(Dim::Nq),
};
const B: OutputSpec = OutputSpec {
    name: "B",
    shape: Shape::Matrix(Dim::Nq, Dim::Nu),
};
const QDD: OutputSpec = OutputSpec {
    name: "qdd",
    shape: Shape::Vector(Dim::Nq),
};
const A_STATE: OutputSpec = OutputSpec {
    name: "A",
    shape: Shape::Matrix(Dim::Nx, Dim::Nx),
};
const B_STATE: OutputSpec = OutputSpec {
    name: "Bx",
    shape: Shape::Matrix(Dim::Nx, Dim::Nu),
};
const POS: OutputSpec = OutputSpec {
    name: "pos",
    shape: Shape::Matrix(Dim::Np, Dim::Two),
};
const JACOBIANS: OutputSpec = OutputSpec {
    name: "J",
    shape: Shape::Matrix(Dim::Np2, Dim::Nv),
};
const BIAS: OutputSpec = OutputSpec {
    name: "b",
    shape: Shape::Matrix(Dim::Np, Dim::Two),
};
const KINETIC: OutputSpec = OutputSpec {
    name: "T",
    shape: Shape::Scalar,
};
const POTENTIAL: OutputSpec = OutputSpec {
    name: "V",
    shape: Shape::Scalar,
};
const REGRESSOR: OutputSpec = OutputSpec {
    name: "Y",
    shape: Shape::Matrix(Dim::Nq, Dim::Nk),
};
const BASE_REGRESSOR: OutputSpec = OutputSpec {
    name: "Yb",
    shape: Shape::Matrix(Dim::Nq, Dim::Nb),
};
const BETA: OutputSpec = OutputSpec {
    name: "beta",
    shape: Shape::Vector(Dim::Nb),
};

/// The hot functions, in the order of the contract (DESIGN.md).
pub const FUNCTIONS: &[FunctionSpec] = {
    use Arg::*;
    &[
        FunctionSpec {
            takes_coeffs: true,
            name: "mass_matrix",
            inputs: &[Q, R],
            outputs: &[M],
            doc: "M(q, r), row-major",
            recipe: Recipe::Cut("dynamics"),
        },
        FunctionSpec {
            takes_coeffs: true,
            name: "coriolis",
            inputs: &[Q, Qd, R, Rd],
            outputs: &[C],
            doc: "C(q, qd, r, rd) = H(q, r) w^2",
            recipe: Recipe::Cut("dynamics"),
        },
        FunctionSpec {
            takes_coeffs: true,
            name: "gravity",
            inputs: &[Q, R],
            outputs: &[G],
            doc: "G(q, r), row-major, joints x inputs",
            // Not cut from `dynamics`: alone it projects the field by rotations,
            // which is cheaper than reusing the sines and cosines that M needs.
            recipe: Recipe::Build(2, |b| b.gravity()),
        },
        FunctionSpec {
            takes_coeffs: true,
            name: "dynamics",
            inputs: &[Q, Qd, R, Rd],
            outputs: &[M, C, G],
            doc: "M, C and G at once, sharing the trigonometry",
            recipe: Recipe::Build(0, |b| b.dynamics()),
        },
        FunctionSpec {
            takes_coeffs: true,
            name: "inverse_dynamics",
            inputs: &[Q, Qd, Qdd, R, Rd, A],
            outputs: &[TAU],
            doc: "tau = M qdd + C + G a",
            recipe: Recipe::Build(1, |b| b.inverse_dynamics()),
        },
        FunctionSpec {
            takes_coeffs: true,
            name: "actuation",
            inputs: &[Q, R],
            outputs: &[B],
            doc: "B(q, r) with the generalized force Q = B u, row-major (NQ x NU)",
            recipe: Recipe::Build(3, |b| b.actuation()),
        },
        FunctionSpec {
            takes_coeffs: true,
            name: "forward_dynamics",
            inputs: &[Q, Qd, U, R, Rd, A],
            outputs: &[QDD],
            doc: "qdd = M^-1 (B u - C - G a), through an unrolled block LDL^T factorization of M",
            recipe: Recipe::Build(4, |b| b.forward_dynamics()),
        },
        FunctionSpec {
            takes_coeffs: true,
            name: "linearize",
            inputs: &[Q, Qd, U, R, Rd, A],
            outputs: &[QDD, A_STATE, B_STATE],
            doc: "qdd, A = df/dx and Bx = df/du of xd = f(x, u) with x = (q, qd), row-major, exact",
            recipe: Recipe::Build(5, |b| b.linearize()),
        },
        FunctionSpec {
            takes_coeffs: true,
            name: "points",
            inputs: &[Q, R],
            outputs: &[POS],
            doc: "every point's position in the base frame, NP x 2, row-major: com first, then the model's points",
            recipe: Recipe::Build(6, |b| b.points()),
        },
        FunctionSpec {
            takes_coeffs: true,
            name: "point_jacobians",
            inputs: &[Q, R],
            outputs: &[JACOBIANS],
            doc: "J = d(points)/d(q, r), 2 NP x (NQ + NR), row-major: row 2 i + c is coordinate c of point i, the q columns then the r columns, so that pd = J (qd, rd)",
            recipe: Recipe::Build(7, |b| b.point_jacobians()),
        },
        FunctionSpec {
            takes_coeffs: true,
            name: "point_bias",
            inputs: &[Q, Qd, R, Rd],
            outputs: &[BIAS],
            doc: "Jdot (qd, rd), NP x 2: each point's acceleration when qdd = 0 and rdd = 0",
            recipe: Recipe::Build(8, |b| b.point_bias()),
        },
        FunctionSpec {
            takes_coeffs: true,
            name: "energy",
            inputs: &[Q, Qd, R, Rd, A],
            outputs: &[KINETIC, POTENTIAL],
            doc: "the kinetic energy T and the potential V = sum of m (a1 x + a2 y) in the field",
            recipe: Recipe::Build(9, |b| b.energy()),
        },
        FunctionSpec {
            takes_coeffs: false,
            name: "regressor",
            inputs: &[Q, Qd, Qdd, R, Rd, A],
            outputs: &[REGRESSOR],
            doc: "Y with tau = Y k exactly, NQ x NK, row-major: the lumped coefficients are the regression parameters",
            recipe: Recipe::Build(10, |b| b.regressor()),
        },
        FunctionSpec {
            takes_coeffs: false,
            name: "base_regressor",
            inputs: &[Q, Qd, Qdd, R, Rd, A],
            outputs: &[BASE_REGRESSOR],
            doc: "Yb with tau = Yb beta, NQ x NB, row-major: the columns of Y that data can tell apart",
            recipe: Recipe::Build(11, |b| b.base_regressor()),
        },
        FunctionSpec {
            takes_coeffs: true,
            name: "base_parameters",
            inputs: &[],
            outputs: &[BETA],
            doc: "beta, NB: the base parameters, the combinations of k that base_regressor multiplies",
            recipe: Recipe::Build(12, |b| b.base_parameters()),
        },
    ]
};

impl<'a> Builder<'a> {
    /// `C = H · w²`: through the basis form (`C = B_qᵀ H̃ w²`) when there is one.
    pub(crate) fn coriolis_spec(&mut self) -> Result<OutSpec<'a>, OpError> {
        let n = self.tables.d.nq();
        let rows = |h: &'a [Vec<Poly>]| -> Entries<'a> {
            h.iter()
                .map(|row| {
                    row.iter()
                        .enumerate()
                        .map(|(j, p)| (p, State::W2(j)))
                        .collect()
                })
                .collect()
        };
        Ok(match self.tables.basis {
            Some(b) => OutSpec {
                name: "C",
                shape: (n, 1),
                entries: rows(&b.centrifugal),
                combine: Some(Combine::Rows(b.transpose_combination())),
                along: None,
            },
            None => Self::plain("C", (n, 1), rows(self.joint()?.1)),
        })
    }

    /// Builds a function both with `M` from the basis form (`M = B_qᵀ M̃ B_q`) and
    /// with `M`'s own entries, and keeps the cheaper (the entries on a tie): for a
    /// few joints the entries can share more with the rest of the function, for
    /// many the basis form wins by far (so the entries are only tried up to four
    /// joints, where building them is cheap).
    pub(crate) fn cheaper(
        &mut self,
        build: impl Fn(&mut Self, OutSpec<'a>) -> Result<Program, OpError>,
    ) -> Result<Program, OpError> {
        let n = self.tables.d.nq();
        let plain = |m: &'a [Vec<Poly>]| Self::plain("M", (n, n), Self::matrix(m));
        let Some(b) = self.tables.basis else {
            let (mass, _) = self.joint()?;
            return build(self, plain(mass));
        };
        let basis = OutSpec {
            name: "M",
            shape: (n, n),
            entries: Self::matrix(&b.mass),
            combine: Some(Combine::Congruence(b.bq.clone())),
            along: None,
        };
        // Beyond four joints the basis form alone: there is nothing to choose.
        if n > 4 {
            return build(self, basis);
        }
        let via_basis = self.candidate(|b| build(b, basis)).transpose()?;
        // M's own entries, when they could be mapped back (else the basis form).
        let d: &'a Dynamics = self.tables.d;
        let Ok(mass) = d.mass_matrix() else {
            return Ok(self.keep(via_basis));
        };
        let direct = self.candidate(|b| build(b, plain(mass))).transpose()?;
        Ok(if cheapest([&direct.value, &via_basis.value]) == 0 {
            self.keep(direct)
        } else {
            self.keep(via_basis)
        })
    }

    /// `G` alone.
    pub(crate) fn gravity(&mut self) -> Result<Built, OpError> {
        let d = self.tables.d;
        let (n, na) = (d.nq(), d.model.inputs.len());
        let g = Self::plain("G", (n, na), Self::matrix(&d.input_matrix));
        self.function(vec![g]).map(Built::from)
    }

    /// `M`, `C` and `G` together, sharing the trigonometry.
    pub(crate) fn dynamics(&mut self) -> Result<Built, OpError> {
        let d = self.tables.d;
        let (n, na) = (d.nq(), d.model.inputs.len());
        self.cheaper(|b, m| {
            let c = b.coriolis_spec()?;
            b.function(vec![
                m,
                c,
                Self::plain("G", (n, na), Self::matrix(&d.input_matrix)),
            ])
        })
        .map(Built::from)
    }

    /// `tau`: the closed form, or for a chain the recursive Newton–Euler pass
    /// when that costs less (or when the build asks for one form), with a note
    /// saying which was chosen and what the other costs.
    pub(crate) fn inverse_dynamics(&mut self) -> Result<Built, OpError> {
        let closed = self.closed_form_inverse_dynamics()?;
        if self.chain_form == ChainForm::ClosedForm {
            return Ok(closed.into());
        }
        let recursive = self.candidate(|b| b.newton_euler_inverse_dynamics());
        let Some(recursive) = recursive.transpose() else {
            return Ok(closed.into());
        };
        // The closed form first: it is kept on a tie.
        let chosen = match self.chain_form {
            ChainForm::Recursive => 1,
            _ => cheapest([&closed, &recursive.value]),
        };
        Ok(if chosen == 1 {
            let note = format!(
                "an unrolled recursive Newton–Euler pass over the chain (the closed form M qdd + C + G a would take {})",
                cost_text(&closed, false)
            );
            Built {
                program: self.keep(recursive),
                note: Some(note),
            }
        } else {
            let note = format!(
                "the closed form M qdd + C + G a (a recursive Newton–Euler pass over the chain would take {})",
                cost_text(&recursive.value, false)
            );
            Built {
                program: closed,
                note: Some(note),
            }
        })
    }

    /// `tau = M q̈ + C + G a`, through the basis form when there is one.
    pub(crate) fn closed_form_inverse_dynamics(&mut self) -> Result<Program, OpError> {
        let d = self.tables.d;
        let n = d.nq();
        let rows = Self::equation_entries;
        let spec = match self.tables.basis {
            Some(b) => OutSpec {
                name: "tau",
                shape: (n, 1),
                entries: rows(&b.mass, &b.input, &b.centrifugal, State::Alpha),
                combine: Some(Combine::Rows(b.transpose_combination())),
                along: None,
            },
            None => {
                let (mass, centrifugal) = self.joint()?;
                Self::plain(
                    "tau",
                    (n, 1),
                    rows(mass, &d.input_matrix, centrifugal, State::Qdd),
                )
            }
        };
        self.function(vec![spec])
    }

    /// `k = coeffs(params)`: every lumped coefficient from the physical parameters.
    /// Call it after building the hot functions, which define the coefficients.
    pub(crate) fn coeffs(&self) -> Program {
        let mut prog = Program::default();
        let params = &self.tables.d.model.parameters;
        let index: FxMap<SymId, usize> = params
            .iter()
            .enumerate()
            .map(|(i, p)| (p.symbol, i))
            .collect();
        // 1 / Σ m, for the centre of mass: the one division, once per parameter set.
        let m = &self.tables.d.model;
        let mut inverse_mass = None;
        let mut values = Vec::new();
        for poly in &self.coefficients.polys {
            let mut parts = Vec::new();
            for (k, c) in poly.terms() {
                let mut factors: Vec<Id> = Vec::new();
                for &(s, e) in &k.mono.0 {
                    let x = if s == m.inverse_mass {
                        *inverse_mass
                            .get_or_insert_with(|| total_mass_reciprocal(&mut prog, m, &index))
                    } else {
                        prog.input(Arg::Param, index[&s])
                    };
                    factors.extend(std::iter::repeat_n(x, e as usize));
                }
                parts.push(product(&mut prog, factors, c));
            }
            let s = prog.sum(parts);
            values.push(prog.materialize(s));
        }
        prog.outputs = vec![Output {
            name: "k",
            shape: (values.len(), 1),
            values,
        }];
        prog
    }
}

/// `±c · Π factors` of one term of a parameter polynomial.
fn product(prog: &mut Program, mut factors: Vec<Id>, c: Rational) -> Signed {
    let mag = c.checked_abs().expect("reduced coefficients");
    if mag != Rational::ONE || factors.is_empty() {
        factors.insert(0, prog.constant(mag));
    }
    let id = factors
        .into_iter()
        .reduce(|a, b| prog.add_node(Node::Mul(a, b)))
        .expect("at least one factor");
    Signed {
        id,
        negative: c.is_negative(),
    }
}

/// `1 / Σ m` over the bodies, each mass a parameter polynomial.
fn total_mass_reciprocal(
    prog: &mut Program,
    m: &crate::front::model::Model,
    index: &FxMap<SymId, usize>,
) -> Id {
    let mut parts = Vec::new();
    for body in &m.bodies {
        for (k, c) in body.mass.terms() {
            let mut factors: Vec<Id> = Vec::new();
            for &(s, e) in &k.mono.0 {
                let x = prog.input(Arg::Param, index[&s]);
                factors.extend(std::iter::repeat_n(x, e as usize));
            }
            parts.push(product(prog, factors, c));
        }
    }
    let s = prog.sum(parts);
    let total = prog.materialize(s);
    let one = prog.constant(Rational::ONE);
    prog.add_node(Node::Div(one, total))
}
