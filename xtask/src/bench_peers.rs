//! `cargo xtask bench-peers`: lagrangen's wheeled biped next to the same inverse
//! dynamics derived with sympy and with CasADi; then its forward dynamics and exact
//! linearisation next to CasADi's, sympy's and Pinocchio's, and lagrangen-control's LQR
//! gains next to python-control's (those steps are in `bench_peers_forward.rs`).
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
//!     both timed in C++ (`bench_peers_urdf.rs`; `cargo xtask bench-peers urdf` runs
//!     these alone).
//! 11. `report`: Markdown tables on stdout and in `target/bench-peers/results.md`.
//!
//! Not part of `.ci/run`: it needs PyPI. Progress goes to stderr, the table to stdout.

use crate::bench_peers_forward as forward;
use crate::bench_peers_urdf as urdf;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::time::Instant;

/// Runs of each peer script (fresh processes); the median run is reported.
pub(crate) const PEER_RUNS: usize = 3;
/// Runs of the `lagrangen` binary whose median is reported.
const LAGRANGEN_RUNS: usize = 7;
/// Timing rounds of the harness (the median over rounds is reported).
pub(crate) const ROUNDS: usize = 31;
pub(crate) const MODEL: &str = "model/wheeled_biped.toml";
pub(crate) const HEADER_DIR: &str = "generated/include";
pub(crate) const CFLAGS: &[&str] = &["-O2", "-std=c11"];

/// A failed step: its name and what went wrong.
pub(crate) struct Failure {
    pub(crate) step: &'static str,
    pub(crate) message: String,
}

pub(crate) type Result<T> = std::result::Result<T, Failure>;

pub(crate) fn fail<T>(step: &'static str, message: impl Into<String>) -> Result<T> {
    Err(Failure {
        step,
        message: message.into(),
    })
}

pub fn run() -> ExitCode {
    match bench() {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure { step, message }) => {
            eprintln!("error: bench-peers: step `{step}` failed: {message}");
            ExitCode::FAILURE
        }
    }
}

pub(crate) struct Paths {
    pub(crate) root: PathBuf,
    pub(crate) out: PathBuf,
    pub(crate) peers: PathBuf,
    pub(crate) python: PathBuf,
}

fn bench() -> Result<()> {
    let start = Instant::now();
    let root = crate::root();
    let out = root.join("target/bench-peers");
    let paths = Paths {
        peers: root.join("xtask/peers"),
        python: out.join("venv/bin/python"),
        out,
        root,
    };
    if let Err(e) = std::fs::create_dir_all(&paths.out) {
        return fail(
            "venv",
            format!("cannot create {}: {e}", paths.out.display()),
        );
    }

    progress("venv", "Python virtual environment");
    let Venv {
        versions,
        missing_optional,
    } = venv(&paths)?;

    progress("sympy", "derivation and C with sympy");
    let sympy = peer_script(&paths, "sympy", "sympy_biped.py", &[])?;
    progress("casadi", "derivation and C with CasADi");
    let casadi = peer_script(&paths, "casadi", "casadi_biped.py", &[])?;
    let (sympy_forward, casadi_forward) = forward::peers(&paths)?;

    progress("lagrangen", "release build, then check and generate");
    let lagrangen = lagrangen(&paths)?;

    progress("compile", "gcc the timing harness");
    let (harness, mut compile_commands) = compile(&paths)?;

    progress("harness", "agreement check and timing");
    let timing = run_harness(&harness)?;

    let fwd = forward::run(
        &paths,
        &lagrangen,
        sympy_forward,
        casadi_forward,
        missing_optional.as_deref(),
    )?;
    compile_commands.extend(fwd.compile_commands.iter().cloned());

    let urdf = urdf::run(&paths, missing_optional.as_deref())?;

    progress("report", "results table");
    let machine = machine_info();
    let table = report(&Report {
        versions: &versions,
        sympy: &sympy,
        casadi: &casadi,
        lagrangen: &lagrangen,
        timing: &timing,
        machine: &machine,
        compile_commands: &compile_commands,
        forward: &fwd,
    })?;
    let table = table + &urdf::report(&urdf)?;
    print!("{table}");
    let results = paths.out.join("results.md");
    if let Err(e) = std::fs::write(&results, &table) {
        return fail("report", format!("cannot write {}: {e}", results.display()));
    }
    eprintln!(
        "bench-peers: wrote {} ({:.1} s in all)",
        rel(&paths.root, &results),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

pub(crate) fn progress(step: &str, what: &str) {
    eprintln!("bench-peers: [{step}] {what}");
}

fn rel(root: &Path, p: &Path) -> String {
    p.strip_prefix(root).unwrap_or(p).display().to_string()
}

/// Runs a command to completion, capturing stdout and stderr; a spawn failure or a
/// non-zero exit fails `step`, showing the command and its stderr.
pub(crate) fn output(step: &'static str, cmd: &mut Command) -> Result<(String, String)> {
    let shown = show(cmd);
    let out = match cmd.stdin(Stdio::null()).output() {
        Ok(o) => o,
        Err(e) => return fail(step, format!("cannot run `{shown}`: {e}")),
    };
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    if !out.status.success() {
        return fail(
            step,
            format!(
                "`{shown}` exited with {}\n--- stderr ---\n{}\n--- stdout ---\n{}",
                out.status,
                tail(&stderr, 60),
                tail(&stdout, 30)
            ),
        );
    }
    Ok((stdout, stderr))
}

/// Runs a command with its output going to our stderr (for pip and cargo's progress).
pub(crate) fn status(step: &'static str, cmd: &mut Command) -> Result<()> {
    let shown = show(cmd);
    match cmd.stdin(Stdio::null()).stdout(std::io::stderr()).status() {
        Ok(s) if s.success() => Ok(()),
        Ok(s) => fail(step, format!("`{shown}` exited with {s}")),
        Err(e) => fail(step, format!("cannot run `{shown}`: {e}")),
    }
}

fn show(cmd: &Command) -> String {
    std::iter::once(cmd.get_program())
        .chain(cmd.get_args())
        .map(|a| a.to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join(" ")
}

fn tail(s: &str, lines: usize) -> String {
    let all: Vec<&str> = s.lines().collect();
    all[all.len().saturating_sub(lines)..].join("\n")
}

// ---- venv ----

/// The `name==version` pins of the requirements file, each with whether it is marked
/// `# optional`.
fn pins(requirements: &Path) -> Result<Vec<(String, String, bool)>> {
    let text = match std::fs::read_to_string(requirements) {
        Ok(t) => t,
        Err(e) => {
            return fail(
                "venv",
                format!("cannot read {}: {e}", requirements.display()),
            );
        }
    };
    let mut pins = Vec::new();
    for line in text.lines() {
        let (line, comment) = line.split_once('#').unwrap_or((line, ""));
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let optional = comment.trim() == "optional";
        match line.split_once("==") {
            Some((name, version)) => pins.push((
                name.trim().to_string(),
                version.trim().to_string(),
                optional,
            )),
            None => {
                return fail(
                    "venv",
                    format!(
                        "{}: `{line}` is not an exact `name==version` pin",
                        requirements.display()
                    ),
                );
            }
        }
    }
    Ok(pins)
}

/// Installed versions of `names` in the venv, or None when its Python does not run.
fn installed(python: &Path, names: &[&str]) -> Option<HashMap<String, String>> {
    const SCRIPT: &str = "import importlib.metadata as m, sys\n\
        for n in sys.argv[1:]:\n    \
            try:\n        print(n, m.version(n))\n    \
            except m.PackageNotFoundError:\n        print(n, '-')\n";
    let out = Command::new(python)
        .arg("-c")
        .arg(SCRIPT)
        .args(names)
        .stdin(Stdio::null())
        .stderr(Stdio::null())
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    Some(
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .filter_map(|l| l.split_once(' '))
            .map(|(n, v)| (n.to_string(), v.to_string()))
            .collect(),
    )
}

fn missing_pins(python: &Path, pins: &[(String, String, bool)]) -> Option<Vec<String>> {
    let names: Vec<&str> = pins.iter().map(|(n, _, _)| n.as_str()).collect();
    let have = installed(python, &names)?;
    Some(
        pins.iter()
            .filter(|(n, v, _)| have.get(n) != Some(v))
            .map(|(n, v, _)| {
                format!(
                    "{n}=={v} (have {})",
                    have.get(n).map_or("-", String::as_str)
                )
            })
            .collect(),
    )
}

/// The venv's pins (name, version) and the Python version; and, when pins marked
/// `# optional` could not be installed, which.
pub(crate) struct Venv {
    pub(crate) versions: Vec<(String, String)>,
    pub(crate) missing_optional: Option<String>,
}

fn pip_install(paths: &Paths, requirements: &Path) -> Result<()> {
    status(
        "venv",
        Command::new(&paths.python)
            .args([
                "-m",
                "pip",
                "install",
                "--disable-pip-version-check",
                "--no-input",
                "--only-binary=:all:",
                "-r",
            ])
            .arg(requirements),
    )
}

/// Makes sure the venv has the pinned versions (all of them, or at least those not
/// marked optional).
pub(crate) fn venv(paths: &Paths) -> Result<Venv> {
    let requirements = paths.peers.join("requirements.txt");
    let pins = pins(&requirements)?;
    let required: Vec<(String, String, bool)> = pins.iter().filter(|p| !p.2).cloned().collect();
    let venv_dir = paths.out.join("venv");
    let mut missing_optional = None;
    match missing_pins(&paths.python, &pins) {
        Some(missing) if missing.is_empty() => {
            eprintln!("bench-peers: reusing {}", rel(&paths.root, &venv_dir));
        }
        state => {
            if state.is_none() {
                let python3 = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
                eprintln!(
                    "bench-peers: creating {} with {python3} -m venv",
                    rel(&paths.root, &venv_dir)
                );
                status(
                    "venv",
                    Command::new(&python3)
                        .args(["-m", "venv", "--clear"])
                        .arg(&venv_dir),
                )?;
            } else if let Some(missing) = state {
                eprintln!("bench-peers: installing {}", missing.join(", "));
            }
            if let Err(all) = pip_install(paths, &requirements) {
                if required.len() == pins.len() {
                    return Err(all);
                }
                // Without the optional pins: write the others to a file of their own.
                let subset = paths.out.join("requirements-required.txt");
                let text: String = required
                    .iter()
                    .map(|(n, v, _)| format!("{n}=={v}\n"))
                    .collect();
                if let Err(e) = std::fs::write(&subset, text) {
                    return fail("venv", format!("cannot write {}: {e}", subset.display()));
                }
                eprintln!(
                    "bench-peers: {}; installing without the pins marked optional",
                    all.message
                );
                pip_install(paths, &subset)?;
            }
            match missing_pins(&paths.python, &required) {
                Some(m) if m.is_empty() => {}
                Some(m) => {
                    return fail(
                        "venv",
                        format!("after pip install, still not installed: {}", m.join(", ")),
                    );
                }
                None => return fail("venv", "the venv's python does not run after pip install"),
            }
            if let Some(m) = missing_pins(&paths.python, &pins).filter(|m| !m.is_empty()) {
                eprintln!("bench-peers: optional pins not installed: {}", m.join(", "));
                missing_optional = Some(format!(
                    "pip could not install the optional pins of xtask/peers/requirements.txt \
                     (see pip's output on stderr): {}",
                    m.join(", ")
                ));
            }
        }
    }
    let (py_out, py_err) = output("venv", Command::new(&paths.python).arg("--version"))?;
    let mut versions: Vec<(String, String)> = pins.into_iter().map(|(n, v, _)| (n, v)).collect();
    versions.push((
        "python".into(),
        format!("{}{}", py_out.trim(), py_err.trim()),
    ));
    Ok(Venv {
        versions,
        missing_optional,
    })
}

// ---- peers ----

/// What a peer script printed as `result KEY VALUE`, plus its process wall time.
pub(crate) struct Peer {
    pub(crate) results: HashMap<String, String>,
    pub(crate) wall_ms: f64,
}

impl Peer {
    pub(crate) fn get(&self, step: &'static str, key: &str) -> Result<&str> {
        match self.results.get(key) {
            Some(v) => Ok(v),
            None => fail(step, format!("the script printed no `result {key} …` line")),
        }
    }

    pub(crate) fn ms(&self, step: &'static str, key: &str) -> Result<f64> {
        let v = self.get(step, key)?;
        match v.parse() {
            Ok(x) => Ok(x),
            Err(_) => fail(step, format!("`result {key} {v}` is not a number")),
        }
    }
}

/// Runs `xtask/peers/SCRIPT ARGS…` once in the venv (PYTHONHASHSEED fixed) and reads its
/// `result KEY VALUE` lines.
pub(crate) fn script_once(
    paths: &Paths,
    step: &'static str,
    script: &str,
    args: &[&std::ffi::OsStr],
) -> Result<Peer> {
    let start = Instant::now();
    let (stdout, stderr) = output(
        step,
        Command::new(&paths.python)
            .arg(paths.peers.join(script))
            .args(args)
            .env("PYTHONHASHSEED", "0"),
    )?;
    let wall_ms = start.elapsed().as_secs_f64() * 1e3;
    if !stderr.trim().is_empty() {
        eprintln!("{}", stderr.trim_end());
    }
    let results: HashMap<String, String> = stdout
        .lines()
        .filter_map(|l| l.strip_prefix("result "))
        .filter_map(|l| l.split_once(' '))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    Ok(Peer { results, wall_ms })
}

/// Runs a peer script (`SCRIPT OUT_DIR EXTRA…`) `PEER_RUNS` times (each a fresh
/// interpreter, so no warm caches) and keeps the run with the median in-process time.
/// PYTHONHASHSEED is fixed so that every run writes the same C.
pub(crate) fn peer_script(
    paths: &Paths,
    step: &'static str,
    script: &str,
    extra: &[&str],
) -> Result<Peer> {
    let mut args = vec![paths.out.as_os_str()];
    args.extend(extra.iter().map(std::ffi::OsStr::new));
    let mut runs = Vec::new();
    for _ in 0..PEER_RUNS {
        let peer = script_once(paths, step, script, &args)?;
        let wall_ms = peer.wall_ms;
        let total = peer.ms(step, "total_ms")?;
        eprintln!(
            "bench-peers: {step}: {total:.1} ms in-process ({wall_ms:.1} ms with interpreter start and import)"
        );
        runs.push((total, peer));
    }
    runs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mid = runs.len() / 2;
    Ok(runs.swap_remove(mid).1)
}

// ---- lagrangen ----

pub(crate) struct Lagrangen {
    /// The release binary that was timed.
    pub(crate) exe: PathBuf,
    pub(crate) version: String,
    /// Median of `generate --c`'s own "done in X ms" (parse, derive, program, render, write).
    pub(crate) generate_ms: f64,
    /// Median process wall time of `generate --c`.
    pub(crate) generate_wall_ms: f64,
    /// Median of each stage of `check`, in the order printed.
    stages: Vec<(String, f64)>,
    /// Operation counts of inverse_dynamics and coeffs in the header the harness times
    /// (from its comment), else from `lagrangen check`.
    ops: String,
    coeffs_ops: String,
    /// Set when `lagrangen check` (the working tree) counts differently from the header.
    ops_note: Option<String>,
}

/// The "Floating-point operations per call" entry `name` of the generated header.
pub(crate) fn header_ops(header: &str, name: &str) -> Option<String> {
    header.lines().find_map(|l| {
        let rest = l.trim_start().strip_prefix('*')?.trim_start();
        let rest = rest.strip_prefix(name)?;
        rest.starts_with(' ')
            .then(|| rest.trim().to_string())
            .filter(|r| r.contains(" add"))
    })
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn lagrangen(paths: &Paths) -> Result<Lagrangen> {
    const STEP: &str = "lagrangen";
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
    let (version, _) = output(STEP, Command::new(&exe).arg("--version"))?;

    // `check`: the operation counts and the stage timings.
    let mut stage_runs: Vec<Vec<(String, f64)>> = Vec::new();
    let mut ops = None;
    let mut coeffs_ops = None;
    for _ in 0..LAGRANGEN_RUNS {
        let (stdout, _) = output(
            STEP,
            Command::new(&exe)
                .args(["check", MODEL])
                .current_dir(&paths.root),
        )?;
        let Some(line) = stdout
            .lines()
            .find_map(|l| l.trim().strip_prefix("stages: "))
        else {
            return fail(
                STEP,
                format!("`lagrangen check` printed no `stages:` line:\n{stdout}"),
            );
        };
        // "parse X ms, derive Y ms, program Z ms; total T ms"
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
        stage_runs.push(stages);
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

    // `generate --c`: what the Python scripts do, derive and write C.
    let header = paths.out.join("lagrangen_wheeled_biped.h");
    let mut inproc = Vec::new();
    let mut wall = Vec::new();
    for _ in 0..LAGRANGEN_RUNS {
        let _ = std::fs::remove_file(&header);
        let start = Instant::now();
        let (_, stderr) = output(
            STEP,
            Command::new(&exe)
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
        generate_ms: median(inproc),
        generate_wall_ms: median(wall),
        stages,
        ops,
        coeffs_ops,
        ops_note,
    })
}

// ---- compile and run the harness ----

fn compile(paths: &Paths) -> Result<(PathBuf, Vec<String>)> {
    let sources = [
        (paths.peers.join("harness.c"), true),
        (paths.out.join("sympy_biped.c"), false),
        (paths.out.join("casadi_biped.c"), false),
        (paths.out.join("casadi_biped_f32.c"), false),
    ];
    compile_sources(paths, "compile", &sources, "harness")
}

/// Compiles each (source, ours) to an object in the output directory (ours with
/// warnings on) and links them into `exe`; returns it and the commands, as run.
pub(crate) fn compile_sources(
    paths: &Paths,
    step: &'static str,
    sources: &[(PathBuf, bool)],
    exe: &str,
) -> Result<(PathBuf, Vec<String>)> {
    let gcc = std::env::var("CC").unwrap_or_else(|_| "gcc".into());
    let include = paths.root.join(HEADER_DIR);
    let mut commands = Vec::new();
    let mut objects = Vec::new();
    for (src, ours) in sources {
        let obj = paths
            .out
            .join(src.file_name().unwrap_or_default())
            .with_extension("o");
        let mut cmd = Command::new(&gcc);
        cmd.args(CFLAGS);
        if *ours {
            cmd.args(["-Wall", "-Wextra"]);
        }
        cmd.arg("-I")
            .arg(&include)
            .arg("-I")
            .arg(&paths.out)
            .arg("-c")
            .arg(src)
            .arg("-o")
            .arg(&obj)
            .current_dir(&paths.root);
        commands.push(show_rel(&paths.root, &cmd));
        let (_, stderr) = output(step, &mut cmd)?;
        if *ours && !stderr.trim().is_empty() {
            eprintln!("{}", stderr.trim_end());
        }
        objects.push(obj);
    }
    let exe = paths.out.join(exe);
    let mut cmd = Command::new(&gcc);
    cmd.args(&objects)
        .arg("-lm")
        .arg("-o")
        .arg(&exe)
        .current_dir(&paths.root);
    commands.push(show_rel(&paths.root, &cmd));
    output(step, &mut cmd)?;
    Ok((exe, commands))
}

pub(crate) fn show_rel(root: &Path, cmd: &Command) -> String {
    let root = format!("{}/", root.display());
    show(cmd).replace(&root, "")
}

/// ns per evaluation: (precision, implementation) -> (median, min); and the agreement
/// check's largest relative error per (precision, implementation).
struct Timing {
    ns: HashMap<(String, String), (f64, f64)>,
    max_err: Vec<(String, String, String)>,
}

fn run_harness(exe: &Path) -> Result<Timing> {
    const STEP: &str = "harness";
    let (stdout, stderr) = output(STEP, Command::new(exe).arg(ROUNDS.to_string()))?;
    if !stderr.trim().is_empty() {
        eprintln!("{}", stderr.trim_end());
    }
    let mut ns = HashMap::new();
    let mut max_err = Vec::new();
    for line in stdout.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.as_slice() {
            ["time", prec, imp, med, min] => match (med.parse(), min.parse()) {
                (Ok(med), Ok(min)) => {
                    ns.insert((prec.to_string(), imp.to_string()), (med, min));
                }
                _ => return fail(STEP, format!("cannot read `{line}`")),
            },
            ["check", prec, imp, err] => {
                max_err.push((prec.to_string(), imp.to_string(), err.to_string()));
            }
            _ => {}
        }
    }
    if ns.len() != 8 {
        return fail(
            STEP,
            format!("expected 8 timings, got {}:\n{stdout}", ns.len()),
        );
    }
    Ok(Timing { ns, max_err })
}

// ---- report ----

pub(crate) fn machine_info() -> Vec<(String, String)> {
    let run = |prog: &str, args: &[&str]| -> Option<String> {
        let o = Command::new(prog)
            .args(args)
            .stdin(Stdio::null())
            .output()
            .ok()?;
        o.status
            .success()
            .then(|| String::from_utf8_lossy(&o.stdout).into_owned())
    };
    let cpu = run("lscpu", &[])
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("Model name:").map(|m| m.trim().to_string()))
        })
        .unwrap_or_else(|| "unknown (no lscpu)".into());
    let cores = std::thread::available_parallelism().map_or(0, usize::from);
    let gcc = std::env::var("CC").unwrap_or_else(|_| "gcc".into());
    let gcc_version = run(&gcc, &["--version"])
        .and_then(|s| s.lines().next().map(str::to_string))
        .unwrap_or_default();
    let rustc = run("rustc", &["--version"])
        .map(|s| s.trim().to_string())
        .unwrap_or_default();
    let os = std::fs::read_to_string("/etc/os-release")
        .ok()
        .and_then(|s| {
            s.lines().find_map(|l| {
                l.strip_prefix("PRETTY_NAME=")
                    .map(|v| v.trim_matches('"').to_string())
            })
        })
        .unwrap_or_default();
    vec![
        ("CPU".into(), format!("{cpu} ({cores} cores available)")),
        ("OS".into(), os),
        ("C compiler".into(), gcc_version),
        ("Rust".into(), rustc),
    ]
}

struct Report<'a> {
    versions: &'a [(String, String)],
    sympy: &'a Peer,
    casadi: &'a Peer,
    lagrangen: &'a Lagrangen,
    timing: &'a Timing,
    machine: &'a [(String, String)],
    compile_commands: &'a [String],
    forward: &'a forward::Forward,
}

/// Adds operation counts written as "21 add, 25 mul, 3 neg, 0 sin, 0 cos".
pub(crate) fn add_ops(a: &str, b: &str) -> String {
    let mut order: Vec<String> = Vec::new();
    let mut sum: HashMap<String, u64> = HashMap::new();
    for part in a.split(',').chain(b.split(',')) {
        if let Some((n, name)) = part.trim().split_once(' ')
            && let Ok(n) = n.parse::<u64>()
        {
            if !sum.contains_key(name) {
                order.push(name.to_string());
            }
            *sum.entry(name.to_string()).or_default() += n;
        }
    }
    order
        .iter()
        .map(|name| format!("{} {name}", sum[name]))
        .collect::<Vec<_>>()
        .join(", ")
}

fn report(r: &Report) -> Result<String> {
    const STEP: &str = "report";
    let version = |name: &str| {
        r.versions
            .iter()
            .find(|(n, _)| n == name)
            .map_or("?", |(_, v)| v.as_str())
    };
    let ns = |prec: &str, imp: &str| -> String {
        r.timing
            .ns
            .get(&(prec.to_string(), imp.to_string()))
            .map_or("?".into(), |(med, _)| format!("{med:.1}"))
    };
    let l = r.lagrangen;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Peer benchmark: wheeled biped inverse dynamics, forward dynamics and linearisation\n"
    );
    let _ = writeln!(
        s,
        "tau = M(q, r) qdd + C(q, qd, r, rd) + G(q, r) a for `{MODEL}` (3 joints, prescribed base \
         angle, 11 parameters), derived from the same Lagrangian by each tool and emitted as C.\n"
    );
    let _ = writeln!(
        s,
        "| tool | version | derive + emit C, in-process (ms) | same, whole process (ms) | ns/eval f64 | ns/eval f32 | operations per evaluation |"
    );
    let _ = writeln!(s, "| --- | --- | ---: | ---: | ---: | ---: | --- |");
    let _ = writeln!(
        s,
        "| lagrangen (k = coeffs(params) once) | {} | {:.2} | {:.1} | {} | {} | {} |",
        l.version,
        l.generate_ms,
        l.generate_wall_ms,
        ns("f64", "lagrangen"),
        ns("f32", "lagrangen"),
        l.ops
    );
    let _ = writeln!(
        s,
        "| lagrangen, coeffs(params) every evaluation | | | | {} | {} | {} |",
        ns("f64", "lagrangen+coeffs"),
        ns("f32", "lagrangen+coeffs"),
        add_ops(&l.ops, &l.coeffs_ops)
    );
    let _ = writeln!(
        s,
        "| sympy (expand + cse + ccode) | {} | {:.1} | {:.1} | {} | {} | {} |",
        r.sympy.get(STEP, "version")?,
        r.sympy.ms(STEP, "total_ms")?,
        r.sympy.wall_ms,
        ns("f64", "sympy"),
        ns("f32", "sympy"),
        r.sympy.get(STEP, "ops")?
    );
    let _ = writeln!(
        s,
        "| CasADi (SX + cse + CodeGenerator) | {} | {:.1} | {:.1} | {} | {} | {} |",
        r.casadi.get(STEP, "version")?,
        r.casadi.ms(STEP, "total_ms")?,
        r.casadi.wall_ms,
        ns("f64", "casadi"),
        ns("f32", "casadi"),
        r.casadi.get(STEP, "ops")?
    );

    let stages: Vec<String> = l
        .stages
        .iter()
        .map(|(n, ms)| format!("{n} {ms:.2} ms"))
        .collect();
    let _ = writeln!(s, "\n## How the numbers were taken\n");
    let _ = writeln!(
        s,
        "- ns/eval: median over {ROUNDS} interleaved rounds (order rotated each round) of the \
         mean over 1000 random states (fixed seed), default parameters, one out-of-line call per \
         evaluation; `gcc {}`, no `-march`, no `-ffast-math`.",
        CFLAGS.join(" ")
    );
    let mins: Vec<String> = ["lagrangen", "lagrangen+coeffs", "sympy", "casadi"]
        .iter()
        .flat_map(|imp| ["f64", "f32"].map(|p| (p, *imp)))
        .filter_map(|(p, imp)| {
            r.timing
                .ns
                .get(&(p.to_string(), imp.to_string()))
                .map(|(_, min)| format!("{imp} {p} {min:.1}"))
        })
        .collect();
    let _ = writeln!(s, "- fastest round (ns/eval): {}.", mins.join(", "));
    let _ = writeln!(
        s,
        "- derive + emit C: lagrangen is the median of {LAGRANGEN_RUNS} runs of \
         `lagrangen generate {MODEL} --c OUT.h` (release build; its own `done in` time: parse, \
         derive, program, render both f64 and f32, write); `lagrangen check` stages (median): {}. \
         sympy and CasADi: the median of {PEER_RUNS} runs of each script, each in a fresh \
         interpreter, timed inside the script after `import` (derivation, simplification, CSE, \
         C for f64 and f32, writing the files); the whole-process column is that run's wall time \
         with interpreter start and import.",
        stages.join(", ")
    );
    let _ = writeln!(
        s,
        "- sympy {:.0} ms: Euler–Lagrange {} ms, expand {} ms, cse {} ms, ccode {} ms; {} temporaries. \
         CasADi {:.0} ms: SX Lagrangian and Euler–Lagrange {} ms, cse + Function {} ms, \
         CodeGenerator {} ms.",
        r.sympy.ms(STEP, "total_ms")?,
        r.sympy.get(STEP, "derive_ms")?,
        r.sympy.get(STEP, "simplify_ms")?,
        r.sympy.get(STEP, "cse_ms")?,
        r.sympy.get(STEP, "ccode_ms")?,
        r.sympy.get(STEP, "temporaries")?,
        r.casadi.ms(STEP, "total_ms")?,
        r.casadi.get(STEP, "derive_ms")?,
        r.casadi.get(STEP, "function_ms")?,
        r.casadi.get(STEP, "codegen_ms")?,
    );
    let _ = writeln!(
        s,
        "- operations: lagrangen's from the timed header's comment (the same as `lagrangen check`); sympy's counted on the CSE'd \
         expressions (x^n as n-1 products); CasADi's from the Function's SX instructions. \
         CasADi's float code keeps double literals and calls double `sin`/`cos`."
    );
    if let Some(note) = &l.ops_note {
        let _ = writeln!(s, "- note: {note}.");
    }
    let errs: Vec<String> = r
        .timing
        .max_err
        .iter()
        .map(|(p, imp, e)| format!("{imp} {p} {e}"))
        .collect();
    let _ = writeln!(
        s,
        "- agreement (checked before timing, at the default and at randomly scaled parameters; \
         f64 tolerance 1e-9, f32 1e-3, relative to max(1, |tau|) of lagrangen f64): largest \
         error {}.",
        errs.join(", ")
    );
    s.push_str(&forward::report(r.forward, l)?);
    let _ = writeln!(s, "\n## Machine and versions\n");
    for (k, v) in r.machine {
        let _ = writeln!(s, "- {k}: {v}");
    }
    let pins: Vec<String> = r
        .versions
        .iter()
        .filter(|(n, _)| n != "python")
        .map(|(n, v)| format!("{n} {v}"))
        .collect();
    let _ = writeln!(
        s,
        "- {}; {} (`xtask/peers/requirements.txt`)",
        version("python"),
        pins.join(", ")
    );
    let _ = writeln!(s, "\n## Command\n\n```\ncargo xtask bench-peers\n```\n");
    let _ = writeln!(
        s,
        "which writes the header with inline sin/cos and compiles the harnesses with\n\n```"
    );
    for c in r.compile_commands {
        let _ = writeln!(s, "{c}");
    }
    let _ = writeln!(s, "```");
    Ok(s)
}
