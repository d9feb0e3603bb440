//! `lagrangen identify` as a user runs it: a log simulated from the biped fixture,
//! written to a scratch folder, fitted by the built binary; a bad log exits with 1
//! and its line and column, a missing one with 2.

use lagrangen::Arg;
use lagrangen::identify::{Forces, Layout};
use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_lagrangen");

/// The frozen biped fixture (not `model/`, which users edit).
fn biped() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/wheeled_biped.toml")
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("identify_cli")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A noise-free log of the biped at its model file's parameters: `rows` rows of a
/// deterministic sequence, with a time column the command must ignore.
fn log(rows: usize) -> String {
    let bytes = std::fs::read(biped()).unwrap();
    let g = lagrangen::generate("wheeled_biped.toml", &bytes).unwrap();
    let params = g.dynamics.model.parameter_values();
    let k = g.programs.coeffs.eval(|_, i| params[i]).swap_remove(0);
    let tau = g.programs.program("inverse_dynamics").unwrap();
    let mut out = format!(
        "# a biped log\ntime,{}\n",
        Layout::new(&g).header(Forces::Tau).join(",")
    );
    let mut x = 0.5f64;
    let mut next = || {
        x = (x * 3.7 + 0.123).fract();
        2.0 * x - 1.0
    };
    for n in 0..rows {
        let s: Vec<f64> = (0..14).map(|_| next()).collect();
        let f = tau.eval(|arg, i| match arg {
            Arg::Coeff => k[i],
            Arg::Q => 3.0 * s[i],
            Arg::Qd => 2.0 * s[3 + i],
            Arg::Qdd => 5.0 * s[6 + i],
            Arg::R => s[9],
            Arg::Rd => s[10],
            Arg::A => s[11 + i] + if i == 1 { 9.81 } else { 0.0 },
            _ => unreachable!(),
        });
        let mut cells = vec![format!("{:?}", n as f64 * 0.01)];
        for (i, v) in s.iter().enumerate() {
            let scale = match i {
                0..3 => 3.0,
                3..6 => 2.0,
                6..9 => 5.0,
                _ => 1.0,
            };
            let shift = if i == 12 { 9.81 } else { 0.0 };
            cells.push(format!("{:?}", scale * v + shift));
        }
        cells.extend(f[0].iter().map(|v| format!("{v:?}")));
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// The 1-based column of a name in the log's header.
fn text_header_column(name: &str) -> usize {
    let header = log(0)
        .lines()
        .nth(1)
        .unwrap()
        .replacen(",th2_dot,", ",th2_dt,", 1);
    header.find(&format!(",{name},")).unwrap() + 2
}

fn run(dir: &Path, data: &str) -> (i32, String, String) {
    let out = Command::new(BIN)
        .arg("identify")
        .arg(biped())
        .arg(data)
        .current_dir(dir)
        .output()
        .unwrap();
    (
        out.status.code().expect("exits, not killed"),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn identify_prints_the_table_and_notes_the_ignored_column() {
    let dir = scratch("good");
    std::fs::write(dir.join("log.csv"), log(100)).unwrap();
    let (code, out, err) = run(&dir, "log.csv");
    assert_eq!(code, 0, "{err}");
    assert!(
        out.starts_with("log.csv: model `wheeled_biped`, 100 rows, 300 equations (3 per row)"),
        "{out}"
    );
    assert!(out.contains("condition number of the stacked Yb"), "{out}");
    assert!(
        out.contains("with its columns scaled to unit norm"),
        "{out}"
    );
    assert!(out.contains("numerical rank 12 of 12"), "{out}");
    assert!(out.contains("formula in the parameters"), "{out}");
    assert!(out.contains("m3*l3^2 + I3"), "{out}");
    // Noise-free: each estimate is the model value, to the digits printed.
    let rows: Vec<&str> = out
        .lines()
        .skip_while(|l| !l.contains("estimate"))
        .skip(1)
        .collect();
    assert_eq!(rows.len(), 12, "{out}");
    for r in rows {
        let cells: Vec<f64> = r
            .split_whitespace()
            .take(4)
            .map(|c| c.parse().unwrap())
            .collect();
        assert!((cells[1] - cells[3]).abs() <= 1e-6 * cells[3].abs(), "{r}");
        assert!(cells[2] < 1e-9 * cells[3].abs(), "{r}");
    }
    assert!(
        err.contains("note: ignoring the column `time` of `log.csv`, which model `wheeled_biped` does not use"),
        "{err}"
    );
}

#[test]
fn identify_errors_exit_with_the_data_files_line_and_column() {
    let dir = scratch("bad");
    let text = log(10).replacen(",th2_dot,", ",th2_dt,", 1);
    std::fs::write(dir.join("log.csv"), text).unwrap();
    let (code, out, err) = run(&dir, "log.csv");
    assert_eq!(code, 1, "{err}");
    assert!(out.is_empty());
    assert!(err.contains("error: missing column `th2_dot`"), "{err}");
    // Under the near name.
    let at = text_header_column("th2_dt");
    assert!(err.contains(&format!("--> log.csv:2:{at}")), "{err}");
    let text = log(10).replacen("\n0.02,", "\n0.02,x,", 1);
    std::fs::write(dir.join("short.csv"), text).unwrap();
    let (code, _, err) = run(&dir, "short.csv");
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("--> short.csv:5:"), "{err}");
    let (code, _, err) = run(&dir, "absent.csv");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("error: cannot read `absent.csv`"), "{err}");
}

/// `--strict` turns warnings into exit code 3: a log whose angles are in degrees
/// (here the biped's, scaled) fits with a warning, exit 0 without `--strict`.
#[test]
fn strict_makes_warnings_exit_with_three() {
    let dir = scratch("strict");
    let text: String = log(100)
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i < 2 {
                return format!("{l}\n");
            }
            let mut cells: Vec<String> = l.split(',').map(String::from).collect();
            for c in &mut cells[1..4] {
                *c = format!("{:?}", c.parse::<f64>().unwrap().to_degrees());
            }
            cells.join(",") + "\n"
        })
        .collect();
    std::fs::write(dir.join("deg.csv"), text).unwrap();
    let (code, _, err) = run(&dir, "deg.csv");
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("look like degrees"), "{err}");
    let out = Command::new(BIN)
        .args(["identify", "--strict"])
        .arg(biped())
        .arg("deg.csv")
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `--json` writes every base parameter's estimate exactly (Rust's round-trip
/// form) as the library computes it, with its expression and the fit's quality.
#[test]
fn json_has_every_estimate_exactly() {
    let dir = scratch("json");
    let text = log(100);
    std::fs::write(dir.join("log.csv"), &text).unwrap();
    let out = Command::new(BIN)
        .args(["identify", "--json", "fit.json"])
        .arg(biped())
        .arg("log.csv")
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json = std::fs::read_to_string(dir.join("fit.json")).unwrap();
    let bytes = std::fs::read(biped()).unwrap();
    let g = lagrangen::generate("wheeled_biped.toml", &bytes).unwrap();
    let fit = lagrangen::identify::from_csv(&g, "log.csv", text.as_bytes()).unwrap();
    let estimates: Vec<f64> = json
        .match_indices("\"estimate\": ")
        .map(|(at, key)| {
            let rest = &json[at + key.len()..];
            rest[..rest.find(',').unwrap()].parse().unwrap()
        })
        .collect();
    let want: Vec<f64> = fit.parameters.iter().map(|p| p.estimate.unwrap()).collect();
    assert_eq!(estimates, want);
    for key in [
        "\"relative_residual\": {",
        "\"condition\": ",
        "\"warnings\": [",
        "\"formula\": \"m3*l3^2 + I3\"",
    ] {
        assert!(json.contains(key), "{key} in\n{json}");
    }
    // Balanced, as a JSON object is.
    assert_eq!(json.matches('{').count(), json.matches('}').count());
    assert!(json.trim_start().starts_with('{') && json.trim_end().ends_with('}'));
}

/// `--write-model`: a cart and a flywheel, whose base parameters are the cart's
/// mass and the wheel's inertia themselves; the log is simulated at other values
/// than the file's, and the written model file has those, still derives, and
/// lists every base parameter's estimate in a comment.
#[test]
fn write_model_sets_what_the_data_determine() {
    let model = "name = \"cart_wheel\"\n\n[coordinates]\ngeneralized = [\"x\", \"th\"]\n\n[parameters]\nm = { value = 2.0, unit = \"kg\", description = \"cart\" }\nJ = { value = 0.5, unit = \"kg m^2\", description = \"wheel\" }\n\n[dynamics]\ninputs = []\n\n[[body]]\nname = \"cart\"\nmass = \"m\"\ninertia = \"0\"\nangle = \"0\"\nposition = [\"x\", \"0\"]\n\n[[body]]\nname = \"wheel\"\nmass = \"1\"\ninertia = \"J\"\nangle = \"th\"\nposition = [\"0\", \"1\"]\n";
    let dir = scratch("write_model");
    std::fs::write(dir.join("cart_wheel.toml"), model).unwrap();
    // The truth: m = 3, J = 0.8; tau = (m xdd, J thdd).
    let mut csv = String::from("x,th,x_dot,th_dot,x_ddot,th_ddot,tau_x,tau_th\n");
    for i in 0..50 {
        let t = i as f64 * 0.1;
        let (xdd, thdd) = ((1.3 * t).sin(), (0.7 * t).cos());
        csv.push_str(&format!(
            "{},{},0,0,{xdd},{thdd},{},{}\n",
            t.sin(),
            t.cos(),
            3.0 * xdd,
            0.8 * thdd
        ));
    }
    std::fs::write(dir.join("log.csv"), csv).unwrap();
    let out = Command::new(BIN)
        .args([
            "identify",
            "--write-model",
            "fitted.toml",
            "cart_wheel.toml",
            "log.csv",
        ])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let fitted = std::fs::read_to_string(dir.join("fitted.toml")).unwrap();
    let g2 = lagrangen::generate("fitted.toml", fitted.as_bytes())
        .unwrap_or_else(|e| panic!("{e}\n{fitted}"));
    let values: Vec<(String, f64)> = g2
        .dynamics
        .model
        .parameters
        .iter()
        .map(|p| (p.name.clone(), p.value))
        .collect();
    for (name, want) in [("m", 3.0), ("J", 0.8)] {
        let got = values.iter().find(|(n, _)| n == name).unwrap().1;
        assert!((got - want).abs() < 1e-9, "{name} = {got}\n{fitted}");
    }
    assert!(fitted.contains("# Set from the data: "), "{fitted}");
    assert!(fitted.contains("#   beta0 = "), "{fitted}");
}
