//! A loop model's base parameters. The open tree's base columns (found exactly,
//! `super::regressor`) stay independent as functions of the tree's state, but
//! projected by `Sᵀ` onto fewer coordinates more of them can become
//! combinations of the others. `S` is not a polynomial, so they are told apart
//! here numerically, at the model file's geometry as the reduced regressor is:
//! the reduced `Yb` is evaluated at states near the picture's pose, its columns
//! are reduced in order by Gram–Schmidt, and a column left with less than
//! [`DEPENDENT`] of its norm is a combination of the earlier ones, whose
//! coefficients (least squares on those) fold its parameter into theirs:
//! `Yb β = Σ_kept y_i (β_i + Σ_d c_di β_d)`.

use super::arena::{Arg, Id, Program};
use crate::algebra::rational::Rational;
use crate::mechanics::Dynamics;

/// A column that keeps less than this fraction of its norm after the earlier
/// columns are projected out is a combination of them.
const DEPENDENT: f64 = 1e-8;

/// Which of the tree's base columns the reduced regressor keeps, and how the
/// others fold into them.
pub(crate) struct Reduction {
    /// Indices into the tree's base columns, in order.
    pub(crate) kept: Vec<usize>,
    /// For each tree base column, `(kept index, c)`: column `j` is `Σ c y_kept`
    /// (a kept column is itself with `c = 1`).
    pub(crate) fold: Vec<Vec<(usize, Rational)>>,
}

/// The reduction of a reduced `Yb` program (`nq × nb` output) sampled at
/// `samples` states, each a function from an argument element to its value.
pub(crate) fn reduce(
    yb: &Program,
    nq: usize,
    samples: &[Box<dyn Fn(Arg, usize) -> f64 + '_>],
) -> Reduction {
    let nb = yb.outputs[0].shape.1;
    // Stacked rows: one column per base parameter.
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); nb];
    for sample in samples {
        let y = &yb.eval(sample)[0];
        if y.iter().any(|x| !x.is_finite()) {
            continue;
        }
        for i in 0..nq {
            for (j, column) in columns.iter_mut().enumerate() {
                column.push(y[i * nb + j]);
            }
        }
    }
    let mut q: Vec<Vec<f64>> = Vec::new(); // orthonormal, one per kept column
    let mut r: Vec<Vec<f64>> = Vec::new(); // r[k][i] = q_i · kept column k
    let mut kept = Vec::new();
    let mut fold = Vec::with_capacity(nb);
    for (j, column) in columns.iter().enumerate() {
        let norm = dot(column, column).sqrt();
        let mut rest = column.clone();
        let mut coefficients = vec![0.0; q.len()];
        // Twice, for orthogonality to working precision.
        for _ in 0..2 {
            for (i, qi) in q.iter().enumerate() {
                let c = dot(qi, &rest);
                coefficients[i] += c;
                for (x, y) in rest.iter_mut().zip(qi) {
                    *x -= c * y;
                }
            }
        }
        let left = dot(&rest, &rest).sqrt();
        if norm == 0.0 {
            fold.push(Vec::new());
        } else if left > DEPENDENT * norm {
            let index = kept.len();
            kept.push(j);
            let mut own = coefficients.clone();
            own.push(left);
            r.push(own);
            q.push(rest.iter().map(|x| x / left).collect());
            fold.push(vec![(index, Rational::ONE)]);
        } else {
            // column = Σ_i coefficients_i q_i = Σ_k c_k kept_k with R c = coefficients.
            let n = q.len();
            let mut c = vec![0.0; n];
            for k in (0..n).rev() {
                let s: f64 = (k + 1..n).map(|m| r[m][k] * c[m]).sum();
                c[k] = (coefficients[k] - s) / r[k][k];
            }
            fold.push(
                c.into_iter()
                    .enumerate()
                    .filter(|&(_, x)| x.abs() > 1e-12)
                    .map(|(k, x)| (k, nearest_rational(x)))
                    .collect(),
            );
        }
    }
    Reduction { kept, fold }
}

/// States near the picture's pose (where the loops close), from a fixed
/// sequence: what the base reduction samples the reduced regressor at.
#[allow(clippy::type_complexity)]
pub(crate) fn sample_states(d: &Dynamics, n: usize) -> Vec<Box<dyn Fn(Arg, usize) -> f64 + '_>> {
    let m = &d.model;
    let mut pose = vec![0.0; m.independent().len()];
    for &(s, v) in &m.picture_pose {
        if let Some(i) = m.independent().iter().position(|&q| q == s) {
            pose[i] = v;
        }
    }
    // SplitMix64, seeded: the same states on every run, so the output is deterministic.
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = move |scale: f64| {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        scale * ((z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0)
    };
    let sizes = [m.independent().len(), m.prescribed.len(), m.inputs.len()];
    (0..n)
        .map(|_| {
            let q: Vec<f64> = pose.iter().map(|p| p + next(0.3)).collect();
            let [qd, qdd]: [Vec<f64>; 2] =
                [0, 1].map(|_| (0..sizes[0]).map(|_| next(2.0)).collect());
            let [r, rd]: [Vec<f64>; 2] = [0, 1].map(|_| (0..sizes[1]).map(|_| next(0.3)).collect());
            let a: Vec<f64> = (0..sizes[2]).map(|_| next(10.0)).collect();
            Box::new(move |arg: Arg, i: usize| match arg {
                Arg::Q => q[i],
                Arg::Qd => qd[i],
                Arg::Qdd => qdd[i],
                Arg::R => r[i],
                Arg::Rd => rd[i],
                Arg::A => a[i],
                _ => 0.0,
            }) as Box<dyn Fn(Arg, usize) -> f64>
        })
        .collect()
}

/// The reduced `Yb` with only the kept columns, and `β` with the others folded in.
pub(crate) fn reduced_base(yb: &Program, beta: &Program, r: &Reduction) -> (Program, Program) {
    let mut kept = yb.clone();
    let nb = yb.outputs[0].shape.1;
    let rows = yb.outputs[0].shape.0;
    let values = &yb.outputs[0].values;
    kept.outputs[0].values = (0..rows)
        .flat_map(|i| r.kept.iter().map(move |&j| values[i * nb + j]))
        .collect();
    kept.outputs[0].shape = (rows, r.kept.len());
    let mut prog = Program::default();
    let mut ops = super::folded::Ops { prog: &mut prog };
    let tree_beta = super::compose::splice(
        beta,
        &beta.outputs[0].values,
        &mut ops,
        &mut |ops, arg, i| super::folded::Folded::node(ops.prog.input(arg, i)),
        &|_, _| None,
    );
    let mut sums = vec![Vec::new(); r.kept.len()];
    for (j, fold) in r.fold.iter().enumerate() {
        for &(k, c) in fold {
            sums[k].push((super::folded::Folded::Const(c), tree_beta[j]));
        }
    }
    let out: Vec<Id> = sums
        .into_iter()
        .map(|terms| {
            let x = ops.dot(terms);
            ops.id(x)
        })
        .collect();
    prog.outputs = vec![super::arena::Output {
        name: "beta",
        shape: (out.len(), 1),
        values: out,
    }];
    (kept, prog)
}

/// The base columns and combinations of `k` after the reduction.
pub(crate) fn fold_base(
    r: &Reduction,
    columns: &[usize],
    combination: &[Vec<(usize, crate::algebra::rational::Rational)>],
) -> (
    Vec<usize>,
    Vec<Vec<(usize, crate::algebra::rational::Rational)>>,
) {
    use crate::algebra::rational::Rational;
    let kept = r.kept.iter().map(|&j| columns[j]).collect();
    let mut sums: Vec<std::collections::BTreeMap<usize, Rational>> =
        vec![Default::default(); r.kept.len()];
    for (j, fold) in r.fold.iter().enumerate() {
        for &(k, c) in fold {
            for &(coefficient, weight) in &combination[j] {
                let e = sums[k].entry(coefficient).or_insert(Rational::ZERO);
                // The folds are rounded to 100 bits: an overflow keeps the term as it was.
                *e = c
                    .checked_mul(weight)
                    .and_then(|x| e.checked_add(x))
                    .unwrap_or(*e);
            }
        }
    }
    let combination = sums
        .into_iter()
        .map(|s| s.into_iter().filter(|(_, c)| !c.is_zero()).collect())
        .collect();
    (kept, combination)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The simplest rational within a few units in the last place of `x` (the
/// continued fraction's first convergent that close): `0.0729` is `729/10000`, so
/// products of such values stay exact and small; a value with no short fraction
/// gets the convergent with a denominator under 2⁵³.
pub(crate) fn nearest_rational(x: f64) -> Rational {
    if x == 0.0 || !x.is_finite() {
        return Rational::ZERO;
    }
    let tol = 4.0 * f64::EPSILON * x.abs();
    let (mut h0, mut h1, mut k0, mut k1): (i128, i128, i128, i128) = (0, 1, 1, 0);
    let mut rest = x.abs();
    let mut best = Rational::ZERO;
    for _ in 0..64 {
        let a = rest.floor();
        if a > 1e18 {
            break;
        }
        let a = a as i128;
        let (h, k) = (a * h1 + h0, a * k1 + k0);
        if k > 1 << 53 {
            break;
        }
        (h0, h1, k0, k1) = (h1, h, k1, k);
        best = Rational::new(if x < 0.0 { -h } else { h }, k).unwrap_or(best);
        if (h as f64 / k as f64 - x.abs()).abs() <= tol {
            break;
        }
        let frac = rest - a as f64;
        if frac <= 0.0 {
            break;
        }
        rest = 1.0 / frac;
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_decimals_come_back_as_their_fractions() {
        assert_eq!(
            nearest_rational(0.27 * 0.27),
            Rational::new(729, 10000).unwrap()
        );
        assert_eq!(nearest_rational(-0.5), Rational::new(-1, 2).unwrap());
        assert_eq!(nearest_rational(1.0 / 3.0), Rational::new(1, 3).unwrap());
        let pi = nearest_rational(std::f64::consts::PI);
        assert!((pi.to_f64() - std::f64::consts::PI).abs() < 1e-15);
    }
}
