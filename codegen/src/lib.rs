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

//! A library user needs the root alone:
//!
//! ```
//! let text = lagrangen::planar_chain(2).expect("a 2-link chain");
//! let g = lagrangen::generate("model/planar_chain_2.toml", text.as_bytes())?;
//! let header = g.c_header(); // C99, `double` and `float`, branch-free
//! assert!(header.contains("planar_chain_2_forward_dynamics"));
//! // Every emitted function, evaluated in f64 without compiling it.
//! let mass_matrix = g.programs.program("mass_matrix").expect("every model has M");
//! let p = g.dynamics.model.parameter_values();
//! let k = g.programs.coeffs.eval(|_, i| p[i]).concat();
//! let m = mass_matrix.eval(|arg, i| match arg {
//!     lagrangen::Arg::Coeff => k[i],
//!     _ => 0.3,
//! });
//! assert_eq!(m[0].len(), 4);
//! # Ok::<(), lagrangen::Error>(())
//! ```
//!
//! The stage modules are private; lagrangen's own tests, xtask and control crate
//! reach them through [`internal`], which is no stable API.

#![warn(missing_docs)]

mod algebra;
mod emit;
#[cfg(feature = "render")]
mod files;
mod front;
#[cfg(feature = "identify")]
pub mod identify;
#[cfg(feature = "import")]
pub mod import;
mod mechanics;
#[cfg(feature = "markdown")]
mod paper;
mod pipeline;
mod program;

pub use algebra::normal::{Angle, Func, Key, Monomial, Poly};
pub use algebra::rational::Rational;
pub use algebra::symbols::{Role, SymId, Symbol, SymbolKind, Symbols};
pub use emit::provenance::Provenance;
#[cfg(feature = "markdown")]
pub use emit::svg::escape as escape_xml;
#[cfg(feature = "render")]
pub use files::output::write_all;
pub use front::catalog::{MAX_CHAIN_LINKS, planar_chain};
pub use front::diag::{Diagnostic, Error, ErrorKind, SourceFile};
pub use front::load::{MAX_FILE_BYTES, load, read_file as read_model_file};
pub use front::model::{Model, TrigMode};
pub use mechanics::{Dynamics, derive};
pub use pipeline::{EmitOptions, Generated, format_timings, generate, generate_with};
pub use program::{Arg, FUNCTIONS, FunctionSpec, OpCount, Program, Programs};

/// The stages' own modules, for lagrangen's tests, its xtask and the
/// `lagrangen-control` crate of this workspace: what they check or build on
/// below the root's API (the normal form, the programs' forms, the repository's
/// layout). Not a stable API; a library user needs none of it.
#[doc(hidden)]
pub mod internal {
    #![allow(missing_docs)]
    pub mod algebra {
        pub use crate::algebra::*;
    }
    pub mod emit {
        pub use crate::emit::*;
    }
    #[cfg(feature = "render")]
    pub mod files {
        pub use crate::files::*;
    }
    pub mod front {
        pub use crate::front::*;
    }
    pub mod mechanics {
        pub use crate::mechanics::*;
    }
    #[cfg(feature = "markdown")]
    pub mod paper {
        pub use crate::paper::*;
    }
    pub mod pipeline {
        pub use crate::pipeline::*;
    }
    pub mod program {
        pub use crate::program::*;
    }
}
