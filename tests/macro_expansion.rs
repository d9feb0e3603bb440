//! The proc-macro against the committed module `cargo xtask regenerate` wrote from the
//! same model file: the same parameters, the same results, bit for bit. Written
//! against the module's sizes (`NQ`, `NR`, `NA`, `NK`, `NU`, `NX`) only, with random lumped
//! coefficients, so that it holds whatever values or parameters the user's
//! `model/wheeled_biped.toml` has.

lagrangen_macros::model!("model/wheeled_biped.toml");
lagrangen_macros::model!("model/wheel_legged.toml");

#[path = "support/newton_euler.rs"]
mod newton_euler;

use nalgebra::SVector;
use newton_euler::SplitMix64;

/// One test per model: the macro's module `$expanded` against `$committed`.
macro_rules! same_as_committed {
    ($test:ident, $committed:path, $expanded:ident) => {
        #[test]
        fn $test() {
            use committed::{NA, NB, NK, NP, NQ, NR, NU, NX};
            use $committed as committed;
            use $expanded as expanded;
            assert_eq!(
                (NQ, NR, NA, NK, NU, NX, NB, NP),
                (
                    expanded::NQ,
                    expanded::NR,
                    expanded::NA,
                    expanded::NK,
                    expanded::NU,
                    expanded::NX,
                    expanded::NB,
                    expanded::NP
                )
            );
            assert_eq!(
                committed::coeffs(&committed::PARAMS).k,
                expanded::coeffs(&expanded::PARAMS).k
            );
            let mut rng = SplitMix64::new(99);
            for _ in 0..50 {
                let k = std::array::from_fn(|_| rng.uniform(-2.0, 2.0));
                let (k, k2) = (committed::Coeffs { k }, expanded::Coeffs { k });
                let mut v = |n: f64| SVector::<f64, NQ>::from_fn(|_, _| rng.uniform(-n, n));
                let (q, qd, qdd) = (v(3.2), v(5.0), v(9.0));
                let r = SVector::<f64, NR>::from_fn(|_, _| rng.uniform(-3.0, 3.0));
                let rd = SVector::<f64, NR>::from_fn(|_, _| rng.uniform(-3.0, 3.0));
                let a = SVector::<f64, NA>::from_fn(|_, _| rng.uniform(-9.0, 9.0));
                assert_eq!(
                    committed::mass_matrix(&k, &q, &r),
                    expanded::mass_matrix(&k2, &q, &r)
                );
                assert_eq!(
                    committed::coriolis(&k, &q, &qd, &r, &rd),
                    expanded::coriolis(&k2, &q, &qd, &r, &rd)
                );
                assert_eq!(
                    committed::gravity(&k, &q, &r),
                    expanded::gravity(&k2, &q, &r)
                );
                assert_eq!(
                    committed::dynamics(&k, &q, &qd, &r, &rd),
                    expanded::dynamics(&k2, &q, &qd, &r, &rd)
                );
                assert_eq!(
                    committed::inverse_dynamics(&k, &q, &qd, &qdd, &r, &rd, &a),
                    expanded::inverse_dynamics(&k2, &q, &qd, &qdd, &r, &rd, &a)
                );
                let u = SVector::<f64, NU>::from_fn(|_, _| rng.uniform(-5.0, 5.0));
                assert_eq!(
                    committed::actuation(&k, &q, &r),
                    expanded::actuation(&k2, &q, &r)
                );
                // Bit for bit, NaN included (random coefficients need not give a definite M).
                let bits = |x: f64| x.to_bits();
                assert_eq!(
                    committed::forward_dynamics(&k, &q, &qd, &u, &r, &rd, &a).map(bits),
                    expanded::forward_dynamics(&k2, &q, &qd, &u, &r, &rd, &a).map(bits)
                );
                let (x, y) = (
                    committed::linearize(&k, &q, &qd, &u, &r, &rd, &a),
                    expanded::linearize(&k2, &q, &qd, &u, &r, &rd, &a),
                );
                assert_eq!(x.0.map(bits), y.0.map(bits));
                assert_eq!(x.1.map(bits), y.1.map(bits));
                assert_eq!(x.2.map(bits), y.2.map(bits));
                assert_eq!(committed::points(&k, &q, &r), expanded::points(&k2, &q, &r));
                assert_eq!(
                    committed::point_jacobians(&k, &q, &r),
                    expanded::point_jacobians(&k2, &q, &r)
                );
                assert_eq!(
                    committed::point_bias(&k, &q, &qd, &r, &rd),
                    expanded::point_bias(&k2, &q, &qd, &r, &rd)
                );
                assert_eq!(
                    committed::energy(&k, &q, &qd, &r, &rd, &a),
                    expanded::energy(&k2, &q, &qd, &r, &rd, &a)
                );
                assert_eq!(
                    committed::regressor(&q, &qd, &qdd, &r, &rd, &a),
                    expanded::regressor(&q, &qd, &qdd, &r, &rd, &a)
                );
                assert_eq!(
                    committed::base_regressor(&q, &qd, &qdd, &r, &rd, &a),
                    expanded::base_regressor(&q, &qd, &qdd, &r, &rd, &a)
                );
                assert_eq!(
                    committed::base_parameters(&k),
                    expanded::base_parameters(&k2)
                );
            }
        }
    };
}

same_as_committed!(
    the_biped_macro_module_returns_exactly_what_the_generated_module_returns,
    lagrangen_generated::wheeled_biped,
    wheeled_biped
);
same_as_committed!(
    the_wheel_legged_macro_module_returns_exactly_what_the_generated_module_returns,
    lagrangen_generated::wheel_legged,
    wheel_legged
);
