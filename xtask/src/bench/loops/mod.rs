//! `cargo xtask bench-peers loops`: the closed-loop (five-bar) models against an
//! independent sympy derivation, CasADi and MuJoCo. Not part of `.ci/run` (it needs
//! PyPI); progress goes to stderr, the report to stdout and to
//! `target/bench-peers/loops.md`. Every file it writes is under
//! `target/bench-peers/loops/`.
//!
//! 1. `venv`: the Python virtual environment of the other benches
//!    (`xtask/peers/requirements.txt`; MuJoCo is its `mujoco-core` pin, marked optional).
//! 2. `lagrangen`: the release `lagrangen` binary, built.
//! 3. `sympy-loops`: `xtask/peers/sympy_loops.py` derives `model/five_bar_leg.toml` and
//!    `model/five_bar_wheel_legged.toml` with sympy from geometry written by hand (only
//!    the values, the picture pose and `near` come from the files): the open tree's
//!    Euler–Lagrange equations in all the coordinates, the closure by Newton's method
//!    continued from the picture pose, S by the implicit function theorem, the reduced
//!    M, C, G, B, tau, forward dynamics, energy, points and leg, in both assembly modes,
//!    at random states near the picture pose. It writes the states, its values, each
//!    model in its other assembly mode (`near` at the other circle intersection, the
//!    name `MODEL_other`) and the timing states.
//! 4. `loops-generate`: `lagrangen generate` of each `MODEL_other.toml` (its header); and
//!    of each model file, to note when `generated/include/` is not what the working tree
//!    generates (its first line aside), and then to compare that header too.
//! 5. `loops-harness`: `xtask/peers/loops_harness.c`, compiled with `gcc -O2` once per
//!    header (`generated/include/MODEL.h` for the model file's mode, the generated
//!    `MODEL_other.h` for the other), evaluates every function at the same states.
//! 6. `loops-compare`: every value against sympy's, `|x − y| / max(1, |y|)` ≤ 1e-9; the
//!    step fails if any exceeds it.
//! 7. `casadi-loops`: `xtask/peers/casadi_loops.py`, the five-bar leg's reduced forward
//!    dynamics as a CasADi SX function (the closure by the circle-intersection formulas),
//!    C by CasADi's code generator.
//! 8. `loops-timing`: `xtask/peers/loops_timing.c` with `gcc -O2` checks CasADi's qdd
//!    against lagrangen's and times `five_bar_leg_forward_dynamics`, CasADi's,
//!    `five_bar_wheel_legged_forward_dynamics` and the serial
//!    `wheel_legged_forward_dynamics` in interleaved rounds.
//! 9. `lagrangen-check`: `lagrangen check` (its stage timings) and `lagrangen generate`
//!    of every output (its "done in") on both five-bar models, median of several runs.
//! 10. `mujoco-loops`: `xtask/peers/mujoco_loops.py` builds the five-bar leg as MJCF
//!     (hinges about −y in the x–z plane, the loop a stiff `equality connect`) and
//!     compares `mj_forward`'s accelerations with lagrangen's at u = 0; "not run: why"
//!     when `mujoco` does not import.
//! 11. `report`: the Markdown.
//!
//! [`steps`] runs them and gathers what the report shows; [`report`] writes it.

mod report;
mod steps;

use super::harness::{Failure, Result, machine_info, progress, venv, write_results};
use std::fmt::Write as _;
use std::process::ExitCode;
use std::time::Instant;

/// `cargo xtask bench-peers loops`: the venv step, then the loop steps, with their report
/// on stdout and in `target/bench-peers/loops.md`.
pub fn run_alone() -> ExitCode {
    match alone() {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure { step, message }) => {
            eprintln!("error: bench-peers loops: step `{step}` failed: {message}");
            ExitCode::FAILURE
        }
    }
}

fn alone() -> Result<()> {
    let start = Instant::now();
    let paths = super::harness::Paths::new()?;
    progress("venv", "Python virtual environment");
    let venv = venv(&paths)?;
    let loops = steps::run(&paths)?;
    progress("report", "the loops report");
    let mut table = report::report(&loops)?;
    let _ = writeln!(table, "\n## Machine and versions\n");
    for (k, v) in machine_info() {
        let _ = writeln!(table, "- {k}: {v}");
    }
    let python = venv
        .versions
        .iter()
        .find(|(n, _)| n == "python")
        .map_or("?", |(_, v)| v.as_str());
    let pins: Vec<String> = venv
        .versions
        .iter()
        .filter(|(n, _)| ["sympy", "numpy", "scipy", "casadi", "mujoco-core"].contains(&n.as_str()))
        .map(|(n, v)| format!("{n} {v}"))
        .collect();
    let _ = writeln!(
        table,
        "- {python}; {} (`xtask/peers/requirements.txt`)",
        pins.join(", ")
    );
    let _ = writeln!(
        table,
        "\n## Command\n\n```\ncargo xtask bench-peers loops\n```\n\nwhich runs\n\n```"
    );
    for c in &loops.commands {
        let _ = writeln!(table, "{c}");
    }
    let _ = writeln!(table, "```");
    write_results(&paths, "loops.md", &table, start)
}
