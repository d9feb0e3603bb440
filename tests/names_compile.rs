//! The Rust modules of every model in `tests/fixtures/names/` (every accepted class
//! of name as a parameter and as a coordinate, constant outputs, empty arguments),
//! as lagrangen emits them (`tests/support/build.rs` writes them) in both trigonometry
//! modes, compiled through `include!` with every warning an error: the build of
//! this test is the test. Unused items are allowed (a user calls what they need);
//! unused variables and the like are not.

#![deny(warnings)]
#![allow(dead_code)]

pub mod code_names_coordinates {
    include!(concat!(env!("OUT_DIR"), "/names/code_names_coordinates.rs"));
}
pub mod code_names_coordinates_inline {
    include!(concat!(
        env!("OUT_DIR"),
        "/names/code_names_coordinates_inline.rs"
    ));
}
pub mod code_names_parameters {
    include!(concat!(env!("OUT_DIR"), "/names/code_names_parameters.rs"));
}
pub mod code_names_parameters_inline {
    include!(concat!(
        env!("OUT_DIR"),
        "/names/code_names_parameters_inline.rs"
    ));
}
pub mod library_functions_coordinates {
    include!(concat!(
        env!("OUT_DIR"),
        "/names/library_functions_coordinates.rs"
    ));
}
pub mod library_functions_coordinates_inline {
    include!(concat!(
        env!("OUT_DIR"),
        "/names/library_functions_coordinates_inline.rs"
    ));
}
pub mod library_functions_parameters {
    include!(concat!(
        env!("OUT_DIR"),
        "/names/library_functions_parameters.rs"
    ));
}
pub mod library_functions_parameters_inline {
    include!(concat!(
        env!("OUT_DIR"),
        "/names/library_functions_parameters_inline.rs"
    ));
}
pub mod lookalikes_coordinates {
    include!(concat!(env!("OUT_DIR"), "/names/lookalikes_coordinates.rs"));
}
pub mod lookalikes_coordinates_inline {
    include!(concat!(
        env!("OUT_DIR"),
        "/names/lookalikes_coordinates_inline.rs"
    ));
}
pub mod lookalikes_parameters {
    include!(concat!(env!("OUT_DIR"), "/names/lookalikes_parameters.rs"));
}
pub mod lookalikes_parameters_inline {
    include!(concat!(
        env!("OUT_DIR"),
        "/names/lookalikes_parameters_inline.rs"
    ));
}
pub mod module_items_coordinates {
    include!(concat!(
        env!("OUT_DIR"),
        "/names/module_items_coordinates.rs"
    ));
}
pub mod module_items_coordinates_inline {
    include!(concat!(
        env!("OUT_DIR"),
        "/names/module_items_coordinates_inline.rs"
    ));
}
pub mod module_items_parameters {
    include!(concat!(
        env!("OUT_DIR"),
        "/names/module_items_parameters.rs"
    ));
}
pub mod module_items_parameters_inline {
    include!(concat!(
        env!("OUT_DIR"),
        "/names/module_items_parameters_inline.rs"
    ));
}
pub mod no_inputs {
    include!(concat!(env!("OUT_DIR"), "/names/no_inputs.rs"));
}
pub mod no_inputs_inline {
    include!(concat!(env!("OUT_DIR"), "/names/no_inputs_inline.rs"));
}
pub mod no_parameters {
    include!(concat!(env!("OUT_DIR"), "/names/no_parameters.rs"));
}
pub mod no_parameters_inline {
    include!(concat!(env!("OUT_DIR"), "/names/no_parameters_inline.rs"));
}
pub mod single_pendulum {
    include!(concat!(env!("OUT_DIR"), "/names/single_pendulum.rs"));
}
pub mod single_pendulum_inline {
    include!(concat!(env!("OUT_DIR"), "/names/single_pendulum_inline.rs"));
}

/// Every fixture is compiled above: a new one fails here until it is listed.
#[test]
fn every_names_fixture_is_compiled_here() {
    let listed = [
        "code_names_coordinates.toml",
        "code_names_parameters.toml",
        "library_functions_coordinates.toml",
        "library_functions_parameters.toml",
        "lookalikes_coordinates.toml",
        "lookalikes_parameters.toml",
        "module_items_coordinates.toml",
        "module_items_parameters.toml",
        "no_inputs.toml",
        "no_parameters.toml",
        "single_pendulum.toml",
    ];
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/names");
    let mut present: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    present.sort();
    assert_eq!(present, listed);
}

/// The modules work: the single pendulum's `C` is zero and its `tau` is `M q̈ + G a`.
#[test]
fn the_single_pendulum_module_computes() {
    use nalgebra::{SVector, Vector1, Vector2};
    use single_pendulum as p;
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
    let ki = single_pendulum_inline::coeffs(&single_pendulum_inline::PARAMS);
    let ti = single_pendulum_inline::inverse_dynamics(&ki, &q, &qd, &qdd, &none, &none, &a);
    assert!((tau - ti).norm() < 1e-12);
}
