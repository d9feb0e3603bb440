//! `cargo xtask lqr [--check]` runs this: the wheel-legged robot's balance
//! design, written to `generated/control/` (or, with `--check`, compared with the
//! committed files). Usage: `wheel_legged_lqr <workspace root> [--check | --dump FILE]`.
//!
//! `--dump FILE` writes nothing to `generated/`: it writes, as JSON, each schedule
//! point's `A`, `B` (the robot's linearisation at the equilibrium, at rest), `Q`, `R`
//! and gain `K`, for `cargo xtask bench-peers` to check against python-control.

use lagrangen_control::Robot;
use lagrangen_control::nalgebra::{DMatrix, DVector};
use lagrangen_control::wheel_legged::{Design, Settings, design, robot};
use std::process::ExitCode;

enum Mode {
    Write,
    Check,
    Dump(String),
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (root, mode) = match args.as_slice() {
        [root] => (root.clone(), Mode::Write),
        [root, flag] if flag == "--check" => (root.clone(), Mode::Check),
        [root, flag, file] if flag == "--dump" => (root.clone(), Mode::Dump(file.clone())),
        _ => {
            eprintln!("usage: wheel_legged_lqr <workspace root> [--check | --dump FILE]");
            return ExitCode::from(2);
        }
    };
    let start = std::time::Instant::now();
    let d = match design(Settings::default()) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("error: model/wheel_legged.toml: {e}");
            return ExitCode::from(1);
        }
    };
    let check = match mode {
        Mode::Write => false,
        Mode::Check => true,
        Mode::Dump(file) => {
            return match std::fs::write(&file, dump(&d)) {
                Ok(()) => {
                    println!("{} schedule points written to {file}", d.points.len());
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: cannot write {file}: {e}");
                    ExitCode::from(1)
                }
            };
        }
    };
    let dir = std::path::Path::new(&root).join("generated/control");
    match lagrangen_control::files::write_or_check(&dir, &d.files(), check) {
        Ok(report) => {
            for line in report {
                println!("{line}");
            }
            println!(
                "{} leg configurations, fit within {:.2} %, in {:.0} ms",
                d.points.len(),
                100.0 * d.fit_error,
                start.elapsed().as_secs_f64() * 1e3
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// A matrix as JSON rows, every f64 as `{:?}` prints it (round-trips exactly).
fn rows(m: &DMatrix<f64>) -> String {
    let rows: Vec<String> = m
        .row_iter()
        .map(|r| {
            let xs: Vec<String> = r.iter().map(|x| format!("{x:?}")).collect();
            format!("[{}]", xs.join(", "))
        })
        .collect();
    format!("[{}]", rows.join(", "))
}

/// The design's schedule points with the matrices the gains were computed from.
fn dump(d: &Design) -> String {
    let robot = robot();
    let points: Vec<String> = d
        .points
        .iter()
        .map(|s| {
            let eq = &s.equilibrium;
            let (a, b) = robot.linearize(&eq.q, &DVector::zeros(eq.q.len()), &eq.u);
            format!(
                "    {{\"knee\": {:?}, \"leg_length\": {:?},\n     \"A\": {},\n     \"B\": {},\n     \
                 \"Q\": {},\n     \"R\": {},\n     \"K\": {}}}",
                s.knee,
                s.leg_length,
                rows(&a),
                rows(&b),
                rows(&d.settings.q_weight),
                rows(&d.settings.r_weight),
                rows(&s.gain)
            )
        })
        .collect();
    format!("{{\"points\": [\n{}\n]}}\n", points.join(",\n"))
}
