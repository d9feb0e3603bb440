//! lagrangen derives the equations of motion `tau = M(q) q̈ + C(q, q̇) + G(q) a` of a
//! planar robot from its Lagrangian, exactly, in a trigonometric-polynomial normal
//! form, and emits them as branch-free code and as LaTeX in a paper's notation.
//!
//! The flow is one-directional: [`model`] reads and validates a model file,
//! [`lagrange`] derives [`Dynamics`], and the emitters print it.

#![warn(missing_docs)]

pub mod appendix;
mod basis;
pub mod catalog;
pub mod diag;
pub mod emit;
pub mod emit_c;
pub mod emit_md;
pub mod emit_rust;
pub mod generate;
pub mod lagrange;
pub mod latex;
mod linear;
pub mod model;
pub mod names;
pub mod normal;
pub mod output;
pub mod parse;
pub mod program;
#[cfg(feature = "render")]
pub mod project;
pub mod rational;
pub mod short;
pub mod symbols;
pub mod trig;
pub mod velocity_basis;

pub use diag::{Diagnostic, Error, ErrorKind, SourceFile};
pub use generate::{Generated, Provenance, generate};
pub use lagrange::{Dynamics, derive};
pub use model::{Model, load};
pub use normal::{Angle, Func, Key, Monomial, Poly};
pub use rational::Rational;
pub use symbols::{Role, SymId, Symbol, SymbolKind, Symbols};
