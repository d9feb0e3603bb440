//! lagrangen derives the equations of motion `tau = M(q) q̈ + C(q, q̇) + G(q) a` of a
//! planar robot from its Lagrangian, exactly, in a trigonometric-polynomial normal
//! form, and emits them as branch-free code and as LaTeX in a paper's notation.
//!
//! The flow is one-directional, one folder per stage, each importing only from
//! the stages before it (`codegen/tests/tidy.rs` checks):
//!
//! ```text
//! algebra    rationals, symbols, the normal form, exact linear algebra
//! front      model file bytes   -> Model        (grammar, names, schema, validation, diagnostics)
//! mechanics  Model              -> Dynamics     (Euler–Lagrange, velocity basis: M, C = H w², G)
//! program    Dynamics           -> Programs     (straight-line code per emitted function)
//! emit       Programs           -> text         (C header, Rust module, Markdown, LaTeX)
//! paper      Dynamics + LaTeX   -> report       (the published appendix, entry by entry)
//! pipeline   bytes              -> Generated    (the one call every front end makes)
//! files      model/             -> generated/   (freshness, regenerate, atomic writes)
//! identify   Generated + CSV    -> estimates    (least squares on the base parameters;
//!                                                the `identify` feature, with nalgebra)
//! import     URDF               -> model file   (a planar projection, checked by deriving it;
//!                                                the `import` feature, with roxmltree)
//! ```

#![warn(missing_docs)]

pub mod algebra;
pub mod emit;
pub mod files;
pub mod front;
#[cfg(feature = "identify")]
pub mod identify;
#[cfg(feature = "import")]
pub mod import;
pub mod mechanics;
pub mod paper;
pub mod pipeline;
pub mod program;

pub use algebra::normal::{Angle, Func, Key, Monomial, Poly};
pub use algebra::rational::Rational;
pub use algebra::symbols::{Role, SymId, Symbol, SymbolKind, Symbols};
pub use emit::provenance::Provenance;
pub use emit::svg::escape as escape_xml;
pub use front::diag::{Diagnostic, Error, ErrorKind, SourceFile};
pub use front::load::load;
pub use front::model::{Model, TrigMode};
pub use mechanics::{Dynamics, derive};
pub use pipeline::{Generated, generate};
pub use program::{Arg, FUNCTIONS, FunctionSpec, Program, Programs};
