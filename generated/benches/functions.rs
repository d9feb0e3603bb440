//! The generated functions of the biped in f64 and f32: `cargo bench -p lagrangen-generated`.

use criterion::{Criterion, criterion_group, criterion_main};
use lagrangen_generated::wheeled_biped as biped;
use nalgebra::{RealField, SVector, Vector3};
use std::hint::black_box;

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
}

criterion_group!(benches, functions);
criterion_main!(benches);
