//! The generated functions of the biped in f64 and f32, with library `sin`/`cos` (the
//! committed module) and with the inline branch-free ones (the proc-macro with
//! `trig = "inline"`): `cargo bench -p lagrangen-generated`.

use criterion::{Criterion, criterion_group, criterion_main};
use lagrangen_generated::wheeled_biped as biped;
use nalgebra::{RealField, SVector, Vector3};
use std::hint::black_box;

mod inline {
    lagrangen_macros::model!("../model/wheeled_biped.toml", trig = "inline");
}

fn bench_precision<T: RealField + Copy>(c: &mut Criterion, name: &str, k: biped::Coeffs<T>) {
    let v = |a: f64, b: f64, cc: f64| {
        Vector3::new(
            nalgebra::convert(a),
            nalgebra::convert(b),
            nalgebra::convert(cc),
        )
    };
    let (q, qd, qdd, a) = (
        v(0.1, -0.4, 0.3),
        v(0.5, 0.2, -0.2),
        v(1.0, -2.0, 0.5),
        v(0.3, 9.81, 0.1),
    );
    let (r, rd) = (
        SVector::<T, 1>::new(nalgebra::convert(0.05)),
        SVector::<T, 1>::new(nalgebra::convert(0.4)),
    );
    let mut g = c.benchmark_group(format!("biped_{name}"));
    g.bench_function("mass_matrix", |b| {
        b.iter(|| biped::mass_matrix(black_box(&k), black_box(&q), black_box(&r)))
    });
    g.bench_function("coriolis", |b| {
        b.iter(|| {
            biped::coriolis(
                black_box(&k),
                black_box(&q),
                black_box(&qd),
                black_box(&r),
                black_box(&rd),
            )
        })
    });
    g.bench_function("gravity", |b| {
        b.iter(|| biped::gravity(black_box(&k), black_box(&q), black_box(&r)))
    });
    g.bench_function("dynamics", |b| {
        b.iter(|| {
            biped::dynamics(
                black_box(&k),
                black_box(&q),
                black_box(&qd),
                black_box(&r),
                black_box(&rd),
            )
        })
    });
    g.bench_function("inverse_dynamics", |b| {
        b.iter(|| {
            biped::inverse_dynamics(
                black_box(&k),
                black_box(&q),
                black_box(&qd),
                black_box(&qdd),
                black_box(&r),
                black_box(&rd),
                black_box(&a),
            )
        })
    });
    let u = v(0.7, -1.1, 0.4);
    g.bench_function("forward_dynamics", |b| {
        b.iter(|| {
            biped::forward_dynamics(
                black_box(&k),
                black_box(&q),
                black_box(&qd),
                black_box(&u),
                black_box(&r),
                black_box(&rd),
                black_box(&a),
            )
        })
    });
    // The route the issue compares against: `dynamics`, then a generic solve of
    // M q̈ = u − C − G a (nalgebra's LU with partial pivoting).
    g.bench_function("dynamics_then_lu_solve", |b| {
        b.iter(|| {
            let (m, cc, gg) = biped::dynamics(
                black_box(&k),
                black_box(&q),
                black_box(&qd),
                black_box(&r),
                black_box(&rd),
            );
            let rhs = black_box(&u) - cc - gg * black_box(&a);
            m.lu().solve(&rhs)
        })
    });
    g.bench_function("linearize", |b| {
        b.iter(|| {
            biped::linearize(
                black_box(&k),
                black_box(&q),
                black_box(&qd),
                black_box(&u),
                black_box(&r),
                black_box(&rd),
                black_box(&a),
            )
        })
    });
    g.finish();
}

/// The whole wheel-legged robot (four coordinates, three motors), in f64.
fn wheel_legged(c: &mut Criterion) {
    use lagrangen_generated::wheel_legged as wl;
    use nalgebra::Vector4;
    let k = wl::coeffs(&wl::PARAMS);
    let (q, qd, qdd) = (
        Vector4::new(0.3, -0.1, 0.9, -0.7),
        Vector4::new(2.0, 0.2, -0.3, 0.1),
        Vector4::new(1.0, -2.0, 0.5, 0.2),
    );
    let (u, a) = (
        Vector3::new(0.2, -0.5, 0.3),
        nalgebra::Vector2::new(0.0, 9.81),
    );
    let none = SVector::<f64, 0>::zeros();
    let mut g = c.benchmark_group("wheel_legged_f64");
    g.bench_function("inverse_dynamics", |b| {
        b.iter(|| {
            wl::inverse_dynamics(
                black_box(&k),
                black_box(&q),
                black_box(&qd),
                black_box(&qdd),
                &none,
                &none,
                black_box(&a),
            )
        })
    });
    g.bench_function("forward_dynamics", |b| {
        b.iter(|| {
            wl::forward_dynamics(
                black_box(&k),
                black_box(&q),
                black_box(&qd),
                black_box(&u),
                &none,
                &none,
                black_box(&a),
            )
        })
    });
    g.bench_function("linearize", |b| {
        b.iter(|| {
            wl::linearize(
                black_box(&k),
                black_box(&q),
                black_box(&qd),
                black_box(&u),
                &none,
                &none,
                black_box(&a),
            )
        })
    });
    g.finish();
}

fn functions(c: &mut Criterion) {
    bench_precision::<f64>(c, "f64", biped::coeffs(&biped::PARAMS));
    bench_precision::<f32>(
        c,
        "f32",
        biped::coeffs(&biped::Params::<f32>::from_f64(&biped::PARAMS)),
    );
    c.bench_function("biped_coeffs_f64", |b| {
        b.iter(|| biped::coeffs(black_box(&biped::PARAMS)))
    });
    inline_trig(c);
    wheel_legged(c);
}

/// `dynamics` and `inverse_dynamics` with the inline sine/cosine.
fn inline_trig(c: &mut Criterion) {
    use inline::wheeled_biped as bi;
    fn run<T: RealField + Copy + bi::InlineTrig>(c: &mut Criterion, name: &str, k: bi::Coeffs<T>) {
        let v = |a: f64, b: f64, cc: f64| {
            Vector3::new(
                nalgebra::convert(a),
                nalgebra::convert(b),
                nalgebra::convert(cc),
            )
        };
        let (q, qd, qdd, a) = (
            v(0.1, -0.4, 0.3),
            v(0.5, 0.2, -0.2),
            v(1.0, -2.0, 0.5),
            v(0.3, 9.81, 0.1),
        );
        let (r, rd) = (
            SVector::<T, 1>::new(nalgebra::convert(0.05)),
            SVector::<T, 1>::new(nalgebra::convert(0.4)),
        );
        let mut g = c.benchmark_group(format!("biped_inline_trig_{name}"));
        g.bench_function("dynamics", |b| {
            b.iter(|| {
                bi::dynamics(
                    black_box(&k),
                    black_box(&q),
                    black_box(&qd),
                    black_box(&r),
                    black_box(&rd),
                )
            })
        });
        g.bench_function("inverse_dynamics", |b| {
            b.iter(|| {
                bi::inverse_dynamics(
                    black_box(&k),
                    black_box(&q),
                    black_box(&qd),
                    black_box(&qdd),
                    black_box(&r),
                    black_box(&rd),
                    black_box(&a),
                )
            })
        });
        g.finish();
    }
    run::<f64>(c, "f64", bi::coeffs(&bi::PARAMS));
    run::<f32>(
        c,
        "f32",
        bi::coeffs(&bi::Params::<f32>::from_f64(&bi::PARAMS)),
    );
}

criterion_group!(benches, functions);
criterion_main!(benches);
