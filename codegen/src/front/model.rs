//! A validated model: symbols, parameters, bodies and the field, every expression
//! already in normal form ([`super::load`] makes one from a file).

use super::diag::SourceFile;
use crate::algebra::normal::Poly;
use crate::algebra::symbols::{SymId, Symbols};
use std::ops::Range;

/// A validated model: symbols, parameters and bodies, expressions in normal form.
#[derive(Clone, Debug)]
pub struct Model {
    /// The model's name: a C identifier, the prefix of every emitted C name.
    pub name: String,
    /// A one-line title.
    pub title: String,
    /// Free text on the model's conventions, copied into generated documentation.
    pub notes: Option<String>,
    /// The file it was read from.
    pub source: SourceFile,
    /// Every symbol.
    pub symbols: Symbols,
    /// Generalized coordinates, in order: the independent `q` first, then the
    /// [`Model::dependent`] ones that the loops fix (the open tree's coordinates,
    /// in which the mechanics derives; the emitted functions take only `q`, see
    /// [`Model::independent`]).
    pub generalized: Vec<SymId>,
    /// How many of the last [`Model::generalized`] coordinates are dependent.
    pub dependent: usize,
    /// The closed loops, in file order.
    pub loops: Vec<Loop>,
    /// The virtual legs (`[[leg]]`), in file order.
    pub legs: Vec<Leg>,
    /// Prescribed coordinates `r`, in order.
    pub prescribed: Vec<SymId>,
    /// Parameters in declaration order.
    pub parameters: Vec<Parameter>,
    /// The uniform acceleration field `(a1, a2)`, if the model has one.
    pub field: Option<[SymId; 2]>,
    /// The input vector `a` of the `G a` term.
    pub inputs: Vec<SymId>,
    /// The velocity basis `w` in which `C = H · w²` is printed (linear in velocities):
    /// as declared, or else the bodies' absolute angular velocities, which the
    /// derivation completes when `C` needs more (see [`crate::mechanics::velocity_basis`]).
    pub velocity_basis: Vec<Poly>,
    /// Whether the model file declares `velocity_basis`.
    pub velocity_basis_declared: bool,
    /// The rigid bodies.
    pub bodies: Vec<Body>,
    /// The chain's structure when the model is one chain and nothing else (no
    /// explicit bodies): what a recursive Newton–Euler program walks.
    pub chain: Option<Chain>,
    /// The declared points, in file order (the centre of mass `com` is not among them).
    pub points: Vec<Point>,
    /// The whole robot's centre of mass, `Σ m p / Σ m`, with `1 / Σ m` the symbol
    /// [`Model::inverse_mass`].
    pub com: [Poly; 2],
    /// The symbol of `1 / Σ m` (kind [`SymbolKind::InverseMass`](crate::algebra::symbols::SymbolKind)).
    pub inverse_mass: SymId,
    /// The configuration of the model's picture: coordinate values (others zero).
    pub picture_pose: Vec<(SymId, f64)>,
    /// The actuators, in file order; none means every generalized coordinate is
    /// driven directly (`B = I`, `u = tau`).
    pub actuators: Vec<Actuator>,
    /// Spans of declarations that derivation errors point at.
    pub spans: ModelSpans,
    /// How emitted code computes sines and cosines (`[emit] trig`).
    pub trig: TrigMode,
}

impl Model {
    /// The independent coordinates `q`: what every emitted function takes.
    pub fn independent(&self) -> &[SymId] {
        &self.generalized[..self.generalized.len() - self.dependent]
    }

    /// The coordinates the loops fix, in `[coordinates] dependent` order.
    pub fn dependent_coordinates(&self) -> &[SymId] {
        &self.generalized[self.generalized.len() - self.dependent..]
    }

    /// The model file's parameter values, in the order of [`Model::parameters`]
    /// (what `coeffs` reads as `p`).
    pub fn parameter_values(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.value).collect()
    }
}

/// How the emitted code computes sines and cosines.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub enum TrigMode {
    /// Calls `sin`/`cos` (`sinf`/`cosf`), or `T::sin`/`T::cos` in Rust.
    #[default]
    Libm,
    /// The branch-free inline polynomial of `emit::inline_trig`.
    Inline,
}

impl TrigMode {
    /// Reads `"libm"` or `"inline"`.
    pub fn parse(s: &str) -> Option<TrigMode> {
        match s {
            "libm" => Some(TrigMode::Libm),
            "inline" => Some(TrigMode::Inline),
            _ => None,
        }
    }
}

/// Byte ranges in the model file of the declarations that later stages report on.
#[derive(Clone, Debug, Default)]
pub struct ModelSpans {
    /// The `name` value.
    pub name: Range<usize>,
    /// The `inputs` array.
    pub inputs: Range<usize>,
    /// The `velocity_basis` array, or the bodies when it is implied.
    pub velocity_basis: Range<usize>,
    /// The kinetic-energy declarations: the chain, or the first body.
    pub bodies: Range<usize>,
    /// Each generalized coordinate's name in `[coordinates]`.
    pub generalized: Vec<Range<usize>>,
}

/// A physical parameter.
#[derive(Clone, Debug)]
pub struct Parameter {
    /// Its symbol.
    pub symbol: SymId,
    /// Its name.
    pub name: String,
    /// The model file's value.
    pub value: f64,
    /// The unit, as written.
    pub unit: String,
    /// A one-line description.
    pub description: String,
}

/// An actuator: a name and the quantity `d(q, r)` it drives. Its generalized force
/// is `B u` with `B`'s column `∂d/∂q` (virtual work).
#[derive(Clone, Debug)]
pub struct Actuator {
    /// Its name.
    pub name: String,
    /// The driven quantity.
    pub drives: Poly,
    /// The driven quantity as the model file writes it, for comments.
    pub drives_text: String,
    /// `∂d/∂q_i`, one entry per generalized coordinate: its column of `B`.
    pub column: Vec<Poly>,
}

/// A rigid body in the plane.
#[derive(Clone, Debug)]
pub struct Body {
    /// Its name.
    pub name: String,
    /// Mass.
    pub mass: Poly,
    /// Moment of inertia about the centre of mass.
    pub inertia: Poly,
    /// Absolute angle.
    pub angle: Poly,
    /// Centre of mass `(x, y)` in the base frame.
    pub position: [Poly; 2],
    /// The origin of its frame, whose axes are the base frame's turned by `angle`:
    /// a chain link's joint (the link runs along the frame's `y`), an explicit
    /// body's centre of mass.
    pub origin: [Poly; 2],
}

/// A planar serial chain as the model file gives it: link `k`'s absolute angle is
/// `base_angle + joint_1 + … + joint_k`, its joint at the end of link `k − 1`.
#[derive(Clone, Debug)]
pub struct Chain {
    /// The base angle, an integer combination of coordinates (zero without one).
    pub base_angle: crate::algebra::normal::Angle,
    /// The first joint's position.
    pub base_position: [Poly; 2],
    /// The links, base first.
    pub links: Vec<ChainLink>,
}

/// One link of a [`Chain`]; each length and distance may depend on coordinates.
#[derive(Clone, Debug)]
pub struct ChainLink {
    /// The coordinate of its joint.
    pub joint: SymId,
    /// Mass.
    pub mass: Poly,
    /// Inertia about the centre of mass.
    pub inertia: Poly,
    /// Joint to the next joint (zero for the last link without one).
    pub length: Poly,
    /// Joint to the centre of mass, along the link.
    pub com: Poly,
}

/// A closed loop: a point of one body that coincides with a point of another,
/// closed by a dyad (two links, each turned by one dependent coordinate about a
/// pivot that the independent coordinates place).
#[derive(Clone, Debug)]
pub struct Loop {
    /// Its name.
    pub name: String,
    /// The sides `a` and `b`.
    pub sides: [DyadSide; 2],
    /// The assembly mode, `+1` or `−1`: the sign of `(O_b − O_a) × (P − O_a)`,
    /// with `O` the pivots and `P` the loop point, kept at every configuration.
    pub mode: i8,
}

/// One side of a loop's dyad: `point = pivot + R(turn · φ) arm`, `φ` its
/// dependent coordinate.
#[derive(Clone, Debug)]
pub struct DyadSide {
    /// The body the side's point is on, by index in the model's bodies.
    pub body: usize,
    /// The dependent coordinate that turns this side.
    pub coordinate: SymId,
    /// The side's point in the base frame (a function of every coordinate).
    pub point: [Poly; 2],
    /// What `φ` turns the point about: a function of the independent coordinates.
    pub pivot: [Poly; 2],
    /// `point − pivot` at `φ = 0`.
    pub arm: [Poly; 2],
    /// `+1` when `φ` turns the arm counter-clockwise, `−1` when clockwise.
    pub turn: i8,
    /// `|arm|²`, a function of the parameters only.
    pub reach: Poly,
}

/// A virtual leg: the distance and the angle from one point to another.
#[derive(Clone, Debug)]
pub struct Leg {
    /// Its name.
    pub name: String,
    /// The rows of its two points in `points` (`com` is row 0).
    pub from: usize,
    /// The point it reaches to.
    pub to: usize,
}

/// A named point of the model, for kinematics (`P_points`, its Jacobians).
#[derive(Clone, Debug)]
pub struct Point {
    /// Its name (`com` is the whole robot's centre of mass, never declared).
    pub name: String,
    /// Its position in the base frame, a function of the configuration.
    pub position: [Poly; 2],
    /// The body it is attached to, as an index into the model's bodies.
    pub body: Option<usize>,
}

// ---- Loading and validation ----
