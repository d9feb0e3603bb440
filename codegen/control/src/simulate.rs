//! Fixed-step RK4 of `ẋ = (q̇, q̈(q, q̇, u))` with a feedback `u(q, q̇)`.

use nalgebra::DVector;

/// One trajectory: the times and the states `(q, q̇)` at each.
pub struct Trajectory {
    pub t: Vec<f64>,
    pub q: Vec<DVector<f64>>,
    pub qd: Vec<DVector<f64>>,
}

/// `q̈(q, q̇, u)`.
pub type Dynamics<'a> = &'a dyn Fn(&DVector<f64>, &DVector<f64>, &DVector<f64>) -> DVector<f64>;
/// `u(q, q̇)`.
pub type Feedback<'a> = &'a dyn Fn(&DVector<f64>, &DVector<f64>) -> DVector<f64>;

/// Integrates from `(q, q̇)` for `duration` at step `h`, with `u` evaluated at
/// each stage (a continuous-time controller), recording every `every`-th step.
pub fn rk4(
    forward_dynamics: Dynamics<'_>,
    control: Feedback<'_>,
    mut q: DVector<f64>,
    mut qd: DVector<f64>,
    h: f64,
    duration: f64,
    every: usize,
) -> Trajectory {
    let f = |q: &DVector<f64>, qd: &DVector<f64>| forward_dynamics(q, qd, &control(q, qd));
    let steps = (duration / h).round() as usize;
    let mut out = Trajectory {
        t: vec![0.0],
        q: vec![q.clone()],
        qd: vec![qd.clone()],
    };
    for step in 1..=steps {
        let (k1q, k1v) = (qd.clone(), f(&q, &qd));
        let (q2, v2) = (&q + &k1q * (h / 2.0), &qd + &k1v * (h / 2.0));
        let (k2q, k2v) = (v2.clone(), f(&q2, &v2));
        let (q3, v3) = (&q + &k2q * (h / 2.0), &qd + &k2v * (h / 2.0));
        let (k3q, k3v) = (v3.clone(), f(&q3, &v3));
        let (q4, v4) = (&q + &k3q * h, &qd + &k3v * h);
        let (k4q, k4v) = (v4.clone(), f(&q4, &v4));
        q += (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (h / 6.0);
        qd += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
        if step % every == 0 {
            out.t.push(step as f64 * h);
            out.q.push(q.clone());
            out.qd.push(qd.clone());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A harmonic oscillator q̈ = −q from (1, 0): q(t) = cos t, to RK4's accuracy.
    #[test]
    fn a_harmonic_oscillator_follows_its_cosine() {
        let f = |q: &DVector<f64>, _: &DVector<f64>, _: &DVector<f64>| -q;
        let none = |_: &DVector<f64>, _: &DVector<f64>| DVector::zeros(0);
        let tr = rk4(
            &f,
            &none,
            DVector::from_element(1, 1.0),
            DVector::zeros(1),
            1e-3,
            2.0,
            100,
        );
        for (t, q) in tr.t.iter().zip(&tr.q) {
            assert!(
                (q[0] - t.cos()).abs() < 1e-12,
                "t = {t}: {} vs {}",
                q[0],
                t.cos()
            );
        }
        assert_eq!(tr.t.len(), 21);
    }
}
