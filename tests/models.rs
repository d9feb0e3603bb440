//! The models besides the biped, each against an independent reference: the
//! cart-pole against its hand-derived closed form, the planar N-link chains
//! (N = 2 … 10) against Newton–Euler, and the biped written with explicit bodies
//! against the chain version. Each uses a frozen fixture from `tests/fixtures/`;
//! what holds for every model in `model/` is in `tests/every_model.rs`.

lagrangen_macros::model!("tests/fixtures/cart_pole.toml");
lagrangen_macros::model!("tests/fixtures/planar_chain_3.toml");

#[path = "support/newton_euler.rs"]
mod newton_euler;

use lagrangen::Arg;
use nalgebra::{SVector, Vector2};
use newton_euler::{BaseMotion, Link, SplitMix64, inverse_dynamics};
use std::path::Path;

fn model(path: &str) -> lagrangen::Generated {
    let bytes = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).unwrap();
    lagrangen::generate(path, &bytes).unwrap_or_else(|e| panic!("{e}"))
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0)
}

#[test]
fn explicit_bodies_give_exactly_the_chain_normal_form() {
    let (chain, bodies) = (
        model("tests/fixtures/wheeled_biped.toml").dynamics,
        model("tests/fixtures/wheeled_biped_bodies.toml").dynamics,
    );
    assert_eq!(chain.energies().unwrap(), bodies.energies().unwrap());
    assert_eq!(chain.mass_matrix().unwrap(), bodies.mass_matrix().unwrap());
    assert_eq!(chain.input_matrix, bodies.input_matrix);
    assert_eq!(chain.centrifugal().unwrap(), bodies.centrifugal().unwrap());
}

/// The cart-pole by hand: with the pole's centre of mass at (x − lc sin θ, lc cos θ),
/// T = ½(mc + mp)ẋ² − mp lc cos θ ẋ θ̇ + ½(Ip + mp lc²)θ̇² and V = (mc + mp) a1 x +
/// mp lc (a2 cos θ − a1 sin θ), so
/// tau_x = (mc + mp)ẍ − mp lc cos θ θ̈ + mp lc sin θ θ̇² + (mc + mp) a1,
/// tau_θ = −mp lc cos θ ẍ + (Ip + mp lc²)θ̈ − mp lc (a1 cos θ + a2 sin θ).
#[test]
fn cart_pole_matches_its_closed_form() {
    use cart_pole as cp;
    let mut rng = SplitMix64::new(11);
    for _ in 0..100 {
        let p = cp::Params {
            mc: rng.uniform(0.1, 5.0),
            mp: rng.uniform(0.1, 5.0),
            Ip: rng.uniform(0.001, 0.5),
            lc: rng.uniform(0.05, 1.0),
        };
        let k = cp::coeffs(&p);
        let mut v = |n: f64| Vector2::new(rng.uniform(-n, n), rng.uniform(-n, n));
        let (q, qd, qdd, a) = (v(3.2), v(6.0), v(20.0), v(15.0));
        let (none, th, thd) = (SVector::<f64, 0>::zeros(), q[1], qd[1]);
        let (s, c) = th.sin_cos();
        let want = Vector2::new(
            (p.mc + p.mp) * qdd[0] - p.mp * p.lc * c * qdd[1]
                + p.mp * p.lc * s * thd * thd
                + (p.mc + p.mp) * a[0],
            -p.mp * p.lc * c * qdd[0] + (p.Ip + p.mp * p.lc * p.lc) * qdd[1]
                - p.mp * p.lc * (a[0] * c + a[1] * s),
        );
        let tau = cp::inverse_dynamics(&k, &q, &qd, &qdd, &none, &none, &a);
        for i in 0..2 {
            assert!(
                close(tau[i], want[i], 1e-12),
                "tau[{i}] = {} but the closed form gives {}",
                tau[i],
                want[i]
            );
        }
        let (m, cc, g) = cp::dynamics(&k, &q, &qd, &none, &none);
        assert!(close(m[(0, 1)], -p.mp * p.lc * c, 1e-12) && close(m[(0, 0)], p.mc + p.mp, 1e-12));
        assert!(close(cc[0], p.mp * p.lc * s * thd * thd, 1e-12) && cc[1] == 0.0);
        assert!(close(g[(1, 1)], -p.mp * p.lc * s, 1e-12) && g[(0, 1)] == 0.0);
    }
}

/// The chain fixture is what `cargo xtask chain 3` writes.
#[test]
fn chain_fixture_is_the_generators_output() {
    let fixture = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/planar_chain_3.toml"),
    )
    .unwrap();
    assert!(
        fixture == lagrangen::planar_chain(3).unwrap(),
        "run `cargo xtask chain 3 > tests/fixtures/planar_chain_3.toml`"
    );
}

/// Every chain length derives, builds its programs and emits; the straight-line
/// `inverse_dynamics` and `dynamics` programs agree with Newton–Euler on a fixed base.
#[test]
fn planar_chains_up_to_ten_links_match_newton_euler() {
    let mut rng = SplitMix64::new(2024);
    for n in 2..=10 {
        let text = lagrangen::planar_chain(n).unwrap();
        let g = lagrangen::generate("planar_chain.toml", text.as_bytes())
            .unwrap_or_else(|e| panic!("N = {n}: {e}"));
        assert!(
            g.c_header()
                .contains(&format!("planar_chain_{n}_inverse_dynamics("))
        );
        assert!(g.rust_module().contains("pub fn inverse_dynamics"));
        for _ in 0..10 {
            let links: Vec<Link> = (0..n)
                .map(|_| Link {
                    mass: rng.uniform(0.1, 5.0),
                    inertia: rng.uniform(0.001, 0.5),
                    length: rng.uniform(0.05, 1.0),
                    com: rng.uniform(0.01, 1.0),
                })
                .collect();
            // Parameters in the model's order: m, I, l (not for the last link), d per link.
            let mut params = Vec::new();
            for (k, l) in links.iter().enumerate() {
                params.extend([l.mass, l.inertia]);
                if k + 1 < n {
                    params.push(l.length);
                }
                params.push(l.com);
            }
            let k = &g.programs.coeffs.eval(|_, i| params[i])[0];
            let mut vec = |s: f64| (0..n).map(|_| rng.uniform(-s, s)).collect::<Vec<f64>>();
            let (q, qd, qdd) = (vec(3.2), vec(6.0), vec(20.0));
            let a = [rng.uniform(-15.0, 15.0), rng.uniform(-15.0, 15.0)];
            let input = |arg: Arg, i: usize| match arg {
                Arg::Coeff => k[i],
                Arg::Q => q[i],
                Arg::Qd => qd[i],
                Arg::Qdd => qdd[i],
                Arg::A => a[i],
                _ => unreachable!("a fixed-base chain has no prescribed coordinates"),
            };
            let base = BaseMotion {
                th0: 0.0,
                th0_dot: 0.0,
                th0_ddot: 0.0,
                ax: a[0],
                ay: a[1] - 9.81,
                g: 9.81,
            };
            let want = inverse_dynamics(&links, &base, &q, &qd, &qdd);
            let tau = &g.programs.program("inverse_dynamics").unwrap().eval(input)[0];
            let mcg = g.programs.program("dynamics").unwrap().eval(input);
            for i in 0..n {
                let assembled = (0..n).map(|j| mcg[0][i * n + j] * qdd[j]).sum::<f64>()
                    + mcg[1][i]
                    + (0..2).map(|j| mcg[2][i * 2 + j] * a[j]).sum::<f64>();
                assert!(
                    close(tau[i], want[i], 1e-11),
                    "N = {n}, tau[{i}]: {} vs Newton–Euler {}",
                    tau[i],
                    want[i]
                );
                assert!(
                    close(assembled, want[i], 1e-11),
                    "N = {n}, (M q̈ + C + G a)[{i}]: {assembled} vs {}",
                    want[i]
                );
            }
        }
    }
}

/// Deriving in the velocity basis (the fast route) gives exactly the normal form
/// of the derivation in the model's own coordinates, and each fixture takes the
/// route it should: the chains on the fast one, the cart-pole (a prismatic
/// coordinate outside sin/cos) in its own coordinates. (Without the route check the
/// test would compare a route with itself if the fast one silently fell back.)
/// `tests/every_model.rs` checks the agreement for every model in `model/`.
#[test]
fn both_derivation_routes_agree_exactly() {
    let fixtures = |name: &str| {
        let rel = format!("tests/fixtures/{name}.toml");
        let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(&rel));
        (rel, text.unwrap())
    };
    let mut texts: Vec<(String, String, bool)> = [
        ("wheeled_biped", true),
        ("wheeled_biped_bodies", true),
        ("planar_chain_3", true),
        ("cart_pole", false),
    ]
    .into_iter()
    .map(|(name, fast)| {
        let (rel, text) = fixtures(name);
        (rel, text, fast)
    })
    .collect();
    texts.push(("chain 6".into(), lagrangen::planar_chain(6).unwrap(), true));
    for (name, text, in_basis) in texts {
        let fast = lagrangen::derive(lagrangen::load(&name, text.as_bytes()).unwrap()).unwrap();
        let reference = lagrangen::internal::mechanics::derive_in_model_coordinates(
            lagrangen::load(&name, text.as_bytes()).unwrap(),
        )
        .unwrap();
        assert_eq!(fast.derived_in_basis(), in_basis, "{name}: route");
        assert!(!reference.derived_in_basis());
        assert_eq!(
            fast.mass_matrix().unwrap(),
            reference.mass_matrix().unwrap(),
            "{name}: M"
        );
        assert_eq!(fast.input_matrix, reference.input_matrix, "{name}: G");
        assert_eq!(
            fast.centrifugal().unwrap(),
            reference.centrifugal().unwrap(),
            "{name}: H"
        );
    }
}

/// A point mass in a field, described in the rotated velocity basis
/// `w = (ẋ + ẏ, ẋ − ẏ)`. By hand: `T = ½m(ẋ² + ẏ²)` and `V = m(a1 x + a2 y)`, so
/// `M = m·I`, `C = 0` and `G = m·I`. `H` is zero, and each `C` entry is a
/// combination of zeros that cancels: the programs must still build.
#[test]
fn a_basis_whose_combinations_cancel_gives_zero_coriolis() {
    let text = r#"
name = "point"
title = "Point mass"

[coordinates]
generalized = ["x", "y"]

[parameters]
m = { value = 2.0, unit = "kg", description = "mass" }

[field]
components = ["a1", "a2"]

[dynamics]
inputs = ["a1", "a2"]
velocity_basis = ["x_dot + y_dot", "x_dot - y_dot"]

[[body]]
name = "point"
mass = "m"
inertia = "0"
angle = "0"
position = ["x", "y"]
"#;
    let g = lagrangen::generate("point.toml", text.as_bytes()).unwrap_or_else(|e| panic!("{e}"));
    let p = &g.programs;
    let m: f64 = 2.0;
    let input = |a: Arg, i: usize| match a {
        Arg::Coeff => p.coefficients[i].terms().fold(0.0, |acc, (k, c)| {
            // Each coefficient is a rational times a power of `m`.
            let degree: u32 = k.mono.0.iter().map(|&(_, e)| e).sum();
            acc + c.to_f64() * m.powi(degree as i32)
        }),
        _ => 0.7 + i as f64,
    };
    let out = p.program("dynamics").unwrap().eval(input);
    assert_eq!(out[0], [m, 0.0, 0.0, m], "M");
    assert_eq!(out[1], [0.0, 0.0], "C");
    assert_eq!(out[2], [m, 0.0, 0.0, m], "G");
}

/// The emitted Rust module of the 3-link chain (a `G` of 3 × 2, not square like
/// the biped's) against Newton–Euler, in `f64` and `f32`: `inverse_dynamics`, and
/// `M q̈ + C + G a` assembled from `dynamics`.
#[test]
fn chain_module_matches_newton_euler() {
    use planar_chain_3 as chain;
    let mut rng = SplitMix64::new(31);
    for _ in 0..100 {
        let links: Vec<Link> = (0..3)
            .map(|_| Link {
                mass: rng.uniform(0.1, 5.0),
                inertia: rng.uniform(0.001, 0.5),
                length: rng.uniform(0.05, 1.0),
                com: rng.uniform(0.01, 1.0),
            })
            .collect();
        let p = chain::Params {
            m1: links[0].mass,
            I1: links[0].inertia,
            l1: links[0].length,
            d1: links[0].com,
            m2: links[1].mass,
            I2: links[1].inertia,
            l2: links[1].length,
            d2: links[1].com,
            m3: links[2].mass,
            I3: links[2].inertia,
            d3: links[2].com,
        };
        let mut v = |s: f64| SVector::<f64, 3>::from_fn(|_, _| rng.uniform(-s, s));
        let (q, qd, qdd) = (v(3.2), v(6.0), v(20.0));
        let a = Vector2::new(rng.uniform(-15.0, 15.0), rng.uniform(-15.0, 15.0));
        let base = BaseMotion {
            th0: 0.0,
            th0_dot: 0.0,
            th0_ddot: 0.0,
            ax: a[0],
            ay: a[1] - 9.81,
            g: 9.81,
        };
        let want = inverse_dynamics(&links, &base, q.as_slice(), qd.as_slice(), qdd.as_slice());
        let none = SVector::<f64, 0>::zeros();
        let k = chain::coeffs(&p);
        let tau = chain::inverse_dynamics(&k, &q, &qd, &qdd, &none, &none, &a);
        let (m, c, g) = chain::dynamics(&k, &q, &qd, &none, &none);
        let assembled = m * qdd + c + g * a;
        // f32: the same call in single precision, against the f64 reference.
        let k32 = chain::coeffs(&chain::Params::<f32>::from_f64(&p));
        let f = |x: SVector<f64, 3>| x.map(|e| e as f32);
        let none32 = SVector::<f32, 0>::zeros();
        let tau32 = chain::inverse_dynamics(
            &k32,
            &f(q),
            &f(qd),
            &f(qdd),
            &none32,
            &none32,
            &a.map(|e| e as f32),
        );
        for i in 0..3 {
            assert!(
                close(tau[i], want[i], 1e-12),
                "tau[{i}]: {} against {}",
                tau[i],
                want[i]
            );
            assert!(
                close(assembled[i], want[i], 1e-12),
                "M q̈ + C + G a [{i}]: {} against {}",
                assembled[i],
                want[i]
            );
            assert!(
                close(f64::from(tau32[i]), want[i], 1e-4),
                "f32 tau[{i}]: {} against {}",
                tau32[i],
                want[i]
            );
        }
    }
}

/// The telescoping pendulum (tip at `(−e sin θ, e cos θ)`, `e` a coordinate) by hand:
/// `T = ½ m (ė² + e² θ̇²) + ½ I θ̇²`, so `C_θ = 2 m e ė θ̇` and `C_e = −m e θ̇²`. The
/// cross term needs more than the angular velocity `θ̇`: the chosen basis is
/// `(θ̇, ė, θ̇ + ė)`, and no two squares could do (`span{θ̇², w²}` never holds `θ̇ė`).
/// With only `θ̇` declared, the error names the term and suggests the two entries.
const TELESCOPE: &str = r#"
name = "telescope"
[coordinates]
generalized = ["th", "e"]
[parameters]
m = { value = 1.5, unit = "kg", description = "tip mass" }
I = { value = 0.02, unit = "kg m^2", description = "tip inertia" }
[dynamics]
inputs = []
[[body]]
name = "tip"
mass = "m"
inertia = "I"
angle = "th"
position = ["-e*sin(th)", "e*cos(th)"]
"#;

#[test]
fn a_cross_term_gets_the_smallest_basis_that_expresses_it() {
    let g = lagrangen::generate("telescope.toml", TELESCOPE.as_bytes())
        .unwrap_or_else(|e| panic!("{e}"));
    let d = &g.dynamics;
    let basis: Vec<String> = d
        .model
        .velocity_basis
        .iter()
        .map(|w| w.linear_text(&d.model.symbols))
        .collect();
    assert_eq!(basis, ["th_dot", "e_dot", "th_dot + e_dot"]);
    let s = &d.model.symbols;
    let mut rng = SplitMix64::new(5);
    for _ in 0..20 {
        let mut v = vec![0.0; s.len()];
        let mut set = |name: &str, x: f64| v[s.lookup(name).unwrap().index()] = x;
        let (m, e, thd, ed) = (
            rng.uniform(0.1, 3.0),
            rng.uniform(-2.0, 2.0),
            rng.uniform(-3.0, 3.0),
            rng.uniform(-3.0, 3.0),
        );
        set("m", m);
        set("I", rng.uniform(0.0, 1.0));
        set("th", rng.uniform(-3.0, 3.0));
        set("e", e);
        set("th_dot", thd);
        set("e_dot", ed);
        let c = d.coriolis().unwrap();
        assert!(close(c[0].eval(&v), 2.0 * m * e * ed * thd, 1e-12));
        assert!(close(c[1].eval(&v), -m * e * thd * thd, 1e-12));
    }
    let why = d
        .basis_choice
        .explanation(&d.model, &|x| x.to_string())
        .unwrap();
    assert!(
        why.contains("(th_dot), then e_dot, th_dot + e_dot") && why.contains("th_dot·e_dot"),
        "{why}"
    );
    assert!(g.c_header().contains(&why));

    let declared = TELESCOPE.replace("inputs = []", "inputs = []\nvelocity_basis = [\"th_dot\"]");
    let e = lagrangen::generate("telescope.toml", declared.as_bytes()).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("declared velocity basis: its `th_dot·e_dot` term (in the row of `th`) is no combination"),
        "{text}"
    );
    assert!(
        text.contains("add \"e_dot\", \"th_dot + e_dot\" to `velocity_basis`"),
        "{text}"
    );
    assert!(
        text.contains("velocity_basis = [\"th_dot\"]"),
        "the caret is under the declared basis:\n{text}"
    );
}

/// Two bodies turning opposite ways (`φ` and `−φ`): their angular velocities have
/// the same square, and the default basis keeps one of them instead of failing as
/// "not independent".
#[test]
fn opposite_angular_velocities_give_one_basis_entry() {
    let text = r#"
name = "gears"
[coordinates]
generalized = ["phi", "x"]
[parameters]
m = { value = 1.0, unit = "kg", description = "mass" }
I1 = { value = 0.1, unit = "kg m^2", description = "inertia" }
I2 = { value = 0.2, unit = "kg m^2", description = "inertia" }
[dynamics]
inputs = []
[[body]]
name = "a"
mass = "m"
inertia = "I1"
angle = "phi"
position = ["x", "0"]
[[body]]
name = "b"
mass = "m"
inertia = "I2"
angle = "-phi"
position = ["x + cos(phi)", "sin(phi)"]
"#;
    let g = lagrangen::generate("gears.toml", text.as_bytes()).unwrap_or_else(|e| panic!("{e}"));
    let d = &g.dynamics;
    assert_eq!(
        d.model.velocity_basis.len(),
        1,
        "{:?}",
        d.model.velocity_basis
    );
}
