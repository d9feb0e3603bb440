//! A differential test of the derivation on random models: a few dozen small
//! explicit-body models, generated here from a fixed seed (two or three generalized
//! coordinates, angles and lengths among them, sometimes a prescribed coordinate;
//! body positions that are sums of `L·sin(…)`, `L·cos(…)`, `L·q` and `L·q·cos(…)`
//! terms; no velocity basis declared). Each must agree with the independent oracle
//! of `tests/support/oracle.rs` (d'Alembert's principle with Taylor-series
//! derivatives, none of lagrangen's engine) at random states, have `M` as the
//! Hessian of `T`, give the same normal form on both routes, print LaTeX that reads
//! back, and have forward dynamics and a linearisation that agree with the oracle's.
//! The one refusal allowed is of a model whose `M` is singular (fewer bodies'
//! degrees of freedom than coordinates), and only when the oracle finds it so.

#[path = "support/model_checks.rs"]
mod model_checks;

use model_checks::Subject;
use model_checks::oracle::{Oracle, State};

/// Whether the oracle's `M`, at the model's values and a few configurations, has
/// a smallest eigenvalue below 1e-9 of its largest at every one of them.
fn oracle_mass_is_singular(text: &str) -> bool {
    let oracle = Oracle::new(text);
    let doc: toml::Table = text.parse().unwrap();
    let count = |key: &str| {
        doc["coordinates"]
            .get(key)
            .and_then(|v| v.as_array())
            .map_or(0, Vec::len)
    };
    let (nq, nr) = (count("generalized"), count("prescribed"));
    let na = doc["dynamics"]["inputs"].as_array().map_or(0, Vec::len);
    (0..4).all(|probe| {
        let angle = |i: usize| 0.37 * (i + 1) as f64 + 0.91 * probe as f64;
        let state = State {
            params: oracle.values(),
            q: (0..nq).map(angle).collect(),
            qd: vec![0.0; nq],
            qdd: vec![0.0; nq],
            r: (nq..nq + nr).map(angle).collect(),
            rd: vec![0.0; nr],
            a: vec![0.0; na],
        };
        let m = nalgebra::DMatrix::from_row_slice(nq, nq, &oracle.parts(&state).0);
        let eig = m.symmetric_eigenvalues();
        eig.min() <= 1e-9 * eig.amax()
    })
}

/// SplitMix64, the test's own: the models must not change when another test's
/// random sequence does.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn chance(&mut self, p: f64) -> bool {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 <= p
    }
}

/// How many models the test generates.
const MODELS: usize = 40;

/// One random model file.
fn random_model(rng: &mut Rng, n: usize) -> String {
    let nq = 2 + rng.below(2);
    let generalized: Vec<String> = (1..=nq).map(|i| format!("q{i}")).collect();
    // At least one angle; the others are angles or lengths (prismatic), at random.
    let angle_like: Vec<bool> = (0..nq).map(|i| i == 0 || rng.chance(0.6)).collect();
    let prescribed = rng.chance(0.4);
    let mut angles: Vec<String> = generalized
        .iter()
        .zip(&angle_like)
        .filter(|(_, a)| **a)
        .map(|(q, _)| q.clone())
        .collect();
    if prescribed {
        angles.push("r1".into());
    }
    let combination = |rng: &mut Rng| -> String {
        loop {
            let mut terms = Vec::new();
            for a in &angles {
                match rng.below(4) {
                    0 => terms.push(format!("- {a}")),
                    1 | 2 => terms.push(format!("+ {a}")),
                    _ => {}
                }
            }
            if !terms.is_empty() {
                let text = terms.join(" ");
                return text.strip_prefix("+ ").unwrap_or(&text).to_string();
            }
        }
    };
    let nb = 1 + rng.below(3);
    let mut used = vec![false; nq];
    let mut bodies = Vec::new();
    for b in 1..=nb {
        let angle = if rng.chance(0.8) {
            combination(rng)
        } else {
            "0".to_string()
        };
        let mut position = [String::new(), String::new()];
        for coordinate in &mut position {
            let mut terms = Vec::new();
            for _ in 0..1 + rng.below(3) {
                let l = format!("L{}", 1 + rng.below(4));
                let q = rng.below(nq);
                let sign = if rng.chance(0.3) { "-" } else { "+" };
                let term = match rng.below(4) {
                    0 => format!("{l}*sin({})", combination(rng)),
                    1 => format!("{l}*cos({})", combination(rng)),
                    2 => {
                        used[q] = true;
                        format!("{l}*q{}", q + 1)
                    }
                    _ => {
                        used[q] = true;
                        format!("{l}*q{}*cos({})", q + 1, combination(rng))
                    }
                };
                terms.push(format!("{sign} {term}"));
            }
            *coordinate = terms.join(" ");
        }
        bodies.push((b, angle, position));
    }
    // Every coordinate moves something (through an angle or a position), or M is singular.
    for (i, u) in used.iter_mut().enumerate() {
        let q = format!("q{}", i + 1);
        let in_angle = bodies.iter().any(|(_, a, p)| {
            a.contains(&q)
                || p.iter()
                    .any(|x| x.contains(&format!("({q}")) || x.contains(&format!(" {q}")))
        });
        if !*u && !in_angle {
            bodies[0].2[0].push_str(&format!(" + L1*{q}"));
            *u = true;
        }
    }
    let mut text = format!(
        "name = \"random_{n}\"\n\n[coordinates]\ngeneralized = [{}]\n",
        generalized
            .iter()
            .map(|q| format!("\"{q}\""))
            .collect::<Vec<_>>()
            .join(", ")
    );
    if prescribed {
        text.push_str("prescribed = [\"r1\"]\n");
    }
    text.push_str("\n[parameters]\n");
    for i in 1..=4 {
        text.push_str(&format!(
            "L{i} = {{ value = {:?}, unit = \"m\", description = \"a length\" }}\n",
            0.1 + 0.2 * i as f64
        ));
    }
    for i in 1..=nb {
        text.push_str(&format!(
            "m{i} = {{ value = {:?}, unit = \"kg\", description = \"a mass\" }}\n",
            0.5 + i as f64
        ));
        text.push_str(&format!(
            "I{i} = {{ value = {:?}, unit = \"kg m^2\", description = \"an inertia\" }}\n",
            0.01 * i as f64
        ));
    }
    text.push_str("\n[field]\ncomponents = [\"a1\", \"a2\"]\n\n[dynamics]\n");
    text.push_str(if prescribed {
        "inputs = [\"a1\", \"a2\", \"r1_ddot\"]\n"
    } else {
        "inputs = [\"a1\", \"a2\"]\n"
    });
    for (b, angle, [x, y]) in bodies {
        let x = x.strip_prefix("+ ").unwrap_or(&x).to_string();
        let y = y.strip_prefix("+ ").unwrap_or(&y).to_string();
        text.push_str(&format!(
            "\n[[body]]\nname = \"body{b}\"\nmass = \"m{b}\"\ninertia = \"I{b}\"\nangle = \"{angle}\"\nposition = [\"{x}\", \"{y}\"]\n"
        ));
    }
    text
}

#[test]
fn random_explicit_body_models_all_derive_and_agree_with_the_oracle() {
    let mut rng = Rng(0x5eed_2026);
    let mut completed = 0;
    let mut refused = 0;
    for n in 0..MODELS {
        let text = random_model(&mut rng, n);
        let rel = format!("random_{n}.toml");
        if let Err(e) = lagrangen::generate(&rel, text.as_bytes()) {
            let message = e.to_string();
            assert!(
                message.contains("M is not positive definite") && oracle_mass_is_singular(&text),
                "random model {n} was refused:\n{message}\n{text}"
            );
            refused += 1;
            continue;
        }
        let s = Subject::from_text(&rel, text);
        s.check_against_the_oracle();
        s.check_mass_matrix_is_the_hessian_of_t();
        s.check_both_routes_agree();
        s.check_latex_round_trips();
        s.check_forward_dynamics();
        s.check_linearization();
        s.check_points();
        s.check_energy();
        s.check_regressor();
        let d = &s.generated.dynamics;
        if d.model.velocity_basis.len() > d.model.bodies.len() {
            completed += 1;
        }
    }
    // Both ways of the refusal are exercised: some singular models, refused, and
    // not so many that the rest test little.
    assert!(
        (1..=MODELS / 4).contains(&refused),
        "{refused} of {MODELS} random models have a singular M"
    );
    // The test would not exercise the choice of basis if no model needed more than
    // the bodies' angular velocities.
    assert!(
        completed >= MODELS / 4,
        "only {completed} models needed a completed basis"
    );
}
