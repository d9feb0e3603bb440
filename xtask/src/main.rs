//! `cargo xtask regenerate [--check]`: renders every model in `model/` into
//! `generated/`, or with `--check` fails when the committed files are stale.

mod bench;

use lagrangen::internal::files::project::Progress;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

const USAGE: &str = "usage: cargo xtask <task>

  regenerate          render every model in model/ into generated/ (with the
                      wheel-legged robot's balance design in generated/control/)
  regenerate --check  write nothing; fail if generated/ is not what the models give
  chain N             print the model file of a planar N-link chain (N = 1 … 30)
  bench-peers         time the wheeled biped against sympy and CasADi (needs PyPI; see xtask/src/bench/mod.rs)
  bench-peers urdf    only the URDF import against Pinocchio (see xtask/src/bench/urdf/mod.rs)
  bench-peers loops   the five-bar models against sympy, CasADi and MuJoCo (needs PyPI; see xtask/src/bench/loops/mod.rs)
  bench-macro         time one model! expansion of the biped inside rustc (needs nightly; see xtask/src/bench/macro_expansion.rs)";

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
        ["bench-peers"] => bench::run_peers(),
        ["bench-peers", "urdf"] => bench::urdf::run_alone(),
        ["bench-peers", "loops"] => bench::loops::run_alone(),
        ["bench-macro"] => bench::macro_expansion::run(),
        ["chain", n] => match n.parse().ok().and_then(lagrangen::planar_chain) {
            Some(text) => {
                print!("{text}");
                ExitCode::SUCCESS
            }
            None => {
                eprintln!(
                    "error: `{n}` is not a chain length from 1 to {}",
                    lagrangen::MAX_CHAIN_LINKS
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

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace root")
        .to_path_buf()
}

fn regenerate(check: bool) -> ExitCode {
    let root = root();
    let start = Instant::now();
    // Each model's line as it is done, and a line before each stage that takes
    // seconds (the balance design), so that a long run is never silent.
    let progress = |p: Progress<'_>| match p {
        Progress::Starting { model_path, stage } => println!("{model_path}: {stage} …"),
        Progress::Done(m) => println!(
            "{}: {}",
            m.model_path,
            lagrangen::format_timings(&m.timings)
        ),
    };
    let rendered = match lagrangen_control::render_workspace(&root, &progress) {
        Ok(r) => r,
        Err(e) => {
            eprint!("{e}");
            return ExitCode::from(1);
        }
    };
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
        "{} model(s) in {:.1} s{}",
        rendered.models.len(),
        start.elapsed().as_secs_f64(),
        if check { ", generated/ is fresh" } else { "" }
    );
    ExitCode::SUCCESS
}
