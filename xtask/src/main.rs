//! `cargo xtask regenerate [--check]`: renders every model in `model/` into
//! `generated/`, or with `--check` fails when the committed files are stale.

mod bench;

use lagrangen::files::project;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

const USAGE: &str = "usage: cargo xtask <task>

  regenerate          render every model in model/ into generated/
  regenerate --check  write nothing; fail if generated/ is not what the models give
  chain N             print the model file of a planar N-link chain (N = 1 … 30)
  lqr                 design the wheel-legged robot's balance controller into generated/control/
                      (regenerate does this too when model/wheel_legged.toml exists)
  lqr --check         write nothing; fail if generated/control/ is not what the design gives
  bench-peers         time the wheeled biped against sympy and CasADi (needs PyPI; see xtask/src/bench_peers.rs)
  bench-peers urdf    only the URDF import against Pinocchio (see xtask/src/bench_peers_urdf.rs)
  bench-macro         time one model! expansion of the biped inside rustc (needs nightly; see xtask/src/bench_macro.rs)";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>()
        .as_slice()
    {
        ["regenerate"] => regenerate(false),
        ["regenerate", "--check"] => regenerate(true),
        ["lqr"] => lqr(false),
        ["lqr", "--check"] => lqr(true),
        ["bench-peers"] => bench::run_peers(),
        ["bench-peers", "urdf"] => bench::urdf::run_alone(),
        ["bench-macro"] => bench::macro_expansion::run(),
        ["chain", n] => match n
            .parse()
            .ok()
            .and_then(lagrangen::front::catalog::planar_chain)
        {
            Some(text) => {
                print!("{text}");
                ExitCode::SUCCESS
            }
            None => {
                eprintln!(
                    "error: `{n}` is not a chain length from 1 to {}",
                    lagrangen::front::catalog::MAX_CHAIN_LINKS
                );
                ExitCode::from(2)
            }
        },
        ["-h" | "--help" | "help"] => {
            println!("{USAGE}");
            ExitCode::SUCCESS
        }
        _ => {
            eprintln!("{USAGE}");
            ExitCode::from(2)
        }
    }
}

/// The design runs in `lagrangen-control`'s example, in release: the xtask itself
/// stays free of nalgebra and the generated modules.
fn lqr(check: bool) -> ExitCode {
    let root = root();
    let mut cmd =
        std::process::Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    cmd.current_dir(&root)
        .args([
            "run",
            "--quiet",
            "--release",
            "-p",
            "lagrangen-control",
            "--example",
            "wheel_legged_lqr",
            "--",
        ])
        .arg(&root);
    if check {
        cmd.arg("--check");
    }
    match cmd.status() {
        Ok(s) if s.success() => ExitCode::SUCCESS,
        Ok(s) => ExitCode::from(s.code().map_or(1, |c| c.clamp(1, 255) as u8)),
        Err(e) => {
            eprintln!("error: cannot run cargo: {e}");
            ExitCode::from(2)
        }
    }
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace root")
        .to_path_buf()
}

fn regenerate(check: bool) -> ExitCode {
    let root = root();
    let start = Instant::now();
    let rendered = match project::render_all(&root) {
        Ok(r) => r,
        Err(e) => {
            eprint!("{e}");
            return ExitCode::from(1);
        }
    };
    for m in &rendered.models {
        println!(
            "{}: {}",
            m.model_path,
            lagrangen::pipeline::format_timings(&m.timings)
        );
    }
    if check {
        let stale = rendered.stale(&root);
        if !stale.is_empty() {
            eprintln!("error: generated/ is stale; these files are not what the models give:");
            for s in &stale {
                eprintln!("  {s}");
            }
            eprintln!("run `cargo xtask regenerate` and commit the result");
            return ExitCode::from(1);
        }
    } else {
        match rendered.write(&root) {
            Ok(changes) => {
                for c in changes {
                    println!("  {c}");
                }
            }
            Err(e) => {
                eprint!("{e}");
                return ExitCode::from(2);
            }
        }
    }
    println!(
        "{} model(s) in {:.1} ms{}",
        rendered.models.len(),
        start.elapsed().as_secs_f64() * 1e3,
        if check { ", generated/ is fresh" } else { "" }
    );
    // The balance design in generated/control/ is an output of
    // model/wheel_legged.toml too: a new value there must refresh it (and a check
    // must find it stale), or the suite goes red after a plain regenerate.
    if root.join("model/wheel_legged.toml").is_file() {
        return lqr(check);
    }
    ExitCode::SUCCESS
}
