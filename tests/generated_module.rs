//! The emitted Rust module of the biped (the branch-free Rust that `cargo xtask
//! regenerate` commits, here expanded by the proc-macro from the frozen fixture
//! `tests/fixtures/wheeled_biped.toml`, so editing `model/` cannot change what is
//! tested), tested as a user calls it:
//!
//! 1. in f64 against the independent numeric Newton–Euler oracle in
//!    `support/newton_euler.rs`, entry by entry (M, G, C) and as a whole
//!    (`inverse_dynamics`);
//! 2. in f32 against the same oracle run in f64, with a measured error bound;
//! 3. by properties that need no oracle: M symmetric positive definite, G's
//!    field columns the gradient of the field potential (finite differences
//!    of forward kinematics written here), `inverse_dynamics` = M q̈ + C + G a,
//!    `dynamics` = (`mass_matrix`, `coriolis`, `gravity`), and G's base-angle
//!    column = M's first column;
//! 4. by the energy balance d/dt(½ q̇ᵀ M q̇) = q̇ᵀ tau on a fixed base with no
//!    field, which checks C without Newton–Euler;
//! 5. `PARAMS` against the fixture's `[parameters]`, and its f32 conversion;
//! 6. the centre of mass, its Jacobian and the energy against kinematics written
//!    here by hand, and the regressor against `inverse_dynamics` and Newton–Euler.
//!
//! All random states are seeded (SplitMix64), 100 per test, with random
//! positive parameters. Comparisons use `|a − b| ≤ tol · max(1, |a|, |b|)`:
//! relative for large values, absolute near zero.

// Row and column indices read best as indices in matrix code.
#![allow(clippy::needless_range_loop)]

#[path = "support/newton_euler.rs"]
mod newton_euler;

lagrangen_macros::model!("tests/fixtures/wheeled_biped.toml");

use nalgebra::{SVector, Vector1, Vector3};
use newton_euler::{BaseMotion, Link, SplitMix64};
use wheeled_biped::{
    Coeffs, NA, NQ, NR, PARAMS, Params, coeffs, coriolis, dynamics, gravity, inverse_dynamics,
    mass_matrix,
};

/// Gravity used to split the input a2 = ÿ0 + g for the oracle.
const G_ACC: f64 = 9.81;
/// Number of random states per test.
const STATES: usize = 100;

/// `|a − b| / max(1, |a|, |b|)`.
fn rel_err(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1.0)
}

#[track_caller]
fn assert_close(what: &str, state: usize, got: f64, want: f64, tol: f64) {
    assert!(
        rel_err(got, want) <= tol,
        "state {state}: {what}: generated {got:e}, expected {want:e}, \
         difference {:e}, tolerance {tol:e} (relative, floor 1)",
        got - want
    );
}

/// One random state of the robot: parameters, joints, base and inputs.
#[derive(Clone, Copy, Debug)]
struct State {
    p: Params<f64>,
    q: [f64; 3],
    qd: [f64; 3],
    qdd: [f64; 3],
    th0: f64,
    th0_dot: f64,
    /// a = (a1, a2, th0_ddot).
    a: [f64; 3],
}

fn random_params(rng: &mut SplitMix64) -> Params<f64> {
    let mut u = |lo, hi| rng.uniform(lo, hi);
    Params {
        m1: u(0.1, 5.0),
        m2: u(0.1, 5.0),
        m3: u(0.1, 5.0),
        I1: u(0.001, 0.5),
        I2: u(0.001, 0.5),
        I3: u(0.001, 0.5),
        l1: u(0.05, 1.0),
        l2: u(0.05, 1.0),
        // l3 is link 3's centre-of-mass distance (d3 = l3).
        l3: u(0.01, 1.0),
        x1c: u(0.01, 1.0),
        x2c: u(0.01, 1.0),
    }
}

fn random_state(rng: &mut SplitMix64) -> State {
    let p = random_params(rng);
    let mut v = |lo, hi| {
        [
            rng.uniform(lo, hi),
            rng.uniform(lo, hi),
            rng.uniform(lo, hi),
        ]
    };
    let (q, qd, qdd, a) = (v(-3.2, 3.2), v(-6.0, 6.0), v(-20.0, 20.0), v(-15.0, 15.0));
    State {
        p,
        q,
        qd,
        qdd,
        th0: rng.uniform(-3.2, 3.2),
        th0_dot: rng.uniform(-6.0, 6.0),
        a,
    }
}

/// The same state with every number rounded to f32 (and back to f64), so that
/// the f32 module and the f64 oracle see exactly the same inputs.
fn rounded_to_f32(s: &State) -> State {
    let r = |x: f64| x as f32 as f64;
    let r3 = |v: [f64; 3]| v.map(r);
    let p = s.p;
    let p = Params {
        m1: r(p.m1),
        m2: r(p.m2),
        m3: r(p.m3),
        I1: r(p.I1),
        I2: r(p.I2),
        I3: r(p.I3),
        l1: r(p.l1),
        l2: r(p.l2),
        l3: r(p.l3),
        x1c: r(p.x1c),
        x2c: r(p.x2c),
    };
    State {
        p,
        q: r3(s.q),
        qd: r3(s.qd),
        qdd: r3(s.qdd),
        th0: r(s.th0),
        th0_dot: r(s.th0_dot),
        a: r3(s.a),
    }
}

/// The biped as a Newton–Euler chain. Link 3's length is unused (nothing
/// hangs from it); its centre of mass is at l3.
fn links(p: &Params<f64>) -> [Link; 3] {
    [
        Link {
            mass: p.m1,
            inertia: p.I1,
            length: p.l1,
            com: p.x1c,
        },
        Link {
            mass: p.m2,
            inertia: p.I2,
            length: p.l2,
            com: p.x2c,
        },
        Link {
            mass: p.m3,
            inertia: p.I3,
            length: p.l3,
            com: p.l3,
        },
    ]
}

/// Newton–Euler joint torques at the state's parameters, base angle and joint
/// angles, with the given velocities, accelerations and inputs.
fn oracle(s: &State, qd: [f64; 3], th0_dot: f64, qdd: [f64; 3], a: [f64; 3]) -> [f64; 3] {
    let base = BaseMotion {
        th0: s.th0,
        th0_dot,
        th0_ddot: a[2],
        ax: a[0],
        ay: a[1] - G_ACC,
        g: G_ACC,
    };
    let tau = newton_euler::inverse_dynamics(&links(&s.p), &base, &s.q, &qd, &qdd);
    [tau[0], tau[1], tau[2]]
}

/// Unit vector `j` of length 3.
fn unit(j: usize) -> [f64; 3] {
    let mut e = [0.0; 3];
    e[j] = 1.0;
    e
}

/// The module's arguments, built from a state in precision `T`.
struct Args<T: nalgebra::RealField + Copy> {
    k: Coeffs<T>,
    q: SVector<T, NQ>,
    qd: SVector<T, NQ>,
    qdd: SVector<T, NQ>,
    r: SVector<T, NR>,
    rd: SVector<T, NR>,
    a: SVector<T, NA>,
}

fn args<T: nalgebra::RealField + Copy>(s: &State) -> Args<T> {
    let c = |x: f64| nalgebra::convert::<f64, T>(x);
    let v = |x: [f64; 3]| Vector3::new(c(x[0]), c(x[1]), c(x[2]));
    Args {
        k: coeffs(&Params::<T>::from_f64(&s.p)),
        q: v(s.q),
        qd: v(s.qd),
        qdd: v(s.qdd),
        r: Vector1::new(c(s.th0)),
        rd: Vector1::new(c(s.th0_dot)),
        a: v(s.a),
    }
}

#[test]
fn module_constants_describe_the_biped() {
    assert_eq!((NQ, NR, NA), (3, 1, 3));
}

// ---------------------------------------------------------------------------
// 1. f64 against Newton–Euler
// ---------------------------------------------------------------------------

/// Relative tolerance of the f64 comparisons with the oracle: two different
/// f64 evaluation orders. Measured worst over the 100 states: M 3.8e-15,
/// G 2.7e-15, C 1.9e-14, tau 9.8e-15 (over 100,000 states: 2.3e-13).
const F64_TOL: f64 = 1e-12;

#[test]
fn f64_module_matches_newton_euler() {
    let mut rng = SplitMix64::new(101);
    for n in 0..STATES {
        let s = random_state(&mut rng);
        let x = args::<f64>(&s);
        let zero = [0.0; 3];

        // Column j of M: unit q̈_j at rest, no field, base still.
        let m = mass_matrix(&x.k, &x.q, &x.r);
        // Column j of G: unit input j at rest.
        let g = gravity(&x.k, &x.q, &x.r);
        for j in 0..3 {
            let m_col = oracle(&s, zero, 0.0, unit(j), zero);
            let g_col = oracle(&s, zero, 0.0, zero, unit(j));
            for i in 0..3 {
                assert_close(&format!("M[{i}][{j}]"), n, m[(i, j)], m_col[i], F64_TOL);
                assert_close(&format!("G[{i}][{j}]"), n, g[(i, j)], g_col[i], F64_TOL);
            }
        }

        // C: the state's joint and base velocities only.
        let c = coriolis(&x.k, &x.q, &x.qd, &x.r, &x.rd);
        let c_ne = oracle(&s, s.qd, s.th0_dot, zero, zero);
        // The full state.
        let tau = inverse_dynamics(&x.k, &x.q, &x.qd, &x.qdd, &x.r, &x.rd, &x.a);
        let tau_ne = oracle(&s, s.qd, s.th0_dot, s.qdd, s.a);
        for i in 0..3 {
            assert_close(&format!("C[{i}]"), n, c[i], c_ne[i], F64_TOL);
            assert_close(&format!("tau[{i}]"), n, tau[i], tau_ne[i], F64_TOL);
        }
    }
}

// ---------------------------------------------------------------------------
// 2. f32 against Newton–Euler in f64
// ---------------------------------------------------------------------------

/// Bound on the f32 module's error against the f64 oracle, relative with a
/// floor of 1. Measured worst over the 100 states below (inputs rounded to
/// f32 first, so only the f32 arithmetic is measured): 8.5e-6, in tau[0] of
/// state 35; per quantity the worst are M 8.2e-7, G 1.9e-6, C 7.3e-6,
/// tau 8.5e-6. f32's unit roundoff is 6e-8; C and tau lose the most
/// because their terms (up to ~10²–10³) cancel to results of a few units. The
/// error has a long tail: over 100,000 states of the same distribution the
/// worst is 7.0e-5 and a block of 100 exceeds 3.8e-5 one time in a hundred.
/// The bound is a safety factor of ~12 over this seed's worst and stays above
/// the 100,000-state worst, so that a reseeding or a regenerated evaluation
/// order does not trip it; a real error (a wrong constant or term) is O(1).
const F32_TOL: f64 = 1e-4;

#[test]
fn f32_module_matches_newton_euler_within_measured_bound() {
    let mut rng = SplitMix64::new(102);
    let mut worst = (0.0_f64, String::new());
    let mut note = |what: &str, n: usize, got: f32, want: f64| {
        let e = rel_err(f64::from(got), want);
        assert!(e.is_finite(), "state {n}: {what}: {got} vs {want}");
        if e > worst.0 {
            worst = (
                e,
                format!("state {n}: {what}: f32 {got:e}, f64 oracle {want:e}"),
            );
        }
    };
    for n in 0..STATES {
        let s = rounded_to_f32(&random_state(&mut rng));
        let x = args::<f32>(&s);
        let zero = [0.0; 3];
        let m = mass_matrix(&x.k, &x.q, &x.r);
        let g = gravity(&x.k, &x.q, &x.r);
        for j in 0..3 {
            let m_col = oracle(&s, zero, 0.0, unit(j), zero);
            let g_col = oracle(&s, zero, 0.0, zero, unit(j));
            for i in 0..3 {
                note(&format!("M[{i}][{j}]"), n, m[(i, j)], m_col[i]);
                note(&format!("G[{i}][{j}]"), n, g[(i, j)], g_col[i]);
            }
        }
        let c = coriolis(&x.k, &x.q, &x.qd, &x.r, &x.rd);
        let c_ne = oracle(&s, s.qd, s.th0_dot, zero, zero);
        let tau = inverse_dynamics(&x.k, &x.q, &x.qd, &x.qdd, &x.r, &x.rd, &x.a);
        let tau_ne = oracle(&s, s.qd, s.th0_dot, s.qdd, s.a);
        for i in 0..3 {
            note(&format!("C[{i}]"), n, c[i], c_ne[i]);
            note(&format!("tau[{i}]"), n, tau[i], tau_ne[i]);
        }
    }
    eprintln!(
        "f32 worst relative error {:.2e} (bound {F32_TOL:e}) at {}",
        worst.0, worst.1
    );
    assert!(
        worst.0 <= F32_TOL,
        "f32 worst relative error {:e} exceeds {F32_TOL:e} at {}",
        worst.0,
        worst.1
    );
}

// ---------------------------------------------------------------------------
// 3. Properties
// ---------------------------------------------------------------------------

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let mut rng = SplitMix64::new(103);
    for n in 0..STATES {
        let s = random_state(&mut rng);
        let x = args::<f64>(&s);
        // Symmetric by construction (M[i][j] and M[j][i] are one value); the
        // entries themselves are checked against Newton–Euler above.
        let m = mass_matrix(&x.k, &x.q, &x.r);
        assert!(
            m.cholesky().is_some(),
            "state {n}: M is not positive definite: {m}"
        );
    }
}

/// Centres of mass of links 1–3 relative to the axle, written from the model's
/// conventions: φk = th0 + th1 + … + thk, e(φ) = (−sin φ, cos φ), link k's
/// centre of mass at Σ_{i<k} lᵢ e(φᵢ) + dₖ e(φₖ) with d = (x1c, x2c, l3).
fn centres_of_mass(p: &Params<f64>, th0: f64, q: [f64; 3]) -> [[f64; 2]; 3] {
    let lengths = [p.l1, p.l2];
    let d = [p.x1c, p.x2c, p.l3];
    let mut phi = th0;
    let mut joint = [0.0, 0.0];
    let mut out = [[0.0; 2]; 3];
    for k in 0..3 {
        phi += q[k];
        let e = [-phi.sin(), phi.cos()];
        out[k] = [joint[0] + d[k] * e[0], joint[1] + d[k] * e[1]];
        if k < 2 {
            joint = [joint[0] + lengths[k] * e[0], joint[1] + lengths[k] * e[1]];
        }
    }
    out
}

/// (Σ mₖ xₖ, Σ mₖ yₖ): the field potential is V = a1 X + a2 Y.
fn field_moments(p: &Params<f64>, th0: f64, q: [f64; 3]) -> [f64; 2] {
    let c = centres_of_mass(p, th0, q);
    let m = [p.m1, p.m2, p.m3];
    let mut xy = [0.0; 2];
    for k in 0..3 {
        xy[0] += m[k] * c[k][0];
        xy[1] += m[k] * c[k][1];
    }
    xy
}

/// Step of the central differences of the field moments.
///
/// X and Y are sums of sines and cosines of the absolute angles with total
/// amplitude S = m1·x1c + m2·(l1 + x2c) + m3·(l1 + l2 + l3) ≤ 30 here, so
/// every derivative is bounded by S: the truncation error of a central
/// difference is ≤ h²/6·S and its rounding error ~ 4ε·S/(2h). h = 1e-5
/// roughly balances the two (5e-10 + 1.3e-9 at S = 30); h = 1e-6 would be
/// rounding-dominated (~1.3e-8). Measured worst at h = 1e-5: 2.2e-10 (4.3e-10
/// over 100,000 states); at h = 1e-6 it is ~10 times larger.
const FD_STEP: f64 = 1e-5;
/// Tolerance of the field-gradient check, relative with floor 1: ~5× the
/// ~2e-9 error estimate above, ~60× the measured worst. A real error in G is
/// O(S).
const FD_TOL: f64 = 1e-8;

#[test]
fn field_columns_of_g_are_the_gradient_of_the_field_potential() {
    let mut rng = SplitMix64::new(104);
    let mut worst = 0.0_f64;
    for n in 0..STATES {
        let s = random_state(&mut rng);
        let x = args::<f64>(&s);
        let g = gravity(&x.k, &x.q, &x.r);
        for i in 0..3 {
            let (mut plus, mut minus) = (s.q, s.q);
            plus[i] += FD_STEP;
            minus[i] -= FD_STEP;
            let (hi, lo) = (
                field_moments(&s.p, s.th0, plus),
                field_moments(&s.p, s.th0, minus),
            );
            for (col, name) in [(0, "a1 (x)"), (1, "a2 (y)")] {
                let fd = (hi[col] - lo[col]) / (2.0 * FD_STEP);
                worst = worst.max(rel_err(g[(i, col)], fd));
                assert_close(
                    &format!("G[{i}][{col}], {name}"),
                    n,
                    g[(i, col)],
                    fd,
                    FD_TOL,
                );
            }
        }
    }
    eprintln!("field gradient: worst relative difference {worst:.2e} (tolerance {FD_TOL:e})");
}

/// `inverse_dynamics` against M q̈ + C + G a from the separate functions: the
/// same polynomial summed in two orders. Measured worst over the 100 states:
/// 6.1e-15. Note the tail: over 100,000 states the worst is 1.1e-13 (terms of
/// ~10³ cancelling to a few units, against the floor of 1), so this bound
/// holds for this seed with a factor ~16 but is not a bound for every state.
const ASSEMBLY_TOL: f64 = 1e-13;

#[test]
fn inverse_dynamics_equals_the_assembled_normal_form() {
    let mut rng = SplitMix64::new(105);
    let mut worst = 0.0_f64;
    for n in 0..STATES {
        let s = random_state(&mut rng);
        let x = args::<f64>(&s);
        let m = mass_matrix(&x.k, &x.q, &x.r);
        let c = coriolis(&x.k, &x.q, &x.qd, &x.r, &x.rd);
        let g = gravity(&x.k, &x.q, &x.r);
        let assembled = m * x.qdd + c + g * x.a;
        let tau = inverse_dynamics(&x.k, &x.q, &x.qd, &x.qdd, &x.r, &x.rd, &x.a);
        for i in 0..3 {
            worst = worst.max(rel_err(tau[i], assembled[i]));
            assert_close(
                &format!("tau[{i}] vs (M q̈ + C + G a)[{i}]"),
                n,
                tau[i],
                assembled[i],
                ASSEMBLY_TOL,
            );
        }
    }
    eprintln!("assembly: worst relative difference {worst:.2e} (tolerance {ASSEMBLY_TOL:e})");
}

/// `gravity` is built apart from `dynamics` (its own factoring and trigonometry),
/// yet computes the same `G` bit for bit. (`mass_matrix` and `coriolis` are cut
/// out of `dynamics`, so theirs are the same operations by construction.)
#[test]
fn gravity_is_bit_identical_to_the_g_of_dynamics() {
    let mut rng = SplitMix64::new(106);
    for n in 0..STATES {
        let s = random_state(&mut rng);
        let x = args::<f64>(&s);
        let (_, _, g) = dynamics(&x.k, &x.q, &x.qd, &x.r, &x.rd);
        let g1 = gravity(&x.k, &x.q, &x.r);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(g.as_slice()), bits(g1.as_slice()), "state {n}: G");
    }
}

/// The base angle enters every absolute angle exactly as th1 does, so the
/// generalized force of θ̈0 is M's first column. The generator emits the same
/// operations in the same order for both (`gravity`'s third column repeats
/// `mass_matrix`'s first-column code), so they agree bit for bit.
#[test]
fn base_angle_column_of_g_is_the_first_column_of_m() {
    let mut rng = SplitMix64::new(107);
    for n in 0..STATES {
        let s = random_state(&mut rng);
        let x = args::<f64>(&s);
        let m = mass_matrix(&x.k, &x.q, &x.r);
        let g = gravity(&x.k, &x.q, &x.r);
        let (dm, _, dg) = dynamics(&x.k, &x.q, &x.qd, &x.r, &x.rd);
        for i in 0..3 {
            assert_eq!(
                g[(i, 2)].to_bits(),
                m[(i, 0)].to_bits(),
                "state {n}: G[{i}][2] = {:e}, M[{i}][0] = {:e}",
                g[(i, 2)],
                m[(i, 0)]
            );
            assert_eq!(
                dg[(i, 2)].to_bits(),
                dm[(i, 0)].to_bits(),
                "state {n}: dynamics"
            );
        }
    }
}

// ---------------------------------------------------------------------------
// 4. Energy balance
// ---------------------------------------------------------------------------

/// Time step of the central difference of the kinetic energy.
const ENERGY_STEP: f64 = 1e-5;
/// Tolerance of the plain central difference, relative to
/// max(1, |T|, |q̇ᵀ tau|). Its truncation error is h²/6·|T'''| with
/// T''' = ½ q̇ᵀ M⃛ q̇ + 3 q̇ᵀ M̈ q̈ + 3 q̈ᵀ Ṁ q̈ along the path (q̈ is constant):
/// with M's derivatives of the order of M, |q̇| ≲ 10 and |q̈| ≲ 35 this is
/// up to ~10⁴·|M|, i.e. ~10⁻⁷·|M| after the factor h²/6 = 1.7e-11, while T
/// and q̇ᵀ tau can be a few |M| only; the rounding error is ~10ε·T/(2h) ≈
/// 1e-10·T. Measured worst: 1.2e-8 (1.6e-7 over 100,000 states), entirely
/// truncation, as the extrapolation below shows; 1e-6 leaves a factor ~80. A
/// wrong C term changes q̇ᵀ tau by O(|M|·|q̇|³), i.e. O(1) relative.
const ENERGY_TOL: f64 = 1e-6;
/// Tolerance after Richardson extrapolation of the central differences at h
/// and 2h, (4 D(h) − D(2h))/3, which removes the h² term (the h⁴ term is
/// ~1e-20·|T⁽⁵⁾|, negligible), leaving the rounding error ~(5/3)·10ε·T/(2h)
/// ≈ 2e-10·T. Measured worst: 4.3e-11 (5.5e-10 over 100,000 states). This
/// checks q̇ᵀ C ~500 times more tightly than the plain difference.
const ENERGY_EXTRAPOLATED_TOL: f64 = 2e-9;

/// ½ q̇ᵀ M(q) q̇ with the base fixed (ṙ = 0).
fn kinetic_energy(k: &Coeffs<f64>, q: Vector3<f64>, qd: Vector3<f64>, r: Vector1<f64>) -> f64 {
    0.5 * qd.dot(&(mass_matrix(k, &q, &r) * qd))
}

#[test]
fn kinetic_energy_rate_equals_joint_power() {
    let mut rng = SplitMix64::new(108);
    let mut worst = (0.0_f64, 0.0_f64);
    for n in 0..STATES {
        let s = random_state(&mut rng);
        let x = args::<f64>(&s);
        // Path q(t) = q0 + v t + ½ acc t²: q̇(0) = v, q̈ = acc.
        let (q0, v, acc) = (x.q, x.qd, x.qdd);
        let at = |t: f64| (q0 + v * t + acc * (0.5 * t * t), v + acc * t);
        let energy = |t: f64| {
            let (q, qd) = at(t);
            kinetic_energy(&x.k, q, qd, x.r)
        };
        let central = |h: f64| (energy(h) - energy(-h)) / (2.0 * h);
        let rate = central(ENERGY_STEP);
        let extrapolated = (4.0 * rate - central(2.0 * ENERGY_STEP)) / 3.0;
        // Fixed base, no field: ṙ = 0 and a = 0.
        let tau = inverse_dynamics(
            &x.k,
            &q0,
            &v,
            &acc,
            &x.r,
            &Vector1::zeros(),
            &Vector3::zeros(),
        );
        let power = v.dot(&tau);
        let t0 = energy(0.0);
        let scale = t0.abs().max(power.abs()).max(1.0);
        let e = (rate - power).abs() / scale;
        let ex = (extrapolated - power).abs() / scale;
        worst = (worst.0.max(e), worst.1.max(ex));
        assert!(
            e <= ENERGY_TOL,
            "state {n}: dT/dt by central difference {rate:e}, q̇ᵀ tau {power:e}, \
             T {t0:e}: relative difference {e:e} > {ENERGY_TOL:e}"
        );
        assert!(
            ex <= ENERGY_EXTRAPOLATED_TOL,
            "state {n}: dT/dt extrapolated {extrapolated:e}, q̇ᵀ tau {power:e}, \
             T {t0:e}: relative difference {ex:e} > {ENERGY_EXTRAPOLATED_TOL:e}"
        );
    }
    eprintln!(
        "energy: worst relative difference {:.2e} (tolerance {ENERGY_TOL:e}), \
         extrapolated {:.2e} (tolerance {ENERGY_EXTRAPOLATED_TOL:e})",
        worst.0, worst.1
    );
}

// ---------------------------------------------------------------------------
// 5. PARAMS against the model file
// ---------------------------------------------------------------------------

/// Every field of `Params` by name. The exhaustive destructuring makes this
/// stop compiling if the struct gains or loses a field.
fn fields<T: Copy>(p: &Params<T>) -> [(&'static str, T); 11] {
    let Params {
        m1,
        m2,
        m3,
        I1,
        I2,
        I3,
        l1,
        l2,
        l3,
        x1c,
        x2c,
    } = *p;
    [
        ("m1", m1),
        ("m2", m2),
        ("m3", m3),
        ("I1", I1),
        ("I2", I2),
        ("I3", I3),
        ("l1", l1),
        ("l2", l2),
        ("l3", l3),
        ("x1c", x1c),
        ("x2c", x2c),
    ]
}

/// The `[parameters]` section of a model file as (name, value) pairs, by a
/// line scan of `name = { value = X, … }` entries; panics on any other line
/// in the section except blanks and comments.
fn model_parameters(toml: &str) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    let mut inside = false;
    for line in toml.lines() {
        let line = line.trim();
        if line.starts_with('[') {
            inside = line == "[parameters]";
            continue;
        }
        if !inside || line.is_empty() || line.starts_with('#') {
            continue;
        }
        let (name, rest) = line
            .split_once('=')
            .unwrap_or_else(|| panic!("not `name = {{ … }}`: {line}"));
        let rest = rest.trim();
        let body = rest
            .strip_prefix('{')
            .and_then(|r| r.strip_suffix('}'))
            .unwrap_or_else(|| panic!("not an inline table: {line}"));
        let value = body
            .split(',')
            .find_map(|item| {
                let (key, value) = item.split_once('=')?;
                (key.trim() == "value").then(|| value.trim())
            })
            .unwrap_or_else(|| panic!("no `value`: {line}"));
        let value: f64 = value
            .parse()
            .unwrap_or_else(|e| panic!("`{value}` is not a number ({e}): {line}"));
        out.push((name.trim().to_owned(), value));
    }
    out
}

#[test]
fn params_equal_the_model_file() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/wheeled_biped.toml"
    );
    let toml = std::fs::read_to_string(path).expect("the model file is readable");
    let model = model_parameters(&toml);

    let mut model_names: Vec<&str> = model.iter().map(|(n, _)| n.as_str()).collect();
    let mut field_names: Vec<&str> = fields(&PARAMS).iter().map(|&(n, _)| n).collect();
    model_names.sort_unstable();
    field_names.sort_unstable();
    assert_eq!(model_names, field_names, "parameter names");

    let p32 = Params::<f32>::from_f64(&PARAMS);
    let f32_fields = fields(&p32);
    for (name, value) in fields(&PARAMS) {
        let want = model
            .iter()
            .find(|(n, _)| n == name)
            .map(|&(_, v)| v)
            .expect("checked above");
        assert_eq!(
            value.to_bits(),
            want.to_bits(),
            "PARAMS.{name} = {value:e}, model file {want:e}"
        );
        let (_, single) = f32_fields.iter().find(|(n, _)| *n == name).unwrap();
        assert_eq!(
            single.to_bits(),
            (want as f32).to_bits(),
            "Params::<f32>::from_f64(&PARAMS).{name} = {single:e}, expected {:e}",
            want as f32
        );
    }
}

/// A link's `(m, I, p, ṗ, φ̇)`: mass, inertia, centre of mass and its velocity,
/// angular velocity.
type BodyMotion = (f64, f64, [f64; 2], [f64; 2], f64);

/// The biped's link centres of mass and absolute angles, written here from the
/// appendix's conventions (angles from the upward vertical, link axis
/// `(−sin φ, cos φ)`, axle at the origin), with their rates.
fn bodies_by_hand(s: &State) -> Vec<BodyMotion> {
    let p = &s.p;
    let (mut phi, mut phi_dot) = (s.th0, s.th0_dot);
    let (mut joint, mut joint_dot) = ([0.0, 0.0], [0.0, 0.0]);
    let mut out = Vec::new();
    for (i, l) in links(p).iter().enumerate() {
        phi += s.q[i];
        phi_dot += s.qd[i];
        let (axis, axis_dot) = (
            [-phi.sin(), phi.cos()],
            [-phi.cos() * phi_dot, -phi.sin() * phi_dot],
        );
        let at = |d: f64| {
            (
                [joint[0] + d * axis[0], joint[1] + d * axis[1]],
                [
                    joint_dot[0] + d * axis_dot[0],
                    joint_dot[1] + d * axis_dot[1],
                ],
            )
        };
        let (c, c_dot) = at(l.com);
        out.push((l.mass, l.inertia, c, c_dot, phi_dot));
        (joint, joint_dot) = at(l.length);
    }
    out
}

/// `points` (the centre of mass), `point_jacobians` and `energy` of the module as
/// a user calls them, against the hand-written kinematics above: the centre of
/// mass `Σ m p / Σ m`, its velocity `J (q̇, ṙ)`, `T = Σ ½ m |ṗ|² + ½ I φ̇²` and
/// `V = Σ m (a1 x + a2 y)`; and `regressor · k` = `inverse_dynamics` = the
/// Newton–Euler torques, `base_regressor · base_parameters(k)` likewise.
#[test]
fn centre_of_mass_energy_and_regressor_match_the_hand_kinematics_and_newton_euler() {
    use wheeled_biped::{
        NK, POINT_COM, base_parameters, base_regressor, energy, point_jacobians, points, regressor,
    };
    let mut rng = SplitMix64::new(314);
    for n in 0..100 {
        let s = random_state(&mut rng);
        let x = args::<f64>(&s);
        let bodies = bodies_by_hand(&s);
        let total: f64 = bodies.iter().map(|b| b.0).sum();
        let com = |axis: usize| bodies.iter().map(|b| b.0 * b.2[axis]).sum::<f64>() / total;
        let com_dot = |axis: usize| bodies.iter().map(|b| b.0 * b.3[axis]).sum::<f64>() / total;
        let pos = points(&x.k, &x.q, &x.r);
        let jac = point_jacobians(&x.k, &x.q, &x.r);
        let v: Vec<f64> = x.qd.iter().chain(x.rd.iter()).copied().collect();
        for axis in 0..2 {
            assert_close("com", n, pos[(POINT_COM, axis)], com(axis), 1e-12);
            let rate: f64 = (0..NQ + NR)
                .map(|j| jac[(2 * POINT_COM + axis, j)] * v[j])
                .sum();
            assert_close("J v of com", n, rate, com_dot(axis), 1e-12);
        }
        let (t, potential) = energy(&x.k, &x.q, &x.qd, &x.r, &x.rd, &x.a);
        let want_t: f64 = bodies
            .iter()
            .map(|b| 0.5 * b.0 * (b.3[0] * b.3[0] + b.3[1] * b.3[1]) + 0.5 * b.1 * b.4 * b.4)
            .sum();
        let want_v: f64 = bodies
            .iter()
            .map(|b| b.0 * (s.a[0] * b.2[0] + s.a[1] * b.2[1]))
            .sum();
        assert_close("T", n, t, want_t, 1e-12);
        assert_close("V", n, potential, want_v, 1e-12);

        let tau = inverse_dynamics(&x.k, &x.q, &x.qd, &x.qdd, &x.r, &x.rd, &x.a);
        let ne = oracle(&s, s.qd, s.th0_dot, s.qdd, s.a);
        let k = SVector::<f64, NK>::from_column_slice(&x.k.k);
        let yk = regressor(&x.q, &x.qd, &x.qdd, &x.r, &x.rd, &x.a) * k;
        let yb = base_regressor(&x.q, &x.qd, &x.qdd, &x.r, &x.rd, &x.a) * base_parameters(&x.k);
        for i in 0..NQ {
            assert_close("Y k", n, yk[i], tau[i], 1e-12);
            assert_close("Yb beta", n, yb[i], tau[i], 1e-12);
            assert_close("Y k against Newton–Euler", n, yk[i], ne[i], 1e-9);
        }
    }
}
