//! The URDF bench of `cargo xtask bench-peers` (issue #15; the order of all steps is in
//! `bench/mod.rs`; `cargo xtask bench-peers urdf` runs the venv step and these alone):
//! the biped imported from `model/wheeled_biped.urdf` by the library, checked against
//! Pinocchio loading the same URDF, and both timed in one C++ program.
//!
//! - `urdf-import`: `lagrangen::import::urdf_to_model` (plane xz, th0 prescribed, field
//!   base, as the README's `lagrangen import` line), then `lagrangen::generate` of the
//!   imported text; writes `target/bench-peers/urdf/wheeled_biped.toml` and its C header
//!   `wheeled_biped.h` there.
//! - `urdf-harness`: writes `STATES` random states, compiles `xtask/peers/urdf_harness.c`
//!   against that header (`gcc -O2 -std=c11`) and runs it: the header's M, tau and G a at
//!   each state, at the model's default parameters.
//! - `pinocchio-urdf`: `xtask/peers/pinocchio_urdf.py` compares Pinocchio's `crba`,
//!   `rnea` and `computeGeneralizedGravity` on the same URDF with them, every entry to
//!   1e-10 relative, and fails the run if any differs.
//! - `pinocchio-timing`: compiles `xtask/peers/pinocchio_timing.cpp` with `g++ -O2`
//!   against the Pinocchio, Boost and Eigen headers and the libraries of the venv's
//!   wheels (`cmeel.prefix`), the imported header included as C, and runs it: Pinocchio's
//!   `rnea` and `aba` and lagrangen's `inverse_dynamics` and `forward_dynamics`, checked
//!   against each other and then timed in the same interleaved rounds. The binary is kept
//!   and only rebuilt when its source or the header changed: the compile takes minutes.
//!
//! The Pinocchio steps say "not run: why" (here and in the report) when `pin` is not
//! installed, and `pinocchio-timing` does when the headers or libraries are missing or
//! the compile fails.
//!
//! [`steps`] runs them and gathers what the report shows; [`report`] writes it.

mod report;
mod steps;

pub(crate) use report::report;
pub(crate) use steps::run;

use super::harness::{Failure, Paths, Result, machine_info, progress, venv, write_results};
use std::fmt::Write as _;
use std::process::ExitCode;
use std::time::Instant;

/// `cargo xtask bench-peers urdf`: the venv step, then the URDF steps alone, with their
/// report on stdout and in `target/bench-peers/results-urdf.md`.
pub fn run_alone() -> ExitCode {
    match alone() {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure { step, message }) => {
            eprintln!("error: bench-peers urdf: step `{step}` failed: {message}");
            ExitCode::FAILURE
        }
    }
}

fn alone() -> Result<()> {
    let start = Instant::now();
    let paths = Paths::new()?;
    progress("venv", "Python virtual environment");
    let venv = venv(&paths)?;
    let urdf = run(&paths, venv.missing_optional.as_deref())?;
    let mut table = report(&urdf)?;
    let _ = writeln!(table, "\n## Machine\n");
    for (k, v) in machine_info() {
        let _ = writeln!(table, "- {k}: {v}");
    }
    let _ = writeln!(
        table,
        "\n## Command\n\n```\ncargo xtask bench-peers urdf\n```"
    );
    write_results(&paths, "results-urdf.md", &table, start)
}
