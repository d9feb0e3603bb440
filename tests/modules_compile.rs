//! The Rust module of every model in `model/` (whoever wrote it) and in
//! `tests/fixtures/names/` (every accepted class of name as a parameter and as a
//! coordinate, constant outputs, empty arguments), as lagrangen emits it in both
//! trigonometry modes, compiled through `include!` with every warning an error:
//! the build of this test is the test (`tests/support/build.rs` writes the
//! modules). Unused items are allowed, since a user calls what they need; unused
//! variables and the like are not.

#![deny(warnings)]
#![allow(dead_code)]

include!(concat!(env!("OUT_DIR"), "/modules.rs"));

/// The modules work: the single pendulum's `C` is zero and its `tau` is `M q̈ + G a`,
/// with library and with inline sine and cosine.
#[test]
fn the_single_pendulum_module_computes() {
    use nalgebra::{SVector, Vector1, Vector2};
    use names_single_pendulum_inline as inline;
    use names_single_pendulum_libm as p;
    let k = p::coeffs(&p::PARAMS);
    let none = SVector::<f64, 0>::zeros();
    let (q, qd, qdd, a) = (
        Vector1::new(0.3),
        Vector1::new(2.0),
        Vector1::new(1.5),
        Vector2::new(0.0, 9.81),
    );
    let (m, c, g) = p::dynamics(&k, &q, &qd, &none, &none);
    assert_eq!(c[0], 0.0);
    let tau = p::inverse_dynamics(&k, &q, &qd, &qdd, &none, &none, &a);
    assert!((tau - (m * qdd + g * a)).norm() < 1e-12);
    let ki = inline::coeffs(&inline::PARAMS);
    let ti = inline::inverse_dynamics(&ki, &q, &qd, &qdd, &none, &none, &a);
    assert!((tau - ti).norm() < 1e-12);
}

/// Every model of `model/` is among the modules compiled here.
#[test]
fn every_model_is_compiled_here() {
    let modules = include_str!(concat!(env!("OUT_DIR"), "/modules.rs"));
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/model");
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        for trig in ["libm", "inline"] {
            assert!(
                modules.contains(&format!("pub mod model_{stem}_{trig} ")),
                "model/{stem}.toml ({trig}) is not compiled; does it derive?"
            );
        }
    }
}
