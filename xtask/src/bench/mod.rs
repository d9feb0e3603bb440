//! `cargo xtask bench-peers`: lagrangen's wheeled biped next to the same inverse
//! dynamics derived with sympy and with CasADi; then its forward dynamics and exact
//! linearisation next to CasADi's, sympy's and Pinocchio's, and lagrangen-control's LQR
//! gains next to python-control's; then the biped imported from its URDF next to
//! Pinocchio. Each bench is a module of its own ([`peers`], [`forward`], [`urdf`]; and
//! [`macro_expansion`] for `cargo xtask bench-macro`), and they share only [`harness`].
//!
//! 1. `venv`: a Python virtual environment in `target/bench-peers/venv` with the pins of
//!    `xtask/peers/requirements.txt` (reused when it already has them). Pins marked
//!    `# optional` (Pinocchio's) may fail to install: the rest is then installed without
//!    them and the step that needs them says so.
//! 2. `sympy`, `casadi`: `xtask/peers/{sympy,casadi}_biped.py` derive the biped and write
//!    C into `target/bench-peers/`, reporting their own timings.
//! 3. `sympy-forward`, `casadi-forward`: `xtask/peers/{sympy,casadi}_forward.py`, the
//!    same for forward dynamics and the linearisation.
//! 4. `lagrangen`: the release `lagrangen` binary's `check` and `generate` on
//!    `model/wheeled_biped.toml`, median of several runs.
//! 5. `compile`, `harness`: `xtask/peers/harness.c` with `gcc -O2` against
//!    `generated/include/wheeled_biped.h` and the peers' C; it checks that all three agree
//!    and times them.
//! 6. `lagrangen-inline`: `lagrangen generate --trig inline` writes the biped's header with
//!    its own branch-free sin/cos into `target/bench-peers/inline/`.
//! 7. `compile-forward`, `forward-harness`: `xtask/peers/forward_harness.c` the same way
//!    for forward dynamics and the linearisation, with that header in
//!    `xtask/peers/lagrangen_inline.c` and sin/cos-only entries; it also writes states for
//!    Pinocchio.
//! 8. `pinocchio`: `xtask/peers/pinocchio_biped.py` compares Pinocchio's ABA and its
//!    derivatives with lagrangen's at those states and times them.
//! 9. `lqr`: the `wheel_legged_lqr` example's `--dump`, then `xtask/peers/lqr_check.py`.
//! 10. `urdf-import`, `urdf-harness`, `pinocchio-urdf`, `pinocchio-timing`: the biped
//!     imported from `model/wheeled_biped.urdf` against Pinocchio on the same URDF, and
//!     both timed in C++ ([`urdf`]; `cargo xtask bench-peers urdf` runs these alone).
//! 11. `report`: Markdown tables on stdout and in `target/bench-peers/results.md`.
//!
//! `cargo xtask bench-peers loops` runs the closed-loop (five-bar) bench alone, against
//! sympy, CasADi and MuJoCo ([`loops`]; not part of the run above).
//!
//! Not part of `.ci/run`: it needs PyPI. Progress goes to stderr, the table to stdout.

mod forward;
mod harness;
pub(crate) mod loops;
pub(crate) mod macro_expansion;
mod peers;
pub(crate) mod urdf;

use harness::{Failure, Paths, Result, Venv, lagrangen, machine_info, progress, venv};
use std::fmt::Write as _;
use std::process::ExitCode;
use std::time::Instant;

/// `cargo xtask bench-peers`: every step, then the report.
pub fn run_peers() -> ExitCode {
    match bench() {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure { step, message }) => {
            eprintln!("error: bench-peers: step `{step}` failed: {message}");
            ExitCode::FAILURE
        }
    }
}

fn bench() -> Result<()> {
    let start = Instant::now();
    let paths = Paths::new()?;

    progress("venv", "Python virtual environment");
    let Venv {
        versions,
        missing_optional,
    } = venv(&paths)?;

    let inverse_peers = peers::scripts(&paths)?;
    let (sympy_forward, casadi_forward) = forward::scripts(&paths)?;

    progress("lagrangen", "release build, then check and generate");
    let lagrangen = lagrangen(&paths)?;

    let inverse = peers::run(&paths, inverse_peers)?;
    let fwd = forward::run(
        &paths,
        &lagrangen,
        sympy_forward,
        casadi_forward,
        missing_optional.as_deref(),
    )?;
    let mut compile_commands = inverse.compile_commands.clone();
    compile_commands.extend(fwd.compile_commands.iter().cloned());

    let urdf = urdf::run(&paths, missing_optional.as_deref())?;

    progress("report", "results table");
    let mut table = peers::report(&inverse, &lagrangen)?;
    table.push_str(&forward::report(&fwd, &lagrangen)?);
    closing(&mut table, &versions, &compile_commands);
    table.push_str(&urdf::report(&urdf)?);
    harness::write_results(&paths, "results.md", &table, start)
}

/// The machine, the versions and the commands that reproduce the tables.
fn closing(s: &mut String, versions: &[(String, String)], compile_commands: &[String]) {
    let python = versions
        .iter()
        .find(|(n, _)| n == "python")
        .map_or("?", |(_, v)| v.as_str());
    let _ = writeln!(s, "\n## Machine and versions\n");
    for (k, v) in machine_info() {
        let _ = writeln!(s, "- {k}: {v}");
    }
    let pins: Vec<String> = versions
        .iter()
        .filter(|(n, _)| n != "python")
        .map(|(n, v)| format!("{n} {v}"))
        .collect();
    let _ = writeln!(
        s,
        "- {python}; {} (`xtask/peers/requirements.txt`)",
        pins.join(", ")
    );
    let _ = writeln!(s, "\n## Command\n\n```\ncargo xtask bench-peers\n```\n");
    let _ = writeln!(
        s,
        "which writes the header with inline sin/cos and compiles the harnesses with\n\n```"
    );
    for c in compile_commands {
        let _ = writeln!(s, "{c}");
    }
    let _ = writeln!(s, "```");
}
