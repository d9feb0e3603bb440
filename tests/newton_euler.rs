//! The derived `M`, `C`, `G` and `H` of the wheeled biped against an independent
//! numeric Newton–Euler evaluation of the same robot on a moving, rotating base, at
//! 100 seeded random states with random positive parameters.

// Row and column indices read best as indices in matrix code.
#![allow(clippy::needless_range_loop)]

#[path = "support/biped.rs"]
mod biped;
#[path = "support/newton_euler.rs"]
mod newton_euler;

use newton_euler::{BaseMotion, Link, SplitMix64, inverse_dynamics};

const TOL: f64 = 1e-12;
const G: f64 = 9.81;

/// Relative agreement, with an absolute floor of 1 for entries near zero.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= TOL * a.abs().max(b.abs()).max(1.0)
}

struct State {
    links: [Link; 3],
    q: [f64; 3],
    qd: [f64; 3],
    qdd: [f64; 3],
    th0: f64,
    th0_dot: f64,
    /// a = (a1, a2, th0_ddot): the axle's acceleration plus gravity, then the base angle's.
    a: [f64; 3],
}

fn random_state(rng: &mut SplitMix64) -> State {
    let mut link = |com_is_length: bool| {
        let length = rng.uniform(0.05, 1.0);
        Link {
            mass: rng.uniform(0.1, 5.0),
            inertia: rng.uniform(0.001, 0.5),
            length,
            com: if com_is_length {
                length
            } else {
                rng.uniform(0.01, 1.0)
            },
        }
    };
    // Link 3's centre of mass sits at l3 from joint 3, as in the appendix.
    let links = [link(false), link(false), link(true)];
    let mut v = |lo, hi| {
        [
            rng.uniform(lo, hi),
            rng.uniform(lo, hi),
            rng.uniform(lo, hi),
        ]
    };
    let (q, qd, qdd, a) = (v(-3.2, 3.2), v(-6.0, 6.0), v(-20.0, 20.0), v(-15.0, 15.0));
    State {
        links,
        q,
        qd,
        qdd,
        th0: rng.uniform(-3.2, 3.2),
        th0_dot: rng.uniform(-6.0, 6.0),
        a,
    }
}

/// Newton–Euler torques with the given accelerations, velocities and inputs.
fn newton_euler(s: &State, qd: [f64; 3], th0_dot: f64, qdd: [f64; 3], a: [f64; 3]) -> Vec<f64> {
    let base = BaseMotion {
        th0: s.th0,
        th0_dot,
        th0_ddot: a[2],
        ax: a[0],
        ay: a[1] - G,
        g: G,
    };
    inverse_dynamics(&s.links, &base, &s.q, &qd, &qdd)
}

fn values<'a>(d: &'a lagrangen::Dynamics, s: &State) -> biped::Values<'a> {
    let mut v = biped::Values::new(d);
    for (k, l) in s.links.iter().enumerate() {
        v.set(&format!("m{}", k + 1), l.mass);
        v.set(&format!("I{}", k + 1), l.inertia);
        v.set(&format!("l{}", k + 1), l.length);
    }
    v.set("x1c", s.links[0].com);
    v.set("x2c", s.links[1].com);
    for k in 0..3 {
        v.set(&format!("th{}", k + 1), s.q[k]);
        v.set(&format!("th{}_dot", k + 1), s.qd[k]);
    }
    v.set("th0", s.th0);
    v.set("th0_dot", s.th0_dot);
    v
}

fn assert_close(what: &str, state: usize, derived: f64, oracle: f64) {
    assert!(
        close(derived, oracle),
        "state {state}: {what}: derived {derived:e}, Newton–Euler {oracle:e}, difference {:e}",
        derived - oracle
    );
}

#[test]
fn mass_matrix_coriolis_and_input_matrix_match_newton_euler() {
    let d = biped::dynamics();
    let coriolis = d.coriolis().unwrap();
    let mut rng = SplitMix64::new(0x5eed_b1ed);
    for n in 0..100 {
        let s = random_state(&mut rng);
        let v = values(&d, &s);
        let zero = [0.0; 3];
        for j in 0..3 {
            let mut e = zero;
            e[j] = 1.0;
            // Column j of M: unit joint acceleration, at rest, no field, base angle still.
            let col = newton_euler(&s, zero, 0.0, e, zero);
            // Column j of G: unit input j, at rest.
            let gcol = newton_euler(&s, zero, 0.0, zero, e);
            for i in 0..3 {
                assert_close(
                    &format!("M[{i}][{j}]"),
                    n,
                    v.eval(&d.mass_matrix().unwrap()[i][j]),
                    col[i],
                );
                assert_close(
                    &format!("G[{i}][{j}]"),
                    n,
                    v.eval(&d.input_matrix[i][j]),
                    gcol[i],
                );
            }
        }
        // C: the state's velocities, no accelerations, no field.
        let c = newton_euler(&s, s.qd, s.th0_dot, zero, zero);
        // w = absolute angular velocities, the model's velocity basis.
        let w1 = s.th0_dot + s.qd[0];
        let w = [w1, w1 + s.qd[1], w1 + s.qd[1] + s.qd[2]];
        for i in 0..3 {
            assert_close(&format!("C[{i}]"), n, v.eval(&coriolis[i]), c[i]);
            let hw2: f64 = (0..3)
                .map(|k| v.eval(&d.centrifugal().unwrap()[i][k]) * w[k] * w[k])
                .sum();
            assert_close(&format!("(H w²)[{i}]"), n, hw2, c[i]);
        }
    }
}

#[test]
fn full_inverse_dynamics_matches_newton_euler() {
    let d = biped::dynamics();
    let (coriolis, tau_poly) = (d.coriolis().unwrap(), d.tau().unwrap());
    let mut rng = SplitMix64::new(42);
    for n in 0..100 {
        let s = random_state(&mut rng);
        let mut v = values(&d, &s);
        for k in 0..3 {
            v.set(&format!("th{}_ddot", k + 1), s.qdd[k]);
        }
        v.set("a1", s.a[0]);
        v.set("a2", s.a[1]);
        v.set("th0_ddot", s.a[2]);
        let tau = newton_euler(&s, s.qd, s.th0_dot, s.qdd, s.a);
        for i in 0..3 {
            // The Euler–Lagrange tau itself, and M q̈ + C + G a assembled from the parts.
            assert_close(&format!("tau[{i}]"), n, v.eval(&tau_poly[i]), tau[i]);
            let assembled = (0..3)
                .map(|j| v.eval(&d.mass_matrix().unwrap()[i][j]) * s.qdd[j])
                .sum::<f64>()
                + v.eval(&coriolis[i])
                + (0..3)
                    .map(|k| v.eval(&d.input_matrix[i][k]) * s.a[k])
                    .sum::<f64>();
            assert_close(&format!("(M q̈ + C + G a)[{i}]"), n, assembled, tau[i]);
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let d = biped::dynamics();
    let mut rng = SplitMix64::new(7);
    for _ in 0..100 {
        let s = random_state(&mut rng);
        let v = values(&d, &s);
        // Symmetry is checked by the derivation itself (it rejects an asymmetric M).
        let m = nalgebra::Matrix3::from_fn(|i, j| v.eval(&d.mass_matrix().unwrap()[i][j]));
        assert!(m.cholesky().is_some(), "M is not positive definite: {m}");
    }
}
