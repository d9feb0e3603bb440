//! Models with closed loops: every emitted function of the five-bar leg and of
//! the whole five-bar wheel-legged robot (fixtures, copies of `model/`'s), in
//! both assembly modes, against references that lagrangen's reduction does not
//! share: the closure oracle (`support/closure_oracle.rs`: Newton iteration with
//! continuation on the open tree's loop equations, Kane's method on the tree,
//! no closed form), the firmware's five-bar formulas (`support/five_bar.rs`),
//! the checks of `support/loop_checks.rs` (identities, central differences,
//! energy conservation, rank) and the C header in `double` and `float`.

#[path = "support/closure_oracle.rs"]
mod closure_oracle;
#[path = "support/five_bar.rs"]
mod five_bar;
#[path = "support/loop_checks.rs"]
mod loop_checks;

lagrangen_macros::model!("tests/fixtures/five_bar_leg.toml");

use closure_oracle::{ClosureOracle, State as OracleState, wrap};
use loop_checks::{Subject, assert_close};

/// The loop models under test (copies of `model/`'s, so that editing a value
/// there does not change what is tested).
const MODELS: &[&str] = &[
    "tests/fixtures/five_bar_leg.toml",
    "tests/fixtures/five_bar_wheel_legged.toml",
];

fn root() -> &'static std::path::Path {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A fixture's text in its own assembly mode, and in the other: `near` moved
/// to the other solution at the picture's pose.
fn both_modes(rel: &str) -> [(String, String); 2] {
    let text = std::fs::read_to_string(root().join(rel)).unwrap();
    let g = lagrangen::generate(rel, text.as_bytes()).unwrap();
    let mut m = g.dynamics.model.clone();
    for l in &mut m.loops {
        l.mode = -l.mode;
    }
    let mut values = lagrangen::internal::emit::picture::pose_values(&m);
    assert!(lagrangen::internal::front::loops::close_loops(
        &m,
        &mut values
    ));
    let mut other = String::new();
    for line in text.lines() {
        if line.trim_start().starts_with("near = {") {
            let l = m
                .loops
                .iter()
                .find(|l| {
                    l.sides
                        .iter()
                        .all(|s| line.contains(&format!("{} =", m.symbols.name(s.coordinate))))
                })
                .expect("a loop's near");
            let entries: Vec<String> = l
                .sides
                .iter()
                .map(|s| {
                    format!(
                        "{} = {:?}",
                        m.symbols.name(s.coordinate),
                        values[s.coordinate.index()]
                    )
                })
                .collect();
            other.push_str(&format!("near = {{ {} }}\n", entries.join(", ")));
        } else {
            other.push_str(line);
            other.push('\n');
        }
    }
    assert_ne!(text, other, "{rel}: the other mode's text differs");
    [
        (rel.to_string(), text),
        (format!("{rel} (other mode)"), other),
    ]
}

fn subjects() -> Vec<(Subject, ClosureOracle)> {
    MODELS
        .iter()
        .flat_map(|rel| both_modes(rel))
        .map(|(rel, text)| (Subject::from_text(&rel, &text), ClosureOracle::new(&text)))
        .collect()
}

#[test]
fn every_loop_fixture_passes_the_loop_checks() {
    for (s, _) in subjects() {
        s.check_all();
    }
}

/// Every function against the closure oracle at states near the pose, in both
/// assembly modes (the oracle's Newton iteration starts from `near`).
#[test]
fn every_function_agrees_with_the_closure_oracle() {
    const TOL: f64 = 1e-9;
    for (s, o) in subjects() {
        let (nq, nu) = (s.nq(), s.nu());
        for (n, st) in s.states(31, 8).into_iter().enumerate() {
            let os = OracleState {
                params: o.values(),
                q: st.q.clone(),
                qd: st.qd.clone(),
                qdd: st.qdd.clone(),
                r: Vec::new(),
                rd: Vec::new(),
                a: st.a.clone(),
            };
            let c = o.close(&os.params, &os.q, &os.r);
            let (m, cc, g) = o.parts_at(&c, &os);
            let (t, v) = o.energy_at(&c, &os);
            let legs: Vec<f64> = o.legs_at(&c).into_iter().flatten().collect();
            let want: Vec<(&str, Vec<f64>)> = vec![
                ("closure", c.dep.clone()),
                ("inverse_dynamics", o.tau_at(&c, &os)),
                ("dynamics", [m.clone(), cc.clone(), g.clone()].concat()),
                ("mass_matrix", m),
                ("coriolis", cc),
                ("gravity", g),
                ("actuation", o.actuation_at(&c)),
                ("forward_dynamics", o.forward_dynamics_at(&c, &os, &st.u)),
                ("points", o.point_positions_at(&c)),
                ("point_jacobians", o.point_jacobians_at(&c)),
                ("point_bias", o.point_bias(&os)),
                ("energy", vec![t, v]),
                ("leg", legs),
                (
                    "leg_jacobian",
                    o.leg_jacobians_exact(&os.params, &os.q, &os.r),
                ),
            ];
            for (name, want) in want {
                let got: Vec<f64> = s.run(name, &st).into_iter().flatten().collect();
                assert_eq!(
                    got.len(),
                    want.len(),
                    "{}: {name} has {} values",
                    s.rel,
                    want.len()
                );
                for (j, (g, w)) in got.iter().zip(&want).enumerate() {
                    let (g, w) = match name {
                        // Angles compare modulo 2π.
                        "closure" => (*g, g + wrap(w - g)),
                        _ => (*g, *w),
                    };
                    assert_close(
                        g,
                        w,
                        TOL,
                        &format!("{}, state {n}: {name}[{j}] against the oracle", s.rel),
                    );
                }
            }
            let _ = (nq, nu);
        }
    }
}

/// The five-bar leg's `leg` against the closed-form formulas of balance-robot
/// firmware (`A0`, `B0`, `C0`, the half-angle `atan2`), in their convention:
/// angles from the horizontal, y down, the rear motor at the origin.
#[test]
fn the_five_bar_leg_is_the_firmware_virtual_leg() {
    let rel = MODELS[0];
    let s = Subject::load(root(), rel);
    let o = ClosureOracle::new(&std::fs::read_to_string(root().join(rel)).unwrap());
    let [l1, l2, l3, l4, l5] = ["l1", "l2", "l3", "l4", "l5"].map(|p| o.value(p));
    for (n, st) in s.states(41, 20).into_iter().enumerate() {
        let leg = s.run("leg", &st).remove(0);
        let (fw1, fw4) = (
            five_bar::angle_to_firmware(st.q[0]),
            five_bar::angle_to_firmware(st.q[1]),
        );
        let (l0, phi0) = five_bar::virtual_leg(l1, l2, l3, l4, l5, fw1, fw4);
        assert_close(leg[0], l0, 1e-12, &format!("{rel}, state {n}: L"));
        let phi = five_bar::leg_angle_from_firmware(phi0);
        assert_close(
            leg[1],
            leg[1] + wrap(phi - leg[1]),
            1e-12,
            &format!("{rel}, state {n}: phi"),
        );
    }
}

/// Each fixture's header, generated afresh, compiled and run in `double` and
/// `float` against the programs.
#[test]
fn every_loop_fixtures_header_computes_what_its_programs_do() {
    let scratch = std::env::temp_dir().join(format!("lagrangen-loops-{}", std::process::id()));
    for rel in MODELS {
        let s = Subject::load(root(), rel);
        let name = &s.g.dynamics.model.name;
        let dir = scratch.join(name);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(format!("{name}.h")), s.g.c_header()).unwrap();
        s.check_header(&dir, &scratch);
    }
    let _ = std::fs::remove_dir_all(&scratch);
}

/// The proc-macro's module of the five-bar leg computes what the programs do
/// (the same straight-line code: to rounding), for the loop's own functions
/// and the reduced ones.
#[test]
fn the_proc_macros_loop_module_computes_what_the_programs_do() {
    use nalgebra::SVector;
    let s = Subject::load(root(), MODELS[0]);
    let k = five_bar_leg::coeffs(&five_bar_leg::PARAMS);
    assert_eq!(k.k.to_vec(), s.k);
    let r = SVector::<f64, 0>::zeros();
    for st in s.states(51, 10) {
        let q = SVector::<f64, { five_bar_leg::NQ }>::from_column_slice(&st.q);
        let qd = SVector::<f64, { five_bar_leg::NQ }>::from_column_slice(&st.qd);
        let u = SVector::<f64, { five_bar_leg::NU }>::from_column_slice(&st.u);
        let a = SVector::<f64, { five_bar_leg::NA }>::from_column_slice(&st.a);
        let row_major = |m: &dyn Fn(usize, usize) -> f64, rows: usize, cols: usize| -> Vec<f64> {
            (0..rows)
                .flat_map(|i| (0..cols).map(move |j| m(i, j)))
                .collect()
        };
        let closure = five_bar_leg::closure(&k, &q, &r);
        let leg = five_bar_leg::leg(&k, &q, &r);
        let j = five_bar_leg::leg_jacobian(&k, &q, &r);
        let m = five_bar_leg::mass_matrix(&k, &q, &r);
        let fd = five_bar_leg::forward_dynamics(&k, &q, &qd, &u, &r, &r, &a);
        let got: Vec<(&str, Vec<f64>)> = vec![
            ("closure", closure.iter().copied().collect()),
            ("leg", row_major(&|i, c| leg[(i, c)], five_bar_leg::NL, 2)),
            (
                "leg_jacobian",
                row_major(&|i, c| j[(i, c)], 2 * five_bar_leg::NL, five_bar_leg::NQ),
            ),
            (
                "mass_matrix",
                row_major(&|i, c| m[(i, c)], five_bar_leg::NQ, five_bar_leg::NQ),
            ),
            ("forward_dynamics", fd.iter().copied().collect()),
        ];
        for (name, got) in got {
            let want: Vec<f64> = s.run(name, &st).into_iter().flatten().collect();
            assert_eq!(got.len(), want.len(), "{name}");
            for (g, w) in got.iter().zip(&want) {
                assert_close(*g, *w, 1e-13, &format!("the macro's {name}"));
            }
        }
    }
}
