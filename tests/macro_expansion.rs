//! The proc-macro against the committed module: the same functions, the same results.

lagrangen_macros::model!("model/wheeled_biped.toml");

#[path = "support/newton_euler.rs"]
mod newton_euler;

use lagrangen_generated::wheeled_biped as committed;
use nalgebra::SVector;
use newton_euler::SplitMix64;

#[test]
fn macro_module_returns_exactly_what_the_generated_module_returns() {
    assert_eq!(wheeled_biped::PARAMS.m3, committed::PARAMS.m3);
    let mut rng = SplitMix64::new(99);
    for _ in 0..50 {
        let p = committed::Params::<f64> {
            m1: rng.uniform(0.1, 5.0),
            ..committed::PARAMS
        };
        let p2 = wheeled_biped::Params::<f64> {
            m1: p.m1,
            ..wheeled_biped::PARAMS
        };
        let (k, k2) = (committed::coeffs(&p), wheeled_biped::coeffs(&p2));
        assert_eq!(k.k, k2.k);
        let mut v = |n: f64| SVector::<f64, 3>::from_fn(|_, _| rng.uniform(-n, n));
        let (q, qd, qdd, a) = (v(3.2), v(5.0), v(9.0), v(9.0));
        let (r, rd) = (
            SVector::<f64, 1>::new(rng.uniform(-3.0, 3.0)),
            SVector::<f64, 1>::new(rng.uniform(-3.0, 3.0)),
        );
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
