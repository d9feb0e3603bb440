//! The wheel-legged robot's balance design, checked as a controls engineer would:
//! the equilibria balance (by the forward dynamics, and by the centre of mass
//! computed here from the parameters), the scheduled gains bring the nonlinear
//! robot back from a 10° pitch at every leg configuration, the fitted gains
//! stabilise the linearisation between the schedule's points, the C header of
//! the fit compiles warning-free and computes the fit, and the model's programs
//! evaluated at run time (what the design uses) are the committed module's code.
//! That `generated/control/` is what the design gives is the freshness test's.

use lagrangen::Generated;
use lagrangen_control::balance::BalanceError;
use lagrangen_control::evaluated::EvaluationError;
use lagrangen_control::wheel_legged::{
    self, Settings, design, equilibrium_at, leg_length, pitch, push_response,
};
use lagrangen_control::{ModelRobot, Robot};
use lagrangen_generated::wheel_legged::PARAMS;
use nalgebra::DVector;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// `model/wheel_legged.toml`, derived.
fn model() -> Generated {
    let path = "model/wheel_legged.toml";
    let bytes = std::fs::read(root().join(path)).unwrap();
    lagrangen::generate(path, &bytes).unwrap_or_else(|e| panic!("{e}"))
}

fn robot() -> ModelRobot {
    wheel_legged::robot(&model()).unwrap()
}

lagrangen_control::robot!(
    /// The committed module, compiled.
    struct Compiled for committed
);
use lagrangen_generated::wheel_legged as committed;

/// The programs the design evaluates give what the compiled module computes, to
/// rounding, at states spread over the robot's range: the design's numbers are
/// those firmware gets from the header.
#[test]
fn the_evaluated_programs_are_the_compiled_module() {
    let evaluated = robot();
    let compiled = Compiled {
        k: committed::coeffs(&PARAMS),
        a: nalgebra::Vector2::new(0.0, 9.81),
    };
    assert_eq!(
        (evaluated.nq(), evaluated.nu()),
        (compiled.nq(), compiled.nu())
    );
    // A fixed pseudo-random sequence in [-1.5, 1.5).
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 3.0 - 1.5
    };
    let close = |a: &[f64], b: &[f64], what: &str| {
        assert_eq!(a.len(), b.len(), "{what}");
        for (x, y) in a.iter().zip(b) {
            assert!(
                (x - y).abs() <= 1e-12 * (1.0 + y.abs()),
                "{what}: {a:?} against {b:?}"
            );
        }
    };
    for _ in 0..20 {
        let q = DVector::from_fn(4, |_, _| next());
        let qd = DVector::from_fn(4, |_, _| 3.0 * next());
        let u = DVector::from_fn(3, |_, _| next());
        close(
            evaluated.forward_dynamics(&q, &qd, &u).as_slice(),
            compiled.forward_dynamics(&q, &qd, &u).as_slice(),
            "forward_dynamics",
        );
        let (a, b) = evaluated.linearize(&q, &qd, &u);
        let (a2, b2) = compiled.linearize(&q, &qd, &u);
        close(a.as_slice(), a2.as_slice(), "A");
        close(b.as_slice(), b2.as_slice(), "Bx");
        close(
            evaluated.actuation(&q).as_slice(),
            compiled.actuation(&q).as_slice(),
            "B",
        );
        close(
            evaluated.field_force(&q).as_slice(),
            compiled.field_force(&q).as_slice(),
            "G a",
        );
    }
}

/// The horizontal position of the whole robot's centre of mass, by hand: the
/// axle at x = −R φ_w, each link's centre of mass along its absolute angle
/// (x = −Σ lᵢ sin φᵢ − d sin φ, angles from the upward vertical).
fn centre_of_mass_x(q: &DVector<f64>) -> f64 {
    let p = PARAMS;
    let axle = -p.R * q[0];
    let (a1, a2, a3) = (q[1], q[1] + q[2], q[1] + q[2] + q[3]);
    let shank = axle - p.x1c * a1.sin();
    let knee = axle - p.l1 * a1.sin();
    let thigh = knee - p.x2c * a2.sin();
    let hip = knee - p.l2 * a2.sin();
    let body = hip - p.l3 * a3.sin();
    (p.mw * axle + p.m1 * shank + p.m2 * thigh + p.m3 * body) / (p.mw + p.m1 + p.m2 + p.m3)
}

#[test]
fn every_equilibrium_balances_with_its_centre_of_mass_over_the_contact_point() {
    let r = robot();
    for &knee in &Settings::default().knees {
        let eq = equilibrium_at(&r, knee).unwrap();
        let qdd = r.forward_dynamics(&eq.q, &DVector::zeros(4), &eq.u);
        assert!(
            qdd.amax() < 1e-9,
            "knee {knee}: at rest under u_eq, q̈ = {qdd:?}"
        );
        // φ_w = 0: the contact point is at x = 0.
        let x = centre_of_mass_x(&eq.q);
        assert!(
            x.abs() < 1e-9,
            "knee {knee}: the centre of mass is at x = {x} m"
        );
        assert!(
            pitch(&eq.q).abs() < 1e-12,
            "knee {knee}: the body is not upright"
        );
    }
}

#[test]
fn the_scheduled_gains_bring_the_nonlinear_robot_back_from_a_10_degree_pitch() {
    let g = model();
    let d = design(&g, Settings::default()).unwrap();
    let r = wheel_legged::robot(&g).unwrap();
    for p in &d.points {
        let tr = push_response(&r, &p.equilibrium, &p.gain, 10.0, 5.0, 1e-3);
        let last = tr.q.len() - 1;
        let error = (&tr.q[last] - &p.equilibrium.q)
            .amax()
            .max(tr.qd[last].amax());
        assert!(
            error < 1e-4,
            "leg length {:.3} m: 5 s after the push the state is {error:e} from the equilibrium",
            p.leg_length
        );
        let worst =
            tr.q.iter()
                .map(|q| pitch(q).to_degrees().abs())
                .fold(0.0, f64::max);
        assert!(
            worst <= 10.0 + 1e-9,
            "leg length {:.3} m: the pitch grew to {worst}°",
            p.leg_length
        );
    }
}

#[test]
fn the_fitted_gains_stabilise_the_robot_between_the_schedule_points() {
    let settings = Settings::default();
    let knees = settings.knees.clone();
    let g = model();
    let d = design(&g, settings).unwrap();
    let r = wheel_legged::robot(&g).unwrap();
    for pair in knees.windows(2) {
        let knee = 0.5 * (pair[0] + pair[1]);
        let eq = equilibrium_at(&r, knee).unwrap();
        let (a, b) = r.linearize(&eq.q, &DVector::zeros(4), &eq.u);
        let k = d.fitted_gain(leg_length(&r, knee).unwrap());
        let worst = (a - b * k)
            .complex_eigenvalues()
            .iter()
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            worst < 0.0,
            "knee {knee}: A − B K_fit has an eigenvalue with real part {worst}"
        );
    }
}

#[test]
fn the_c_header_of_the_fit_compiles_cleanly_and_computes_the_fit() {
    let d = design(&model(), Settings::default()).unwrap();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("lqr_header");
    std::fs::create_dir_all(&dir).unwrap();
    let header = d
        .files()
        .into_iter()
        .find(|(n, _)| *n == "wheel_legged_lqr.h")
        .unwrap()
        .1;
    std::fs::write(dir.join("wheel_legged_lqr.h"), header).unwrap();
    let lengths = [0.1, 0.2, 0.25];
    let mut main = String::from(
        "#include <stdio.h>\n#include \"wheel_legged_lqr.h\"\nint main(void) {\n    double K[24]; float K32[24]; int i;\n",
    );
    for l in lengths {
        main.push_str(&format!(
            "    wheel_legged_lqr_gains({l:?}, K);\n    wheel_legged_lqr_gains_f32({l:?}f, K32);\n    for (i = 0; i < 24; i++) printf(\"%.17g %.9g\\n\", K[i], (double)K32[i]);\n"
        ));
    }
    main.push_str("    return 0;\n}\n");
    std::fs::write(dir.join("main.c"), main).unwrap();
    let exe = dir.join("main");
    let strict = [
        "-std=c99",
        "-Wall",
        "-Wextra",
        "-Wpedantic",
        "-Wshadow",
        "-Wconversion",
        "-Wdouble-promotion",
        "-Werror",
    ];
    let out = match std::process::Command::new("cc")
        .args(strict)
        .arg("-I")
        .arg(&dir)
        .arg(dir.join("main.c"))
        .arg("-o")
        .arg(&exe)
        .output()
    {
        Ok(o) => o,
        Err(e) if std::env::var_os("CI").is_none() => {
            eprintln!("note: cc cannot run ({e}); the gain header is not compiled");
            return;
        }
        Err(e) => panic!("cc: {e} (CI is set, so it must be installed)"),
    };
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = std::process::Command::new(&exe).output().unwrap();
    let numbers: Vec<f64> = String::from_utf8(run.stdout)
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(numbers.len(), 2 * 24 * lengths.len());
    for (n, &l) in lengths.iter().enumerate() {
        let want = d.fitted_gain(l);
        for i in 0..24 {
            let w = want[(i / 8, i % 8)];
            let (got, got32) = (numbers[2 * (24 * n + i)], numbers[2 * (24 * n + i) + 1]);
            // Seven printed digits of each coefficient.
            assert!(
                (got - w).abs() <= 1e-5 * w.abs().max(1.0),
                "L = {l}: K[{i}] = {got}, the fit gives {w}"
            );
            assert!(
                (got32 - w).abs() <= 1e-4 * w.abs().max(1.0),
                "L = {l}: K_f32[{i}] = {got32}, the fit gives {w}"
            );
        }
    }
}

#[test]
fn a_model_without_the_designs_parameters_is_an_error_not_a_panic() {
    // A two-link chain from the catalogue: `l1`, but no `l2` (its last link has no
    // length), no `R` and no actuators.
    let text = lagrangen::planar_chain(2).unwrap();
    let g = lagrangen::generate("model/planar_chain_2.toml", text.as_bytes()).unwrap();
    let r = ModelRobot::new(&g, &[0.0, 9.81]).unwrap_or_else(|e| panic!("it evaluates: {e}"));
    assert!(r.param("l1").is_ok());
    assert_eq!(
        leg_length(&r, 0.5).map(|_| ()),
        Err(BalanceError::Model(EvaluationError::UnknownParameter(
            "l2".into()
        )))
    );
    assert!(
        ModelRobot::new(&g, &[0.0]).is_err(),
        "a field vector of the wrong length"
    );
    // The stage's diagnostic names the model file instead of panicking.
    let e = wheel_legged::outputs(&g).map(|_| ()).unwrap_err();
    assert!(
        e.to_string()
            .contains("model/planar_chain_2.toml: the balance design"),
        "{e}"
    );
    assert_eq!(wheel_legged::STATE.len(), 2 * robot().nq());
}
