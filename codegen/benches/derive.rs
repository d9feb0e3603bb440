//! Derivation and emission time: the biped, the wheel-legged robot, and the planar N-link chains for
//! N = 2 … 10, 15, 20, 25 and 30 so that the growth with N shows. `cargo bench -p lagrangen`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;

/// Everything a front end does in-process except writing files and formatting
/// Rust with prettyplease: parse, derive, build the programs, write the C header
/// (both precisions) and the Rust module's source.
fn derive_and_emit(path: &str, bytes: &[u8]) -> (String, String) {
    let g = lagrangen::generate(path, bytes).expect("the model derives");
    (g.c_header(), g.rust_source())
}

fn biped(c: &mut Criterion) {
    let bytes = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../model/wheeled_biped.toml"
    ))
    .unwrap();
    c.bench_function("biped/derive", |b| {
        b.iter(|| lagrangen::generate("model/wheeled_biped.toml", black_box(&bytes)).unwrap())
    });
    // Each front end emits one language: the CLI and xtask the C header (and
    // the formatted module), the proc-macro the Rust source.
    c.bench_function("biped/derive_and_emit_c", |b| {
        b.iter(|| {
            let g = lagrangen::generate("model/wheeled_biped.toml", black_box(&bytes)).unwrap();
            g.c_header()
        })
    });
    // What the proc-macro does before handing the source to rustc's lexer.
    c.bench_function("biped/derive_and_emit_rust", |b| {
        b.iter(|| {
            let g = lagrangen::generate("model/wheeled_biped.toml", black_box(&bytes)).unwrap();
            g.rust_source()
        })
    });
    c.bench_function("biped/derive_and_emit", |b| {
        b.iter(|| derive_and_emit("model/wheeled_biped.toml", black_box(&bytes)))
    });
    let g = lagrangen::generate("model/wheeled_biped.toml", &bytes).unwrap();
    c.bench_function("biped/render_rust_module", |b| {
        b.iter(|| black_box(&g).rust_module())
    });
}

/// The whole wheel-legged robot: every function, both languages (target: 5 ms).
fn wheel_legged(c: &mut Criterion) {
    let bytes = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../model/wheel_legged.toml"
    ))
    .unwrap();
    c.bench_function("wheel_legged/derive_and_emit", |b| {
        b.iter(|| derive_and_emit("model/wheel_legged.toml", black_box(&bytes)))
    });
}

fn chains(c: &mut Criterion) {
    let mut group = c.benchmark_group("planar_chain/derive_and_emit");
    group.sample_size(10);
    for n in (2..=10).chain([15, 20, 25, 30]) {
        let text = lagrangen::planar_chain(n).unwrap();
        group.bench_with_input(BenchmarkId::from_parameter(n), &text, |b, text| {
            b.iter(|| derive_and_emit("planar_chain.toml", black_box(text.as_bytes())))
        });
    }
    group.finish();
    // The emitters alone, on the ten-link chain's programs.
    let text = lagrangen::planar_chain(10).unwrap();
    let g = lagrangen::generate("planar_chain.toml", text.as_bytes()).unwrap();
    c.bench_function("planar_chain_10/c_header", |b| {
        b.iter(|| black_box(&g).c_header())
    });
    c.bench_function("planar_chain_10/rust_source", |b| {
        b.iter(|| black_box(&g).rust_source())
    });
}

criterion_group!(benches, biped, wheel_legged, chains);
criterion_main!(benches);
