//! `cargo xtask bench-peers` runs this to check the wheel-legged robot's gains
//! against python-control: it writes, as JSON, each schedule point's `A`, `B` (the
//! robot's linearisation at the equilibrium, at rest), `Q`, `R` and gain `K`.
//! Usage: `wheel_legged_lqr <workspace root> --dump FILE`. The design's files are
//! written by `cargo xtask regenerate`, not here.

use lagrangen_control::Robot;
use lagrangen_control::nalgebra::{DMatrix, DVector};
use lagrangen_control::wheel_legged::{Design, Settings, design_with, robot};
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [root, flag, file] = args.as_slice() else {
        eprintln!("usage: wheel_legged_lqr <workspace root> --dump FILE");
        return ExitCode::from(2);
    };
    if flag != "--dump" {
        eprintln!("usage: wheel_legged_lqr <workspace root> --dump FILE");
        return ExitCode::from(2);
    }
    let path = "model/wheel_legged.toml";
    let generated = lagrangen::read_model_file(&std::path::Path::new(root).join(path))
        .map_err(|e| format!("{path}: {e}"))
        .and_then(|bytes| lagrangen::generate(path, &bytes).map_err(|e| e.to_string()));
    let result = generated.and_then(|g| {
        let r = robot(&g).map_err(|e| format!("{path}: {e}"))?;
        let d = design_with(&r, g.provenance(), Settings::default())
            .map_err(|e| format!("{path}: {e}"))?;
        Ok((d, r))
    });
    let (d, r) = match result {
        Ok(x) => x,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    match std::fs::write(file, dump(&d, &r)) {
        Ok(()) => {
            println!("{} schedule points written to {file}", d.points.len());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: cannot write {file}: {e}");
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
fn dump(d: &Design, robot: &dyn Robot) -> String {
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
