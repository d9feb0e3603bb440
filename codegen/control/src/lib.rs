//! LQR design and simulation on the models lagrangen derives: a model's
//! programs evaluated as a robot ([`evaluated`]; a compiled module through
//! [`robot!`]), a Riccati solver ([`riccati`]), balanced equilibria of
//! underactuated robots ([`balance`]), fixed-step simulation ([`simulate`]),
//! polynomial gain fits ([`fit`]) and SVG line charts ([`svg`]), put together for
//! the wheel-legged robot in [`wheel_legged`], whose files `cargo xtask
//! regenerate` writes to `generated/control/` with the model's own.

pub mod balance;
pub mod evaluated;
pub mod fit;
pub mod riccati;
pub mod robot;
pub mod simulate;
pub mod svg;
pub mod wheel_legged;

pub use evaluated::ModelRobot;
pub use nalgebra;
pub use robot::Robot;

use lagrangen::Error;
use lagrangen::internal::files::project::{Progress, Rendered, render_all_with};

/// Everything `generated/` holds for the models in `root/model/`: each model's
/// outputs and, for the model a design is made for, the design's. The one call
/// behind `cargo xtask regenerate`, its `--check` and the freshness test.
pub fn render_workspace(
    root: &std::path::Path,
    progress: &dyn Fn(Progress<'_>),
) -> Result<Rendered, Error> {
    render_all_with(root, &[wheel_legged::STAGE], progress)
}
