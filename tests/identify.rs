//! `lagrangen identify`'s library call on data simulated from the models: random
//! states, the forces from the `inverse_dynamics` (or, through the actuators, the
//! `forward_dynamics`) program at perturbed true parameters, Gaussian noise of
//! known σ. The estimates must recover the true base parameters (from `coeffs` and
//! `base_parameters` at the true parameters) within four stated standard errors,
//! the stated errors must be of the right size, and noise-free data must give `β`
//! to rounding. Then every kind of bad CSV, each with its line, column and name,
//! and garbage that must give an error, never a panic.

use lagrangen::Arg;
use lagrangen::Generated;
use lagrangen::identify::{self, DataErrorKind, Forces, Identification, Layout};
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn load(rel: &str) -> Generated {
    let bytes = std::fs::read(root().join(rel)).unwrap();
    lagrangen::generate(rel, &bytes).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// splitmix64, with uniform and Gaussian draws.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Box–Muller.
    fn gaussian(&mut self) -> f64 {
        let u = 1.0 - self.unit();
        let v = self.unit();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// `β` and `k` at some parameters.
fn beta_at(g: &Generated, params: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let k = g.programs.coeffs.eval(|_, i| params[i]).swap_remove(0);
    let beta = g
        .programs
        .program("base_parameters")
        .unwrap()
        .eval(|_, i| k[i])
        .swap_remove(0);
    (beta, k)
}

/// The model's parameters, each scaled by a factor in [0.75, 1.25], but a
/// loop's lengths (what its pivots and arms read): a loop model's regressor
/// holds at the file's geometry only.
fn perturbed(g: &Generated, rng: &mut Rng) -> Vec<f64> {
    let m = &g.dynamics.model;
    let geometry: Vec<lagrangen::SymId> = m
        .loops
        .iter()
        .flat_map(|l| &l.sides)
        .flat_map(|s| s.pivot.iter().chain(&s.arm))
        .flat_map(|p| p.symbols())
        .collect();
    m.parameters
        .iter()
        .map(|p| {
            let f = rng.uniform(0.75, 1.25);
            if geometry.contains(&p.symbol) {
                p.value
            } else {
                p.value * f
            }
        })
        .collect()
}

/// A simulated log: a time column first (which the reader ignores), then the
/// model's columns; the forces at `params` with Gaussian noise of `sigma` on every
/// force column (on `tau`, or on the actuator inputs `u`).
fn simulate(
    g: &Generated,
    params: &[f64],
    rows: usize,
    sigma: f64,
    forces: Forces,
    rng: &mut Rng,
    hold: Option<usize>,
) -> String {
    let m = &g.dynamics.model;
    let layout = Layout::new(g);
    let (nq, nr, nu) = (layout.nq, layout.nr, g.dynamics.nu());
    let k = g.programs.coeffs.eval(|_, i| params[i]).swap_remove(0);
    let gravity = m.field.map(|[_, a2]| a2);
    let mut out = format!(
        "# simulated from {}, {rows} rows, noise sigma = {sigma}\nt,{}\n",
        m.name,
        layout.header(forces).join(",")
    );
    // A loop model's configurations near its picture's pose, where its loops close.
    let mut pose = vec![0.0; nq];
    for &(s, v) in &m.picture_pose {
        if let Some(i) = m.independent().iter().position(|&q| q == s) {
            pose[i] = v;
        }
    }
    let spread = if m.loops.is_empty() { 3.1 } else { 0.25 };
    for n in 0..rows {
        let mut q: Vec<f64> = (0..nq)
            .map(|i| pose[i] + rng.uniform(-spread, spread))
            .collect();
        let mut qd: Vec<f64> = (0..nq).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let mut qdd: Vec<f64> = (0..nq).map(|_| rng.uniform(-5.0, 5.0)).collect();
        let r: Vec<f64> = (0..nr).map(|_| rng.uniform(-0.5, 0.5)).collect();
        let rd: Vec<f64> = (0..nr).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let a: Vec<f64> = m
            .inputs
            .iter()
            .map(|&x| rng.uniform(-2.0, 2.0) + if Some(x) == gravity { 9.81 } else { 0.0 })
            .collect();
        if let Some(j) = hold {
            (q[j], qd[j], qdd[j]) = (0.3, 0.0, 0.0);
        }
        let u: Vec<f64> = (0..nu).map(|_| rng.uniform(-3.0, 3.0)).collect();
        let run = |name: &str, qdd: &[f64]| {
            g.programs
                .program(name)
                .unwrap()
                .eval(|arg, i| match arg {
                    Arg::Coeff => k[i],
                    Arg::Q => q[i],
                    Arg::Qd => qd[i],
                    Arg::Qdd => qdd[i],
                    Arg::R => r[i],
                    Arg::Rd => rd[i],
                    Arg::A => a[i],
                    Arg::U => u[i],
                    Arg::Param | Arg::Solved => unreachable!(),
                })
                .swap_remove(0)
        };
        let logged: Vec<f64> = match forces {
            Forces::Tau => run("inverse_dynamics", &qdd),
            Forces::Actuators => {
                qdd = run("forward_dynamics", &qdd);
                u.clone()
            }
        };
        let logged: Vec<f64> = logged.iter().map(|x| x + sigma * rng.gaussian()).collect();
        let cells: Vec<String> = std::iter::once(n as f64 * 0.001)
            .chain(q.iter().chain(&qd).chain(&qdd).copied())
            .chain(r.iter().chain(&rd).chain(&a).copied())
            .chain(logged)
            .map(|x| format!("{x:?}"))
            .collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

fn fit(g: &Generated, csv: &str) -> Identification {
    identify::from_csv(g, "sim.csv", csv.as_bytes()).unwrap_or_else(|e| panic!("{e}"))
}

/// Every estimate within four of its standard errors of the truth; returns the
/// largest deviation in standard errors.
fn assert_within_four_errors(what: &str, got: &Identification, truth: &[f64]) -> f64 {
    let mut worst: f64 = 0.0;
    for (p, &t) in got.parameters.iter().zip(truth) {
        let (est, se) = (p.estimate.unwrap(), p.standard_error.unwrap());
        let z = (est - t).abs() / se;
        worst = worst.max(z);
        assert!(
            z <= 4.0,
            "{what}: beta[{}] = {} estimated {est:e} ± {se:e}, the truth is {t:e} ({z:.1} standard errors)",
            p.index,
            p.formula.in_parameters
        );
    }
    worst
}

/// Truth against estimate, for the test's output.
fn comparison(got: &Identification, truth: &[f64]) -> String {
    let mut out = String::from("   b          truth       estimate  deviation / std error\n");
    for (p, &t) in got.parameters.iter().zip(truth) {
        let (e, se) = (p.estimate.unwrap(), p.standard_error.unwrap());
        out.push_str(&format!(
            "{:>4}  {t:>13.6e}  {e:>13.6e}  {:>+6.2}\n",
            p.index,
            (e - t) / se
        ));
    }
    out
}

/// The model file's values are far from the truth in many standard errors, so a
/// fit that returned them would fail.
fn assert_defaults_would_fail(what: &str, got: &Identification, truth: &[f64]) {
    let far = got
        .parameters
        .iter()
        .zip(truth)
        .filter(|(p, t)| (p.model_value - **t).abs() > 10.0 * p.standard_error.unwrap())
        .count();
    assert!(
        2 * far >= got.parameters.len(),
        "{what}: only {far} of {} model values are 10 standard errors from the truth",
        got.parameters.len()
    );
}

#[test]
fn the_biped_header_is_named_after_its_symbols() {
    let g = load("tests/fixtures/wheeled_biped.toml");
    let l = Layout::new(&g);
    assert_eq!(
        l.header(Forces::Tau).join(","),
        "th1,th2,th3,th1_dot,th2_dot,th3_dot,th1_ddot,th2_ddot,th3_ddot,th0,th0_dot,a1,a2,th0_ddot,tau_th1,tau_th2,tau_th3"
    );
    assert!(l.actuators.is_empty());
    let a = load("tests/fixtures/acrobot.toml");
    assert_eq!(
        Layout::new(&a).header(Forces::Actuators).join(","),
        "q1,q2,q1_dot,q2_dot,q1_ddot,q2_ddot,a1,a2,elbow"
    );
}

#[test]
fn the_biped_with_noise_recovers_the_true_base_parameters_within_their_errors() {
    let g = load("tests/fixtures/wheeled_biped.toml");
    let mut rng = Rng(14);
    let params = perturbed(&g, &mut rng);
    let (truth, _) = beta_at(&g, &params);
    let sigma = 0.02;
    let csv = simulate(&g, &params, 2000, sigma, Forces::Tau, &mut rng, None);
    let got = fit(&g, &csv);
    assert_eq!((got.rows, got.equations), (2000, 6000));
    assert_eq!(got.rank, got.parameters.len());
    assert!(got.warnings.is_empty(), "{:?}", got.warnings);
    assert_eq!(got.ignored, ["t"]);
    assert_eq!(got.forces, Forces::Tau);
    let worst = assert_within_four_errors("biped", &got, &truth);
    assert_defaults_would_fail("biped", &got, &truth);
    // The stated errors are the right size: σ is estimated to within 20 %, and each
    // coordinate's residual is the noise.
    let ratio = got.sigma / sigma;
    assert!((0.8..1.2).contains(&ratio), "sigma {:e}", got.sigma);
    for (name, rms) in &got.residual_rms {
        assert!((0.8..1.2).contains(&(rms / sigma)), "{name}: {rms:e}");
    }
    eprintln!(
        "{got}{}worst deviation {worst:.2} standard errors, sigma ratio {ratio:.4}",
        comparison(&got, &truth)
    );
}

#[test]
fn the_acrobot_from_its_actuator_column_recovers_its_base_parameters() {
    let g = load("tests/fixtures/acrobot.toml");
    let mut rng = Rng(3);
    let params = perturbed(&g, &mut rng);
    let (truth, _) = beta_at(&g, &params);
    let sigma = 0.01;
    let csv = simulate(&g, &params, 3000, sigma, Forces::Actuators, &mut rng, None);
    assert!(csv.lines().nth(1).unwrap().ends_with(",a1,a2,elbow"));
    let got = fit(&g, &csv);
    assert_eq!(got.forces, Forces::Actuators);
    assert_eq!(got.force_columns, ["elbow"]);
    let worst = assert_within_four_errors("acrobot", &got, &truth);
    assert_defaults_would_fail("acrobot", &got, &truth);
    // The noise is on u, which only the elbow's equation carries (B = (0, 1)): the
    // shoulder's equations are exact, so the pooled σ is the noise over √2 and the
    // elbow's residual is the noise itself.
    let ratio = got.sigma / (sigma / 2f64.sqrt());
    assert!((0.8..1.2).contains(&ratio), "sigma {:e}", got.sigma);
    let elbow = got.residual_rms[1].1 / sigma;
    assert!((0.8..1.2).contains(&elbow), "{:?}", got.residual_rms);
    assert!(
        got.residual_rms[0].1 < 0.1 * sigma,
        "{:?}",
        got.residual_rms
    );
    // The standard errors use each coordinate's own noise: the elbow's is σ.
    assert!(
        (0.8..1.2).contains(&(got.noise[1].1 / sigma)),
        "{:?}",
        got.noise
    );
    assert!(got.noise[0].1 < 0.1 * sigma, "{:?}", got.noise);
    eprintln!(
        "{got}{}worst deviation {worst:.2} standard errors, sigma ratio {ratio:.4}",
        comparison(&got, &truth)
    );
}

/// Over repeated logs (the same true parameters, fresh states and noise), the
/// deviations of the estimates in their stated standard errors have an RMS near 1:
/// the stated errors are the errors the estimates make. For the acrobot, whose
/// noise is on its one actuator, the textbook `σ² (YᵀY)⁻¹` with one pooled σ gave
/// 1.44 here; with each coordinate's own noise it gives 1.04.
#[test]
fn the_stated_standard_errors_are_the_spread_over_repeated_logs() {
    for (rel, forces, sigma) in [
        ("tests/fixtures/wheeled_biped.toml", Forces::Tau, 0.05),
        ("tests/fixtures/acrobot.toml", Forces::Actuators, 0.02),
    ] {
        let g = load(rel);
        let mut rng = Rng(21);
        let params = perturbed(&g, &mut rng);
        let (truth, _) = beta_at(&g, &params);
        let mut z2 = Vec::new();
        for _ in 0..40 {
            let csv = simulate(&g, &params, 300, sigma, forces, &mut rng, None);
            let got = fit(&g, &csv);
            for (p, &t) in got.parameters.iter().zip(&truth) {
                z2.push(((p.estimate.unwrap() - t) / p.standard_error.unwrap()).powi(2));
            }
        }
        let rms = (z2.iter().sum::<f64>() / z2.len() as f64).sqrt();
        eprintln!(
            "{rel}: RMS deviation {rms:.3} standard errors over {} estimates",
            z2.len()
        );
        assert!(
            (0.8..1.2).contains(&rms),
            "{rel}: RMS deviation {rms} standard errors"
        );
    }
}

#[test]
fn noise_free_data_gives_beta_to_rounding_for_every_model() {
    let mut rels: Vec<String> = std::fs::read_dir(root().join("model"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .map(|n| format!("model/{n}"))
        .collect();
    rels.sort();
    rels.push("tests/fixtures/wheeled_biped.toml".into());
    rels.push("tests/fixtures/acrobot.toml".into());
    let mut rng = Rng(7);
    for rel in rels {
        let g = load(&rel);
        let params = perturbed(&g, &mut rng);
        let (truth, _) = beta_at(&g, &params);
        let nb = truth.len();
        let forces = if g.dynamics.model.actuators.is_empty() {
            Forces::Tau
        } else {
            Forces::Actuators
        };
        let rows = 20 * nb;
        let csv = simulate(&g, &params, rows, 0.0, forces, &mut rng, None);
        let got = fit(&g, &csv);
        assert_eq!(got.rank, nb, "{rel}: rank");
        for (p, &t) in got.parameters.iter().zip(&truth) {
            let est = p.estimate.unwrap();
            assert!(
                (est - t).abs() <= 1e-8 * t.abs(),
                "{rel}: beta[{}] = {est:e}, the truth is {t:e}",
                p.index
            );
        }
        eprintln!(
            "{rel}: {nb} base parameters from {rows} rows, condition {:.2e} scaled ({:.2e} unscaled), sigma {:.1e}",
            got.condition, got.condition_unscaled, got.sigma
        );
    }
}

#[test]
fn a_joint_that_never_moves_leaves_its_parameters_not_excited_and_the_rest_recovered() {
    let g = load("tests/fixtures/wheeled_biped.toml");
    let mut rng = Rng(5);
    let params = perturbed(&g, &mut rng);
    let (truth, _) = beta_at(&g, &params);
    let sigma = 0.02;
    // The hip (th3) held at 0.3 rad.
    let csv = simulate(&g, &params, 1000, sigma, Forces::Tau, &mut rng, Some(2));
    let got = fit(&g, &csv);
    let nb = got.parameters.len();
    assert!(got.rank < nb, "rank {}", got.rank);
    assert!(got.condition > 1e12, "condition {:e}", got.condition);
    let not: Vec<usize> = got
        .parameters
        .iter()
        .filter(|p| p.estimate.is_none())
        .map(|p| p.index)
        .collect();
    assert!(!not.is_empty());
    assert_eq!(got.warnings.len(), 1);
    let w = &got.warnings[0];
    assert!(w.contains("do not excite") && w.contains(&format!("rank {} of {nb}", got.rank)));
    for b in &not {
        assert!(w.contains(&format!("{b} (`")), "{w}");
    }
    assert!(got.to_string().contains("not excited"));
    // What the data do determine is still right.
    for (p, &t) in got.parameters.iter().zip(&truth) {
        if let (Some(est), Some(se)) = (p.estimate, p.standard_error) {
            assert!((est - t).abs() <= 4.0 * se, "beta[{}]", p.index);
        }
    }
    eprintln!("{w}");
}

/// A valid biped log of a few rows, to break.
fn small_log() -> (Generated, String) {
    let g = load("tests/fixtures/wheeled_biped.toml");
    let mut rng = Rng(1);
    let params = g.dynamics.model.parameter_values();
    let csv = simulate(&g, &params, 6, 0.01, Forces::Tau, &mut rng, None);
    (g, csv)
}

fn error_of(g: &Generated, csv: &str) -> (DataErrorKind, String) {
    match identify::from_csv(g, "log.csv", csv.as_bytes()) {
        Ok(_) => panic!("accepted:\n{csv}"),
        Err(e) => (e.kind.clone(), e.to_string()),
    }
}

#[test]
fn a_missing_column_is_named_with_what_the_header_has_and_a_near_name() {
    let (g, csv) = small_log();
    let csv = csv.replacen(",th2_ddot,", ",th2_dd,", 1);
    let (kind, msg) = error_of(&g, &csv);
    assert!(
        matches!(&kind, DataErrorKind::MissingColumns { missing, .. } if missing == &["th2_ddot"]),
        "{kind:?}"
    );
    assert!(
        msg.contains("error: missing column `th2_ddot`, which model `wheeled_biped` needs"),
        "{msg}"
    );
    let at = csv.lines().nth(1).unwrap().find(",th2_dd,").unwrap() + 2;
    assert!(msg.contains(&format!("--> log.csv:2:{at}")), "{msg}");
    assert!(
        msg.contains("did you mean `th2_dd` for `th2_ddot`?"),
        "{msg}"
    );
    assert!(msg.contains("the header has `t`, `th1`"), "{msg}");
}

#[test]
fn missing_forces_say_which_columns_give_them() {
    let g = load("tests/fixtures/acrobot.toml");
    let csv = "q1,q2,q1_dot,q2_dot,q1_ddot,q2_ddot,a1,a2\n";
    let (_, msg) = error_of(&g, csv);
    assert!(
        msg.contains("missing column `elbow`, which model `acrobot` needs"),
        "{msg}"
    );
    assert!(
        msg.contains("generalized forces `tau_q1` and `tau_q2`"),
        "{msg}"
    );
}

#[test]
fn a_cell_that_is_not_a_number_is_named_by_line_column_and_text() {
    let (g, csv) = small_log();
    // Line 4 (after the comment and the header) is the second row; its fourth cell is th3.
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();
    let mut cells: Vec<String> = lines[3].split(',').map(String::from).collect();
    cells[3] = "abc".into();
    let column = cells[..3].iter().map(|c| c.len() + 1).sum::<usize>() + 1;
    lines[3] = cells.join(",");
    let (kind, msg) = error_of(&g, &(lines.join("\n") + "\n"));
    assert_eq!(
        kind,
        DataErrorKind::NotANumber {
            column: "th3".into(),
            text: "abc".into()
        }
    );
    assert!(
        msg.contains("the cell of column `th3` is not a finite number: `abc`"),
        "{msg}"
    );
    assert!(msg.contains(&format!("--> log.csv:4:{column}")), "{msg}");
    for bad in ["nan", "inf", "-inf", "1e999", "", "0x10", "1,5"] {
        let mut cells: Vec<String> = csv
            .lines()
            .nth(3)
            .unwrap()
            .split(',')
            .map(String::from)
            .collect();
        cells[1] = bad.into();
        let mut lines: Vec<String> = csv.lines().map(String::from).collect();
        lines[3] = cells.join(",");
        let (kind, msg) = error_of(&g, &lines.join("\n"));
        assert!(
            matches!(
                kind,
                DataErrorKind::NotANumber { .. } | DataErrorKind::CellCount { .. }
            ),
            "`{bad}`: {msg}"
        );
        assert!(msg.contains("log.csv:4:"), "`{bad}`: {msg}");
    }
}

#[test]
fn a_short_row_gives_its_line_and_the_cell_counts() {
    let (g, csv) = small_log();
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();
    let cut = lines[4].rfind(',').unwrap();
    lines[4].truncate(cut);
    let width = lines[4].chars().count();
    let (kind, msg) = error_of(&g, &lines.join("\n"));
    assert_eq!(
        kind,
        DataErrorKind::CellCount {
            expected: 18,
            found: 17
        }
    );
    assert!(
        msg.contains("this row has 17 cells, the header has 18"),
        "{msg}"
    );
    assert!(
        msg.contains(&format!("--> log.csv:5:{}", width + 1)),
        "{msg}"
    );
    // And a long one points at its first cell too many.
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();
    let at = lines[2].chars().count() + 2;
    lines[2].push_str(",1.0");
    let (_, msg) = error_of(&g, &lines.join("\n"));
    assert!(
        msg.contains("this row has 19 cells, the header has 18"),
        "{msg}"
    );
    assert!(msg.contains(&format!("--> log.csv:3:{at}")), "{msg}");
}

#[test]
fn too_few_rows_say_how_many_are_needed() {
    let (g, csv) = small_log();
    let lines: Vec<&str> = csv.lines().collect();
    // The comment, the header and four rows: 12 equations for 12 base parameters.
    let (kind, msg) = error_of(&g, &lines[..6].join("\n"));
    assert_eq!(
        kind,
        DataErrorKind::TooFewEquations {
            rows: 4,
            equations: 12,
            parameters: 12
        }
    );
    assert!(
        msg.contains("4 data rows give 12 equations (3 per row"),
        "{msg}"
    );
    assert!(msg.contains("at least 5 rows"), "{msg}");
    assert!(msg.contains("--> log.csv:6:1"), "{msg}");
    let (kind, msg) = error_of(&g, &lines[..2].join("\n"));
    assert!(
        matches!(kind, DataErrorKind::TooFewEquations { rows: 0, .. }),
        "{msg}"
    );
    // Five rows are enough.
    assert!(identify::from_csv(&g, "log.csv", lines[..7].join("\n").as_bytes()).is_ok());
}

#[test]
fn a_duplicate_column_is_named_at_its_second_place() {
    let (g, csv) = small_log();
    let csv = csv.replacen("t,th1,", "th1,th1,", 1);
    let (kind, msg) = error_of(&g, &csv);
    assert_eq!(
        kind,
        DataErrorKind::DuplicateColumn {
            name: "th1".into(),
            first: 1
        }
    );
    assert!(
        msg.contains("column `th1` appears twice in the header (cells 1 and 2)"),
        "{msg}"
    );
    assert!(msg.contains("--> log.csv:2:5"), "{msg}");
}

#[test]
fn an_empty_file_or_one_of_comments_has_no_header() {
    let (g, _) = small_log();
    for (text, phrase) in [
        ("", "log.csv: the data file is empty"),
        ("\n  \n", "log.csv: the data file is empty"),
        ("# only a comment\n\n", "no header row"),
    ] {
        let (kind, msg) = error_of(&g, text);
        assert_eq!(kind, DataErrorKind::Empty);
        assert!(msg.contains(phrase), "{msg}");
        assert!(
            msg.contains(
                "help: the first line that is not a comment names the columns: th1,th2,th3,"
            ),
            "{msg}"
        );
    }
    let e = identify::from_csv(&g, "log.csv", b"th1\xff\n").unwrap_err();
    assert_eq!(e.kind, DataErrorKind::Encoding);
    assert!(e.to_string().contains("log.csv:1:4"), "{e}");
}

#[test]
fn the_format_takes_any_column_order_spaces_crlf_quotes_and_a_byte_order_mark() {
    let (g, csv) = small_log();
    let plain = fit(&g, &csv);
    // Reverse the columns, add spaces, quote the names, end lines with \r\n.
    let lines: Vec<String> = csv
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if l.starts_with('#') {
                return l.to_string();
            }
            let mut cells: Vec<String> = l
                .split(',')
                .map(|c| {
                    if i == 1 {
                        format!(" \"{c}\" ")
                    } else {
                        format!(" {c} ")
                    }
                })
                .collect();
            cells.reverse();
            cells.join(",")
        })
        .collect();
    let messy = format!("\u{feff}{}\r\n\r\n# the end\r\n", lines.join("\r\n"));
    let got = fit(&g, &messy);
    for (a, b) in plain.parameters.iter().zip(&got.parameters) {
        assert_eq!(a.estimate, b.estimate);
    }
    assert_eq!(got.ignored, ["t"]);
}

/// Garbage and mutations of a valid log: an error or a fit, never a panic.
#[test]
fn garbage_never_panics() {
    let (g, csv) = small_log();
    let mut rng = Rng(99);
    let alphabet: &[u8] = b"0123456789.,-+eE\n\r# \"abcnaifx_\xff\xc3";
    for n in 0..400 {
        let bytes: Vec<u8> = if n % 2 == 0 {
            (0..rng.uniform(0.0, 300.0) as usize)
                .map(|_| alphabet[(rng.next() % alphabet.len() as u64) as usize])
                .collect()
        } else {
            let mut b = csv.clone().into_bytes();
            for _ in 0..1 + n % 7 {
                let at = (rng.next() % b.len() as u64) as usize;
                match rng.next() % 3 {
                    0 => b[at] = alphabet[(rng.next() % alphabet.len() as u64) as usize],
                    1 => {
                        b.remove(at);
                    }
                    _ => b.insert(at, alphabet[(rng.next() % alphabet.len() as u64) as usize]),
                }
            }
            b
        };
        let _ = identify::from_csv(&g, "fuzz.csv", &bytes).map(|f| f.to_string());
    }
    // Huge but finite values overflow the regressor: an error at the row.
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();
    let mut cells: Vec<String> = lines[3].split(',').map(String::from).collect();
    cells[4] = "1e200".into(); // th1_dot
    lines[3] = cells.join(",");
    let (kind, msg) = error_of(&g, &lines.join("\n"));
    assert_eq!(kind, DataErrorKind::Overflow, "{msg}");
    assert!(msg.contains("log.csv:4:1"), "{msg}");
}
