//! `lagrangen identify` on logs as robots write them: a time column, the encoder
//! angles quantised to 2^14 counts per revolution and the motor torques with 2 %
//! Gaussian noise, 40 s at 1 kHz of sum-of-sines motion, no velocities, no
//! accelerations, gravity given as `--field`. The truth is the simulated model's:
//! a prescribed trajectory with its exact inverse dynamics (the 3-link arm, all
//! joints driven), or the forward dynamics integrated by RK4 under sum-of-sines
//! motor torques (the acrobot, only its elbow driven). The base parameters must
//! come out with a median error of at most 5e-3 and a worst of 2e-2, within four
//! of their stated standard errors, and predict the torques of a held-out 20 s
//! log within 1 % RMS.

use lagrangen::identify::{self, DataErrorKind, logs::Options};
use lagrangen::{Arg, Generated};
use std::f64::consts::{PI, TAU};
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn load(rel: &str) -> Generated {
    let bytes = std::fs::read(root().join(rel)).unwrap();
    lagrangen::generate(rel, &bytes).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// splitmix64 with Gaussian draws (Box–Muller).
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn gaussian(&mut self) -> f64 {
        let u = 1.0 - self.unit();
        (-2.0 * u.ln()).sqrt() * (TAU * self.unit()).cos()
    }
}

const RATE: f64 = 1000.0;
const GRAVITY: [f64; 2] = [0.0, 9.81];

/// A sum of sines: `(amplitude, frequency in Hz, phase)` terms.
type Sines = Vec<(f64, f64, f64)>;

fn sines(rng: &mut Rng, n: usize, amplitude: f64, top: f64) -> Sines {
    (0..n)
        .map(|_| {
            (
                amplitude * (0.3 + rng.unit()),
                0.1 + top * rng.unit(),
                TAU * rng.unit(),
            )
        })
        .collect()
}

/// Value, rate and acceleration of a sum of sines at `t`.
fn eval(s: &Sines, t: f64) -> [f64; 3] {
    s.iter().fold([0.0; 3], |[x, v, a], &(c, f, p)| {
        let w = TAU * f;
        let arg = w * t + p;
        [
            x + c * arg.sin(),
            v + c * w * arg.cos(),
            a - c * w * w * arg.sin(),
        ]
    })
}

/// A run of a model's program with `k` and the state.
fn run(
    g: &Generated,
    name: &str,
    k: &[f64],
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    u: &[f64],
) -> Vec<f64> {
    g.programs.program(name).unwrap().eval(|arg, i| match arg {
        Arg::Coeff => k[i],
        Arg::Q => q[i],
        Arg::Qd => qd[i],
        Arg::Qdd => qdd[i],
        Arg::U => u[i],
        Arg::A => GRAVITY[i],
        _ => 0.0,
    })[0]
        .clone()
}

/// The exact trajectory of a log: `(q, qd, qdd, forces)` per sample.
type Exact = Vec<(Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>)>;

/// A CSV of `t`, the quantised angles and the noisy forces.
fn csv(g: &Generated, exact: &Exact, force_names: &[String], rng: &mut Rng) -> String {
    let m = &g.dynamics.model;
    let names: Vec<&str> = m.independent().iter().map(|&q| m.symbols.name(q)).collect();
    let mut out = format!("t,{},{}\n", names.join(","), force_names.join(","));
    let count = 2.0 * PI / 16384.0;
    let nf = force_names.len();
    let rms: Vec<f64> = (0..nf)
        .map(|j| (exact.iter().map(|e| e.3[j] * e.3[j]).sum::<f64>() / exact.len() as f64).sqrt())
        .collect();
    for (i, (q, _, _, f)) in exact.iter().enumerate() {
        let mut cells = vec![format!("{:?}", i as f64 / RATE)];
        cells.extend(
            q.iter()
                .map(|x| format!("{:?}", (x / count).round() * count)),
        );
        cells.extend(
            f.iter()
                .zip(&rms)
                .map(|(x, r)| format!("{:?}", x + 0.02 * r * rng.gaussian())),
        );
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// The true base parameters at the model file's values.
fn truth(g: &Generated) -> (Vec<f64>, Vec<f64>) {
    let p = g.dynamics.model.parameter_values();
    let k = g.programs.coeffs.eval(|_, i| p[i]).remove(0);
    let beta = g
        .programs
        .program("base_parameters")
        .unwrap()
        .eval(|_, i| k[i])
        .remove(0);
    (k, beta)
}

/// Fits the log and checks the errors and the held-out prediction.
fn check(rel: &str, g: &Generated, log: &str, held_out: &Exact) {
    let options = Options {
        field: Some(GRAVITY.to_vec()),
        ..Options::default()
    };
    let fit = identify::from_csv_with(g, "log.csv", log.as_bytes(), &options)
        .unwrap_or_else(|e| panic!("{rel}: {e}"));
    let derived = fit.derived.as_ref().expect("the velocities were derived");
    assert!(
        (derived.rate - RATE).abs() < 1e-9 * RATE,
        "{rel}: the rate from t: {}",
        derived.rate
    );
    let (_, beta) = truth(g);
    let mut errors: Vec<f64> = fit
        .parameters
        .iter()
        .zip(&beta)
        .map(|(p, &b)| (p.estimate.unwrap() - b).abs() / b.abs())
        .collect();
    errors.sort_by(f64::total_cmp);
    let (median, worst) = (errors[errors.len() / 2], *errors.last().unwrap());
    let z: Vec<f64> = fit
        .parameters
        .iter()
        .zip(&beta)
        .map(|(p, &b)| (p.estimate.unwrap() - b).abs() / p.standard_error.unwrap())
        .collect();
    // Honest errors: the filtered residual is correlated, and with the block
    // estimate the truth lies within a few of them (the i.i.d. formula put it up to
    // 27 of its errors away on these logs).
    assert!(
        z.iter().all(|&z| z < 4.0),
        "{rel}: errors of the estimates in standard errors: {z:.2?}"
    );
    assert!(
        median <= 5e-3 && worst <= 2e-2,
        "{rel}: median error {median:e}, worst {worst:e}\n{fit}"
    );
    // The held-out log's torques from the estimates, at its exact states.
    let estimate: Vec<f64> = fit.parameters.iter().map(|p| p.estimate.unwrap()).collect();
    let nb = estimate.len();
    let (mut err, mut size) = (0.0, 0.0);
    for (q, qd, qdd, _) in held_out {
        let yb = run(g, "base_regressor", &[], q, qd, qdd, &[]);
        let tau_true: Vec<f64> = (0..q.len())
            .map(|i| (0..nb).map(|j| yb[i * nb + j] * beta[j]).sum())
            .collect();
        for (i, t) in tau_true.iter().enumerate() {
            let predicted: f64 = (0..nb).map(|j| yb[i * nb + j] * estimate[j]).sum();
            err += (predicted - t).powi(2);
            size += t * t;
        }
    }
    let relative = (err / size).sqrt();
    assert!(
        relative <= 0.01,
        "{rel}: the held-out torques are predicted to {relative:e} RMS"
    );
}

/// A prescribed trajectory of every coordinate and its exact inverse dynamics.
fn prescribed(g: &Generated, seconds: f64, rng: &mut Rng) -> Exact {
    let (k, _) = truth(g);
    let nq = g.dynamics.model.independent().len();
    let motion: Vec<Sines> = (0..nq).map(|_| sines(rng, 4, 0.4, 1.2)).collect();
    (0..(seconds * RATE) as usize)
        .map(|i| {
            let t = i as f64 / RATE;
            let s: Vec<[f64; 3]> = motion.iter().map(|m| eval(m, t)).collect();
            let (q, qd, qdd): (Vec<f64>, Vec<f64>, Vec<f64>) = (
                s.iter().map(|x| x[0]).collect(),
                s.iter().map(|x| x[1]).collect(),
                s.iter().map(|x| x[2]).collect(),
            );
            let tau = run(g, "inverse_dynamics", &k, &q, &qd, &qdd, &[]);
            (q, qd, qdd, tau)
        })
        .collect()
}

#[test]
fn a_three_link_arm_is_identified_from_angles_and_torques_alone() {
    let rel = "tests/fixtures/planar_chain_3.toml";
    let g = load(rel);
    let mut rng = Rng(3);
    let log = prescribed(&g, 40.0, &mut rng);
    let names: Vec<String> = identify::Layout::new(&g).tau.clone();
    let text = csv(&g, &log, &names, &mut rng);
    let held = prescribed(&g, 20.0, &mut rng);
    check(rel, &g, &text, &held);
}

/// The acrobot driven at its elbow by a sum of sines, integrated by RK4.
#[test]
fn the_acrobot_is_identified_from_its_encoders_and_elbow_torque() {
    let rel = "tests/fixtures/acrobot.toml";
    let g = load(rel);
    let (k, _) = truth(&g);
    let mut rng = Rng(5);
    let simulate = |seconds: f64, rng: &mut Rng| -> Exact {
        let drive = sines(rng, 5, 1.5, 1.5);
        let (mut q, mut qd) = (vec![PI - 0.3, 0.2], vec![0.0, 0.0]);
        let h = 1.0 / RATE;
        let f = |q: &[f64], qd: &[f64], t: f64| {
            run(
                &g,
                "forward_dynamics",
                &k,
                q,
                qd,
                &[],
                &[eval(&drive, t)[0]],
            )
        };
        (0..(seconds * RATE) as usize)
            .map(|i| {
                let t = i as f64 / RATE;
                let u = eval(&drive, t)[0];
                let qdd = f(&q, &qd, t);
                let sample = (q.clone(), qd.clone(), qdd.clone(), vec![u]);
                let step = |q: &[f64], d: &[f64], s: f64| -> Vec<f64> {
                    q.iter().zip(d).map(|(a, b)| a + s * b).collect()
                };
                let (k1q, k1v) = (qd.clone(), qdd);
                let (k2q, k2v) = (
                    step(&qd, &k1v, h / 2.0),
                    f(
                        &step(&q, &k1q, h / 2.0),
                        &step(&qd, &k1v, h / 2.0),
                        t + h / 2.0,
                    ),
                );
                let (k3q, k3v) = (
                    step(&qd, &k2v, h / 2.0),
                    f(
                        &step(&q, &k2q, h / 2.0),
                        &step(&qd, &k2v, h / 2.0),
                        t + h / 2.0,
                    ),
                );
                let (k4q, k4v) = (
                    step(&qd, &k3v, h),
                    f(&step(&q, &k3q, h), &step(&qd, &k3v, h), t + h),
                );
                for j in 0..2 {
                    q[j] += h / 6.0 * (k1q[j] + 2.0 * k2q[j] + 2.0 * k3q[j] + k4q[j]);
                    qd[j] += h / 6.0 * (k1v[j] + 2.0 * k2v[j] + 2.0 * k3v[j] + k4v[j]);
                }
                sample
            })
            .collect()
    };
    let log = simulate(40.0, &mut rng);
    let names: Vec<String> = identify::Layout::new(&g).actuators.clone();
    let text = csv(&g, &log, &names, &mut rng);
    let held = simulate(20.0, &mut rng);
    check(rel, &g, &text, &held);
}

/// A time column whose steps are not regular is refused at the row, and a log
/// without velocities needs a time column or a rate.
#[test]
fn irregular_or_missing_time_is_refused() {
    let rel = "tests/fixtures/planar_chain_3.toml";
    let g = load(rel);
    let mut rng = Rng(9);
    let log = prescribed(&g, 3.0, &mut rng);
    let names: Vec<String> = identify::Layout::new(&g).tau.clone();
    let text = csv(&g, &log, &names, &mut rng);
    let options = Options {
        field: Some(GRAVITY.to_vec()),
        ..Options::default()
    };
    // Row 1001 (line 1002) a millisecond late.
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let cells: Vec<String> = lines[1001].split(',').map(String::from).collect();
    lines[1001] = std::iter::once("1.0015".to_string())
        .chain(cells[1..].iter().cloned())
        .collect::<Vec<_>>()
        .join(",");
    let late = lines.join("\n");
    let e = identify::from_csv_with(&g, "log.csv", late.as_bytes(), &options).unwrap_err();
    assert_eq!(e.kind, DataErrorKind::IrregularTime, "{e}");
    assert!(e.to_string().contains("log.csv:1002:"), "{e}");
    // Without t: the missing columns, and how to do without them.
    let untimed: String = text
        .lines()
        .map(|l| l.split_once(',').unwrap().1.to_string() + "\n")
        .collect();
    let e = identify::from_csv_with(&g, "log.csv", untimed.as_bytes(), &options).unwrap_err();
    assert!(
        matches!(e.kind, DataErrorKind::MissingColumns { .. }),
        "{e}"
    );
    assert!(e.to_string().contains("give a time column `t`"), "{e}");
    // With --rate instead it is read.
    let rated = Options {
        rate: Some(RATE),
        ..options.clone()
    };
    let fit = identify::from_csv_with(&g, "log.csv", untimed.as_bytes(), &rated)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(fit.derived.unwrap().rate, RATE, "the rate as given");
    // A --field of the wrong length.
    let short = Options {
        field: Some(vec![9.81]),
        ..Options::default()
    };
    let e = identify::from_csv_with(&g, "log.csv", text.as_bytes(), &short).unwrap_err();
    assert!(
        e.to_string()
            .contains("--field gives 1 value but the model's a has 2 entries"),
        "{e}"
    );
}

/// Logs that are not what the model reads: semicolons, another model's columns,
/// angles in degrees, gravity's sign wrong.
#[test]
fn wrong_logs_are_refused_or_warned_about() {
    let rel = "tests/fixtures/planar_chain_3.toml";
    let g = load(rel);
    let mut rng = Rng(11);
    let log = prescribed(&g, 4.0, &mut rng);
    let names: Vec<String> = identify::Layout::new(&g).tau.clone();
    let text = csv(&g, &log, &names, &mut rng);
    let options = Options {
        field: Some(GRAVITY.to_vec()),
        ..Options::default()
    };
    let fit = identify::from_csv_with(&g, "log.csv", text.as_bytes(), &options).unwrap();
    assert!(
        fit.warnings.is_empty(),
        "a good log fits without warnings: {:?}",
        fit.warnings
    );
    assert!(
        fit.relative_residual.iter().all(|(_, r)| *r < 0.05),
        "{:?}",
        fit.relative_residual
    );
    // Semicolons.
    let semi = text.replace(',', ";");
    let e = identify::from_csv_with(&g, "log.csv", semi.as_bytes(), &options).unwrap_err();
    assert_eq!(e.kind, DataErrorKind::Separator, "{e}");
    assert!(e.to_string().contains("separated by semicolons"), "{e}");
    // The arm's log given to the acrobot: `q3` and `tau_q3` are not its.
    let acrobot = load("tests/fixtures/acrobot.toml");
    let e = identify::from_csv_with(&acrobot, "log.csv", text.as_bytes(), &options).unwrap_err();
    assert!(
        matches!(&e.kind, DataErrorKind::ForeignColumn { column } if column == "q3"),
        "{e}"
    );
    assert!(e.to_string().contains("another model's log"), "{e}");
    // Degrees.
    let degrees: String = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 0 {
                return format!("{l}\n");
            }
            let mut cells: Vec<String> = l.split(',').map(String::from).collect();
            for c in &mut cells[1..4] {
                *c = format!("{:?}", c.parse::<f64>().unwrap().to_degrees());
            }
            cells.join(",") + "\n"
        })
        .collect();
    let fit = identify::from_csv_with(&g, "log.csv", degrees.as_bytes(), &options).unwrap();
    assert!(
        fit.warnings.iter().any(|w| w.contains("look like degrees")),
        "{:?}",
        fit.warnings
    );
    // The torques' sign flipped: the inertias come out negative.
    let negated: String = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 0 {
                return format!("{l}\n");
            }
            let mut cells: Vec<String> = l.split(',').map(String::from).collect();
            for c in &mut cells[4..7] {
                *c = format!("{:?}", -c.parse::<f64>().unwrap());
            }
            cells.join(",") + "\n"
        })
        .collect();
    let fit = identify::from_csv_with(&g, "log.csv", negated.as_bytes(), &options).unwrap();
    assert!(
        fit.warnings
            .iter()
            .any(|w| w.contains("negative mass or inertia")),
        "{:?}",
        fit.warnings
    );
    // Gravity's sign.
    let flipped = Options {
        field: Some(vec![0.0, -9.81]),
        ..Options::default()
    };
    let fit = identify::from_csv_with(&g, "log.csv", text.as_bytes(), &flipped).unwrap();
    assert!(
        fit.warnings
            .iter()
            .any(|w| w.contains("opposite sign") && w.contains("the sign of a")),
        "{:?}\n{fit}",
        fit.warnings
    );
}

/// On flat ground `a1` stays 0, so the wheel-legged robot's parameter that
/// multiplies only `a1` is listed apart as not excited by this data, and the
/// condition number is that of the others (finite), not infinity.
#[test]
fn what_the_data_cannot_excite_is_listed_apart() {
    let rel = "tests/fixtures/wheel_legged.toml";
    let g = load(rel);
    let mut rng = Rng(13);
    let log = prescribed(&g, 6.0, &mut rng);
    let names: Vec<String> = identify::Layout::new(&g).tau.clone();
    let text = csv(&g, &log, &names, &mut rng);
    let options = Options {
        field: Some(GRAVITY.to_vec()),
        ..Options::default()
    };
    let fit = identify::from_csv_with(&g, "log.csv", text.as_bytes(), &options).unwrap();
    assert!(
        fit.condition.is_infinite(),
        "a zero column: {}",
        fit.condition
    );
    assert!(
        fit.condition_excited.is_finite() && fit.condition_excited < 1e6,
        "{}",
        fit.condition_excited
    );
    let apart: Vec<&String> = fit
        .warnings
        .iter()
        .filter(|w| w.starts_with("not excited by this data"))
        .collect();
    assert_eq!(apart.len(), 1, "{:?}", fit.warnings);
    assert!(
        !fit.warnings
            .iter()
            .any(|w| w.contains("vary every entry of a")),
        "{:?}",
        fit.warnings
    );
    let none = fit
        .parameters
        .iter()
        .filter(|p| p.estimate.is_none())
        .count();
    assert!(none >= 1, "{fit}");
}

/// An empty file's help names the columns a log of this model has: for an
/// actuated model, its actuators, not `tau_<q>`.
#[test]
fn the_empty_file_help_names_the_actuators() {
    let g = load("tests/fixtures/acrobot.toml");
    let e = identify::from_csv(&g, "log.csv", b"# nothing yet\n").unwrap_err();
    let text = e.to_string();
    assert!(text.contains("elbow") && !text.contains("tau_q1"), "{text}");
}
