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
    "tests/fixtures/four_bar.toml",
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

/// The loops' mistakes, each refused with one diagnostic at its line: on the
/// four-bar fixture, one edit at a time.
#[test]
fn loop_mistakes_are_refused_at_their_text() {
    let rel = "tests/fixtures/four_bar.toml";
    let text = std::fs::read_to_string(root().join(rel)).unwrap();
    let line_of = |t: &str, needle: &str| t.lines().position(|l| l.contains(needle)).unwrap() + 1;
    // The two assembly modes' angles at the pose, for a `near` halfway between them.
    let g = lagrangen::generate(rel, text.as_bytes()).unwrap();
    let mut m = g.dynamics.model.clone();
    let mut modes = Vec::new();
    for _ in 0..2 {
        let mut v = lagrangen::internal::emit::picture::pose_values(&m);
        assert!(lagrangen::internal::front::loops::close_loops(&m, &mut v));
        let q3 = m.loops[0].sides[1].coordinate;
        modes.push(v[q3.index()]);
        m.loops[0].mode = -m.loops[0].mode;
    }
    let halfway = format!(
        "near = {{ q3 = {:?} }}",
        wrap(
            (modes[0] + modes[1]) / 2.0
                + if (modes[0] - modes[1]).abs() > std::f64::consts::PI {
                    std::f64::consts::PI
                } else {
                    0.0
                }
        )
    );
    let cases: Vec<(&str, String, &str, &str)> = vec![
        (
            "d = { value = 0.14",
            "d = { value = 0.45".into(),
            "cannot close at the [picture] pose",
            "a = { body",
        ),
        (
            "near = { q2 = -1.3, q3 = 0.3 }",
            "near = { q2x = -1.3 }".into(),
            "names `q2x`, which is not one of the loop's dependent coordinates (`q2`, `q3`) (did you mean `q2`?)",
            "near =",
        ),
        (
            "near = { q2 = -1.3, q3 = 0.3 }",
            halfway,
            "equally far from its two assembly modes",
            "near =",
        ),
        (
            "dependent = [\"q2\", \"q3\"]",
            "dependent = [\"q2\", \"q3\", \"q4\"]".into(),
            "3 dependent coordinates and 1 loop",
            "dependent =",
        ),
        (
            "drives = \"q1\"",
            "drives = \"q2\"".into(),
            "a dependent coordinate that a loop fixes; motors drive independent coordinates",
            "drives =",
        ),
        (
            "position = [\"d - c/2*sin(q3)\", \"c/2*cos(q3)\"]",
            "position = [\"d - c/2*sin(q3) + q2\", \"c/2*cos(q3)\"]".into(),
            "point `b` (on `rocker`) cannot close a dyad: it moves with 2 dependent coordinates",
            "b = { body",
        ),
        (
            "position = [\"d - c/2*sin(q3)\", \"c/2*cos(q3)\"]",
            "position = [\"d - c/2*sin(2*q3)\", \"c/2*cos(2*q3)\"]".into(),
            "it turns by a multiple of `q3`",
            "b = { body",
        ),
        (
            "pose = { q1 = 0.5 }",
            "pose = { q1 = 0.5, q2 = 0.1 }".into(),
            "is a dependent coordinate, which its loop fixes",
            "pose =",
        ),
        // Stretched straight at the pose: the crank's end (-a, 0) and the rocker's pivot
        // (d, 0) are b + c apart.
        (
            "d = { value = 0.14",
            "d = { value = 0.22".into(),
            "is singular at the [picture] pose: its two links are in line",
            "a = { body",
        ),
        (
            "from = \"pivot\"",
            "from = \"pivt\"".into(),
            "leg `reach` reaches from or to `pivt`, which is not a point of the model (did you mean `pivot`?)",
            "from =",
        ),
    ];
    for (from, to, message, at) in cases {
        assert!(text.contains(from), "the fixture has `{from}`");
        let mut edited = text.replacen(from, &to, 1);
        if message.contains("singular") {
            edited = edited.replacen(
                "pose = { q1 = 0.5 }",
                "pose = { q1 = 1.5707963267948966 }",
                1,
            );
        }
        let err = match lagrangen::generate(rel, edited.as_bytes()) {
            Ok(_) => panic!("`{to}` must be refused"),
            Err(e) => e.to_string(),
        };
        assert!(err.contains(message), "`{to}`: {err}");
        assert_eq!(
            err.matches("error:").count(),
            1,
            "one diagnostic for `{to}`: {err}"
        );
        let line = line_of(&edited, at);
        assert!(
            err.contains(&format!("{rel}:{line}:")),
            "`{to}` is reported at line {line}: {err}"
        );
    }
}

/// The unactuated five-bar leg and robot under gravity keep `T + V` (RK4 at
/// 1 ms for 1 s, lagrangen's `forward_dynamics` and `energy`), from about
/// hanging with the legs straight, where they swing for real without reaching
/// a singular pose (the closure oracle's energy test starts from the same).
#[test]
fn the_unactuated_five_bar_models_keep_their_energy_under_gravity() {
    use std::f64::consts::PI;
    for (rel, q, qd) in [
        (MODELS[0], vec![PI + 0.02, -PI - 0.2], vec![0.6, -0.4]),
        (
            MODELS[1],
            vec![0.1, PI - 0.05, PI + 0.2, -PI - 0.05],
            vec![0.3, -0.2, 0.1, 0.4],
        ),
    ] {
        let s = Subject::load(root(), rel);
        let mut st = s.states(0, 1).remove(0);
        st.u.iter_mut().for_each(|u| *u = 0.0);
        st.a = vec![0.0, 9.81];
        (st.q, st.qd) = (q, qd);
        let nq = s.nq();
        let energy = |x: &loop_checks::State| {
            let e = s.run("energy", x);
            (e[0][0] + e[1][0], e[0][0] + e[1][0].abs())
        };
        let f = |x: &loop_checks::State| (x.qd.clone(), s.run("forward_dynamics", x).remove(0));
        let (e0, scale) = energy(&st);
        let h = 1e-3;
        let mut worst: f64 = 0.0;
        for step in 1..=1000 {
            let at = |x: &loop_checks::State, (dq, dv): &(Vec<f64>, Vec<f64>), t: f64| {
                loop_checks::State {
                    q: (0..nq).map(|i| x.q[i] + t * dq[i]).collect(),
                    qd: (0..nq).map(|i| x.qd[i] + t * dv[i]).collect(),
                    ..x.clone()
                }
            };
            let k1 = f(&st);
            let k2 = f(&at(&st, &k1, h / 2.0));
            let k3 = f(&at(&st, &k2, h / 2.0));
            let k4 = f(&at(&st, &k3, h));
            for i in 0..nq {
                st.q[i] += h / 6.0 * (k1.0[i] + 2.0 * k2.0[i] + 2.0 * k3.0[i] + k4.0[i]);
                st.qd[i] += h / 6.0 * (k1.1[i] + 2.0 * k2.1[i] + 2.0 * k3.1[i] + k4.1[i]);
            }
            if step % 10 == 0 {
                worst = worst.max((energy(&st).0 - e0).abs() / scale);
            }
        }
        assert!(
            worst < 1e-6,
            "{rel}: T + V drifts by {worst:e} of its size in 1 s"
        );
        // It moved: the motion was not a rest.
        let moved = s.run("energy", &st)[0][0];
        assert!(moved > 1e-3 * scale, "{rel}: T = {moved:e} at the end");
    }
}

/// Several legs come in file order: the five-bar leg with a second leg from the
/// hip to the foot has the first leg's length and its angle turned by π, and
/// the Jacobian's rows `2 LEG + c` the first's, the angle's the same (a
/// direction and its opposite turn together).
#[test]
fn several_legs_come_in_file_order() {
    let rel = MODELS[0];
    let text = std::fs::read_to_string(root().join(rel)).unwrap();
    let two = format!("{text}\n[[leg]]\nname = \"back\"\nfrom = \"hip\"\nto = \"foot\"\n");
    let s = Subject::from_text(rel, &two);
    let header = s.g.c_header();
    assert!(header.contains("#define five_bar_leg_NL 2"), "P_NL");
    assert!(
        header.contains("#define five_bar_leg_LEG_LEG 0")
            && header.contains("#define five_bar_leg_LEG_BACK 1")
    );
    let nq = s.nq();
    for st in s.states(61, 10) {
        let leg = s.run("leg", &st).remove(0);
        let j = s.run("leg_jacobian", &st).remove(0);
        assert_close(leg[2], leg[0], 1e-14, "the lengths");
        assert_close(
            wrap(leg[3] - leg[1] - std::f64::consts::PI),
            0.0,
            1e-12,
            "the angles, π apart",
        );
        for c in 0..nq {
            assert_close(j[2 * nq + c], j[c], 1e-12, "dL/dq");
            assert_close(j[3 * nq + c], j[nq + c], 1e-12, "dphi/dq");
        }
    }
}
