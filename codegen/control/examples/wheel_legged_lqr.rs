//! `cargo xtask lqr [--check]` runs this: the wheel-legged robot's balance
//! design, written to `generated/control/` (or, with `--check`, compared with the
//! committed files). Usage: `wheel_legged_lqr <workspace root> [--check]`.

use lagrangen_control::wheel_legged::{Settings, design};
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (root, check) = match args.as_slice() {
        [root] => (root.clone(), false),
        [root, flag] if flag == "--check" => (root.clone(), true),
        _ => {
            eprintln!("usage: wheel_legged_lqr <workspace root> [--check]");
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
