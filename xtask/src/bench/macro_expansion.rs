//! `cargo xtask bench-macro`: what one `lagrangen_macros::model!` expansion of the
//! wheeled biped costs inside rustc.
//!
//! A scratch crate in `target/bench-macro/` calls the macro 0 and 10 times (each in
//! its own module); rustc's `-Z time-passes` reports `macro_expand_crate`, and the
//! difference over 10 is one expansion. The same is measured for a baseline
//! proc-macro that hands rustc the committed `generated/src/wheeled_biped.rs` as
//! text, which is what rustc itself spends on the module (lexing it, expanding
//! its derives), so the difference of the two is the derivation and emission.
//! Both with Cargo's default profile, where build dependencies (proc-macros and
//! what they use) are compiled without optimisation, and with
//! `[profile.release.build-override] opt-level = 3`.
//!
//! Needs a nightly toolchain (`-Z time-passes` is unstable); not part of `.ci/run`.

use super::harness::median;
use std::fmt::Write as _;
use std::path::Path;
use std::process::{Command, ExitCode};

/// Timed builds per configuration; the median is reported.
const RUNS: usize = 5;
/// Expansions in the measured crate (`-Z time-passes` prints milliseconds, so
/// this many give a resolution of 0.1 ms per expansion).
const CALLS: usize = 10;
const MODEL: &str = "model/wheeled_biped.toml";

pub fn run() -> ExitCode {
    match bench() {
        Ok(report) => {
            print!("{report}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: bench-macro: {e}");
            ExitCode::FAILURE
        }
    }
}

fn bench() -> Result<String, String> {
    let root = crate::root();
    let version = Command::new("cargo")
        .args(["+nightly", "--version"])
        .output()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if !version.status.success() {
        return Err(
            "needs a nightly toolchain (`rustup toolchain install nightly`) for \
                    rustc's -Z time-passes"
                .into(),
        );
    }
    let dir = root.join("target/bench-macro");
    let module = root.join("generated/src/wheeled_biped.rs");
    write(
        &dir.join("baseline/Cargo.toml"),
        "[package]\nname = \"baseline\"\nversion = \"0.0.0\"\nedition = \"2024\"\n\
         [lib]\nproc-macro = true\n",
    )?;
    write(
        &dir.join("baseline/src/lib.rs"),
        &format!(
            "/// The committed module as text: rustc's own share of an expansion.\n\
             #[proc_macro]\npub fn module(_: proc_macro::TokenStream) -> proc_macro::TokenStream {{\n    \
             format!(\"pub mod wheeled_biped {{{{ {{}} }}}}\", include_str!({:?})).parse().unwrap()\n}}\n",
            module.display().to_string()
        ),
    )?;
    write(
        &dir.join("bench/Cargo.toml"),
        &format!(
            "[package]\nname = \"bench\"\nversion = \"0.0.0\"\nedition = \"2024\"\n\
             [dependencies]\nlagrangen-macros = {{ path = {:?} }}\nbaseline = {{ path = \"../baseline\" }}\n\
             nalgebra = {{ version = \"0.35\", default-features = false, features = [\"std\"] }}\n\
             [workspace]\n\
             [profile.optimised-macros]\ninherits = \"release\"\n\
             [profile.optimised-macros.build-override]\nopt-level = 3\n",
            root.join("codegen/macros").display().to_string()
        ),
    )?;
    let model = std::fs::read(root.join(MODEL)).map_err(|e| format!("cannot read {MODEL}: {e}"))?;
    write(
        &dir.join("bench/model/wheeled_biped.toml"),
        &String::from_utf8_lossy(&model),
    )?;
    // The workspace's lock file, so the scratch crate builds the same versions.
    let _ = std::fs::copy(root.join("Cargo.lock"), dir.join("bench/Cargo.lock"));

    let mut report = String::from(
        "| build dependencies | `model!` per expansion (ms) | rustc's share (ms) | lagrangen's share (ms) |\n\
         | --- | ---: | ---: | ---: |\n",
    );
    for (profile, what) in [
        ("release", "unoptimised (Cargo's default)"),
        ("optimised-macros", "`opt-level = 3`"),
    ] {
        let per_call = |call: &str| -> Result<f64, String> {
            let none = expand_time(&dir, profile, "", 0)?;
            let some = expand_time(&dir, profile, call, CALLS)?;
            Ok((some - none) / CALLS as f64)
        };
        let model = per_call("lagrangen_macros::model!(\"model/wheeled_biped.toml\");")?;
        let baseline = per_call("baseline::module!();")?;
        eprintln!("bench-macro: {profile}: model! {model:.2} ms, baseline {baseline:.2} ms");
        writeln!(
            report,
            "| {what} | {model:.1} | {baseline:.1} | {:.1} |",
            model - baseline
        )
        .unwrap();
    }
    Ok(report)
}

/// The median `macro_expand_crate` time in ms of the scratch crate with `calls`
/// copies of `call`, each in its own module.
fn expand_time(dir: &Path, profile: &str, call: &str, calls: usize) -> Result<f64, String> {
    let crate_dir = dir.join("bench");
    let mut lib = String::new();
    for i in 0..calls {
        writeln!(lib, "pub mod m{i} {{\n    {call}\n}}").unwrap();
    }
    let mut times = Vec::new();
    for run in 0..=RUNS {
        // Rewritten each time so that the crate itself is rebuilt.
        write(
            &crate_dir.join("src/lib.rs"),
            &format!("// run {run}\n{lib}"),
        )?;
        let out = Command::new("cargo")
            .args([
                "+nightly",
                "rustc",
                "-q",
                "--profile",
                profile,
                "--",
                "-Ztime-passes",
            ])
            .current_dir(&crate_dir)
            .env("CARGO_TARGET_DIR", dir.join("target"))
            .output()
            .map_err(|e| format!("cannot run cargo: {e}"))?;
        let stderr = String::from_utf8_lossy(&out.stderr);
        if !out.status.success() {
            return Err(format!("the scratch crate did not build:\n{stderr}"));
        }
        let seconds = stderr
            .lines()
            .find(|l| l.trim_end().ends_with("\tmacro_expand_crate"))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|t| t.trim_end_matches(';').parse::<f64>().ok())
            .ok_or_else(|| format!("no macro_expand_crate line in rustc's output:\n{stderr}"))?;
        // The first build also compiles the dependencies; it is not timed.
        if run > 0 {
            times.push(seconds * 1e3);
        }
    }
    Ok(median(times))
}

fn write(path: &Path, text: &str) -> Result<(), String> {
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent)
            .map_err(|e| format!("cannot create {}: {e}", parent.display()))?;
    }
    std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
}
