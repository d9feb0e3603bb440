//! The forward dynamics of the committed Rust modules, as a simulation uses them:
//!
//! 1. energy: the unactuated wheel-legged robot and the acrobot, integrated for
//!    10 s by a fixed-step RK4 at 1 ms from random states, keep their total energy
//!    (computed here from the model file's bodies by the oracle of
//!    `support/oracle.rs`, none of lagrangen) to 1e-8 of its scale. The states
//!    are random about the hanging equilibrium, where the robots swing: from
//!    upright they fall through the floor (there is no contact in the model), the
//!    light wheel spins up past 100 rad/s, and RK4's truncation error at 1 ms is
//!    then 1e-3, shrinking 16-fold per halving of the step as a fourth-order
//!    method's must — a property of the integrator, not of the dynamics;
//! 2. the acrobot against its textbook closed form (Spong; Tedrake,
//!    *Underactuated Robotics*, ch. 3) at random parameters and states;
//! 3. the wheel-legged robot's joint rows against the prescribed-base biped's
//!    `inverse_dynamics` when the base moves the same way, at random parameters.
//!
//! The modules are the proc-macro's, of the frozen fixtures in `tests/fixtures/`
//! (how fast a robot swings depends on its values, and RK4's error with it); the
//! committed modules are the macro's bit for bit (`tests/macro_expansion.rs`).

#[path = "support/newton_euler.rs"]
mod newton_euler;
#[path = "support/oracle.rs"]
mod oracle;

lagrangen_macros::model!("tests/fixtures/acrobot.toml");
lagrangen_macros::model!("tests/fixtures/wheel_legged.toml");
lagrangen_macros::model!("tests/fixtures/wheeled_biped.toml");

use nalgebra::{SVector, Vector1, Vector2, Vector3, Vector4};
use newton_euler::SplitMix64;
use oracle::{Oracle, State};
use wheel_legged as wl;
use wheeled_biped as biped;

fn model_text(name: &str) -> String {
    let path = format!("{}/tests/fixtures/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// One classical RK4 step of `ẋ = (q̇, f(q, q̇))`.
fn rk4<const N: usize>(
    f: &impl Fn(&SVector<f64, N>, &SVector<f64, N>) -> SVector<f64, N>,
    q: &mut SVector<f64, N>,
    qd: &mut SVector<f64, N>,
    h: f64,
) {
    let (k1q, k1v) = (*qd, f(q, qd));
    let (q2, v2) = (*q + k1q * (h / 2.0), *qd + k1v * (h / 2.0));
    let (k2q, k2v) = (v2, f(&q2, &v2));
    let (q3, v3) = (*q + k2q * (h / 2.0), *qd + k2v * (h / 2.0));
    let (k3q, k3v) = (v3, f(&q3, &v3));
    let (q4, v4) = (*q + k3q * h, *qd + k3v * h);
    let (k4q, k4v) = (v4, f(&q4, &v4));
    *q += (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (h / 6.0);
    *qd += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
}

/// Integrates for 10 s at 1 ms and returns the largest change of `T + V` over
/// the run, relative to the energy's scale (`T + |V|` at the start, at least 1e-3).
fn energy_drift<const N: usize>(
    oracle: &Oracle,
    na: usize,
    f: impl Fn(&SVector<f64, N>, &SVector<f64, N>) -> SVector<f64, N>,
    mut q: SVector<f64, N>,
    mut qd: SVector<f64, N>,
    a: &[f64],
) -> f64 {
    let energy = |q: &SVector<f64, N>, qd: &SVector<f64, N>| {
        let s = State {
            params: oracle.values(),
            q: q.iter().copied().collect(),
            qd: qd.iter().copied().collect(),
            qdd: vec![0.0; N],
            r: Vec::new(),
            rd: Vec::new(),
            a: a[..na].to_vec(),
        };
        oracle.energy(&s)
    };
    let (t0, v0) = energy(&q, &qd);
    let scale = (t0 + v0.abs()).max(1e-3);
    let mut worst: f64 = 0.0;
    for step in 1..=10_000 {
        rk4(&f, &mut q, &mut qd, 1e-3);
        if step % 10 == 0 {
            let (t, v) = energy(&q, &qd);
            worst = worst.max(((t + v) - (t0 + v0)).abs() / scale);
        }
    }
    worst
}

#[test]
fn the_unactuated_acrobot_keeps_its_energy() {
    let oracle = Oracle::new(&model_text("acrobot"));
    let k = acrobot::coeffs(&acrobot::PARAMS);
    let a = Vector2::new(0.0, 9.81);
    let (u, none) = (
        SVector::<f64, { acrobot::NU }>::zeros(),
        SVector::<f64, 0>::zeros(),
    );
    let f = |q: &Vector2<f64>, qd: &Vector2<f64>| {
        acrobot::forward_dynamics(&k, q, qd, &u, &none, &none, &a)
    };
    let mut rng = SplitMix64::new(13);
    for run in 0..3 {
        // About hanging straight down (q1 = π), within a radian.
        let q = Vector2::new(
            std::f64::consts::PI + rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        );
        let qd = Vector2::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        let drift = energy_drift(&oracle, 2, f, q, qd, &[0.0, 9.81]);
        assert!(
            drift < 1e-8,
            "acrobot run {run} from q = {q:?}, q̇ = {qd:?}: energy drifts by {drift:e}"
        );
    }
}

#[test]
fn the_unactuated_wheel_legged_robot_keeps_its_energy() {
    let oracle = Oracle::new(&model_text("wheel_legged"));
    let k = wl::coeffs(&wl::PARAMS);
    let a = Vector2::new(0.0, 9.81);
    let (u, none) = (
        SVector::<f64, { wl::NU }>::zeros(),
        SVector::<f64, 0>::zeros(),
    );
    let f =
        |q: &Vector4<f64>, qd: &Vector4<f64>| wl::forward_dynamics(&k, q, qd, &u, &none, &none, &a);
    let mut rng = SplitMix64::new(14);
    for run in 0..3 {
        // The legs and body hanging below the axle (th1 = π), within 0.3 rad: the
        // light shank and thigh whip round at 40 rad/s from half a radian.
        let mut q = Vector4::from_fn(|_, _| rng.uniform(-0.3, 0.3));
        q[1] += std::f64::consts::PI;
        let qd = Vector4::from_fn(|_, _| rng.uniform(-0.5, 0.5));
        let drift = energy_drift(&oracle, 2, f, q, qd, &[0.0, 9.81]);
        assert!(
            drift < 1e-8,
            "wheel-legged run {run} from q = {q:?}, q̇ = {qd:?}: energy drifts by {drift:e}"
        );
    }
}

/// `|a − b| ≤ tol · max(1, |a|, |b|)`.
fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0)
}

/// The textbook acrobot (angles from the downward vertical, inertias about the
/// pivots): `M(θ) θ̈ + C(θ, θ̇) θ̇ − τ_g(θ) = B u`, returned as the generalized force
/// `M θ̈ + C θ̇ − τ_g`.
fn textbook_acrobot(
    p: &acrobot::Params<f64>,
    g: f64,
    th: [f64; 2],
    thd: [f64; 2],
    thdd: [f64; 2],
) -> [f64; 2] {
    // Inertias about the pivots, from the model's about the centres of mass.
    let i1 = p.I1 + p.m1 * p.lc1 * p.lc1;
    let i2 = p.I2 + p.m2 * p.lc2 * p.lc2;
    let (c2, s1, s2, s12) = (th[1].cos(), th[0].sin(), th[1].sin(), (th[0] + th[1]).sin());
    let m11 = i1 + i2 + p.m2 * p.l1 * p.l1 + 2.0 * p.m2 * p.l1 * p.lc2 * c2;
    let m12 = i2 + p.m2 * p.l1 * p.lc2 * c2;
    let m22 = i2;
    let h = p.m2 * p.l1 * p.lc2 * s2;
    let c = [
        -2.0 * h * thd[1] * thd[0] - h * thd[1] * thd[1],
        h * thd[0] * thd[0],
    ];
    let tau_g = [
        -p.m1 * g * p.lc1 * s1 - p.m2 * g * (p.l1 * s1 + p.lc2 * s12),
        -p.m2 * g * p.lc2 * s12,
    ];
    [
        m11 * thdd[0] + m12 * thdd[1] + c[0] - tau_g[0],
        m12 * thdd[0] + m22 * thdd[1] + c[1] - tau_g[1],
    ]
}

#[test]
fn the_acrobot_is_the_textbook_acrobot() {
    let mut rng = SplitMix64::new(15);
    let none = SVector::<f64, 0>::zeros();
    for n in 0..200 {
        let mut r = |lo: f64, hi: f64| rng.uniform(lo, hi);
        let p = acrobot::Params {
            m1: r(0.5, 2.0),
            m2: r(0.5, 2.0),
            l1: r(0.5, 2.0),
            lc1: r(0.2, 1.0),
            lc2: r(0.2, 1.0),
            I1: r(0.01, 0.5),
            I2: r(0.01, 0.5),
        };
        let g = r(5.0, 15.0);
        let (q, qd, qdd) = (
            [r(-3.0, 3.0), r(-3.0, 3.0)],
            [r(-2.0, 2.0), r(-2.0, 2.0)],
            [r(-5.0, 5.0), r(-5.0, 5.0)],
        );
        let k = acrobot::coeffs(&p);
        let ours = acrobot::inverse_dynamics(
            &k,
            &Vector2::from(q),
            &Vector2::from(qd),
            &Vector2::from(qdd),
            &none,
            &none,
            &Vector2::new(0.0, g),
        );
        // The textbook's θ1 is ours plus π (from the downward vertical); θ2 is ours.
        let want = textbook_acrobot(&p, g, [q[0] + std::f64::consts::PI, q[1]], qd, qdd);
        for i in 0..2 {
            assert!(
                close(ours[i], want[i], 1e-12),
                "case {n}: tau[{i}] = {:e}, the textbook gives {:e}",
                ours[i],
                want[i]
            );
        }
        // Only the elbow is driven: B = (0, 1).
        let b = acrobot::actuation(&k, &Vector2::from(q), &none);
        assert_eq!((b[(0, 0)], b[(1, 0)]), (0.0, 1.0));
    }
}

#[test]
fn the_wheel_legged_joint_rows_are_the_biped_on_a_moving_base() {
    let mut rng = SplitMix64::new(16);
    let none = SVector::<f64, 0>::zeros();
    for n in 0..200 {
        let mut r = |lo: f64, hi: f64| rng.uniform(lo, hi);
        let p = wl::Params {
            m1: r(0.1, 1.0),
            m2: r(0.1, 1.0),
            m3: r(1.0, 5.0),
            I1: r(1e-3, 1e-2),
            I2: r(1e-3, 1e-2),
            I3: r(1e-2, 5e-2),
            l1: r(0.1, 0.3),
            l2: r(0.1, 0.3),
            l3: r(0.05, 0.2),
            x1c: r(0.02, 0.1),
            x2c: r(0.02, 0.1),
            mw: r(0.1, 1.0),
            Iw: r(1e-4, 1e-3),
            R: r(0.03, 0.1),
        };
        let pb = biped::Params {
            m1: p.m1,
            m2: p.m2,
            m3: p.m3,
            I1: p.I1,
            I2: p.I2,
            I3: p.I3,
            l1: p.l1,
            l2: p.l2,
            l3: p.l3,
            x1c: p.x1c,
            x2c: p.x2c,
        };
        let q = Vector4::new(r(-3.0, 3.0), r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0));
        let qd = Vector4::new(r(-5.0, 5.0), r(-2.0, 2.0), r(-2.0, 2.0), r(-2.0, 2.0));
        let qdd = Vector4::new(r(-9.0, 9.0), r(-5.0, 5.0), r(-5.0, 5.0), r(-5.0, 5.0));
        let a = Vector2::new(r(-2.0, 2.0), 9.81 + r(-2.0, 2.0));
        let tau = wl::inverse_dynamics(&wl::coeffs(&p), &q, &qd, &qdd, &none, &none, &a);
        // The axle at (−R φ_w, R) accelerates by −R φ̈_w along x: the biped's a1.
        // Its base angle is 0 (the wheel-legged shank angle is absolute).
        let joints = |v: &Vector4<f64>| Vector3::new(v[1], v[2], v[3]);
        let want = biped::inverse_dynamics(
            &biped::coeffs(&pb),
            &joints(&q),
            &joints(&qd),
            &joints(&qdd),
            &Vector1::new(0.0),
            &Vector1::new(0.0),
            &Vector3::new(a[0] - p.R * qdd[0], a[1], 0.0),
        );
        for i in 0..3 {
            assert!(
                close(tau[i + 1], want[i], 1e-12),
                "case {n}: the wheel-legged row of th{} is {:e}, the biped's {:e}",
                i + 1,
                tau[i + 1],
                want[i]
            );
        }
    }
}
