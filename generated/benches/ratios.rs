//! The time of `forward_dynamics` and `linearize` as multiples of
//! `inverse_dynamics`, measured in the same run: `cargo bench -p lagrangen-generated
//! --bench ratios`. On a shared machine a few percent of noise comes and goes
//! over seconds, so the three are timed in alternation, in rounds of a few
//! milliseconds each, and each ratio is the median of the per-round ratios; the
//! times printed are medians too.

use lagrangen_generated::{wheel_legged as wl, wheeled_biped as biped};
use nalgebra::{SVector, Vector2, Vector3, Vector4};
use std::hint::black_box;
use std::hint::black_box as b;
use std::time::Instant;

const ROUNDS: usize = 201;
const CALLS: usize = 20_000;

/// A function under test; it passes its whole result through `black_box`, so
/// the optimiser cannot drop the outputs nobody reads.
type Timed<'a> = Box<dyn FnMut() + 'a>;

/// Nanoseconds per call of `f`, over `CALLS` calls.
fn per_call(mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    for _ in 0..CALLS {
        f();
    }
    start.elapsed().as_nanos() as f64 / CALLS as f64
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Times the functions in alternation and prints each one's median time and its
/// median ratio to the first.
fn report(model: &str, mut functions: Vec<(&str, Timed<'_>)>) {
    let mut times = vec![Vec::new(); functions.len()];
    for _ in 0..ROUNDS {
        for (t, (_, f)) in times.iter_mut().zip(&mut functions) {
            t.push(per_call(&mut *f));
        }
    }
    let base = times[0].clone();
    for ((name, _), t) in functions.iter().zip(&times) {
        let ratio = median(t.iter().zip(&base).map(|(x, b)| x / b).collect());
        println!(
            "{model:<14} {name:<18} {:>8.1} ns  {ratio:>5.2} × {}",
            median(t.clone()),
            functions[0].0
        );
    }
}

fn main() {
    // Under `cargo test --benches`, a smoke run only.
    if std::env::args().any(|a| a == "--test") {
        return;
    }
    let k = biped::coeffs(&biped::PARAMS);
    let (q, qd, qdd, u, a) = (
        Vector3::new(0.1, -0.4, 0.3),
        Vector3::new(0.5, 0.2, -0.2),
        Vector3::new(1.0, -2.0, 0.5),
        Vector3::new(0.7, -1.1, 0.4),
        Vector3::new(0.3, 9.81, 0.1),
    );
    let (r, rd) = (SVector::<f64, 1>::new(0.05), SVector::<f64, 1>::new(0.4));
    report(
        "wheeled_biped",
        vec![
            (
                "inverse_dynamics",
                Box::new(|| {
                    black_box(biped::inverse_dynamics(
                        b(&k),
                        b(&q),
                        b(&qd),
                        b(&qdd),
                        b(&r),
                        b(&rd),
                        b(&a),
                    ));
                }),
            ),
            (
                "forward_dynamics",
                Box::new(|| {
                    black_box(biped::forward_dynamics(
                        b(&k),
                        b(&q),
                        b(&qd),
                        b(&u),
                        b(&r),
                        b(&rd),
                        b(&a),
                    ));
                }),
            ),
            (
                "dynamics + LU",
                Box::new(|| {
                    let (m, c, g) = biped::dynamics(b(&k), b(&q), b(&qd), b(&r), b(&rd));
                    black_box(m.lu().solve(&(b(&u) - c - g * b(&a))));
                }),
            ),
            (
                "linearize",
                Box::new(|| {
                    black_box(biped::linearize(
                        b(&k),
                        b(&q),
                        b(&qd),
                        b(&u),
                        b(&r),
                        b(&rd),
                        b(&a),
                    ));
                }),
            ),
        ],
    );
    let k = wl::coeffs(&wl::PARAMS);
    let (q, qd, qdd) = (
        Vector4::new(0.3, -0.1, 0.9, -0.7),
        Vector4::new(2.0, 0.2, -0.3, 0.1),
        Vector4::new(1.0, -2.0, 0.5, 0.2),
    );
    let (u, a) = (Vector3::new(0.2, -0.5, 0.3), Vector2::new(0.0, 9.81));
    let none = SVector::<f64, 0>::zeros();
    report(
        "wheel_legged",
        vec![
            (
                "inverse_dynamics",
                Box::new(|| {
                    black_box(wl::inverse_dynamics(
                        b(&k),
                        b(&q),
                        b(&qd),
                        b(&qdd),
                        &none,
                        &none,
                        b(&a),
                    ));
                }),
            ),
            (
                "forward_dynamics",
                Box::new(|| {
                    black_box(wl::forward_dynamics(
                        b(&k),
                        b(&q),
                        b(&qd),
                        b(&u),
                        &none,
                        &none,
                        b(&a),
                    ));
                }),
            ),
            (
                "linearize",
                Box::new(|| {
                    black_box(wl::linearize(
                        b(&k),
                        b(&q),
                        b(&qd),
                        b(&u),
                        &none,
                        &none,
                        b(&a),
                    ));
                }),
            ),
        ],
    );
}
