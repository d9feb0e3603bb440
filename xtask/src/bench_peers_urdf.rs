//! The URDF half of `cargo xtask bench-peers` (issue #15; the order of all steps is in
//! `bench_peers.rs`; `cargo xtask bench-peers urdf` runs the venv step and these alone):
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

use crate::bench_peers::{
    Failure, Paths, Peer, Result, fail, header_ops, output, progress, script_once, show_rel,
};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::{Instant, SystemTime};

/// The URDF imported, relative to the workspace root.
const URDF: &str = "model/wheeled_biped.urdf";
/// The CLI command that does the same import (quoted in the model file's header).
const IMPORT_COMMAND: &str =
    "lagrangen import model/wheeled_biped.urdf --plane xz --prescribed th0 --field base";
/// Under the output directory: the imported model, its header and the harness's files.
const DIR: &str = "urdf";
/// Random states compared with Pinocchio.
const STATES: usize = 1000;
/// Timing rounds of `pinocchio_timing` (each over its 1000 states; all of them take
/// about half a second): more than the other harnesses' because this machine's load
/// varies and Pinocchio's calls are long.
const TIMING_ROUNDS: usize = 201;
const CFLAGS: &[&str] = &["-O2", "-std=c11"];
const CXXFLAGS: &[&str] = &["-O2", "-std=c++17"];
/// What Pinocchio's pkg-config file and CMake targets define for its users.
const PINOCCHIO_DEFINES: &[&str] = &[
    "-DPINOCCHIO_WITH_URDFDOM",
    "-DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION",
    "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
    "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
];
const PINOCCHIO_LIBS: &[&str] = &[
    "-lpinocchio_parsers",
    "-lpinocchio_default",
    "-lboost_filesystem",
    "-lm",
];

/// Everything the report shows.
pub(crate) struct Urdf {
    /// Operation counts of the imported header's inverse_dynamics and forward_dynamics.
    ops: (String, String),
    /// The commands as run (the import is a library call, written as its CLI form).
    commands: Vec<String>,
    /// Pinocchio's agreement (`pinocchio_urdf.py`), or why it did not run.
    compare: std::result::Result<Peer, String>,
    /// The C++ timing, or why it did not run.
    timing: std::result::Result<Timing, String>,
}

struct Timing {
    /// `version`, `eigen`, `nq` lines of the program.
    info: HashMap<String, String>,
    /// (what, largest relative difference, tolerance), in the program's order.
    checks: Vec<(String, String, String)>,
    /// (function, implementation) -> (median, fastest round) ns per call.
    ns: HashMap<(String, String), (f64, f64)>,
    /// How the binary came to be: "compiled in X s" or "reused".
    build: String,
    command: String,
}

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
    let venv = crate::bench_peers::venv(&paths)?;
    let urdf = run(&paths, venv.missing_optional.as_deref())?;
    let mut table = report(&urdf)?;
    let _ = writeln!(table, "\n## Machine\n");
    for (k, v) in crate::bench_peers::machine_info() {
        let _ = writeln!(table, "- {k}: {v}");
    }
    let _ = writeln!(
        table,
        "\n## Command\n\n```\ncargo xtask bench-peers urdf\n```"
    );
    print!("{table}");
    let results = paths.out.join("results-urdf.md");
    if let Err(e) = std::fs::write(&results, &table) {
        return fail("report", format!("cannot write {}: {e}", results.display()));
    }
    eprintln!(
        "bench-peers: wrote {} ({:.1} s in all)",
        show_path(&paths.root, &results),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

pub(crate) fn run(paths: &Paths, missing_optional: Option<&str>) -> Result<Urdf> {
    let dir = paths.out.join(DIR);
    if let Err(e) = std::fs::create_dir_all(&dir) {
        return fail(
            "urdf-import",
            format!("cannot create {}: {e}", dir.display()),
        );
    }
    progress(
        "urdf-import",
        "lagrangen::import::urdf_to_model, then generate the C header",
    );
    let (header, ops) = import(paths, &dir)?;
    let mut commands = vec![
        format!(
            "{IMPORT_COMMAND} --out {}",
            show_path(&paths.root, &dir.join("wheeled_biped.toml"))
        ),
        format!(
            "lagrangen generate {} --c {}",
            show_path(&paths.root, &dir.join("wheeled_biped.toml")),
            show_path(&paths.root, &header)
        ),
    ];

    progress(
        "urdf-harness",
        "the imported header's M, tau and G a at random states",
    );
    let (results, harness_commands) = harness(paths, &dir)?;
    commands.extend(harness_commands);

    progress(
        "pinocchio-urdf",
        "crba, rnea and computeGeneralizedGravity on the same URDF",
    );
    let compare = compare(paths, &results, missing_optional)?;

    progress(
        "pinocchio-timing",
        "rnea and aba in C++ next to inverse_dynamics and forward_dynamics",
    );
    let timing = match missing_optional {
        Some(why) => Err(why.to_string()),
        None => timing(paths, &dir, &header)?,
    };
    if let Err(why) = &timing {
        eprintln!("bench-peers: pinocchio-timing: not run: {why}");
    }
    Ok(Urdf {
        ops,
        commands,
        compare,
        timing,
    })
}

fn show_path(root: &Path, p: &Path) -> String {
    p.strip_prefix(root).unwrap_or(p).display().to_string()
}

/// Writes `text` to `path` unless the file already holds it (so that its time stamp
/// says when it last changed, for the C++ binary's rebuild check).
fn write_if_changed(step: &'static str, path: &Path, text: &str) -> Result<()> {
    if std::fs::read_to_string(path).is_ok_and(|old| old == text) {
        return Ok(());
    }
    std::fs::write(path, text)
        .or_else(|e| fail(step, format!("cannot write {}: {e}", path.display())))
}

// ---- urdf-import ----

/// The imported model file and its header in `dir`; the header's path and the operation
/// counts of its inverse_dynamics and forward_dynamics.
fn import(paths: &Paths, dir: &Path) -> Result<(PathBuf, (String, String))> {
    const STEP: &str = "urdf-import";
    use lagrangen::import::{Field, Options, Plane, urdf_to_model};
    let urdf = paths.root.join(URDF);
    let text = match std::fs::read_to_string(&urdf) {
        Ok(t) => t,
        Err(e) => return fail(STEP, format!("cannot read {}: {e}", urdf.display())),
    };
    let mut options = Options::new(Plane::Xz);
    options.prescribed = vec!["th0".to_string()];
    options.field = Field::Base;
    let model = match urdf_to_model(URDF, &text, &options, IMPORT_COMMAND) {
        Ok(m) => m,
        Err(e) => return fail(STEP, format!("importing {URDF}:\n{e}")),
    };
    let toml = dir.join("wheeled_biped.toml");
    write_if_changed(STEP, &toml, &model)?;
    let toml_shown = show_path(&paths.root, &toml);
    let generated = match lagrangen::generate(&toml_shown, model.as_bytes()) {
        Ok(g) => g,
        Err(e) => return fail(STEP, format!("generating {toml_shown}:\n{e}")),
    };
    let header_text = generated.c_header();
    let header = dir.join("wheeled_biped.h");
    write_if_changed(STEP, &header, &header_text)?;
    let count = |name: &str| match header_ops(&header_text, name) {
        Some(ops) => Ok(ops),
        None => fail(
            STEP,
            format!("the imported header states no operation count of {name}"),
        ),
    };
    let ops = (count("inverse_dynamics")?, count("forward_dynamics")?);
    eprintln!(
        "bench-peers: urdf-import: wrote {} and {}",
        toml_shown,
        show_path(&paths.root, &header)
    );
    Ok((header, ops))
}

// ---- urdf-harness ----

/// splitmix64 with a fixed seed: the same states on every run.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        lo + (hi - lo) * ((z >> 11) as f64 * (1.0 / (1u64 << 53) as f64))
    }
}

/// One line per state: th0..th3, their velocities, their accelerations, a1, a2 (the
/// ranges of `xtask/peers/forward_harness.c`), each number written so that it reads back
/// exactly.
fn states_text() -> String {
    use std::f64::consts::PI;
    let mut rng = Rng(0x7572_6466_2d70_696e);
    let mut text = String::new();
    for _ in 0..STATES {
        let mut state = Vec::with_capacity(14);
        state.extend((0..4).map(|_| rng.uniform(-PI, PI)));
        state.extend((0..4).map(|_| rng.uniform(-10.0, 10.0)));
        state.extend((0..4).map(|_| rng.uniform(-50.0, 50.0)));
        state.push(rng.uniform(-10.0, 10.0));
        state.push(9.81 + rng.uniform(-10.0, 10.0));
        let line: Vec<String> = state.iter().map(|x| format!("{x:e}")).collect();
        let _ = writeln!(text, "{}", line.join(" "));
    }
    text
}

/// The states and the header's values there, in `dir/lagrangen.txt`; its path and the
/// commands as run.
fn harness(paths: &Paths, dir: &Path) -> Result<(PathBuf, Vec<String>)> {
    const STEP: &str = "urdf-harness";
    let states = dir.join("states.txt");
    let results = dir.join("lagrangen.txt");
    let exe = dir.join("urdf_harness");
    write_if_changed(STEP, &states, &states_text())?;
    let gcc = std::env::var("CC").unwrap_or_else(|_| "gcc".into());
    let mut cmd = Command::new(&gcc);
    cmd.args(CFLAGS)
        .args(["-Wall", "-Wextra", "-I"])
        .arg(dir)
        .arg(paths.peers.join("urdf_harness.c"))
        .arg("-lm")
        .arg("-o")
        .arg(&exe)
        .current_dir(&paths.root);
    let mut commands = vec![show_rel(&paths.root, &cmd)];
    let (_, stderr) = output(STEP, &mut cmd)?;
    if !stderr.trim().is_empty() {
        eprintln!("{}", stderr.trim_end());
    }
    let _ = std::fs::remove_file(&results);
    let mut cmd = Command::new(&exe);
    cmd.arg(&states).arg(&results).current_dir(&paths.root);
    commands.push(show_rel(&paths.root, &cmd));
    let (stdout, _) = output(STEP, &mut cmd)?;
    let expected = format!("states {STATES}");
    if stdout.trim() != expected {
        return fail(
            STEP,
            format!("the harness printed `{}`, not `{expected}`", stdout.trim()),
        );
    }
    Ok((results, commands))
}

// ---- pinocchio-urdf ----

fn compare(
    paths: &Paths,
    results: &Path,
    missing_optional: Option<&str>,
) -> Result<std::result::Result<Peer, String>> {
    const STEP: &str = "pinocchio-urdf";
    if let Some(why) = missing_optional {
        eprintln!("bench-peers: {STEP}: not run: {why}");
        return Ok(Err(why.to_string()));
    }
    let urdf = paths.root.join(URDF);
    let peer = script_once(
        paths,
        STEP,
        "pinocchio_urdf.py",
        &[urdf.as_os_str(), results.as_os_str()],
    )?;
    if let Some(why) = peer.results.get("unavailable") {
        eprintln!("bench-peers: {STEP}: not run: {why}");
        return Ok(Err(why.clone()));
    }
    eprintln!(
        "bench-peers: {STEP}: {} states, largest relative difference M {}, tau {}, G a {} (tolerance {})",
        peer.get(STEP, "states")?,
        peer.get(STEP, "err_M")?,
        peer.get(STEP, "err_tau")?,
        peer.get(STEP, "err_G")?,
        peer.get(STEP, "tol")?
    );
    Ok(Ok(peer))
}

// ---- pinocchio-timing ----

/// The venv's `cmeel.prefix` (where the wheels put their headers and libraries), or why
/// it cannot be used.
fn cmeel_prefix(paths: &Paths) -> std::result::Result<PathBuf, String> {
    let lib = paths.out.join("venv/lib");
    let entries =
        std::fs::read_dir(&lib).map_err(|e| format!("cannot read {}: {e}", lib.display()))?;
    let prefix = entries
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with("python3"))
        .map(|e| e.path().join("site-packages/cmeel.prefix"))
        .find(|p| p.is_dir())
        .ok_or_else(|| {
            format!(
                "no python3*/site-packages/cmeel.prefix under {}",
                lib.display()
            )
        })?;
    let needed = [
        "include/pinocchio/algorithm/rnea.hpp",
        "include/pinocchio/parsers/urdf.hpp",
        "include/boost/variant.hpp",
        "include/eigen3/Eigen/Core",
        "lib/libpinocchio_default.so",
        "lib/libpinocchio_parsers.so",
        "lib/libboost_filesystem.so",
    ];
    let missing: Vec<&str> = needed
        .iter()
        .copied()
        .filter(|p| !prefix.join(p).exists())
        .collect();
    if missing.is_empty() {
        Ok(prefix)
    } else {
        Err(format!(
            "the wheels' {} lacks {}",
            prefix.display(),
            missing.join(", ")
        ))
    }
}

fn modified(p: &Path) -> Option<SystemTime> {
    std::fs::metadata(p).and_then(|m| m.modified()).ok()
}

/// Ok(Err(why)) when the program cannot be built; a failure when it is built but does
/// not run or its checks fail.
fn timing(paths: &Paths, dir: &Path, header: &Path) -> Result<std::result::Result<Timing, String>> {
    const STEP: &str = "pinocchio-timing";
    let prefix = match cmeel_prefix(paths) {
        Ok(p) => p,
        Err(why) => return Ok(Err(why)),
    };
    let source = paths.peers.join("pinocchio_timing.cpp");
    let exe = dir.join("pinocchio_timing");
    let cxx = std::env::var("CXX").unwrap_or_else(|_| "g++".into());
    let mut cmd = Command::new(&cxx);
    cmd.args(CXXFLAGS)
        .args(["-Wall", "-Wextra"])
        .args(PINOCCHIO_DEFINES)
        .arg("-I")
        .arg(dir)
        .arg("-isystem")
        .arg(prefix.join("include"))
        .arg("-isystem")
        .arg(prefix.join("include/eigen3"))
        .arg(&source)
        .arg("-L")
        .arg(prefix.join("lib"))
        .arg(format!("-Wl,-rpath,{}", prefix.join("lib").display()))
        .args(PINOCCHIO_LIBS)
        .arg("-o")
        .arg(&exe)
        .current_dir(&paths.root);
    // As run from the workspace root: the rpath must stay absolute.
    let command =
        show_rel(&paths.root, &cmd).replace("-Wl,-rpath,target/", "-Wl,-rpath,$PWD/target/");
    let library = prefix.join("lib/libpinocchio_default.so");
    let stale = match (
        modified(&exe),
        modified(&source),
        modified(header),
        modified(&library),
    ) {
        (Some(built), Some(src), Some(hdr), Some(lib)) => built < src || built < hdr || built < lib,
        _ => true,
    };
    let build = if stale {
        let _ = std::fs::remove_file(&exe);
        eprintln!("bench-peers: {STEP}: compiling (Pinocchio's headers take minutes): {command}");
        let start = Instant::now();
        match output(STEP, &mut cmd) {
            Ok((_, stderr)) => {
                if !stderr.trim().is_empty() {
                    eprintln!("{}", stderr.trim_end());
                }
                format!("compiled in {:.0} s", start.elapsed().as_secs_f64())
            }
            Err(e) => {
                let why = format!(
                    "compiling against Pinocchio failed after {:.0} s: {}",
                    start.elapsed().as_secs_f64(),
                    e.message
                );
                return Ok(Err(why));
            }
        }
    } else {
        eprintln!(
            "bench-peers: {STEP}: reusing {} (newer than its source, the header and Pinocchio's library)",
            show_path(&paths.root, &exe)
        );
        "reused from an earlier run (newer than its source, the header and Pinocchio's library)"
            .to_string()
    };
    let (stdout, stderr) = output(
        STEP,
        Command::new(&exe)
            .arg(paths.root.join(URDF))
            .arg(TIMING_ROUNDS.to_string()),
    )?;
    if !stderr.trim().is_empty() {
        eprintln!("{}", stderr.trim_end());
    }
    let mut info = HashMap::new();
    let mut checks = Vec::new();
    let mut ns = HashMap::new();
    for line in stdout.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.as_slice() {
            ["time", function, imp, med, min] => match (med.parse(), min.parse()) {
                (Ok(med), Ok(min)) => {
                    ns.insert((function.to_string(), imp.to_string()), (med, min));
                }
                _ => return fail(STEP, format!("cannot read `{line}`")),
            },
            ["check", what, err, tol] => {
                checks.push((what.to_string(), err.to_string(), tol.to_string()));
            }
            [key @ ("version" | "eigen" | "nq"), rest @ ..] => {
                info.insert(key.to_string(), rest.join(" "));
            }
            _ => {}
        }
    }
    if ns.len() != 5 || checks.len() != 4 {
        return fail(
            STEP,
            format!(
                "expected 5 timings and 4 checks, got {} and {}:\n{stdout}",
                ns.len(),
                checks.len()
            ),
        );
    }
    let shown = |f: &str, i: &str| {
        ns.get(&(f.to_string(), i.to_string()))
            .map_or("?".to_string(), |(med, _)| format!("{med:.1}"))
    };
    eprintln!(
        "bench-peers: {STEP}: ns per call: rnea {}, inverse_dynamics {}, aba (th0 locked) {}, forward_dynamics {}",
        shown("rnea", "pinocchio"),
        shown("inverse_dynamics", "lagrangen"),
        shown("aba", "pinocchio-th0-locked"),
        shown("forward_dynamics", "lagrangen")
    );
    Ok(Ok(Timing {
        info,
        checks,
        ns,
        build,
        command,
    }))
}

// ---- report ----

pub(crate) fn report(u: &Urdf) -> Result<String> {
    const STEP: &str = "report";
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\n## URDF import checked against Pinocchio (issue #15)\n"
    );
    let _ = writeln!(
        s,
        "`{URDF}` imported by `lagrangen::import::urdf_to_model` (plane xz, th0 prescribed, \
         field base: what `{IMPORT_COMMAND}` does), then `lagrangen::generate` and its C header \
         in `target/bench-peers/{DIR}/`. Pinocchio loads the same URDF with `buildModelFromUrdf` \
         (C++: `urdf::buildModel`): four revolute joints th0, th1, th2, th3, where lagrangen's \
         model has three coordinates th1..th3 and the prescribed base angle th0, whose value, \
         velocity and acceleration are inputs. Pinocchio's gravity is (−a1, 0, −a2) for the \
         model's field (a1, a2), the URDF's z being the model's y.\n"
    );
    match &u.compare {
        Err(why) => {
            let _ = writeln!(s, "Agreement: not run: {why}.\n");
        }
        Ok(p) => {
            let _ = writeln!(
                s,
                "Pinocchio {} against the imported header at {} random states (th0..th3 in \
                 [−π, π], velocities in [−10, 10], accelerations in [−50, 50], a1 in [−10, 10], \
                 a2 in 9.81 + [−10, 10]), the model's default parameters; \
                 `xtask/peers/pinocchio_urdf.py`:\n",
                p.get(STEP, "version")?,
                p.get(STEP, "states")?
            );
            let _ = writeln!(
                s,
                "| quantity | Pinocchio | lagrangen | largest relative difference |"
            );
            let _ = writeln!(s, "| --- | --- | --- | ---: |");
            for (what, pin, ours, key) in [
                (
                    "M",
                    "`crba(q)`, rows and columns th1..th3",
                    "`mass_matrix(q, r)`",
                    "err_M",
                ),
                (
                    "tau",
                    "`rnea(q, v, a)`, rows th1..th3",
                    "`inverse_dynamics`, a = (a1, a2, th0_ddot)",
                    "err_tau",
                ),
                (
                    "G a",
                    "`computeGeneralizedGravity(q)`, rows th1..th3",
                    "`gravity(q, r)` · (a1, a2, 0)",
                    "err_G",
                ),
            ] {
                let _ = writeln!(s, "| {what} | {pin} | {ours} | {} |", p.get(STEP, key)?);
            }
            let _ = writeln!(
                s,
                "\nEach entry x of lagrangen's against y of Pinocchio's as |x − y| / max(1, |y|); \
                 the step fails above {}. With the field's sign flipped (gravity (a1, 0, a2)) \
                 the largest differences would be {} (tau) and {} (G a). Pinocchio's joints: {}.\n",
                p.get(STEP, "tol")?,
                p.get(STEP, "flipped_tau")?,
                p.get(STEP, "flipped_G")?,
                p.get(STEP, "joint_types")?
            );
        }
    }
    match &u.timing {
        Err(why) => {
            let _ = writeln!(s, "Timing in C++: not run: {why}.\n");
        }
        Ok(t) => report_timing(&mut s, u, t),
    }
    let _ = writeln!(
        s,
        "Commands (the import and generation are library calls in the xtask; these are their CLI forms):\n\n```"
    );
    for c in &u.commands {
        let _ = writeln!(s, "{c}");
    }
    if let Ok(t) = &u.timing {
        let _ = writeln!(s, "{}", t.command);
    }
    let _ = writeln!(s, "```");
    Ok(s)
}

fn report_timing(s: &mut String, u: &Urdf, t: &Timing) {
    let info = |k: &str| t.info.get(k).map_or("?", String::as_str);
    let _ = writeln!(
        s,
        "`xtask/peers/pinocchio_timing.cpp` (Pinocchio {}, Eigen {}): both libraries in one \
         process, {TIMING_ROUNDS} interleaved rounds (order rotated each round) over 1000 random states \
         (fixed seed), median and fastest round in ns per call, each result summed into a \
         volatile sink. `g++ {}` with Pinocchio's own defines; Pinocchio's `rnea` and `aba` for \
         `double` are the explicit instantiations in the wheel's `libpinocchio_default.so` (one \
         library call each, compiled as the wheel was), lagrangen's the imported header's static \
         inline functions behind one `noipa` wrapper each. Binary {}.\n",
        info("version"),
        info("eigen"),
        CXXFLAGS.join(" "),
        t.build
    );
    let _ = writeln!(
        s,
        "| call | model | ns per call (median) | fastest round | ÷ lagrangen's | operations |"
    );
    let _ = writeln!(s, "| --- | --- | ---: | ---: | ---: | --- |");
    let ns = |f: &str, i: &str| t.ns.get(&(f.to_string(), i.to_string())).copied();
    let id = ns("inverse_dynamics", "lagrangen");
    let fd = ns("forward_dynamics", "lagrangen");
    for (label, model, (f, i), ours, ops) in [
        (
            "Pinocchio `rnea`",
            "4 joints, th0 moving",
            ("rnea", "pinocchio"),
            id,
            "",
        ),
        (
            "Pinocchio `rnea`",
            "3 joints (th0 locked at 0)",
            ("rnea", "pinocchio-th0-locked"),
            id,
            "",
        ),
        (
            "lagrangen `inverse_dynamics`",
            "3 coordinates + prescribed th0",
            ("inverse_dynamics", "lagrangen"),
            id,
            u.ops.0.as_str(),
        ),
        (
            "Pinocchio `aba`",
            "3 joints (th0 locked at 0)",
            ("aba", "pinocchio-th0-locked"),
            fd,
            "",
        ),
        (
            "lagrangen `forward_dynamics`",
            "3 coordinates + prescribed th0",
            ("forward_dynamics", "lagrangen"),
            fd,
            u.ops.1.as_str(),
        ),
    ] {
        if let Some((med, min)) = ns(f, i) {
            let ratio = ours.map_or("?".to_string(), |(o, _)| format!("{:.1}", med / o));
            let _ = writeln!(
                s,
                "| {label} | {model} | {med:.1} | {min:.1} | {ratio} | {ops} |"
            );
        }
    }
    let checks: Vec<String> = t
        .checks
        .iter()
        .map(|(what, err, tol)| format!("{what} {err} (tolerance {tol})"))
        .collect();
    let _ = writeln!(
        s,
        "\nPinocchio's `aba` runs on the model with th0 locked (`buildReducedModel`): on the \
         four-joint model the joint-space inertia is singular (the link between th0 and th1 has \
         no mass and the two joints share axis and origin, so only th0 + th1 moves anything) and \
         `aba` returns NaN. \"÷ lagrangen's\" divides by the median of `inverse_dynamics` \
         (for `rnea`) or `forward_dynamics` (for `aba`) of the same run. Checked before \
         timing, relative to max(1, |reference|): {}.\n",
        checks.join("; ")
    );
}
