//! Forward dynamics and its exact linearisation assembled around one solve of
//! `M̄ α = T⁻ᵀ B u − h̄`, with `q̈ = T⁻¹ (α − B_r r̈)` returned, by the factorisation
//! of `M̄` ([`super::ldlt`]) or, on a chain, the articulated-body pass.
//!
//! The linearisation differentiates exactly, in the normal form: with `φ = T q`,
//! `∂α/∂φ_i = −M̄⁻¹ (∂M̄/∂φ_i α + ∂h̄/∂φ_i − T⁻ᵀ ∂B/∂φ_i u)`, `∂h̄/∂w_k = 2 H̄_k w_k`,
//! and `∂α/∂u = M̄⁻¹ T⁻ᵀ B`, every solve reusing the one factorisation; then
//! `∂q̈/∂q = T⁻¹ (∂α/∂φ) T`, and `∂q̈/∂q̇ = T⁻¹ (∂α/∂w) C_w` with `w = C_w q̇ + …`.
//! The program that forms the right-hand sides is built with the accelerations
//! as inputs ([`Arg::Solved`]) and assembled around the solve
//! ([`Program::copy_independent`]), so every sine, cosine and coefficient product
//! is shared between the two halves.

use super::aba::ArticulatedSolve;
use super::arena::{Arg, Id, Output, Program};
use super::folded::{Folded, Ops, applied, columns_through, transposed};
use super::ldlt::Factor;
use super::pass_values::Val;
use crate::algebra::rational::Rational;
use crate::mechanics::Dynamics;
use crate::mechanics::forms::Form;

/// How `M̄ α = b` is solved: by an unrolled block `LDLᵀ` of `M̄` with blocks of
/// these sizes, or (a chain) by the articulated-body pass, `α = T M⁻¹ Tᵀ b` since
/// `M = Tᵀ M̄ T`.
pub(crate) enum Solve<'s> {
    Blocks(&'s [usize]),
    Articulated(&'s ArticulatedSolve),
}

/// [`Solve`] with the factorisation made (or the pass with the form's `T`).
enum Solver<'s> {
    Factor(Factor),
    Articulated(&'s ArticulatedSolve, &'s [Vec<Rational>]),
}

impl Solver<'_> {
    fn solve(&self, ops: &mut Ops, b: &[Folded]) -> Vec<Folded> {
        match *self {
            Solver::Factor(ref f) => f.solve(ops, b),
            Solver::Articulated(s, t) => {
                let tb = transposed(ops, t, b);
                let tau: Vec<Val> = tb
                    .into_iter()
                    .map(|v| match v {
                        Folded::Const(c) if c.is_zero() => Val::Zero,
                        Folded::Const(c) => Val::Of(ops.signed_constant(c)),
                        Folded::Node(s) => Val::Of(s),
                    })
                    .collect();
                let x: Vec<Folded> = s
                    .solve(ops.prog, &tau)
                    .into_iter()
                    .map(|v| match v {
                        Val::Zero => Folded::ZERO,
                        Val::Of(s) => Folded::Node(s),
                    })
                    .collect();
                applied(ops, t, &x)
            }
        }
    }
}

/// The solve and what follows it, around the right-hand sides in `built`, in
/// `copy` (the part of `built` independent of the solve, with its node map).
pub(crate) fn assemble(
    d: &Dynamics,
    form: &Form<'_>,
    built: &Program,
    linearize: bool,
    copy: (Program, Vec<Option<Id>>),
    solve: Solve<'_>,
) -> Program {
    let (n, nu, nw) = (d.nq(), d.nu(), d.model.velocity_basis.len());
    let actuated = !d.model.actuators.is_empty();
    let (mut prog, mut map) = copy;
    // The values of a built output in the new program (`None`: it depends on α).
    let values = |map: &[Option<Id>], o: &Output| -> Vec<Option<Id>> {
        o.values.iter().map(|v| map[v.0 as usize]).collect()
    };
    let mut outputs = built.outputs.iter();
    let mut next = || outputs.next().expect("one output per spec");
    let (m_out, h_out) = (next(), next());
    let bu_out = actuated.then(&mut next);
    let mut ops = Ops { prog: &mut prog };
    let read = |ops: &Ops, ids: Vec<Option<Id>>| -> Vec<Folded> {
        ids.into_iter()
            .map(|id| ops.of(id.expect("independent of the solve")))
            .collect()
    };
    let m_flat = read(&ops, values(&map, m_out));
    let m: Vec<Vec<Folded>> = m_flat.chunks(n).map(<[Folded]>::to_vec).collect();
    let h = read(&ops, values(&map, h_out));
    let factor = match solve {
        Solve::Blocks(sizes) => Solver::Factor(Factor::new(&mut ops, &m, sizes)),
        Solve::Articulated(s) => Solver::Articulated(s, &form.t),
    };
    let forces: Vec<Folded> = match bu_out {
        Some(o) => read(&ops, values(&map, o)),
        None => (0..n)
            .map(|j| Folded::node(ops.prog.input(Arg::U, j)))
            .collect(),
    };
    let qu = transposed(&mut ops, &form.tinv, &forces);
    let rhs: Vec<Folded> = (0..n).map(|a| ops.sub(qu[a], h[a])).collect();
    let alpha = factor.solve(&mut ops, &rhs);
    // q̈ = T⁻¹ (α − B_r r̈), with r̈ an input.
    let prescribed: Vec<Folded> = form
        .prescribed_input
        .iter()
        .map(|input| match input {
            Some(i) => Folded::node(ops.prog.input(Arg::A, *i)),
            None => Folded::ZERO,
        })
        .collect();
    let alpha_q: Vec<Folded> = (0..n)
        .map(|a| {
            let r = ops.combine(form.br[a].iter().copied().zip(prescribed.iter().copied()));
            ops.sub(alpha[a], r)
        })
        .collect();
    let qdd = applied(&mut ops, &form.tinv, &alpha_q);
    let qdd_ids: Vec<Id> = qdd.iter().map(|&v| ops.id(v)).collect();
    if !linearize {
        prog.outputs = vec![Output {
            name: "qdd",
            shape: (n, 1),
            values: qdd_ids,
        }];
        return prog;
    }
    let g_outs: Vec<&Output> = (0..nw).map(|_| next()).collect();
    let b_out = actuated.then(&mut next);
    let mut v_outs = Vec::new();
    for _ in 0..n {
        let v = next();
        let dbu = actuated.then(&mut next);
        v_outs.push((v, dbu));
    }
    let alpha_ids: Vec<Id> = alpha.iter().map(|&v| ops.id(v)).collect();
    built.copy_dependent(ops.prog, &mut map, Arg::Solved, &alpha_ids);
    let all = |ops: &Ops, map: &[Option<Id>], o: &Output| -> Vec<Folded> {
        o.values
            .iter()
            .map(|v| ops.of(map[v.0 as usize].expect("copied")))
            .collect()
    };
    // ∂α/∂φ_i = −M̄⁻¹ (∂M̄/∂φ_i α + ∂h̄/∂φ_i − T⁻ᵀ ∂B/∂φ_i u).
    let mut z = vec![vec![Folded::ZERO; n]; n];
    for (i, (v, dbu)) in v_outs.iter().enumerate() {
        let mut rhs: Vec<Folded> = all(&ops, &map, v).into_iter().map(|x| ops.neg(x)).collect();
        if let Some(o) = dbu {
            let dbu = all(&ops, &map, o);
            let dq = transposed(&mut ops, &form.tinv, &dbu);
            for (r, x) in rhs.iter_mut().zip(dq) {
                *r = ops.add(*r, x);
            }
        }
        for (a, x) in factor.solve(&mut ops, &rhs).into_iter().enumerate() {
            z[a][i] = x;
        }
    }
    // ∂q̈/∂q = T⁻¹ (∂α/∂φ) T.
    let dalpha_dq: Vec<Vec<Folded>> = z
        .iter()
        .map(|row| transposed(&mut ops, &form.t, row))
        .collect();
    let dq = columns_through(&mut ops, &form.tinv, &dalpha_dq);
    // ∂α/∂q̇_j = −M̄⁻¹ Σ_k (2 H̄_k w_k) C_w[k][j].
    let g: Vec<Vec<Folded>> = g_outs.iter().map(|o| all(&ops, &map, o)).collect();
    let mut y = vec![vec![Folded::ZERO; n]; n];
    #[allow(clippy::needless_range_loop)] // y is filled by columns
    for j in 0..n {
        let rhs: Vec<Folded> = (0..n)
            .map(|a| {
                let s = ops.combine((0..nw).map(|k| (form.cw[k][j], g[k][a])));
                ops.neg(s)
            })
            .collect();
        for (a, x) in factor.solve(&mut ops, &rhs).into_iter().enumerate() {
            y[a][j] = x;
        }
    }
    let dqd = columns_through(&mut ops, &form.tinv, &y);
    // ∂q̈/∂u = T⁻¹ M̄⁻¹ T⁻ᵀ B.
    let b: Vec<Vec<Folded>> = match b_out {
        Some(o) => all(&ops, &map, o)
            .chunks(nu)
            .map(<[Folded]>::to_vec)
            .collect(),
        None => (0..n)
            .map(|i| {
                (0..nu)
                    .map(|j| {
                        Folded::Const(if i == j {
                            Rational::ONE
                        } else {
                            Rational::ZERO
                        })
                    })
                    .collect()
            })
            .collect(),
    };
    let mut du = vec![vec![Folded::ZERO; nu]; n];
    for j in 0..nu {
        let column: Vec<Folded> = (0..n).map(|i| b[i][j]).collect();
        let q = transposed(&mut ops, &form.tinv, &column);
        let x = factor.solve(&mut ops, &q);
        for (a, v) in applied(&mut ops, &form.tinv, &x).into_iter().enumerate() {
            du[a][j] = v;
        }
    }
    // A = [[0, I], [∂q̈/∂q, ∂q̈/∂q̇]], Bx = [[0], [∂q̈/∂u]], row-major.
    let mut a_values = Vec::with_capacity(4 * n * n);
    for r in 0..n {
        for c in 0..2 * n {
            let v = if c == n + r {
                Folded::Const(Rational::ONE)
            } else {
                Folded::ZERO
            };
            a_values.push(ops.id(v));
        }
    }
    for (dq_row, dqd_row) in dq.iter().zip(&dqd) {
        for &v in dq_row.iter().chain(dqd_row) {
            let id = ops.id(v);
            a_values.push(id);
        }
    }
    let mut bx_values = Vec::with_capacity(2 * n * nu);
    for _ in 0..n * nu {
        bx_values.push(ops.id(Folded::ZERO));
    }
    for row in &du {
        for &v in row {
            let id = ops.id(v);
            bx_values.push(id);
        }
    }
    prog.outputs = vec![
        Output {
            name: "qdd",
            shape: (n, 1),
            values: qdd_ids,
        },
        Output {
            name: "A",
            shape: (2 * n, 2 * n),
            values: a_values,
        },
        Output {
            name: "Bx",
            shape: (2 * n, nu),
            values: bx_values,
        },
    ];
    prog
}
