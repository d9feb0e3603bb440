//! The proc-macro against the committed module `cargo xtask regenerate` wrote from the
//! same model file: the same parameters, the same results, bit for bit. Written
//! against the module's sizes (`NQ`, `NR`, `NA`, `NK`) only, with random lumped
//! coefficients, so that it holds whatever values or parameters the user's
//! `model/wheeled_biped.toml` has.

lagrangen_macros::model!("model/wheeled_biped.toml");

#[path = "support/newton_euler.rs"]
mod newton_euler;

use lagrangen_generated::wheeled_biped as committed;
use nalgebra::SVector;
use newton_euler::SplitMix64;

#[test]
fn macro_module_returns_exactly_what_the_generated_module_returns() {
    use committed::{NA, NK, NQ, NR};
    assert_eq!(
        (NQ, NR, NA, NK),
        (
            wheeled_biped::NQ,
            wheeled_biped::NR,
            wheeled_biped::NA,
            wheeled_biped::NK
        )
    );
    assert_eq!(
        committed::coeffs(&committed::PARAMS).k,
        wheeled_biped::coeffs(&wheeled_biped::PARAMS).k
    );
    let mut rng = SplitMix64::new(99);
    for _ in 0..50 {
        let k = std::array::from_fn(|_| rng.uniform(-2.0, 2.0));
        let (k, k2) = (committed::Coeffs { k }, wheeled_biped::Coeffs { k });
        let mut v = |n: f64| SVector::<f64, NQ>::from_fn(|_, _| rng.uniform(-n, n));
        let (q, qd, qdd) = (v(3.2), v(5.0), v(9.0));
        let r = SVector::<f64, NR>::from_fn(|_, _| rng.uniform(-3.0, 3.0));
        let rd = SVector::<f64, NR>::from_fn(|_, _| rng.uniform(-3.0, 3.0));
        let a = SVector::<f64, NA>::from_fn(|_, _| rng.uniform(-9.0, 9.0));
        assert_eq!(
            committed::mass_matrix(&k, &q, &r),
            wheeled_biped::mass_matrix(&k2, &q, &r)
        );
        assert_eq!(
            committed::coriolis(&k, &q, &qd, &r, &rd),
            wheeled_biped::coriolis(&k2, &q, &qd, &r, &rd)
        );
        assert_eq!(
            committed::gravity(&k, &q, &r),
            wheeled_biped::gravity(&k2, &q, &r)
        );
        assert_eq!(
            committed::dynamics(&k, &q, &qd, &r, &rd),
            wheeled_biped::dynamics(&k2, &q, &qd, &r, &rd)
        );
        assert_eq!(
            committed::inverse_dynamics(&k, &q, &qd, &qdd, &r, &rd, &a),
            wheeled_biped::inverse_dynamics(&k2, &q, &qd, &qdd, &r, &rd, &a)
        );
    }
}
