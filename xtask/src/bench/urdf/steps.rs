//! The steps of the URDF bench, in order, and what they measured.

use crate::bench::harness::{
    CFLAGS, Paths, Peer, Result, echo, fail, header_ops, output, printed, progress, script_once,
    show_rel,
};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Instant, SystemTime};

/// The URDF imported, relative to the workspace root.
pub(super) const URDF: &str = "model/wheeled_biped.urdf";
/// The CLI command that does the same import (quoted in the model file's header).
pub(super) const IMPORT_COMMAND: &str =
    "lagrangen import model/wheeled_biped.urdf --plane xz --prescribed th0 --field base";
/// Under the output directory: the imported model, its header and the harness's files.
pub(super) const DIR: &str = "urdf";
/// Random states compared with Pinocchio.
const STATES: usize = 1000;
/// Timing rounds of `pinocchio_timing` (each over its 1000 states; all of them take
/// about half a second): more than the other harnesses' because this machine's load
/// varies and Pinocchio's calls are long.
pub(super) const TIMING_ROUNDS: usize = 201;
pub(super) const CXXFLAGS: &[&str] = &["-O2", "-std=c++17"];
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
    pub(super) ops: (String, String),
    /// The commands as run (the import is a library call, written as its CLI form).
    pub(super) commands: Vec<String>,
    /// Pinocchio's agreement (`pinocchio_urdf.py`), or why it did not run.
    pub(super) compare: std::result::Result<Peer, String>,
    /// The C++ timing, or why it did not run.
    pub(super) timing: std::result::Result<Timing, String>,
}

pub(super) struct Timing {
    /// `version`, `eigen`, `nq` lines of the program.
    pub(super) info: HashMap<String, String>,
    /// (what, largest relative difference, tolerance), in the program's order.
    pub(super) checks: Vec<(String, String, String)>,
    /// (function, implementation) -> (median, fastest round) ns per call.
    pub(super) ns: HashMap<(String, String), (f64, f64)>,
    /// How the binary came to be: "compiled in X s" or "reused".
    pub(super) build: String,
    pub(super) command: String,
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
            paths.rel(&dir.join("wheeled_biped.toml"))
        ),
        format!(
            "lagrangen generate {} --c {}",
            paths.rel(&dir.join("wheeled_biped.toml")),
            paths.rel(&header)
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
    let toml_shown = paths.rel(&toml);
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
        paths.rel(&header)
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
    echo(&stderr);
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
    let prefix = match cmeel_prefix(paths) {
        Ok(p) => p,
        Err(why) => return Ok(Err(why)),
    };
    let exe = dir.join("pinocchio_timing");
    match build_timing(paths, dir, header, &prefix, &exe) {
        Ok((build, command)) => run_timing(paths, &exe, build, command).map(Ok),
        Err(why) => Ok(Err(why)),
    }
}

const TIMING_STEP: &str = "pinocchio-timing";

/// Compiles `pinocchio_timing.cpp` into `exe` unless `exe` is newer than the source,
/// the header and Pinocchio's library: how the binary came to be, and the command
/// as run from the workspace root; Err(why) when the compile fails.
fn build_timing(
    paths: &Paths,
    dir: &Path,
    header: &Path,
    prefix: &Path,
    exe: &Path,
) -> std::result::Result<(String, String), String> {
    const STEP: &str = TIMING_STEP;
    let source = paths.peers.join("pinocchio_timing.cpp");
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
        .arg(exe)
        .current_dir(&paths.root);
    // As run from the workspace root: the rpath must stay absolute.
    let command =
        show_rel(&paths.root, &cmd).replace("-Wl,-rpath,target/", "-Wl,-rpath,$PWD/target/");
    let library = prefix.join("lib/libpinocchio_default.so");
    let stale = match (
        modified(exe),
        modified(&source),
        modified(header),
        modified(&library),
    ) {
        (Some(built), Some(src), Some(hdr), Some(lib)) => built < src || built < hdr || built < lib,
        _ => true,
    };
    let build = if stale {
        let _ = std::fs::remove_file(exe);
        eprintln!("bench-peers: {STEP}: compiling (Pinocchio's headers take minutes): {command}");
        let start = Instant::now();
        match output(STEP, &mut cmd) {
            Ok((_, stderr)) => {
                echo(&stderr);
                format!("compiled in {:.0} s", start.elapsed().as_secs_f64())
            }
            Err(e) => {
                let why = format!(
                    "compiling against Pinocchio failed after {:.0} s: {}",
                    start.elapsed().as_secs_f64(),
                    e.message
                );
                return Err(why);
            }
        }
    } else {
        eprintln!(
            "bench-peers: {STEP}: reusing {} (newer than its source, the header and Pinocchio's library)",
            paths.rel(exe)
        );
        "reused from an earlier run (newer than its source, the header and Pinocchio's library)"
            .to_string()
    };
    Ok((build, command))
}

/// Runs the built program: its checks must pass; its timings.
fn run_timing(paths: &Paths, exe: &Path, build: String, command: String) -> Result<Timing> {
    const STEP: &str = TIMING_STEP;
    let (stdout, stderr) = output(
        STEP,
        Command::new(exe)
            .arg(paths.root.join(URDF))
            .arg(TIMING_ROUNDS.to_string()),
    )?;
    echo(&stderr);
    let lines = printed(STEP, &stdout)?;
    let ns = lines.ns;
    let mut info = HashMap::new();
    let mut checks = Vec::new();
    for w in &lines.other {
        match w.as_slice() {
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
    Ok(Timing {
        info,
        checks,
        ns,
        build,
        command,
    })
}

// ---- report ----
