//! The steps of the loops bench, in order, and what they measured.

use crate::bench::harness::{
    CFLAGS, HEADER_DIR, LAGRANGEN_RUNS, Paths, Peer, Result, echo, fail, header_ops, median,
    output, peer_script, printed, progress, script_once, show_rel, status,
};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Under the output directory: everything this bench writes.
pub(super) const DIR: &str = "loops";
/// The loop models compared with sympy (names of `model/NAME.toml`).
pub(super) const MODELS: [&str; 2] = ["five_bar_leg", "five_bar_wheel_legged"];
/// The headers compared with sympy, per model: the model file's assembly mode in the
/// committed header (`usual`) and in the working tree's (`fresh`), and the other mode
/// (`other`, from `MODEL_other.toml`). The first two are compared with sympy's values of
/// the file's mode.
pub(super) const MODES: [&str; 3] = ["usual", "fresh", "other"];
/// Every value of lagrangen's within TOL · max(1, |sympy's|).
pub(super) const TOL: f64 = 1e-9;
/// Timing rounds of `loops_timing` (each over its 1000 states per implementation).
pub(super) const TIMING_ROUNDS: usize = 201;
/// Values below this are left out of the relative differences without the floor.
const TINY: f64 = 1e-12;

/// Everything the report shows.
pub(crate) struct Loops {
    /// What `sympy_loops.py` printed.
    pub(super) sympy: Peer,
    /// Per model and mode, lagrangen's header against sympy.
    pub(super) agreement: Vec<Agreement>,
    /// When a committed header is not what the working tree generates.
    pub(super) notes: Vec<String>,
    /// What `casadi_loops.py` printed (the median run of three).
    pub(super) casadi: Peer,
    pub(super) timing: Timing,
    /// `lagrangen check` and `generate` on each loop model.
    pub(super) cli: Vec<Cli>,
    /// What `mujoco_loops.py` printed, or why it did not run.
    pub(super) mujoco: std::result::Result<Peer, String>,
    /// Operation counts from the timed headers' comments: (header, function) → counts.
    pub(super) ops: HashMap<(String, String), String>,
    /// The commands as run, from the workspace root.
    pub(super) commands: Vec<String>,
}

pub(super) struct Agreement {
    pub(super) model: &'static str,
    pub(super) mode: &'static str,
    /// The header evaluated, as shown.
    pub(super) header: String,
    pub(super) states: usize,
    /// Per function: entries per state, the largest |x − y| / max(1, |y|) and the
    /// largest |x − y| / |y| over |y| > TINY.
    pub(super) worst: Vec<(String, usize, f64, f64)>,
    /// This header against the other mode's sympy values: the largest difference over
    /// every function (large: the comparison tells the modes apart).
    pub(super) cross: f64,
}

pub(super) struct Timing {
    /// (implementation, largest relative difference, tolerance).
    pub(super) checks: Vec<(String, String, String)>,
    /// (function, implementation) → (median, fastest round) ns per call.
    pub(super) ns: HashMap<(String, String), (f64, f64)>,
}

pub(super) struct Cli {
    pub(super) model: &'static str,
    /// Median of each stage of `check`, in the order printed.
    pub(super) stages: Vec<(String, f64)>,
    /// `generate` of every output, then of each alone: what was written, the median of
    /// its own "done in X ms" and of the process's wall time.
    pub(super) generate: Vec<(String, f64, f64)>,
}

pub(crate) fn run(paths: &Paths) -> Result<Loops> {
    let dir = paths.out.join(DIR);
    if let Err(e) = std::fs::create_dir_all(&dir) {
        return fail(
            "sympy-loops",
            format!("cannot create {}: {e}", dir.display()),
        );
    }
    let mut commands = Vec::new();

    progress("lagrangen", "release build");
    let exe = build(paths)?;

    progress(
        "sympy-loops",
        "the five-bar models by sympy, in both assembly modes, at random states",
    );
    let mut args = vec![paths.out.as_os_str(), paths.root.as_os_str()];
    args.extend(MODELS.iter().map(std::ffi::OsStr::new));
    let sympy = script_once(paths, "sympy-loops", "sympy_loops.py", &args)?;
    commands.push(format!(
        "target/bench-peers/venv/bin/python xtask/peers/sympy_loops.py target/bench-peers . {}",
        MODELS.join(" ")
    ));
    eprintln!(
        "bench-peers: sympy-loops: {} states per model, {:.0} ms in-process",
        sympy.get("sympy-loops", "states")?,
        sympy.ms("sympy-loops", "total_ms")?
    );

    progress(
        "loops-generate",
        "lagrangen generate of each model in its other assembly mode",
    );
    let (notes, stale) = generate(paths, &exe, &dir, &mut commands)?;

    progress(
        "loops-harness",
        "every function of each header at the same states",
    );
    let lagrangen_files = harness(paths, &dir, &stale, &mut commands)?;

    progress(
        "loops-compare",
        "lagrangen's values against sympy's, 1e-9 relative (floor 1)",
    );
    let agreement = compare(paths, &dir, &stale, &lagrangen_files)?;

    progress(
        "casadi-loops",
        "the five-bar leg's reduced forward dynamics in CasADi, as C",
    );
    let root = paths.root.display().to_string();
    let casadi = peer_script(paths, "casadi-loops", "casadi_loops.py", &[&root])?;
    commands.push(
        "target/bench-peers/venv/bin/python xtask/peers/casadi_loops.py target/bench-peers ."
            .to_string(),
    );

    progress(
        "loops-timing",
        "forward dynamics: five-bar leg, CasADi, the wheel-legged robots",
    );
    let timing = timing(paths, &dir, &mut commands)?;

    progress(
        "lagrangen-check",
        "lagrangen check and generate on the loop models",
    );
    let cli = cli(paths, &exe, &dir, &mut commands)?;

    progress(
        "mujoco-loops",
        "the five-bar leg in MuJoCo, its loop a stiff equality constraint",
    );
    let mujoco = mujoco(paths, &dir, &mut commands)?;

    let mut ops = HashMap::new();
    for (name, path) in [
        (
            "five_bar_leg",
            paths.root.join(HEADER_DIR).join("five_bar_leg.h"),
        ),
        (
            "five_bar_wheel_legged",
            paths.root.join(HEADER_DIR).join("five_bar_wheel_legged.h"),
        ),
        (
            "wheel_legged",
            paths.root.join(HEADER_DIR).join("wheel_legged.h"),
        ),
    ] {
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        for f in ["forward_dynamics", "closure"] {
            if let Some(o) = header_ops(&text, f) {
                ops.insert((name.to_string(), f.to_string()), o);
            }
        }
    }
    Ok(Loops {
        sympy,
        agreement,
        notes,
        casadi,
        timing,
        cli,
        mujoco,
        ops,
        commands,
    })
}

fn read(step: &'static str, path: &Path) -> Result<String> {
    std::fs::read_to_string(path)
        .or_else(|e| fail(step, format!("cannot read {}: {e}", path.display())))
}

// ---- lagrangen ----

/// `cargo build --release` of the binary (as the other benches build it); its path.
fn build(paths: &Paths) -> Result<PathBuf> {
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
    Ok(exe)
}

// ---- loops-generate ----

/// Each `MODEL_other.toml` into `MODEL_other.h`; each model file into `fresh/MODEL.h`,
/// compared with the committed header: notes where they differ, and those models.
fn generate(
    paths: &Paths,
    exe: &Path,
    dir: &Path,
    commands: &mut Vec<String>,
) -> Result<(Vec<String>, Vec<&'static str>)> {
    const STEP: &str = "loops-generate";
    let fresh = dir.join("fresh");
    if let Err(e) = std::fs::create_dir_all(&fresh) {
        return fail(STEP, format!("cannot create {}: {e}", fresh.display()));
    }
    let mut notes = Vec::new();
    let mut stale = Vec::new();
    for model in MODELS {
        let toml = dir.join(format!("{model}_other.toml"));
        let header = dir.join(format!("{model}_other.h"));
        let _ = std::fs::remove_file(&header);
        let mut cmd = Command::new(exe);
        cmd.arg("generate")
            .arg(paths.rel(&toml))
            .arg("--c")
            .arg(paths.rel(&header))
            .current_dir(&paths.root);
        commands.push(show_rel(&paths.root, &cmd));
        output(STEP, &mut cmd)?;

        let committed = paths.root.join(HEADER_DIR).join(format!("{model}.h"));
        let again = fresh.join(format!("{model}.h"));
        output(
            STEP,
            Command::new(exe)
                .arg("generate")
                .arg(format!("model/{model}.toml"))
                .arg("--c")
                .arg(&again)
                .current_dir(&paths.root),
        )?;
        // The first line names the command that wrote it (`cargo xtask regenerate` or
        // `lagrangen generate`): compare the rest.
        let body = |t: String| t.split_once('\n').map(|(_, b)| b.to_string());
        if body(read(STEP, &committed)?) != body(read(STEP, &again)?) {
            notes.push(format!(
                "`{}` is not what the working tree's `lagrangen generate model/{model}.toml` \
                 writes (`{}`, compared too)",
                paths.rel(&committed),
                paths.rel(&again)
            ));
            stale.push(model);
        }
    }
    Ok((notes, stale))
}

// ---- loops-harness ----

/// The headers evaluated: (model, mode, include directory, header name).
/// The working tree's header (`fresh`) only where it differs from the committed one.
fn evaluations(
    paths: &Paths,
    dir: &Path,
    stale: &[&str],
) -> Vec<(&'static str, &'static str, PathBuf, String)> {
    let mut v = Vec::new();
    for model in MODELS {
        v.push((
            model,
            MODES[0],
            paths.root.join(HEADER_DIR),
            model.to_string(),
        ));
        if stale.contains(&model) {
            v.push((model, MODES[1], dir.join("fresh"), model.to_string()));
        }
        v.push((model, MODES[2], dir.to_path_buf(), format!("{model}_other")));
    }
    v
}

/// The mode of sympy's values that `mode`'s header is compared with.
fn reference_mode(mode: &str) -> &'static str {
    if mode == MODES[2] { "other" } else { "usual" }
}

/// Compiles `loops_harness.c` once per header and runs it at the states; the output file
/// of each (model, mode), and of the five-bar leg at the states with u = 0 (for MuJoCo).
fn harness(
    paths: &Paths,
    dir: &Path,
    stale: &[&str],
    commands: &mut Vec<String>,
) -> Result<HashMap<(String, String), PathBuf>> {
    const STEP: &str = "loops-harness";
    let gcc = std::env::var("CC").unwrap_or_else(|_| "gcc".into());
    let mut files = HashMap::new();
    for (model, mode, include, name) in evaluations(paths, dir, stale) {
        let exe = dir.join(format!("loops_harness_{model}_{mode}"));
        let mut cmd = Command::new(&gcc);
        cmd.args(CFLAGS)
            .args(["-Wall", "-Wextra", "-I"])
            .arg(&include)
            .arg("-include")
            .arg(format!("{name}.h"))
            .arg(format!("-DMODEL={name}"))
            .arg(paths.peers.join("loops_harness.c"))
            .arg("-lm")
            .arg("-o")
            .arg(&exe)
            .current_dir(&paths.root);
        commands.push(show_rel(&paths.root, &cmd));
        let (_, stderr) = output(STEP, &mut cmd)?;
        echo(&stderr);
        let mut runs = vec![(
            dir.join(format!("states_{model}.txt")),
            dir.join(format!("lagrangen_{model}_{mode}.txt")),
            mode.to_string(),
        )];
        if model == "five_bar_leg" && mode == MODES[0] {
            runs.push((
                dir.join(format!("states_{model}_u0.txt")),
                dir.join(format!("lagrangen_{model}_u0.txt")),
                "u0".to_string(),
            ));
        }
        for (states, out, key) in runs {
            let _ = std::fs::remove_file(&out);
            let mut cmd = Command::new(&exe);
            cmd.arg(&states).arg(&out).current_dir(&paths.root);
            commands.push(show_rel(&paths.root, &cmd));
            let (stdout, _) = output(STEP, &mut cmd)?;
            if !stdout.trim().starts_with("states ") {
                return fail(
                    STEP,
                    format!("{} printed `{}`", paths.rel(&exe), stdout.trim()),
                );
            }
            files.insert((model.to_string(), key), out);
        }
    }
    Ok(files)
}

// ---- loops-compare ----

/// A values file: (state, function) → values, and the functions in their first order.
struct Values {
    map: HashMap<(usize, String), Vec<f64>>,
    functions: Vec<String>,
    states: usize,
}

fn values(step: &'static str, paths: &Paths, path: &Path) -> Result<Values> {
    let text = read(step, path)?;
    let mut map = HashMap::new();
    let mut functions: Vec<String> = Vec::new();
    let mut states = 0;
    for (n, line) in text.lines().enumerate() {
        let w: Vec<&str> = line.split_whitespace().collect();
        let bad = || {
            fail(
                step,
                format!("{}:{}: cannot read `{line}`", paths.rel(path), n + 1),
            )
        };
        let [tag, state, function, rest @ ..] = w.as_slice() else {
            return bad();
        };
        let Ok(state) = state.parse::<usize>() else {
            return bad();
        };
        if *tag != "value" {
            return bad();
        }
        let mut v = Vec::with_capacity(rest.len());
        for x in rest {
            match x.parse::<f64>() {
                Ok(x) => v.push(x),
                Err(_) => return bad(),
            }
        }
        if !functions.iter().any(|f| f == function) {
            functions.push(function.to_string());
        }
        states = states.max(state + 1);
        map.insert((state, function.to_string()), v);
    }
    Ok(Values {
        map,
        functions,
        states,
    })
}

/// Per function of `reference`: entries, the largest difference with the floor and
/// without it; and the failures (state, function, entry, values) above TOL.
#[allow(clippy::type_complexity)]
fn differences(
    reference: &Values,
    ours: &Values,
) -> std::result::Result<(Vec<(String, usize, f64, f64)>, Vec<String>), String> {
    let mut worst = Vec::new();
    let mut failures = Vec::new();
    if reference.states != ours.states {
        return Err(format!(
            "{} states in sympy's values, {} in lagrangen's",
            reference.states, ours.states
        ));
    }
    for function in &reference.functions {
        let (mut floor, mut plain, mut entries) = (0.0_f64, 0.0_f64, 0);
        for state in 0..reference.states {
            let key = (state, function.clone());
            let (Some(y), Some(x)) = (reference.map.get(&key), ours.map.get(&key)) else {
                return Err(format!("no {function} at state {state} in both"));
            };
            if x.len() != y.len() {
                return Err(format!(
                    "{function} has {} entries in sympy's values and {} in lagrangen's",
                    y.len(),
                    x.len()
                ));
            }
            entries = y.len();
            for (i, (x, y)) in x.iter().zip(y).enumerate() {
                let d = (x - y).abs();
                let e = d / y.abs().max(1.0);
                // NaN counts as the largest difference.
                let e = if e.is_nan() { f64::INFINITY } else { e };
                if e > TOL {
                    failures.push(format!(
                        "{function}[{i}] at state {state}: lagrangen {x:e}, sympy {y:e} ({e:.3e})"
                    ));
                }
                floor = floor.max(e);
                if y.abs() > TINY {
                    plain = plain.max(d / y.abs());
                }
            }
        }
        worst.push((function.clone(), entries, floor, plain));
    }
    Ok((worst, failures))
}

fn compare(
    paths: &Paths,
    dir: &Path,
    stale: &[&str],
    lagrangen: &HashMap<(String, String), PathBuf>,
) -> Result<Vec<Agreement>> {
    const STEP: &str = "loops-compare";
    let mut out = Vec::new();
    let mut failures = Vec::new();
    for (model, mode, include, name) in evaluations(paths, dir, stale) {
        let Some(ours_path) = lagrangen.get(&(model.to_string(), mode.to_string())) else {
            return fail(STEP, format!("no values of {name}"));
        };
        let ours = values(STEP, paths, ours_path)?;
        let ref_mode = reference_mode(mode);
        let reference = values(
            STEP,
            paths,
            &dir.join(format!("sympy_{model}_{ref_mode}.txt")),
        )?;
        let (worst, bad) = match differences(&reference, &ours) {
            Ok(d) => d,
            Err(e) => return fail(STEP, format!("{model} ({mode} mode): {e}")),
        };
        let other = if ref_mode == "usual" {
            "other"
        } else {
            "usual"
        };
        let cross_ref = values(STEP, paths, &dir.join(format!("sympy_{model}_{other}.txt")))?;
        let cross = match differences(&cross_ref, &ours) {
            Ok((w, _)) => w.iter().map(|(_, _, f, _)| *f).fold(0.0, f64::max),
            Err(e) => return fail(STEP, format!("{model} ({mode} against {other}): {e}")),
        };
        let shown = worst
            .iter()
            .map(|(f, _, e, _)| format!("{f} {e:.1e}"))
            .collect::<Vec<_>>()
            .join(", ");
        eprintln!("bench-peers: {STEP}: {model} ({mode}): {shown}");
        failures.extend(
            bad.into_iter()
                .take(10)
                .map(|b| format!("{model} ({mode} mode): {b}")),
        );
        out.push(Agreement {
            model,
            mode,
            header: paths.rel(&include.join(format!("{name}.h"))),
            states: reference.states,
            worst,
            cross,
        });
    }
    if !failures.is_empty() {
        return fail(
            STEP,
            format!(
                "lagrangen differs from sympy by more than {TOL:e} · max(1, |sympy|):\n{}",
                failures.join("\n")
            ),
        );
    }
    Ok(out)
}

// ---- loops-timing ----

fn timing(paths: &Paths, dir: &Path, commands: &mut Vec<String>) -> Result<Timing> {
    const STEP: &str = "loops-timing";
    let gcc = std::env::var("CC").unwrap_or_else(|_| "gcc".into());
    let include = paths.root.join(HEADER_DIR);
    let mut objects = Vec::new();
    for (src, ours) in [
        (paths.peers.join("loops_timing.c"), true),
        (dir.join("casadi_loops.c"), false),
    ] {
        let obj = dir
            .join(src.file_name().unwrap_or_default())
            .with_extension("o");
        let mut cmd = Command::new(&gcc);
        cmd.args(CFLAGS);
        if ours {
            cmd.args(["-Wall", "-Wextra"]);
        }
        cmd.arg("-I")
            .arg(&include)
            .arg("-I")
            .arg(dir)
            .arg("-c")
            .arg(&src)
            .arg("-o")
            .arg(&obj)
            .current_dir(&paths.root);
        commands.push(show_rel(&paths.root, &cmd));
        let (_, stderr) = output(STEP, &mut cmd)?;
        if ours {
            echo(&stderr);
        }
        objects.push(obj);
    }
    let exe = dir.join("loops_timing");
    let mut cmd = Command::new(&gcc);
    cmd.args(&objects)
        .arg("-lm")
        .arg("-o")
        .arg(&exe)
        .current_dir(&paths.root);
    commands.push(show_rel(&paths.root, &cmd));
    output(STEP, &mut cmd)?;

    let mut cmd = Command::new(&exe);
    for m in ["five_bar_leg", "five_bar_wheel_legged", "wheel_legged"] {
        cmd.arg(dir.join(format!("timing_{m}.txt")));
    }
    cmd.arg(TIMING_ROUNDS.to_string()).current_dir(&paths.root);
    commands.push(show_rel(&paths.root, &cmd));
    let (stdout, stderr) = output(STEP, &mut cmd)?;
    echo(&stderr);
    let lines = printed(STEP, &stdout)?;
    let mut checks = Vec::new();
    for w in &lines.other {
        if let ["check", what, err, tol] = w.as_slice() {
            checks.push((what.to_string(), err.to_string(), tol.to_string()));
        }
    }
    if lines.ns.len() != 6 || checks.len() != 2 {
        return fail(
            STEP,
            format!(
                "expected 6 timings and 2 checks, got {} and {}:\n{stdout}",
                lines.ns.len(),
                checks.len()
            ),
        );
    }
    let ns = lines.ns;
    let shown = |f: &str, i: &str| {
        ns.get(&(f.to_string(), i.to_string()))
            .map_or("?".to_string(), |(med, _)| format!("{med:.1}"))
    };
    eprintln!(
        "bench-peers: {STEP}: ns per call: five_bar_leg {}, casadi {}, five_bar_wheel_legged {}, wheel_legged {}",
        shown("forward_dynamics", "five_bar_leg"),
        shown("forward_dynamics", "casadi"),
        shown("forward_dynamics", "five_bar_wheel_legged"),
        shown("forward_dynamics", "wheel_legged"),
    );
    Ok(Timing { checks, ns })
}

// ---- lagrangen-check ----

/// The stages of one `check`'s "stages: parse X ms, derive Y ms, program Z ms; total T ms".
fn stages(step: &'static str, stdout: &str) -> Result<Vec<(String, f64)>> {
    let Some(line) = stdout
        .lines()
        .find_map(|l| l.trim().strip_prefix("stages: "))
    else {
        return fail(
            step,
            format!("`lagrangen check` printed no `stages:` line:\n{stdout}"),
        );
    };
    let mut stages = Vec::new();
    for part in line.split([',', ';']) {
        let words: Vec<&str> = part.split_whitespace().collect();
        match words.as_slice() {
            [name, ms, "ms"] => match ms.parse::<f64>() {
                Ok(x) => stages.push((name.to_string(), x)),
                Err(_) => return fail(step, format!("cannot read the stages line `{line}`")),
            },
            _ => return fail(step, format!("cannot read the stages line `{line}`")),
        }
    }
    Ok(stages)
}

fn cli(paths: &Paths, exe: &Path, dir: &Path, commands: &mut Vec<String>) -> Result<Vec<Cli>> {
    const STEP: &str = "lagrangen-check";
    let emit = dir.join("emit");
    if let Err(e) = std::fs::create_dir_all(&emit) {
        return fail(STEP, format!("cannot create {}: {e}", emit.display()));
    }
    let mut out = Vec::new();
    for model in MODELS {
        let file = format!("model/{model}.toml");
        let mut runs: Vec<Vec<(String, f64)>> = Vec::new();
        for run in 0..LAGRANGEN_RUNS {
            let mut cmd = Command::new(exe);
            cmd.args(["check", &file]).current_dir(&paths.root);
            if run == 0 {
                commands.push(show_rel(&paths.root, &cmd));
            }
            let (stdout, _) = output(STEP, &mut cmd)?;
            runs.push(stages(STEP, &stdout)?);
        }
        let names: Vec<String> = runs[0].iter().map(|(n, _)| n.clone()).collect();
        if runs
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
            .map(|(i, n)| (n.clone(), median(runs.iter().map(|r| r[i].1).collect())))
            .collect();

        let outputs = [
            ("--c", format!("{model}.h")),
            ("--rust", format!("{model}.rs")),
            ("--markdown", format!("{model}.md")),
            ("--svg", format!("{model}.svg")),
        ];
        let mut generate = Vec::new();
        // Every output together (the target), then each alone.
        let sets: Vec<(String, Vec<&(&str, String)>)> =
            std::iter::once(("every output".to_string(), outputs.iter().collect()))
                .chain(outputs.iter().map(|o| (format!("`{}`", o.0), vec![o])))
                .collect();
        for (label, set) in sets {
            let mut inproc = Vec::new();
            let mut wall = Vec::new();
            for run in 0..LAGRANGEN_RUNS {
                let mut cmd = Command::new(exe);
                cmd.args(["generate", &file]).current_dir(&paths.root);
                for (flag, name) in &set {
                    let path = emit.join(name);
                    let _ = std::fs::remove_file(&path);
                    cmd.arg(flag).arg(paths.rel(&path));
                }
                let start = Instant::now();
                let (_, stderr) = output(STEP, &mut cmd)?;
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
                if run == 0 && set.len() > 1 {
                    commands.push(show_rel(&paths.root, &cmd));
                }
            }
            generate.push((label, median(inproc), median(wall)));
        }
        let c = Cli {
            model,
            stages,
            generate,
        };
        eprintln!(
            "bench-peers: {STEP}: {model}: check {}; generate {}",
            c.stages
                .iter()
                .map(|(n, ms)| format!("{n} {ms:.2} ms"))
                .collect::<Vec<_>>()
                .join(", "),
            c.generate
                .iter()
                .map(|(n, ms, wall)| format!("{n} {ms:.2} ms ({wall:.1} ms wall)"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        out.push(c);
    }
    Ok(out)
}

// ---- mujoco-loops ----

fn mujoco(
    paths: &Paths,
    dir: &Path,
    commands: &mut Vec<String>,
) -> Result<std::result::Result<Peer, String>> {
    const STEP: &str = "mujoco-loops";
    let states = dir.join("states_five_bar_leg_u0.txt");
    let values = dir.join("lagrangen_five_bar_leg_u0.txt");
    let peer = script_once(
        paths,
        STEP,
        "mujoco_loops.py",
        &[
            paths.root.as_os_str(),
            states.as_os_str(),
            values.as_os_str(),
        ],
    )?;
    commands.push(format!(
        "target/bench-peers/venv/bin/python xtask/peers/mujoco_loops.py . {} {}",
        paths.rel(&states),
        paths.rel(&values)
    ));
    if let Some(why) = peer.results.get("unavailable") {
        eprintln!("bench-peers: {STEP}: not run: {why}");
        return Ok(Err(why.clone()));
    }
    eprintln!(
        "bench-peers: {STEP}: {} states, largest relative difference {} (solimp {}), {} (solimp {})",
        peer.get(STEP, "states")?,
        peer.get(STEP, "err_stiff")?,
        peer.get(STEP, "d_stiff")?,
        peer.get(STEP, "err_softer")?,
        peer.get(STEP, "d_softer")?
    );
    Ok(Ok(peer))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn of(rows: &[(usize, &str, &[f64])]) -> Values {
        let mut v = Values {
            map: HashMap::new(),
            functions: Vec::new(),
            states: 0,
        };
        for (state, f, x) in rows {
            if !v.functions.iter().any(|g| g == f) {
                v.functions.push(f.to_string());
            }
            v.states = v.states.max(state + 1);
            v.map.insert((*state, f.to_string()), x.to_vec());
        }
        v
    }

    #[test]
    fn differences_have_a_floor_of_one_and_fail_above_the_tolerance() {
        let sympy = of(&[(0, "mass_matrix", &[1e-2, 200.0]), (0, "leg", &[0.2, 1.0])]);
        let close = of(&[
            (0, "mass_matrix", &[1e-2 + 5e-10, 200.0 * (1.0 + 5e-10)]),
            (0, "leg", &[0.2, 1.0]),
        ]);
        let Ok((worst, failures)) = differences(&sympy, &close) else {
            panic!("same layout");
        };
        assert!(failures.is_empty());
        assert_eq!(worst[0].0, "mass_matrix");
        assert!((worst[0].2 - 5e-10).abs() < 1e-12);
        assert!((worst[0].3 - 5e-8).abs() < 1e-10);
        assert_eq!(worst[1].2, 0.0);

        let far = of(&[
            (0, "mass_matrix", &[1e-2, 200.0]),
            (0, "leg", &[0.2, f64::NAN]),
        ]);
        let Ok((worst, failures)) = differences(&sympy, &far) else {
            panic!("same layout");
        };
        assert_eq!(failures.len(), 1);
        assert!(failures[0].starts_with("leg[1] at state 0"));
        assert_eq!(worst[1].2, f64::INFINITY);

        let short = of(&[(0, "mass_matrix", &[1e-2]), (0, "leg", &[0.2, 1.0])]);
        assert!(differences(&sympy, &short).is_err());
    }
}
