//! The emitted functions as data: one table ([`FUNCTIONS`]) says each function's
//! name, arguments in the contract's order, outputs with their shapes, doc line and
//! how its program is made; the emitters, the operation-count listing and the tests
//! iterate it. Adding a function is one entry and its builder (in the file named
//! for what it builds).

use super::arena::Arg;
use super::builder::{Builder, Built};
use crate::algebra::normal::OpError;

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
    /// The dependent coordinates that the loops fix, `NDEP`.
    Ndep,
    /// The virtual legs, `NL`.
    Nl,
    /// The legs' lengths and angles, `2 NL` (`NL2` in Rust).
    Nl2,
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
            Dim::Ndep => "NDEP",
            Dim::Nl => "NL",
            Dim::Nl2 => "NL2",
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
    /// Made of the other functions' programs once they are built, and only
    /// for the models it applies to: `P_closure` for a model with loops (whose
    /// every function is composed so, from the open tree's: `super::reduced`),
    /// the legs' functions for a model with legs (`super::legs`).
    Composed(Presence),
}

/// Which models a composed function is emitted for.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Presence {
    /// Models with loops.
    Loops,
    /// Models with legs.
    Legs,
}

impl std::fmt::Debug for Recipe {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Recipe::Build(rank, _) => write!(f, "Build({rank})"),
            Recipe::Cut(from) => write!(f, "Cut({from:?})"),
            Recipe::Composed(p) => write!(f, "Composed({p:?})"),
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
const QDEP: OutputSpec = OutputSpec {
    name: "qdep",
    shape: Shape::Vector(Dim::Ndep),
};
const LEG: OutputSpec = OutputSpec {
    name: "leg",
    shape: Shape::Matrix(Dim::Nl, Dim::Two),
};
const LEG_JACOBIAN: OutputSpec = OutputSpec {
    name: "J",
    shape: Shape::Matrix(Dim::Nl2, Dim::Nq),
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
        FunctionSpec {
            takes_coeffs: true,
            name: "closure",
            inputs: &[Q, R],
            outputs: &[QDEP],
            doc: "the dependent coordinates qdep (NDEP) that the loops fix at (q, r), in (-pi, pi], in the assembly mode of the model file",
            recipe: Recipe::Composed(Presence::Loops),
        },
        FunctionSpec {
            takes_coeffs: true,
            name: "leg",
            inputs: &[Q, R],
            outputs: &[LEG],
            doc: "each leg's (L, phi), NL x 2: the distance from its first point to its second and that direction's angle from the upward vertical, counter-clockwise, in (-pi, pi]",
            recipe: Recipe::Composed(Presence::Legs),
        },
        FunctionSpec {
            takes_coeffs: true,
            name: "leg_jacobian",
            inputs: &[Q, R],
            outputs: &[LEG_JACOBIAN],
            doc: "J = d(L, phi)/dq, 2 NL x NQ, row-major: virtual model control is tau = J^T (F, Tp)",
            recipe: Recipe::Composed(Presence::Legs),
        },
    ]
};
