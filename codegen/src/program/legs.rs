//! The virtual legs: each `[[leg]]`'s length `L` and angle `phi` from its
//! first point to its second, and their Jacobian, made of the model's own
//! `points` and `point_jacobians` (serial or reduced by loops alike). With
//! `d = p_to − p_from`,
//!
//! ```text
//! L = |d|,   phi = atan2(−d_x, d_y),   ∂L = (d_x ∂d_x + d_y ∂d_y) / L,   ∂phi = (d_x ∂d_y − d_y ∂d_x) / L²
//! ```
//!
//! `phi` is measured from the upward vertical, counter-clockwise (the
//! direction `(−sin phi, cos phi)`), in `(−π, π]` as `atan2` gives it.

use super::arena::{Arg, Id, Node, Output, Program};
use super::compose::splice;
use super::folded::{Folded, Ops};
use crate::front::model::Leg;

/// `(L, phi)` of every leg, `NL × 2`.
pub(crate) fn lengths_and_angles(points: &Program, legs: &[Leg]) -> Program {
    let mut prog = Program::default();
    let mut ops = Ops { prog: &mut prog };
    let mut out = Vec::new();
    for leg in legs {
        let d = difference(&mut ops, points, leg);
        let (l, phi) = length_and_angle(&mut ops, d);
        out.extend([ops.id(l), ops.id(phi)]);
    }
    prog.outputs = vec![Output {
        name: "leg",
        shape: (legs.len(), 2),
        values: out,
    }];
    prog
}

/// `∂(L, phi)/∂q`, `2 NL × NQ`, from the points' Jacobian (`2 NP × (NQ + NR)`).
pub(crate) fn jacobian(points: &Program, jacobians: &Program, legs: &[Leg], nq: usize) -> Program {
    let mut prog = Program::default();
    let mut ops = Ops { prog: &mut prog };
    let j = &jacobians.outputs[0];
    let cols = j.shape.1;
    let mut out = Vec::new();
    for leg in legs {
        let d = difference(&mut ops, points, leg);
        let [dx, dy, _] = d;
        let rows =
            |p: usize, c: usize| j.values[(2 * p + c) * cols..(2 * p + c) * cols + nq].to_vec();
        let mut grad = |c: usize| -> Vec<Folded> {
            let (to, from) = (rows(leg.to, c), rows(leg.from, c));
            let to = splice(jacobians, &to, &mut ops, &mut same, &|_, _| None);
            let from = splice(jacobians, &from, &mut ops, &mut same, &|_, _| None);
            to.into_iter()
                .zip(from)
                .map(|(a, b)| ops.sub(a, b))
                .collect()
        };
        let (gx, gy) = (grad(0), grad(1));
        let (l, _) = length_and_angle(&mut ops, d);
        let inv = ops.recip(l);
        let inv2 = ops.mul(inv, inv);
        for k in 0..nq {
            let radial = ops.dot([(dx, gx[k]), (dy, gy[k])]);
            let dl = ops.mul(radial, inv);
            out.push(ops.id(dl));
        }
        for k in 0..nq {
            let (a, b) = (ops.mul(dx, gy[k]), ops.mul(dy, gx[k]));
            let turn = ops.sub(a, b);
            let dphi = ops.mul(turn, inv2);
            out.push(ops.id(dphi));
        }
    }
    prog.outputs = vec![Output {
        name: "J",
        shape: (2 * legs.len(), nq),
        values: out,
    }];
    prog
}

/// Every input read as itself.
fn same(ops: &mut Ops, arg: Arg, i: usize) -> Folded {
    Folded::node(ops.prog.input(arg, i))
}

/// `p_to − p_from` from the `points` program, and `−d_x` as `from_x − to_x`
/// (so that equal abscissas give `+0` and `atan2` gives `π`, not `−π`).
fn difference(ops: &mut Ops, points: &Program, leg: &Leg) -> [Folded; 3] {
    let pos = &points.outputs[0].values;
    let ids: Vec<Id> = [2 * leg.to, 2 * leg.to + 1, 2 * leg.from, 2 * leg.from + 1]
        .map(|i| pos[i])
        .to_vec();
    let v = splice(points, &ids, ops, &mut same, &|_, _| None);
    [
        ops.sub(v[0], v[2]),
        ops.sub(v[1], v[3]),
        ops.sub(v[2], v[0]),
    ]
}

fn length_and_angle(ops: &mut Ops, [dx, dy, minus_dx]: [Folded; 3]) -> (Folded, Folded) {
    let (xx, yy) = (ops.mul(dx, dx), ops.mul(dy, dy));
    let sum = ops.add(xx, yy);
    let sum = ops.id(sum);
    let l = Folded::node(ops.prog.add_node(Node::Sqrt(sum)));
    let (y, x) = (ops.id(minus_dx), ops.id(dy));
    let phi = Folded::node(ops.prog.add_node(Node::Atan2(y, x)));
    (l, phi)
}
