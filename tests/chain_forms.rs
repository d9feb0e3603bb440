//! The two forms of `inverse_dynamics` and of `forward_dynamics`: the closed forms
//! (`M q̈ + C + G a`, the factorisation of `M`) and, for a chain, the unrolled
//! recursive passes (Newton–Euler, articulated body). For every model in `model/`
//! and the planar chains of 2 to 12 links, both forms (each with its own `coeffs`)
//! agree with each other and with the independent oracle (`support/oracle.rs`,
//! Kane's equations by Taylor arithmetic, its forward dynamics by Gaussian
//! elimination); the recursive passes apply to every chain model on a fixed base;
//! the emitted form is the cheaper; and from 6 links the Newton–Euler pass stays
//! within 40 N additions and multiplications, the articulated-body pass within
//! 100 N and N divisions. The recursive passes of chains of 16 to 30 links, built
//! alone, against the oracle too.

#[path = "support/model_checks.rs"]
mod model_checks;

use lagrangen::internal::program::{Arg, ChainForm, Programs, build_with};
use model_checks::oracle::State;
use model_checks::{Subject, serial_model_files};
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn tau(p: &Programs, s: &State) -> Vec<f64> {
    let k = &p.coeffs.eval(|_, i| s.params[i])[0];
    p.program("inverse_dynamics")
        .unwrap()
        .eval(|arg, i| match arg {
            Arg::Coeff => k[i],
            Arg::Q => s.q[i],
            Arg::Qd => s.qd[i],
            Arg::Qdd => s.qdd[i],
            Arg::R => s.r[i],
            Arg::Rd => s.rd[i],
            Arg::A => s.a[i],
            other => unreachable!("inverse_dynamics reads no {other:?}"),
        })[0]
        .clone()
}

fn qdd(p: &Programs, s: &State, u: &[f64]) -> Vec<f64> {
    let k = &p.coeffs.eval(|_, i| s.params[i])[0];
    p.program("forward_dynamics")
        .unwrap()
        .eval(|arg, i| match arg {
            Arg::Coeff => k[i],
            Arg::Q => s.q[i],
            Arg::Qd => s.qd[i],
            Arg::U => u[i],
            Arg::R => s.r[i],
            Arg::Rd => s.rd[i],
            Arg::A => s.a[i],
            other => unreachable!("forward_dynamics reads no {other:?}"),
        })[0]
        .clone()
}

fn linearization(p: &Programs, s: &State, u: &[f64]) -> Vec<Vec<f64>> {
    let k = &p.coeffs.eval(|_, i| s.params[i])[0];
    p.program("linearize").unwrap().eval(|arg, i| match arg {
        Arg::Coeff => k[i],
        Arg::Q => s.q[i],
        Arg::Qd => s.qd[i],
        Arg::U => u[i],
        Arg::R => s.r[i],
        Arg::Rd => s.rd[i],
        Arg::A => s.a[i],
        other => unreachable!("linearize reads no {other:?}"),
    })
}

fn note(p: &Programs) -> Option<String> {
    note_of(p, "inverse_dynamics")
}

fn note_of(p: &Programs, name: &str) -> Option<String> {
    p.functions
        .iter()
        .find(|f| f.spec.name == name)
        .and_then(|f| f.note.clone())
}

/// Both forms of one model against each other and the oracle; whether the
/// Newton–Euler pass applied.
fn check(subject: &Subject) -> bool {
    let rel = &subject.rel;
    let d = &subject.generated.dynamics;
    let closed = build_with(d, ChainForm::ClosedForm).unwrap();
    let recursive = build_with(d, ChainForm::Recursive).unwrap();
    let applied = note(&recursive).is_some_and(|n| n.contains("Newton–Euler pass over"));
    for (n, s) in subject.states(17).iter().enumerate() {
        let want = subject.oracle.tau(s);
        let (a, b) = (tau(&closed, s), tau(&recursive, s));
        for i in 0..want.len() {
            let scale = want[i].abs().max(1.0);
            assert!(
                (a[i] - want[i]).abs() <= 1e-9 * scale && (b[i] - want[i]).abs() <= 1e-9 * scale,
                "{rel}, state {n}: tau[{i}]: closed form {:e}, Newton–Euler {:e}, the oracle {:e}",
                a[i],
                b[i],
                want[i]
            );
        }
    }
    // Forward dynamics: both forms against the oracle's own solve, relative to
    // the condition number of M (both are backward stable to ~1e-14).
    let nq = d.nq();
    let mut rng = model_checks::oracle_rng(23);
    for (n, s) in subject.states(19).iter().enumerate() {
        let u: Vec<f64> = (0..d.nu()).map(|_| rng(5.0)).collect();
        let want = subject.oracle.forward_dynamics(s, &u);
        let (m, _, _) = subject.oracle.parts(s);
        let eig = nalgebra::DMatrix::from_row_slice(nq, nq, &m).symmetric_eigenvalues();
        let kappa = eig.amax() / eig.min();
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let scale = norm(&want).max(1.0) * 1e-9_f64.max(1e-14 * kappa);
        for (form, got) in [
            ("closed", qdd(&closed, s, &u)),
            ("recursive", qdd(&recursive, s, &u)),
        ] {
            let error: Vec<f64> = got.iter().zip(&want).map(|(a, b)| a - b).collect();
            assert!(
                norm(&error) <= scale,
                "{rel}, state {n}: {form} forward_dynamics {got:?}, the oracle {want:?} (cond M {kappa:e})"
            );
        }
    }
    // The linearisation through the articulated-body pass and through the
    // factorisation of M: the same qdd, A and Bx (each is checked against
    // finite differences of forward_dynamics by `check_linearization`).
    let mut rng = model_checks::oracle_rng(29);
    for (n, s) in subject.states(31).iter().enumerate() {
        let u: Vec<f64> = (0..d.nu()).map(|_| rng(5.0)).collect();
        let (m, _, _) = subject.oracle.parts(s);
        let eig = nalgebra::DMatrix::from_row_slice(nq, nq, &m).symmetric_eigenvalues();
        let kappa = eig.amax() / eig.min();
        let (a, b) = (
            linearization(&closed, s, &u),
            linearization(&recursive, s, &u),
        );
        for (o, (x, y)) in a.iter().zip(&b).enumerate() {
            for (j, (p, q)) in x.iter().zip(y).enumerate() {
                // Both are backward stable: rounding grows with the condition of M.
                assert!(
                    (p - q).abs() <= p.abs().max(q.abs()).max(1.0) * 1e-13 * kappa.max(100.0),
                    "{rel}, state {n}: linearize output {o}[{j}]: factorisation {p:e}, articulated {q:e} (cond M {kappa:e})"
                );
            }
        }
    }
    // From ten links on only the articulated-body linearisation is built for
    // the front ends: it must be the cheaper there, by a growing margin.
    let linearize_cost = |p: &Programs| {
        let c = p.program("linearize").unwrap().count();
        c.add + c.mul + c.neg + 20 * (c.sin + c.cos + c.div)
    };
    if nq >= 10 && note_of(&recursive, "linearize").is_some() {
        let (c, r) = (linearize_cost(&closed), linearize_cost(&recursive));
        assert!(
            r < c && (c - r) * 100 >= (nq - 10) * c,
            "{rel}: the articulated-body linearisation takes {r}, the factorisation {c}"
        );
    }
    // What the front ends use is the cheaper of the two, for every function
    // with two forms.
    for name in ["inverse_dynamics", "forward_dynamics", "linearize"] {
        let cost = |p: &Programs| {
            let c = p.program(name).unwrap().count();
            c.add + c.mul + c.neg + 20 * (c.sin + c.cos + c.div)
        };
        assert_eq!(
            cost(&subject.generated.programs),
            cost(&closed).min(cost(&recursive)),
            "{rel}: the emitted {name} is the cheaper form"
        );
    }
    applied
}

/// Whatever a user put in `model/`: both forms agree with the oracle.
#[test]
fn both_forms_agree_with_the_oracle_for_every_model() {
    for rel in serial_model_files(root()) {
        check(&Subject::load(root(), &rel));
    }
}

/// Where the recursive passes apply, on the frozen fixtures: chains on a fixed or
/// only turning base, not explicit bodies or a rolling base.
#[test]
fn the_recursive_passes_apply_to_chains_on_a_fixed_base() {
    for (fixture, applies) in [
        ("wheeled_biped", true),
        ("planar_chain_3", true),
        ("acrobot", true),
        ("wheeled_biped_bodies", false),
        ("cart_pole", false),
        ("wheel_legged", false),
    ] {
        let rel = format!("tests/fixtures/{fixture}.toml");
        assert_eq!(check(&Subject::load(root(), &rel)), applies, "{rel}");
    }
}

#[test]
fn both_forms_agree_with_the_oracle_for_chains_of_2_to_12_links() {
    for n in 2..=12 {
        let text = lagrangen::planar_chain(n).unwrap();
        let s = Subject::from_text(&format!("planar_chain_{n}.toml"), text);
        assert!(check(&s), "chain {n}: the Newton–Euler pass applies");
        // The fast route ran (a wrong M, C or G on it would fall back to the model's
        // coordinates, silently but slowly).
        assert!(
            s.generated.dynamics.derived_in_basis(),
            "chain {n}: derived in the absolute angles"
        );
        if n <= 8 {
            // The Jacobian route in the absolute angles gives exactly the normal form of
            // Euler–Lagrange in the joint angles (beyond 8 links the reference route is slow).
            s.check_both_routes_agree();
        }
        // Beyond four links the regressor is built from the basis form's rows
        // (`tau = B_qᵀ Q`) and its base parameters from theirs: Y k = tau,
        // Yb beta = tau, and the rank of the stacked Y is NB.
        s.check_regressor();
        s.check_points();
        s.check_energy();
        // Against central differences of forward_dynamics and of the oracle's
        // forward dynamics; from ten links on, where the articulated-body pass is
        // emitted, the oracle's differences lose the digits the check needs, so
        // against forward_dynamics' alone (checked against the oracle's values).
        s.check_linearization_against(n <= 9);
        let recursive = build_with(&s.generated.dynamics, ChainForm::Recursive).unwrap();
        let c = recursive.program("inverse_dynamics").unwrap().count();
        assert_eq!(
            (c.sin, c.cos, c.div),
            (n, n, 0),
            "chain {n}: one sine/cosine pair per link"
        );
        assert!(
            note_of(&recursive, "forward_dynamics")
                .is_some_and(|t| t.contains("articulated-body pass over")),
            "chain {n}: the articulated-body pass applies"
        );
        let f = recursive.program("forward_dynamics").unwrap().count();
        assert_eq!(
            (f.sin, f.cos, f.div),
            (n, n, n),
            "chain {n}: one division per link"
        );
        if n >= 6 {
            assert!(
                f.add + f.mul + f.neg <= 100 * n,
                "chain {n}: the articulated-body pass takes {f}, more than 100 N"
            );
            let emitted = s
                .generated
                .programs
                .program("forward_dynamics")
                .unwrap()
                .count();
            assert!(
                emitted.add + emitted.mul + emitted.neg <= 100 * n && emitted.div <= n,
                "chain {n}: the emitted forward_dynamics takes {emitted}"
            );
            assert!(
                c.add + c.mul + c.neg <= 40 * n,
                "chain {n}: Newton–Euler takes {c}, more than 40 N"
            );
            assert!(
                note(&s.generated.programs).is_some_and(|t| t.contains("Newton–Euler pass over")),
                "chain {n}: the emitted form is Newton–Euler"
            );
        }
    }
}

/// An 8-link chain's header, whose `inverse_dynamics` is the Newton–Euler pass,
/// compiles warning-free in every variant and computes what the oracle does.
#[test]
fn a_newton_euler_header_compiles_cleanly_and_agrees_with_the_oracle() {
    let text = lagrangen::planar_chain(8).unwrap();
    let s = Subject::from_text("planar_chain_8.toml", text);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("newton_euler_header");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let header = s.generated.c_header();
    assert!(header.contains("Computed as an unrolled recursive Newton–Euler pass"));
    std::fs::write(dir.join("planar_chain_8.h"), header).unwrap();
    let scratch = dir.join("build");
    if !s.check_header_in(&dir, &scratch) {
        return; // no C compiler here, and CI is not set: said so above
    }
    assert!(s.check_header_variants(&scratch));
}

/// The recursive passes of long chains, built alone (the closed forms of 16 to 30
/// links take seconds to build), against the oracle's inverse and forward dynamics.
/// Beyond twelve links only the articulated-body linearisation is built: a
/// 16-link chain's, emitted, against central differences of its forward
/// dynamics (the articulated-body pass, checked against the oracle).
#[test]
fn a_long_chains_linearisation_matches_differences_of_its_forward_dynamics() {
    let text = lagrangen::planar_chain(16).unwrap();
    let s = Subject::from_text("planar_chain_16.toml", text);
    assert!(
        note_of(&s.generated.programs, "linearize")
            .is_some_and(|t| t.contains("articulated-body pass solved")),
        "the articulated-body linearisation is emitted"
    );
    s.check_forward_dynamics();
    s.check_linearization_against(false);
}

#[test]
fn recursive_passes_of_long_chains_agree_with_the_oracle() {
    for n in [16, 20, 25, 30] {
        let text = lagrangen::planar_chain(n).unwrap();
        let model = lagrangen::load("chain.toml", text.as_bytes()).unwrap();
        let d = lagrangen::derive(model).unwrap();
        let passes =
            lagrangen::internal::program::recursive_passes(&d).expect("a chain on a fixed base");
        let (c, f) = (
            passes.inverse_dynamics.count(),
            passes.forward_dynamics.count(),
        );
        assert!(
            c.add + c.mul + c.neg <= 40 * n,
            "chain {n}: Newton–Euler takes {c}"
        );
        assert!(
            f.add + f.mul + f.neg <= 100 * n && f.div == n,
            "chain {n}: the articulated-body pass takes {f}"
        );
        let oracle = model_checks::oracle::Oracle::new(&text);
        let mut rng = model_checks::oracle_rng(n as u64);
        for k in 0..3 {
            let mut v = |len: usize, scale: f64| (0..len).map(|_| rng(scale)).collect::<Vec<_>>();
            let s = State {
                params: oracle.values(),
                q: v(n, 3.0),
                qd: v(n, 1.0),
                qdd: v(n, 2.0),
                r: Vec::new(),
                rd: Vec::new(),
                a: vec![0.3, 9.81],
            };
            let u = v(n, 5.0);
            let kv = &passes.coeffs.eval(|_, i| s.params[i])[0];
            let input = |arg: Arg, i: usize| match arg {
                Arg::Coeff => kv[i],
                Arg::Q => s.q[i],
                Arg::Qd => s.qd[i],
                Arg::Qdd => s.qdd[i],
                Arg::U => u[i],
                Arg::A => s.a[i],
                other => unreachable!("no {other:?} here"),
            };
            let tau = &passes.inverse_dynamics.eval(input)[0];
            let want = oracle.tau(&s);
            let norm = |x: &[f64]| x.iter().map(|y| y * y).sum::<f64>().sqrt();
            let error: Vec<f64> = tau.iter().zip(&want).map(|(a, b)| a - b).collect();
            assert!(
                norm(&error) <= 1e-9 * norm(&want).max(1.0),
                "chain {n}, state {k}: Newton–Euler tau {tau:?}, the oracle {want:?}"
            );
            let qdd = &passes.forward_dynamics.eval(input)[0];
            let want = oracle.forward_dynamics(&s, &u);
            let (m, _, _) = oracle.parts(&s);
            let eig = nalgebra::DMatrix::from_row_slice(n, n, &m).symmetric_eigenvalues();
            let kappa = eig.amax() / eig.min();
            let error: Vec<f64> = qdd.iter().zip(&want).map(|(a, b)| a - b).collect();
            assert!(
                norm(&error) <= 1e-9_f64.max(1e-14 * kappa) * norm(&want).max(1.0),
                "chain {n}, state {k}: articulated-body qdd {qdd:?}, the oracle {want:?} (cond M {kappa:e})"
            );
        }
    }
}
