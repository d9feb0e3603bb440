//! Self-tests of the Newton–Euler oracle in `support/newton_euler.rs`.
//!
//! Every expected value here comes from a separate hand derivation (a
//! Lagrangian closed form, a statics moment balance, an energy balance, or a
//! published reference sequence), never from the oracle's own output.
//!
//! Comparisons use the relative measure
//! `|a − b| ≤ tol · max(1, |a|, |b|)`: relative for large values, absolute
//! near zero (where a relative measure would be meaningless).

#[path = "support/newton_euler.rs"]
mod newton_euler;

use nalgebra::DMatrix;
use newton_euler::{BaseMotion, Link, SplitMix64, inverse_dynamics};

const TOL: f64 = 1e-12;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * 1.0_f64.max(a.abs()).max(b.abs())
}

#[track_caller]
fn assert_close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        close(a, b, tol),
        "{what}: {a:e} vs {b:e} (difference {:e}, tolerance {tol:e})",
        (a - b).abs()
    );
}

fn random_link(rng: &mut SplitMix64) -> Link {
    let length = rng.uniform(0.2, 2.0);
    Link {
        mass: rng.uniform(0.1, 5.0),
        inertia: rng.uniform(0.01, 2.0),
        length,
        // Anywhere along the link, and sometimes a little beyond its ends.
        com: rng.uniform(-0.2, 1.2) * length,
    }
}

fn random_base(rng: &mut SplitMix64) -> BaseMotion {
    BaseMotion {
        th0: rng.uniform(-3.2, 3.2),
        th0_dot: rng.uniform(-3.0, 3.0),
        th0_ddot: rng.uniform(-5.0, 5.0),
        ax: rng.uniform(-5.0, 5.0),
        ay: rng.uniform(-5.0, 5.0),
        g: rng.uniform(0.0, 20.0),
    }
}

fn random_vec(rng: &mut SplitMix64, n: usize, lo: f64, hi: f64) -> Vec<f64> {
    (0..n).map(|_| rng.uniform(lo, hi)).collect()
}

/// Reference values of SplitMix64 for seed 1234567 (as in the reference C
/// implementation by Vigna, computed independently here).
#[test]
fn splitmix64_matches_reference_sequence() {
    let mut rng = SplitMix64::new(1_234_567);
    let expected = [
        6_457_827_717_110_365_317_u64,
        3_203_168_211_198_807_973,
        9_817_491_932_198_370_423,
        4_593_380_528_125_082_431,
        16_408_922_859_458_223_821,
    ];
    for want in expected {
        assert_eq!(rng.next_u64(), want);
    }
}

#[test]
fn splitmix64_uniform_stays_in_range_and_spreads() {
    let mut rng = SplitMix64::new(42);
    let (lo, hi) = (-2.5, 7.0);
    let mut min = f64::INFINITY;
    let mut max = f64::NEG_INFINITY;
    let mut sum = 0.0;
    let count = 10_000;
    for _ in 0..count {
        let x = rng.uniform(lo, hi);
        assert!((lo..hi).contains(&x), "{x} outside [{lo}, {hi})");
        min = min.min(x);
        max = max.max(x);
        sum += x;
    }
    assert!(min < lo + 0.01 && max > hi - 0.01, "range [{min}, {max}]");
    let mean = sum / f64::from(count);
    assert!((mean - 2.25).abs() < 0.1, "mean {mean}");
    // The 53-bit method: the unit value is k / 2^53 with k < 2^53, so it is
    // exact, and the bits that were shifted out do not matter.
    let mut a = SplitMix64::new(7);
    let mut b = SplitMix64::new(7);
    let bits = b.next_u64();
    assert_eq!(
        a.uniform(0.0, 1.0),
        (bits >> 11) as f64 / 9_007_199_254_740_992.0
    );
}

/// One link on the moving base.
///
/// Work in the frame translating with p0: it adds the fictitious force
/// −m (ax, ay), so the total field on the centre of mass (x, y) relative to p0
/// has potential V = m (ax·x + (ay + g)·y), with x = −d sin φ, y = d cos φ and
/// φ = th0 + th1. The kinetic energy relative to that frame is
/// T = ½ (I + m d²) φ̇². Lagrange's equation for th1 (∂φ/∂th1 = 1):
///   tau = (I + m d²) φ̈ + ∂V/∂φ
///       = (I + m d²)(th0dd + th1dd) + m d (−ax cos φ − (ay + g) sin φ).
#[test]
fn single_link_matches_pendulum_closed_form() {
    let mut rng = SplitMix64::new(0x5EED_0001);
    for _ in 0..200 {
        let link = random_link(&mut rng);
        let base = random_base(&mut rng);
        let q = rng.uniform(-3.2, 3.2);
        let qd = rng.uniform(-3.0, 3.0);
        let qdd = rng.uniform(-5.0, 5.0);

        let Link {
            mass: m,
            inertia: i,
            com: d,
            ..
        } = link;
        let phi = base.th0 + q;
        let want = (i + m * d * d) * (base.th0_ddot + qdd)
            + m * d * (-base.ax * phi.cos() - (base.ay + base.g) * phi.sin());

        let tau = inverse_dynamics(&[link], &base, &[q], &[qd], &[qdd]);
        assert_eq!(tau.len(), 1);
        assert_close(tau[0], want, TOL, "single link tau");
    }
}

/// Two links on the moving base, by Lagrange in the frame translating with p0.
///
/// Absolute angles φ1 = th0 + th1, φ2 = φ1 + th2, rates ω1, ω2, accelerations
/// α1, α2 (all including th0's). Centres of mass relative to p0:
/// c1 = d1 e1, c2 = l1 e1 + d2 e2, with ė_k = ω_k n_k, n_k = (−cos φk, −sin φk)
/// and n1·n2 = cos(φ1 − φ2) = cos th2. Hence
///   T = ½ J1 ω1² + ½ J2 ω2² + h cos(φ1 − φ2) ω1 ω2,
///   J1 = I1 + m1 d1² + m2 l1², J2 = I2 + m2 d2², h = m2 l1 d2,
///   V = (m1 d1 + m2 l1)(−ax sin φ1 + A cos φ1) + m2 d2 (−ax sin φ2 + A cos φ2),
///   A = ay + g.
/// Generalized forces conjugate to the absolute angles (with
/// sin(φ1 − φ2) = −sin th2):
///   Q1 = J1 α1 + h cos th2 α2 − h sin th2 ω2² + (m1 d1 + m2 l1)(−ax cos φ1 − A sin φ1)
///   Q2 = J2 α2 + h cos th2 α1 + h sin th2 ω1² + m2 d2 (−ax cos φ2 − A sin φ2)
/// and since th1 moves both φ1 and φ2 while th2 moves only φ2:
///   tau1 = Q1 + Q2, tau2 = Q2.
#[test]
fn two_links_match_double_pendulum_closed_form() {
    let mut rng = SplitMix64::new(0x5EED_0002);
    for _ in 0..100 {
        let links = [random_link(&mut rng), random_link(&mut rng)];
        let base = random_base(&mut rng);
        let q = random_vec(&mut rng, 2, -3.2, 3.2);
        let qd = random_vec(&mut rng, 2, -3.0, 3.0);
        let qdd = random_vec(&mut rng, 2, -5.0, 5.0);

        let (m1, i1, l1, d1) = (
            links[0].mass,
            links[0].inertia,
            links[0].length,
            links[0].com,
        );
        let (m2, i2, d2) = (links[1].mass, links[1].inertia, links[1].com);
        let phi1 = base.th0 + q[0];
        let phi2 = phi1 + q[1];
        let w1 = base.th0_dot + qd[0];
        let w2 = w1 + qd[1];
        let a1 = base.th0_ddot + qdd[0];
        let a2 = a1 + qdd[1];
        let (s2, c2) = q[1].sin_cos();
        let ax = base.ax;
        let ay_g = base.ay + base.g;

        let j1 = i1 + m1 * d1 * d1 + m2 * l1 * l1;
        let j2 = i2 + m2 * d2 * d2;
        let h = m2 * l1 * d2;
        let q1 = j1 * a1 + h * c2 * a2 - h * s2 * w2 * w2
            + (m1 * d1 + m2 * l1) * (-ax * phi1.cos() - ay_g * phi1.sin());
        let q2 = j2 * a2
            + h * c2 * a1
            + h * s2 * w1 * w1
            + m2 * d2 * (-ax * phi2.cos() - ay_g * phi2.sin());
        let want = [q1 + q2, q2];

        let tau = inverse_dynamics(&links, &base, &q, &qd, &qdd);
        assert_eq!(tau.len(), 2);
        assert_close(tau[0], want[0], TOL, "two links tau1");
        assert_close(tau[1], want[1], TOL, "two links tau2");
    }
}

fn still_base(th0: f64, g: f64) -> BaseMotion {
    BaseMotion {
        th0,
        th0_dot: 0.0,
        th0_ddot: 0.0,
        ax: 0.0,
        ay: 0.0,
        g,
    }
}

#[test]
fn upright_chain_at_rest_needs_no_torque() {
    let mut rng = SplitMix64::new(0x5EED_0003);
    for n in 1..=4 {
        let links: Vec<Link> = (0..n).map(|_| random_link(&mut rng)).collect();
        let zeros = vec![0.0; n];
        let tau = inverse_dynamics(&links, &still_base(0.0, 9.81), &zeros, &zeros, &zeros);
        assert_eq!(tau.len(), n);
        for (j, t) in tau.iter().enumerate() {
            assert!(t.abs() <= 1e-12, "n = {n}, tau[{j}] = {t:e}");
        }
    }
}

/// Statics by hand. The weight −m g ŷ at horizontal offset x − xp from a pivot
/// has moment (x − xp)(−m g) about it, so a link tilted counter-clockwise
/// (φ > 0, centre of mass to the left: x − xp = −d sin φ < 0) is pulled
/// further counter-clockwise by +m g d sin φ, and holding it takes the
/// clockwise torque −m g d sin φ.
#[test]
fn tilted_link_at_rest_needs_torque_against_the_tilt() {
    let link = Link {
        mass: 2.0,
        inertia: 0.3,
        length: 1.0,
        com: 0.4,
    };
    let g = 9.81;
    let zero = [0.0];
    for tilt in [0.3, -0.3, 2.0, -2.0] {
        let tau = inverse_dynamics(&[link], &still_base(0.0, g), &[tilt], &zero, &zero);
        let want = -2.0 * g * 0.4 * f64::sin(tilt);
        assert_close(tau[0], want, TOL, "tilted link");
        assert_eq!(tau[0] < 0.0, tilt > 0.0, "tilt {tilt}: tau {}", tau[0]);
    }
    // The base angle tilts the link the same way as the joint does.
    let tau = inverse_dynamics(&[link], &still_base(0.3, g), &zero, &zero, &zero);
    assert!(tau[0] < 0.0);
    assert_close(tau[0], -2.0 * g * 0.4 * f64::sin(0.3), TOL, "tilted base");
    // Hanging straight down: no torque either.
    let tau = inverse_dynamics(
        &[link],
        &still_base(0.0, g),
        &[std::f64::consts::PI],
        &zero,
        &zero,
    );
    assert!(tau[0].abs() <= 1e-12, "hanging link: {}", tau[0]);
}

/// Statics of a longer chain: holding torque at joint j balances the moment
/// of the weights of all links outboard of it about joint j:
///   tau_j = g Σ_{k ≥ j} m_k (x_ck − x_pj),
/// with joint and centre-of-mass abscissae from x = −Σ l sin φ directly.
#[test]
fn chain_at_rest_balances_outboard_weights() {
    let mut rng = SplitMix64::new(0x5EED_0004);
    for _ in 0..50 {
        let n = 4;
        let links: Vec<Link> = (0..n).map(|_| random_link(&mut rng)).collect();
        let base = still_base(rng.uniform(-3.2, 3.2), rng.uniform(0.0, 20.0));
        let q = random_vec(&mut rng, n, -3.2, 3.2);

        let mut phi = vec![0.0; n];
        let mut acc = base.th0;
        for k in 0..n {
            acc += q[k];
            phi[k] = acc;
        }
        let joint_x =
            |j: usize| -> f64 { -(0..j).map(|i| links[i].length * phi[i].sin()).sum::<f64>() };
        let com_x = |k: usize| joint_x(k) - links[k].com * phi[k].sin();

        let zeros = vec![0.0; n];
        let tau = inverse_dynamics(&links, &base, &q, &zeros, &zeros);
        for (j, &t) in tau.iter().enumerate() {
            let want: f64 = (j..n)
                .map(|k| base.g * links[k].mass * (com_x(k) - joint_x(j)))
                .sum();
            assert_close(t, want, TOL, &format!("static tau[{j}]"));
        }
    }
}

/// Power balance on a fixed base (th0 constant, ax = ay = 0): the joints'
/// power Σ tau_j q̇_j equals dE/dt with E = Σ ½ m_k |v_k|² + ½ I_k ω_k² + m_k g y_k.
/// Centres of mass from explicit sums: x_k = −Σ_{i<k} l_i sin φi − d_k sin φk,
/// y_k = Σ_{i<k} l_i cos φi + d_k cos φk; differentiating each term
/// (r sin φ)' = r cos φ ω, (r sin φ)'' = r (cos φ α − sin φ ω²),
/// (r cos φ)' = −r sin φ ω, (r cos φ)'' = −r (sin φ α + cos φ ω²), so
///   dE/dt = Σ m_k (ẋ_k ẍ_k + ẏ_k ÿ_k + g ẏ_k) + I_k ω_k α_k.
#[test]
fn three_links_on_fixed_base_conserve_power() {
    let mut rng = SplitMix64::new(0x5EED_0005);
    for _ in 0..100 {
        let n = 3;
        let links: Vec<Link> = (0..n).map(|_| random_link(&mut rng)).collect();
        let base = still_base(rng.uniform(-3.2, 3.2), rng.uniform(0.0, 20.0));
        let q = random_vec(&mut rng, n, -3.2, 3.2);
        let qd = random_vec(&mut rng, n, -3.0, 3.0);
        let qdd = random_vec(&mut rng, n, -5.0, 5.0);

        let (mut phi, mut w, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let (mut p, mut pd, mut pdd) = (base.th0, 0.0, 0.0);
        for k in 0..n {
            p += q[k];
            pd += qd[k];
            pdd += qdd[k];
            (phi[k], w[k], a[k]) = (p, pd, pdd);
        }
        // (ẋ, ẍ, ẏ, ÿ) of the point r e_i on link i.
        let term = |r: f64, i: usize| -> [f64; 4] {
            let (s, c) = phi[i].sin_cos();
            [
                -r * c * w[i],
                -r * (c * a[i] - s * w[i] * w[i]),
                -r * s * w[i],
                -r * (s * a[i] + c * w[i] * w[i]),
            ]
        };
        let mut e_dot = 0.0;
        for k in 0..n {
            let mut v = [0.0; 4];
            let parts = (0..k)
                .map(|i| term(links[i].length, i))
                .chain([term(links[k].com, k)]);
            for t in parts {
                for (vi, ti) in v.iter_mut().zip(t) {
                    *vi += ti;
                }
            }
            let [xd, xdd, yd, ydd] = v;
            e_dot += links[k].mass * (xd * xdd + yd * ydd + base.g * yd)
                + links[k].inertia * w[k] * a[k];
        }

        let tau = inverse_dynamics(&links, &base, &q, &qd, &qdd);
        let power: f64 = tau.iter().zip(&qd).map(|(t, v)| t * v).sum();
        assert_close(power, e_dot, TOL, "power balance");
    }
}

/// Only ay + g is physical (equivalence principle): the engine's tests pick
/// g = 9.81 and ay = a2 − g, so moving acceleration between ay and g must not
/// change tau.
#[test]
fn ay_and_g_enter_only_through_their_sum() {
    let mut rng = SplitMix64::new(0x5EED_0006);
    for _ in 0..50 {
        let n = 3;
        let links: Vec<Link> = (0..n).map(|_| random_link(&mut rng)).collect();
        let base = random_base(&mut rng);
        let q = random_vec(&mut rng, n, -3.2, 3.2);
        let qd = random_vec(&mut rng, n, -3.0, 3.0);
        let qdd = random_vec(&mut rng, n, -5.0, 5.0);
        let shifted = BaseMotion {
            ay: base.ay + base.g - 9.81,
            g: 9.81,
            ..base
        };
        let tau = inverse_dynamics(&links, &base, &q, &qd, &qdd);
        let tau_shifted = inverse_dynamics(&links, &shifted, &q, &qd, &qdd);
        for j in 0..n {
            assert_close(tau[j], tau_shifted[j], 1e-11, &format!("tau[{j}]"));
        }
        // And ax does matter unless it is multiplied by zero moments.
        let pushed = BaseMotion {
            ax: base.ax + 1.0,
            ..base
        };
        let tau_pushed = inverse_dynamics(&links, &pushed, &q, &qd, &qdd);
        assert!((tau_pushed[0] - tau[0]).abs() > 1e-9);
    }
}

/// By the conventions the base angle only adds to every absolute angle, so
/// the motion (th0, th1) and (0, th0 + th1) — with their rates and
/// accelerations moved the same way — need the same torques.
#[test]
fn base_angle_acts_as_a_shift_of_the_first_joint() {
    let mut rng = SplitMix64::new(0x5EED_0007);
    for _ in 0..50 {
        let n = 3;
        let links: Vec<Link> = (0..n).map(|_| random_link(&mut rng)).collect();
        let base = random_base(&mut rng);
        let q = random_vec(&mut rng, n, -3.2, 3.2);
        let qd = random_vec(&mut rng, n, -3.0, 3.0);
        let qdd = random_vec(&mut rng, n, -5.0, 5.0);
        let tau = inverse_dynamics(&links, &base, &q, &qd, &qdd);

        let plain = BaseMotion {
            th0: 0.0,
            th0_dot: 0.0,
            th0_ddot: 0.0,
            ..base
        };
        let mut q2 = q.clone();
        let mut qd2 = qd.clone();
        let mut qdd2 = qdd.clone();
        q2[0] += base.th0;
        qd2[0] += base.th0_dot;
        qdd2[0] += base.th0_ddot;
        let tau2 = inverse_dynamics(&links, &plain, &q2, &qd2, &qdd2);
        for j in 0..n {
            assert_close(tau[j], tau2[j], 1e-11, &format!("tau[{j}]"));
        }
    }
}

/// The mass matrix read off the oracle column by column,
/// M e_i = tau(q, 0, e_i) − tau(q, 0, 0) on a still base without gravity,
/// must be symmetric and positive definite (Newton–Euler does not build in
/// either property; a Lagrangian model has both).
#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let mut rng = SplitMix64::new(0x5EED_0008);
    for _ in 0..30 {
        let n = 4;
        let links: Vec<Link> = (0..n).map(|_| random_link(&mut rng)).collect();
        let base = still_base(rng.uniform(-3.2, 3.2), 0.0);
        let q = random_vec(&mut rng, n, -3.2, 3.2);
        let zeros = vec![0.0; n];
        let rest = inverse_dynamics(&links, &base, &q, &zeros, &zeros);
        let mut m = DMatrix::<f64>::zeros(n, n);
        for i in 0..n {
            let mut unit = zeros.clone();
            unit[i] = 1.0;
            let col = inverse_dynamics(&links, &base, &q, &zeros, &unit);
            for j in 0..n {
                m[(j, i)] = col[j] - rest[j];
            }
        }
        for i in 0..n {
            for j in 0..i {
                assert_close(m[(i, j)], m[(j, i)], TOL, &format!("M[{i},{j}]"));
            }
        }
        // The last diagonal entry is I_N + m_N d_N² by hand.
        let last = links[n - 1];
        assert_close(
            m[(n - 1, n - 1)],
            last.inertia + last.mass * last.com * last.com,
            TOL,
            "M[N,N]",
        );
        assert!(
            m.clone().cholesky().is_some(),
            "M not positive definite: {m}"
        );
    }
}
