//! The lagrangen side of the peer benches: the release `lagrangen` binary, built,
//! then timed on the biped (`check`'s stage timings and operation counts, and
//! `generate --c`, each the median of several runs).

use super::command::{HEADER_DIR, MODEL, Paths, Result, fail, output, status};
use super::lines::{header_ops, median};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Runs of the `lagrangen` binary whose median is reported.
pub(crate) const LAGRANGEN_RUNS: usize = 7;

/// The release binary and what its runs measured.
pub(crate) struct Lagrangen {
    /// The release binary that was timed.
    pub(crate) exe: PathBuf,
    pub(crate) version: String,
    /// Median of `generate --c`'s own "done in X ms" (parse, derive, program, render, write).
    pub(crate) generate_ms: f64,
    /// Median process wall time of `generate --c`.
    pub(crate) generate_wall_ms: f64,
    /// Median of each stage of `check`, in the order printed.
    pub(crate) stages: Vec<(String, f64)>,
    /// Operation counts of inverse_dynamics and coeffs in the header the harness times
    /// (from its comment), else from `lagrangen check`.
    pub(crate) ops: String,
    pub(crate) coeffs_ops: String,
    /// Set when `lagrangen check` (the working tree) counts differently from the header.
    pub(crate) ops_note: Option<String>,
}

/// The `lagrangen` step: builds the release binary and times it.
pub(crate) fn lagrangen(paths: &Paths) -> Result<Lagrangen> {
    let exe = build(paths)?;
    let (version, _) = output(STEP, Command::new(&exe).arg("--version"))?;
    let (stages, ops, coeffs_ops) = check(paths, &exe)?;
    let (generate_ms, generate_wall_ms) = generate(paths, &exe)?;
    // The harness times the committed header; count what it contains.
    let timed = std::fs::read_to_string(paths.root.join(HEADER_DIR).join("wheeled_biped.h"))
        .unwrap_or_default();
    let (ops, coeffs_ops, ops_note) = match (
        header_ops(&timed, "inverse_dynamics"),
        header_ops(&timed, "coeffs"),
    ) {
        (Some(h_ops), Some(h_coeffs)) => {
            let note = (h_ops != ops || h_coeffs != coeffs_ops).then(|| {
                format!(
                    "`lagrangen check` on the working tree counts inverse_dynamics {ops}, coeffs \
                     {coeffs_ops}; the timed {HEADER_DIR}/wheeled_biped.h says inverse_dynamics \
                     {h_ops}, coeffs {h_coeffs} (regenerate to compare like with like)"
                )
            });
            (h_ops, h_coeffs, note)
        }
        _ => (ops, coeffs_ops, None),
    };
    Ok(Lagrangen {
        exe,
        version: version
            .trim()
            .trim_start_matches("lagrangen")
            .trim()
            .to_string(),
        generate_ms,
        generate_wall_ms,
        stages,
        ops,
        coeffs_ops,
        ops_note,
    })
}

const STEP: &str = "lagrangen";

/// `cargo build --release` of the binary; its path.
fn build(paths: &Paths) -> Result<PathBuf> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    status(
        STEP,
        Command::new(&cargo)
            .args([
                "build",
                "--release",
                "-p",
                "lagrangen",
                "--bin",
                "lagrangen",
            ])
            .current_dir(&paths.root),
    )?;
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .map_or_else(|| paths.root.join("target"), |t| paths.root.join(t));
    let exe = target.join("release/lagrangen");
    if !exe.is_file() {
        return fail(
            STEP,
            format!("no binary at {} after the build", exe.display()),
        );
    }
    Ok(exe)
}

/// `check`, [`LAGRANGEN_RUNS`] times: the median of each stage, and the operation
/// counts of inverse_dynamics and coeffs.
#[allow(clippy::type_complexity)]
fn check(paths: &Paths, exe: &Path) -> Result<(Vec<(String, f64)>, String, String)> {
    let mut stage_runs: Vec<Vec<(String, f64)>> = Vec::new();
    let mut ops = None;
    let mut coeffs_ops = None;
    for _ in 0..LAGRANGEN_RUNS {
        let (stdout, _) = output(
            STEP,
            Command::new(exe)
                .args(["check", MODEL])
                .current_dir(&paths.root),
        )?;
        stage_runs.push(stages(&stdout)?);
        for l in stdout.lines() {
            if let Some(rest) = l.trim().strip_prefix("inverse_dynamics ") {
                ops = Some(rest.trim().to_string());
            }
            if let Some(rest) = l.trim().strip_prefix("coeffs ") {
                coeffs_ops = Some(rest.trim().to_string());
            }
        }
    }
    let (Some(ops), Some(coeffs_ops)) = (ops, coeffs_ops) else {
        return fail(
            STEP,
            "`lagrangen check` printed no inverse_dynamics/coeffs operation counts",
        );
    };
    let names: Vec<String> = stage_runs[0].iter().map(|(n, _)| n.clone()).collect();
    if stage_runs
        .iter()
        .any(|r| r.iter().map(|(n, _)| n).ne(names.iter()))
    {
        return fail(
            STEP,
            "`lagrangen check` printed different stages from run to run",
        );
    }
    let stages = names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            (
                n.clone(),
                median(stage_runs.iter().map(|r| r[i].1).collect()),
            )
        })
        .collect();
    Ok((stages, ops, coeffs_ops))
}

/// The stages of one `check`'s "stages: parse X ms, derive Y ms, program Z ms; total T ms".
fn stages(stdout: &str) -> Result<Vec<(String, f64)>> {
    let Some(line) = stdout
        .lines()
        .find_map(|l| l.trim().strip_prefix("stages: "))
    else {
        return fail(
            STEP,
            format!("`lagrangen check` printed no `stages:` line:\n{stdout}"),
        );
    };
    let mut stages = Vec::new();
    for part in line.split([',', ';']) {
        let words: Vec<&str> = part.split_whitespace().collect();
        match words.as_slice() {
            [name, ms, "ms"] => match ms.parse::<f64>() {
                Ok(x) => stages.push((name.to_string(), x)),
                Err(_) => return fail(STEP, format!("cannot read the stages line `{line}`")),
            },
            _ => return fail(STEP, format!("cannot read the stages line `{line}`")),
        }
    }
    Ok(stages)
}

/// `generate --c`, what the Python scripts do (derive and write C), [`LAGRANGEN_RUNS`]
/// times: the medians of its own "done in X ms" and of the process's wall time.
fn generate(paths: &Paths, exe: &Path) -> Result<(f64, f64)> {
    let header = paths.out.join("lagrangen_wheeled_biped.h");
    let mut inproc = Vec::new();
    let mut wall = Vec::new();
    for _ in 0..LAGRANGEN_RUNS {
        let _ = std::fs::remove_file(&header);
        let start = Instant::now();
        let (_, stderr) = output(
            STEP,
            Command::new(exe)
                .args(["generate", MODEL, "--c"])
                .arg(&header)
                .current_dir(&paths.root),
        )?;
        wall.push(start.elapsed().as_secs_f64() * 1e3);
        let done = stderr.lines().find_map(|l| {
            l.split_once("done in ")
                .and_then(|(_, r)| r.trim().strip_suffix(" ms"))
                .and_then(|x| x.parse::<f64>().ok())
        });
        match done {
            Some(ms) => inproc.push(ms),
            None => {
                return fail(
                    STEP,
                    format!("`lagrangen generate` printed no `done in X ms`:\n{stderr}"),
                );
            }
        }
    }
    Ok((median(inproc), median(wall)))
}
