//! Self-tests of the closed-loop oracle (`support/closure_oracle.rs`) and of the
//! firmware's five-bar formulas (`support/five_bar.rs`), and checks of the two
//! five-bar fixtures, each against an independent route:
//!
//! 1. a parallelogram four-bar, whose closure (the coupler stays parallel to the
//!    ground, the rocker turns with the crank) and reduced dynamics (one constant
//!    inertia, gravity of a single pendulum) are known in closed form;
//! 2. the five-bar leg's closure against hand-written loop equations, its other
//!    assembly mode as the mirror image of the first across the knees' line, and
//!    against the firmware's closed form;
//! 3. `S`, the points' Jacobians and bias, and the legs' Jacobians against finite
//!    differences of the closure;
//! 4. the reduced `tau` against Lagrange's equations of the reduced energy;
//! 5. energy under RK4 for both fixtures, unactuated.

#[path = "support/closure_oracle.rs"]
mod closure_oracle;
#[path = "support/five_bar.rs"]
mod five_bar;
#[path = "support/newton_euler.rs"]
mod newton_euler;

use closure_oracle::{ClosureOracle, State, wrap};
use newton_euler::SplitMix64;
use std::cell::RefCell;
use std::f64::consts::PI;

fn fixture(name: &str) -> String {
    let path = format!("{}/tests/fixtures/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn state(o: &ClosureOracle, q: &[f64], qd: &[f64], qdd: &[f64], a: &[f64]) -> State {
    State {
        params: o.values(),
        q: q.to_vec(),
        qd: qd.to_vec(),
        qdd: qdd.to_vec(),
        r: Vec::new(),
        rd: Vec::new(),
        a: a.to_vec(),
    }
}

/// `|a − b| ≤ tol · max(1, |a|, |b|)`.
fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0)
}

fn assert_all_close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len(), "{what}: lengths");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            close(*g, *w, tol),
            "{what}[{i}]: {g} against {w}\n got {got:?}\nwant {want:?}"
        );
    }
}

/// The direction `(−sin θ, cos θ)` of an angle from the upward vertical.
fn dir(th: f64) -> [f64; 2] {
    [-th.sin(), th.cos()]
}

// --- 1. The parallelogram ---------------------------------------------------

/// Crank (`th1`) at the origin and rocker (`th3`) at `(d, 0)`, both `l` long; the
/// coupler (`th2`), `d` long, from the crank's end to the rocker's. Every angle
/// is absolute. Optionally on a base turned by the prescribed `th0`.
fn parallelogram(turning_base: bool) -> String {
    // The crank's absolute angle, and the rocker's pivot (on the turned ground link).
    let (prescribed, crank, pivot) = if turning_base {
        (
            "prescribed = [\"th0\"]\n",
            "th0 + th1",
            ["d*cos(th0)", "d*sin(th0)"],
        )
    } else {
        ("", "th1", ["d", "0"])
    };
    format!(
        r#"
name = "parallelogram"
[coordinates]
generalized = ["th1"]
dependent = ["th2", "th3"]
{prescribed}
[parameters]
l  = {{ value = 0.3 }}
d  = {{ value = 0.5 }}
m1 = {{ value = 0.7 }}
m2 = {{ value = 1.1 }}
m3 = {{ value = 0.4 }}
I1 = {{ value = 0.011 }}
I2 = {{ value = 0.023 }}
I3 = {{ value = 0.005 }}
c1 = {{ value = 0.12 }}
c2 = {{ value = 0.2 }}
c3 = {{ value = 0.17 }}
[field]
components = ["a1", "a2"]
[dynamics]
inputs = ["a1", "a2"]
[[body]]
name = "crank"
mass = "m1"
inertia = "I1"
angle = "{crank}"
position = ["-c1*sin({crank})", "c1*cos({crank})"]
[[body]]
name = "coupler"
mass = "m2"
inertia = "I2"
angle = "th2"
position = ["-l*sin({crank}) - c2*sin(th2)", "l*cos({crank}) + c2*cos(th2)"]
[[body]]
name = "rocker"
mass = "m3"
inertia = "I3"
angle = "th3"
position = ["{px} - c3*sin(th3)", "{py} + c3*cos(th3)"]
[[loop]]
name = "coupler_end"
a = {{ body = "coupler", offset = ["0", "d - c2"] }}
b = {{ body = "rocker", offset = ["0", "l - c3"] }}
near = {{ th2 = -1.4, th3 = 0.3 }}
[picture]
pose = {{ th1 = 0.2 }}
"#,
        px = pivot[0],
        py = pivot[1],
    )
}

#[test]
fn the_parallelogram_keeps_its_coupler_level_and_its_rocker_with_the_crank() {
    let o = ClosureOracle::new(&parallelogram(false));
    let p = o.values();
    let mut rng = SplitMix64::new(1);
    for _ in 0..20 {
        // Away from th1 = ±π/2, where the parallelogram and the crossed branch meet.
        let th1 = rng.uniform(-1.2, 1.2);
        let dep = o.closure(&p, &[th1], &[]);
        assert_all_close("closure", &dep, &[-PI / 2.0, th1], 1e-12);
        // th2 is constant and th3 = th1: S = (1, 0, 1).
        assert_all_close("S", &o.s_matrix(&p, &[th1], &[]), &[1.0, 0.0, 1.0], 1e-10);
    }
}

#[test]
fn the_parallelogram_on_a_turning_base_turns_with_it() {
    let o = ClosureOracle::new(&parallelogram(true));
    let p = o.values();
    let mut rng = SplitMix64::new(2);
    for _ in 0..20 {
        let (th1, th0) = (rng.uniform(-1.0, 1.0), rng.uniform(-0.6, 0.6));
        let dep = o.closure(&p, &[th1], &[th0]);
        // The coupler along the ground link (th0 − π/2), the rocker with the crank.
        assert_all_close("closure", &dep, &[wrap(th0 - PI / 2.0), th0 + th1], 1e-12);
        // Rows th1, th2, th3; columns th1, th0.
        let s = o.s_matrix(&p, &[th1], &[th0]);
        assert_all_close("S", &s, &[1.0, 0.0, 0.0, 1.0, 1.0, 1.0], 1e-10);
    }
}

/// The coupler translates with the crank's end, so `T = ½ M th1_dot²` with the
/// constant `M = I1 + m1 c1² + m2 l² + I3 + m3 c3²`, and `V = −K (a1 sin th1 −
/// a2 cos th1) + const` with `K = m1 c1 + m2 l + m3 c3`: `tau = M th1_ddot −
/// K (a1 cos th1 + a2 sin th1)`, no velocity term.
#[test]
fn the_parallelogram_has_the_dynamics_of_one_pendulum() {
    let o = ClosureOracle::new(&parallelogram(false));
    let v = |n: &str| o.value(n);
    let m = v("I1")
        + v("m1") * v("c1").powi(2)
        + v("m2") * v("l").powi(2)
        + v("I3")
        + v("m3") * v("c3").powi(2);
    let k = v("m1") * v("c1") + v("m2") * v("l") + v("m3") * v("c3");
    let mut rng = SplitMix64::new(3);
    for _ in 0..20 {
        let th1 = rng.uniform(-1.2, 1.2);
        let (qd, qdd) = (rng.uniform(-3.0, 3.0), rng.uniform(-5.0, 5.0));
        let a = [rng.uniform(-3.0, 3.0), rng.uniform(5.0, 15.0)];
        let s = state(&o, &[th1], &[qd], &[qdd], &a);
        let want = m * qdd - k * (a[0] * th1.cos() + a[1] * th1.sin());
        assert_all_close("tau", &o.tau(&s), &[want], 1e-11);
        assert_all_close("M", &o.mass_matrix(&s), &[m], 1e-11);
        let (t, _) = o.energy(&s);
        assert!(close(t, 0.5 * m * qd * qd, 1e-11), "T = {t}");
    }
}

#[test]
fn the_parallelogram_s_other_mode_is_the_crossed_one() {
    let o = ClosureOracle::new(&parallelogram(false));
    let p = o.values();
    let (l, d) = (o.value("l"), o.value("d"));
    // At the picture pose (th1 = 0.2) the crossed mode's coupler end is the
    // parallelogram's mirrored across the line from the crank's end to the
    // rocker's pivot; start Newton a little off its angles.
    let crank_end = dir(0.2).map(|x| l * x);
    let level = [crank_end[0] + d, crank_end[1]];
    let crossed = mirror(level, crank_end, [d, 0.0]);
    let near = [
        angle_of(crank_end, crossed) + 0.1,
        angle_of([d, 0.0], crossed) - 0.1,
    ];
    let mut rng = SplitMix64::new(4);
    for _ in 0..10 {
        let th1 = rng.uniform(-1.2, 1.2);
        let dep = o.closure_near(&p, &[th1], &[], &near);
        let end = dir(th1).map(|x| l * x);
        let coupler = [end[0] + d * dir(dep[0])[0], end[1] + d * dir(dep[0])[1]];
        let rocker = [d + l * dir(dep[1])[0], l * dir(dep[1])[1]];
        assert_all_close("the crossed loop closes", &coupler, &rocker, 1e-12);
        let want = mirror([end[0] + d, end[1]], end, [d, 0.0]);
        assert_all_close(
            "the crossed mode is the mirror image",
            &coupler,
            &want,
            1e-12,
        );
        assert!(
            (dep[1] - th1).abs() > 0.1,
            "th3 = {} is th1 = {th1}",
            dep[1]
        );
    }
}

/// `p` mirrored across the line through `a` and `b`.
fn mirror(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    let d = [b[0] - a[0], b[1] - a[1]];
    let t = ((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / (d[0] * d[0] + d[1] * d[1]);
    let foot = [a[0] + t * d[0], a[1] + t * d[1]];
    [2.0 * foot[0] - p[0], 2.0 * foot[1] - p[1]]
}

/// The angle from the upward vertical of the direction from `a` to `b`.
fn angle_of(a: [f64; 2], b: [f64; 2]) -> f64 {
    (-(b[0] - a[0])).atan2(b[1] - a[1])
}

#[test]
#[should_panic(expected = "Newton did not converge")]
fn a_loop_that_cannot_close_panics() {
    let o = ClosureOracle::new(&fixture("five_bar_leg"));
    let mut p = o.values();
    // Shanks of 10 cm cannot span the knees' 39 cm at the picture pose.
    for name in ["l2", "l3"] {
        let i = o
            .tree
            .parameters
            .iter()
            .position(|(n, _)| n == name)
            .unwrap();
        p[i] = 0.1;
    }
    o.closure(&p, &[1.8, -1.8], &[]);
}

// --- 2. The five-bar leg ----------------------------------------------------

/// The five-bar's joints from the fixture's lengths, by hand: the knees from the
/// motors' angles, then each shank's end from its angle.
struct Leg {
    l: [f64; 5],
}

impl Leg {
    fn new(o: &ClosureOracle) -> Leg {
        Leg {
            l: ["l1", "l2", "l3", "l4", "l5"].map(|n| o.value(n)),
        }
    }
    fn knees(&self, phi1: f64, phi4: f64) -> ([f64; 2], [f64; 2]) {
        let [l1, _, _, l4, l5] = self.l;
        (
            [-l5 / 2.0 + l1 * dir(phi1)[0], l1 * dir(phi1)[1]],
            [l5 / 2.0 + l4 * dir(phi4)[0], l4 * dir(phi4)[1]],
        )
    }
    /// The rear and the front shank's ends.
    fn ends(&self, q: &[f64], dep: &[f64]) -> ([f64; 2], [f64; 2]) {
        let (b, d) = self.knees(q[0], q[1]);
        let (l2, l3) = (self.l[1], self.l[2]);
        (
            [b[0] + l2 * dir(dep[0])[0], b[1] + l2 * dir(dep[0])[1]],
            [d[0] + l3 * dir(dep[1])[0], d[1] + l3 * dir(dep[1])[1]],
        )
    }
}

#[test]
fn the_five_bar_leg_closes_at_random_motor_angles_in_both_modes() {
    let o = ClosureOracle::new(&fixture("five_bar_leg"));
    let (p, leg) = (o.values(), Leg::new(&o));
    // The other mode at the picture pose: the axle mirrored across the knees' line.
    let q0 = o.picture_q.clone();
    let (rear, _) = leg.ends(&q0, &o.closure(&p, &q0, &[]));
    let (b0, d0) = leg.knees(q0[0], q0[1]);
    let up = mirror(rear, b0, d0);
    let near_up = [angle_of(b0, up) - 0.05, angle_of(d0, up) + 0.05];
    let mut rng = SplitMix64::new(5);
    for _ in 0..30 {
        let q = [1.8 + rng.uniform(-0.5, 0.5), -1.8 + rng.uniform(-0.5, 0.5)];
        let down = o.closure(&p, &q, &[]);
        let (r1, f1) = leg.ends(&q, &down);
        assert_all_close("the loop closes", &r1, &f1, 1e-12);
        let other = o.closure_near(&p, &q, &[], &near_up);
        let (r2, f2) = leg.ends(&q, &other);
        assert_all_close("the other mode closes", &r2, &f2, 1e-12);
        let (b, d) = leg.knees(q[0], q[1]);
        assert_all_close(
            "the other mode is the mirror image",
            &r2,
            &mirror(r1, b, d),
            1e-12,
        );
        assert!(
            r1[1] < b[1].min(d[1]),
            "the axle {r1:?} is below the knees {b:?}, {d:?}"
        );
        assert!(
            r2[1] > b[1].max(d[1]),
            "the other axle {r2:?} is above the knees"
        );
        assert!(down.iter().all(|x| x.abs() <= PI), "wrapped: {down:?}");
    }
}

#[test]
fn the_five_bar_leg_s_picture_pose_is_the_usual_mode() {
    let o = ClosureOracle::new(&fixture("five_bar_leg"));
    let (p, leg) = (o.values(), Leg::new(&o));
    let q = o.picture_q.clone();
    assert_eq!(q, vec![1.8, -1.8]);
    let dep = o.closure(&p, &q, &[]);
    let (axle, _) = leg.ends(&q, &dep);
    let (b, d) = leg.knees(q[0], q[1]);
    let l5 = leg.l[4];
    // Knees outwards of their motors, the axle below them, on the middle line.
    assert!(b[0] < -l5 / 2.0 && d[0] > l5 / 2.0, "knees {b:?}, {d:?}");
    assert!(axle[1] < b[1] && axle[0].abs() < 1e-12, "axle {axle:?}");
    let [[l, phi]] = o.legs(&p, &q, &[])[..] else {
        panic!("one leg")
    };
    assert!((0.2..0.24).contains(&l), "L = {l}");
    assert!(phi.abs() < 1e-12, "phi = {phi}");
    // `near` is nearer this mode than the other (by ≥ 1 rad in each angle).
    let up = mirror(axle, b, d);
    let other = [angle_of(b, up), angle_of(d, up)];
    for i in 0..2 {
        let (to_this, to_other) = (
            wrap(o.near[i] - dep[i]).abs(),
            wrap(o.near[i] - other[i]).abs(),
        );
        assert!(
            to_this < 0.01 && to_other > 1.0,
            "near {:?}: {dep:?} / {other:?}",
            o.near
        );
    }
}

#[test]
fn the_five_bar_leg_is_between_15_and_31_cm_long_over_the_motors_range() {
    let o = ClosureOracle::new(&fixture("five_bar_leg"));
    let p = o.values();
    let (mut shortest, mut longest) = (f64::INFINITY, 0.0_f64);
    for i in 0..=6 {
        for j in 0..=6 {
            let q = [1.5 + 0.1 * i as f64, -1.5 - 0.1 * j as f64];
            let [[l, _]] = o.legs(&p, &q, &[])[..] else {
                panic!("one leg")
            };
            (shortest, longest) = (shortest.min(l), longest.max(l));
        }
    }
    assert!(
        shortest > 0.15 && longest < 0.31,
        "L in [{shortest}, {longest}]"
    );
    assert!(longest - shortest > 0.08, "L in [{shortest}, {longest}]");
}

#[test]
fn the_firmware_s_five_bar_is_the_oracle_s() {
    let o = ClosureOracle::new(&fixture("five_bar_leg"));
    let p = o.values();
    let [l1, l2, l3, l4, l5] = Leg::new(&o).l;
    let mut rng = SplitMix64::new(6);
    for _ in 0..30 {
        let q = [1.8 + rng.uniform(-0.5, 0.5), -1.8 + rng.uniform(-0.5, 0.5)];
        let (fw1, fw4) = (
            five_bar::angle_to_firmware(q[0]),
            five_bar::angle_to_firmware(q[1]),
        );
        let fw = five_bar::five_bar(l1, l2, l3, l4, l5, fw1, fw4);
        let (l0, phi0) = five_bar::virtual_leg(l1, l2, l3, l4, l5, fw1, fw4);
        let [[l, phi]] = o.legs(&p, &q, &[])[..] else {
            panic!("one leg")
        };
        assert!(close(l0, l, 1e-12), "L: firmware {l0}, oracle {l}");
        let phi_fw = five_bar::leg_angle_from_firmware(phi0);
        assert!(
            wrap(phi_fw - phi).abs() < 1e-12,
            "phi: firmware {phi_fw}, oracle {phi}"
        );
        assert!(wrap(five_bar::leg_angle_to_firmware(phi) - phi0).abs() < 1e-12);
        let dep = o.closure(&p, &q, &[]);
        // The firmware's shank angles point from the knees to C, as the model's do.
        let shanks = [fw.phi2, fw.phi3].map(five_bar::angle_from_firmware);
        for i in 0..2 {
            assert!(
                wrap(shanks[i] - dep[i]).abs() < 1e-12,
                "shank {i}: {shanks:?} / {dep:?}"
            );
        }
        let axle = five_bar::point_from_firmware(l5, fw.c);
        let foot = &o.point_positions(&state(&o, &q, &[0.0; 2], &[0.0; 2], &[0.0; 2]))[4..6];
        assert_all_close("the axle", &axle, foot, 1e-12);
    }
}

// --- 3. Derivatives against finite differences -----------------------------

/// The two fixtures at random configurations near their picture poses.
fn random_configurations(o: &ClosureOracle, seed: u64, n: usize) -> Vec<Vec<f64>> {
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .map(|_| {
            o.picture_q
                .iter()
                .map(|x| x + rng.uniform(-0.4, 0.4))
                .collect()
        })
        .collect()
}

#[test]
fn s_is_the_derivative_of_the_closure() {
    for name in ["five_bar_leg", "five_bar_wheel_legged"] {
        let o = ClosureOracle::new(&fixture(name));
        let p = o.values();
        let (nq, nd) = (o.nq(), o.nd());
        for q in random_configurations(&o, 7, 8) {
            let c = o.close(&p, &q, &[]);
            let h = 1e-6;
            for j in 0..nq {
                let side = |sign: f64| {
                    let mut qs = q.clone();
                    qs[j] += sign * h;
                    o.close_from(&p, &qs, &[], &c.dep).dep
                };
                let (plus, minus) = (side(1.0), side(-1.0));
                for i in 0..nd {
                    let fd = wrap(plus[i] - minus[i]) / (2.0 * h);
                    let s = c.s[(nq + i) * nq + j];
                    assert!(
                        close(s, fd, 1e-7),
                        "{name}: S[{}][{j}] = {s}, differences {fd}",
                        nq + i
                    );
                }
            }
        }
    }
}

#[test]
fn the_points_move_as_their_jacobians_and_bias_say() {
    for name in ["five_bar_leg", "five_bar_wheel_legged"] {
        let o = ClosureOracle::new(&fixture(name));
        let p = o.values();
        let nq = o.nq();
        let mut rng = SplitMix64::new(8);
        for q in random_configurations(&o, 9, 5) {
            let qd: Vec<f64> = (0..nq).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let qdd: Vec<f64> = (0..nq).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let s = state(&o, &q, &qd, &qdd, &[0.0, 0.0]);
            let j = o.point_jacobians(&s);
            let bias = o.point_bias(&s);
            let middle = o.closure(&p, &q, &[]);
            // Along q(t) = q + q̇ t + ½ q̈ t².
            let at = |t: f64| {
                let qt: Vec<f64> = (0..nq)
                    .map(|i| q[i] + qd[i] * t + 0.5 * qdd[i] * t * t)
                    .collect();
                o.point_positions_at(&o.close_from(&p, &qt, &[], &middle))
            };
            let h = 1e-4;
            let (plus, zero, minus) = (at(h), at(0.0), at(-h));
            for row in 0..2 * o.np() {
                let velocity: f64 = (0..nq).map(|c| j[row * nq + c] * qd[c]).sum();
                let acceleration: f64 =
                    bias[row] + (0..nq).map(|c| j[row * nq + c] * qdd[c]).sum::<f64>();
                let fd_v = (plus[row] - minus[row]) / (2.0 * h);
                let fd_a = (plus[row] - 2.0 * zero[row] + minus[row]) / (h * h);
                assert!(
                    close(velocity, fd_v, 1e-6),
                    "{name} row {row}: J q̇ = {velocity}, {fd_v}"
                );
                assert!(
                    close(acceleration, fd_a, 1e-5),
                    "{name} row {row}: p̈ = {acceleration}, {fd_a}"
                );
            }
        }
    }
}

#[test]
fn the_legs_jacobians_by_differences_are_the_exact_ones() {
    for name in ["five_bar_leg", "five_bar_wheel_legged"] {
        let o = ClosureOracle::new(&fixture(name));
        let p = o.values();
        for q in random_configurations(&o, 10, 5) {
            let fd = o.leg_jacobians(&p, &q, &[]);
            let exact = o.leg_jacobians_exact(&p, &q, &[]);
            assert_all_close(&format!("{name} at {q:?}"), &fd, &exact, 1e-7);
        }
    }
}

// --- 4. Kane against Lagrange -----------------------------------------------

/// `tau_i = Σ_j M_ij q̈_j + Σ_jk (∂_k M_ij − ½ ∂_i M_jk) q̇_j q̇_k + ∂_i V` with
/// `M` from the reduced kinetic energy alone (`T(q, q̇) = T_tree(q_all, S q̇)`,
/// polarised: `M_ij = T(e_i + e_j) − T(e_i) − T(e_j)`), its derivatives and `∂V`
/// by central differences: the oracle's `tau` is Kane's, with `S` and `Ṡ q̇`.
#[test]
fn the_reduced_tau_obeys_lagrange_s_equations_of_the_reduced_energy() {
    for name in ["five_bar_leg", "five_bar_wheel_legged"] {
        let o = ClosureOracle::new(&fixture(name));
        let p = o.values();
        let nq = o.nq();
        let a = [1.3, 9.81];
        let energy = |q: &[f64], qd: &[f64]| o.energy(&state(&o, q, qd, &vec![0.0; nq], &a));
        // The velocity e_i + e_j (2 e_i when i = j).
        let unit = |i: usize, j: usize| -> Vec<f64> {
            (0..nq)
                .map(|k| f64::from(u8::from(k == i) + u8::from(k == j)))
                .collect()
        };
        let mass = |q: &[f64]| -> Vec<f64> {
            let t = |v: &[f64]| energy(q, v).0;
            let mut m = vec![0.0; nq * nq];
            for i in 0..nq {
                for j in 0..nq {
                    // T(e_i + e_j) − T(e_i) − T(e_j), with T(e_i) = T(2 e_i) / 4.
                    m[i * nq + j] = if i == j {
                        t(&unit(i, i)) / 2.0
                    } else {
                        t(&unit(i, j)) - (t(&unit(i, i)) + t(&unit(j, j))) / 4.0
                    };
                }
            }
            m
        };
        let mut rng = SplitMix64::new(11);
        for q in random_configurations(&o, 12, 4) {
            let qd: Vec<f64> = (0..nq).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let qdd: Vec<f64> = (0..nq).map(|_| rng.uniform(-3.0, 3.0)).collect();
            let m = mass(&q);
            let h = 1e-5;
            let shifted = |k: usize, sign: f64| {
                let mut x = q.clone();
                x[k] += sign * h;
                x
            };
            let dm: Vec<Vec<f64>> = (0..nq)
                .map(|k| {
                    let (plus, minus) = (mass(&shifted(k, 1.0)), mass(&shifted(k, -1.0)));
                    plus.iter()
                        .zip(&minus)
                        .map(|(a, b)| (a - b) / (2.0 * h))
                        .collect()
                })
                .collect();
            let dv: Vec<f64> = (0..nq)
                .map(|k| {
                    let v = |x: &[f64]| energy(x, &vec![0.0; nq]).1;
                    (v(&shifted(k, 1.0)) - v(&shifted(k, -1.0))) / (2.0 * h)
                })
                .collect();
            let want: Vec<f64> = (0..nq)
                .map(|i| {
                    let mut t = dv[i];
                    for j in 0..nq {
                        t += m[i * nq + j] * qdd[j];
                        for k in 0..nq {
                            t += (dm[k][i * nq + j] - 0.5 * dm[i][j * nq + k]) * qd[j] * qd[k];
                        }
                    }
                    t
                })
                .collect();
            let s = state(&o, &q, &qd, &qdd, &a);
            let c = o.close(&p, &q, &[]);
            assert_all_close(&format!("{name}: M"), &o.parts_at(&c, &s).0, &m, 1e-10);
            assert_all_close(&format!("{name}: tau"), &o.tau_at(&c, &s), &want, 1e-6);
        }
    }
}

// --- 5. Energy --------------------------------------------------------------

/// Integrates the unactuated model from `(q, q̇)` for 1 s by RK4 at 1 ms under
/// gravity, following the closure by Newton from its last value, and returns
/// the largest change of `T + V` relative to `T + |V|` at the start.
fn energy_drift(o: &ClosureOracle, q: Vec<f64>, qd: Vec<f64>) -> f64 {
    let (p, nq) = (o.values(), o.nq());
    let a = [0.0, 9.81];
    let guess = RefCell::new(o.closure(&p, &q, &[]));
    let closed = |q: &[f64]| {
        let c = o.close_from(&p, q, &[], &guess.borrow());
        *guess.borrow_mut() = c.dep.clone();
        c
    };
    let f = |q: &[f64], qd: &[f64]| -> Vec<f64> {
        let c = closed(q);
        let s = state(o, q, qd, &vec![0.0; nq], &a);
        o.forward_dynamics_at(&c, &s, &vec![0.0; o.tree.nu()])
    };
    let energy = |q: &[f64], qd: &[f64]| {
        let (t, v) = o.energy_at(&closed(q), &state(o, q, qd, &vec![0.0; nq], &a));
        (t + v, t + v.abs())
    };
    let axpy = |x: &[f64], h: f64, y: &[f64]| -> Vec<f64> {
        x.iter().zip(y).map(|(x, y)| x + h * y).collect()
    };
    let (e0, scale) = energy(&q, &qd);
    let (mut q, mut qd) = (q, qd);
    let mut worst: f64 = 0.0;
    let h = 1e-3;
    for step in 1..=1000 {
        let k1 = (qd.clone(), f(&q, &qd));
        let (q2, v2) = (axpy(&q, h / 2.0, &k1.0), axpy(&qd, h / 2.0, &k1.1));
        let k2 = (v2.clone(), f(&q2, &v2));
        let (q3, v3) = (axpy(&q, h / 2.0, &k2.0), axpy(&qd, h / 2.0, &k2.1));
        let k3 = (v3.clone(), f(&q3, &v3));
        let (q4, v4) = (axpy(&q, h, &k3.0), axpy(&qd, h, &k3.1));
        let k4 = (v4.clone(), f(&q4, &v4));
        for i in 0..nq {
            q[i] += h / 6.0 * (k1.0[i] + 2.0 * k2.0[i] + 2.0 * k3.0[i] + k4.0[i]);
            qd[i] += h / 6.0 * (k1.1[i] + 2.0 * k2.1[i] + 2.0 * k3.1[i] + k4.1[i]);
        }
        if step % 10 == 0 {
            worst = worst.max((energy(&q, &qd).0 - e0).abs() / scale);
        }
    }
    // The run stayed in the picture's assembly mode.
    let tracked = o.close_from(&p, &q, &[], &guess.borrow()).dep;
    assert_all_close(
        "the mode at the end",
        &tracked,
        &o.closure(&p, &q, &[]),
        1e-9,
    );
    worst
}

#[test]
fn the_unactuated_five_bar_leg_keeps_its_energy() {
    let o = ClosureOracle::new(&fixture("five_bar_leg"));
    let mut rng = SplitMix64::new(13);
    // About hanging with the legs straight (each thigh in line with its shank,
    // towards the axle 0.42 m down: |phi| = π + 0.12), within 0.2 rad (further,
    // the knees can swing into each other, where the loop is singular).
    let q = vec![
        PI + 0.12 + rng.uniform(-0.2, 0.2),
        -PI - 0.12 + rng.uniform(-0.2, 0.2),
    ];
    let qd = vec![rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)];
    let drift = energy_drift(&o, q.clone(), qd.clone());
    assert!(
        drift < 1e-6,
        "from q = {q:?}, q̇ = {qd:?}: energy drifts by {drift:e}"
    );
}

#[test]
fn the_unactuated_five_bar_wheel_legged_robot_keeps_its_energy() {
    let o = ClosureOracle::new(&fixture("five_bar_wheel_legged"));
    let mut rng = SplitMix64::new(14);
    // Hanging below the axle (th_b = π), the legs about straight, within 0.2 rad.
    let mut q: Vec<f64> = (0..4).map(|_| rng.uniform(-0.2, 0.2)).collect();
    q[1] += PI;
    q[2] += PI + 0.12;
    q[3] += -PI - 0.12;
    let qd: Vec<f64> = (0..4).map(|_| rng.uniform(-0.5, 0.5)).collect();
    let drift = energy_drift(&o, q.clone(), qd.clone());
    assert!(
        drift < 1e-6,
        "from q = {q:?}, q̇ = {qd:?}: energy drifts by {drift:e}"
    );
}

// --- The whole robot's geometry ---------------------------------------------

/// The robot's leg is the firmware's, turned by the body's pitch, from the axle
/// at `(−R phi_w, R)` above the contact point.
#[test]
fn the_robot_s_leg_is_the_firmware_s_turned_by_the_pitch() {
    let o = ClosureOracle::new(&fixture("five_bar_wheel_legged"));
    let p = o.values();
    let [l1, l2, l3, l4, l5] = ["l1", "l2", "l3", "l4", "l5"].map(|n| o.value(n));
    let radius = o.value("R");
    assert_eq!(o.point_names, ["com", "hip", "foot", "contact"]);
    for q in random_configurations(&o, 15, 20) {
        let [phi_w, th_b, th1, th4] = q[..] else {
            unreachable!()
        };
        let (l0, phi0) = five_bar::virtual_leg(
            l1,
            l2,
            l3,
            l4,
            l5,
            five_bar::angle_to_firmware(th1),
            five_bar::angle_to_firmware(th4),
        );
        let [[l, phi]] = o.legs(&p, &q, &[])[..] else {
            panic!("one leg")
        };
        assert!(close(l, l0, 1e-12), "L = {l}, firmware {l0}");
        let want = wrap(five_bar::leg_angle_from_firmware(phi0) + th_b);
        assert!(
            wrap(phi - want).abs() < 1e-12,
            "phi = {phi}, firmware {want}"
        );
        let points = o.point_positions(&state(&o, &q, &[0.0; 4], &[0.0; 4], &[0.0; 2]));
        assert_all_close("foot", &points[4..6], &[-radius * phi_w, radius], 1e-12);
        assert_all_close("contact", &points[6..8], &[-radius * phi_w, 0.0], 1e-12);
    }
}

#[test]
fn the_robot_s_picture_pose_is_upright_in_the_usual_mode() {
    let o = ClosureOracle::new(&fixture("five_bar_wheel_legged"));
    let p = o.values();
    let q = o.picture_q.clone();
    assert_eq!(q, vec![0.0, 0.0, 1.8, -1.8]);
    let dep = o.closure(&p, &q, &[]);
    // The leg's shape is five_bar_leg's at its picture pose: the same shank angles.
    let leg = ClosureOracle::new(&fixture("five_bar_leg"));
    let shanks = leg.closure(&leg.values(), &[1.8, -1.8], &[]);
    assert_all_close("the shanks", &dep, &shanks, 1e-12);
    let [[l, phi]] = o.legs(&p, &q, &[])[..] else {
        panic!("one leg")
    };
    assert!(
        (0.2..0.24).contains(&l) && phi.abs() < 1e-12,
        "L = {l}, phi = {phi}"
    );
    // The loop's other solution, by Newton from the mirrored mode, is distinct.
    let other = o.closure_near(&p, &q, &[], &[-0.81, 0.81]);
    assert!(
        o.loop_residual(&p, &q, &[], &other)
            .iter()
            .all(|x| x.abs() < 1e-12)
    );
    assert!(
        (0..2).all(|i| wrap(other[i] - dep[i]).abs() > 0.5),
        "{other:?} / {dep:?}"
    );
}

/// The same robot with a hub motor on the rear shank would need the rear
/// shank's angle independent and the pitch dependent (the loop's `a` side then
/// turns the thigh–body–thigh assembly, whose reach changes with the hip
/// angles: not a dyad that lagrangen solves). Both charts give the same
/// configurations, velocities and energies.
#[test]
fn the_hub_motor_chart_is_the_same_robot() {
    let text = fixture("five_bar_wheel_legged");
    let hub_text = text
        .replace(
            "generalized = [\"phi_w\", \"th_b\", \"th1\", \"th4\"]",
            "generalized = [\"phi_w\", \"phi2\", \"th1\", \"th4\"]",
        )
        .replace(
            "dependent = [\"phi2\", \"phi3\"]",
            "dependent = [\"th_b\", \"phi3\"]",
        )
        .replace(
            "near = { phi2 = -2.33, phi3 = 2.33 }",
            "near = { th_b = 0.0, phi3 = 2.33 }",
        )
        .replace(
            "pose = { th1 = 1.8, th4 = -1.8 }",
            "pose = { phi2 = -2.3288, th1 = 1.8, th4 = -1.8 }",
        );
    assert_ne!(hub_text, text);
    let (body, hub) = (ClosureOracle::new(&text), ClosureOracle::new(&hub_text));
    assert_eq!(hub.independent, ["phi_w", "phi2", "th1", "th4"]);
    let p = body.values();
    let mut rng = SplitMix64::new(16);
    for q in random_configurations(&body, 17, 10) {
        let qd: Vec<f64> = (0..4).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let c = body.close(&p, &q, &[]);
        let [phi2, phi3] = c.dep[..] else {
            unreachable!()
        };
        let phi2_dot: f64 = (0..4).map(|j| c.s[4 * 4 + j] * qd[j]).sum();
        let hub_q = [q[0], phi2, q[2], q[3]];
        let hub_qd = [qd[0], phi2_dot, qd[2], qd[3]];
        let hub_dep = hub.closure(&p, &hub_q, &[]);
        assert_all_close("pitch and front shank", &hub_dep, &[q[1], phi3], 1e-12);
        let zero = [0.0; 4];
        let (t1, v1) = body.energy(&state(&body, &q, &qd, &zero, &[0.0, 9.81]));
        let (t2, v2) = hub.energy(&state(&hub, &hub_q, &hub_qd, &zero, &[0.0, 9.81]));
        assert!(
            close(t1, t2, 1e-11) && close(v1, v2, 1e-11),
            "T {t1} / {t2}, V {v1} / {v2}"
        );
    }
}
