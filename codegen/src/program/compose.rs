//! Programs made of other programs: [`splice`] copies the part of one program
//! that some of its values need into another, with its inputs bound to values
//! there (folding constants, zeros, ones and signs as it goes, see [`Ops`]),
//! and [`Tangents`] differentiates a program's values with respect to its
//! inputs in forward mode, node by node. A loop model's functions are built
//! this way from the open tree's (`super::reduced`).

use super::arena::{Arg, Id, Node, Program};
use super::folded::{Folded, Ops};
use crate::algebra::rational::Rational;

/// The values `values` of `src`, computed in `ops`'s program with each input
/// element `Input(arg, i)` of `src` read as `input(ops, arg, i)`, and the sine
/// and cosine of an input element as `trig(arg, i)` where it gives them (a
/// loop's angle, whose sine and cosine the closure has without a call).
pub(crate) fn splice(
    src: &Program,
    values: &[Id],
    ops: &mut Ops,
    input: &mut dyn FnMut(&mut Ops, Arg, usize) -> Folded,
    trig: &dyn Fn(Arg, usize) -> Option<(Folded, Folded)>,
) -> Vec<Folded> {
    let mut needed = vec![false; src.nodes.len()];
    for v in values {
        needed[v.0 as usize] = true;
    }
    for i in (0..src.nodes.len()).rev() {
        if needed[i] {
            for operand in operands(src.nodes[i]) {
                needed[operand.0 as usize] = true;
            }
        }
    }
    let mut image: Vec<Folded> = vec![Folded::ZERO; src.nodes.len()];
    for (i, &node) in src.nodes.iter().enumerate() {
        if !needed[i] {
            continue;
        }
        let x = |id: Id| image[id.0 as usize];
        image[i] = match node {
            Node::Input(arg, j) => input(ops, arg, j as usize),
            Node::Const(c) => Folded::Const(src.constant_value(c)),
            Node::Add(a, b) => ops.add(x(a), x(b)),
            Node::Sub(a, b) => ops.sub(x(a), x(b)),
            Node::Mul(a, b) => ops.mul(x(a), x(b)),
            Node::Neg(a) => ops.neg(x(a)),
            Node::Div(a, b) => divide(ops, x(a), x(b)),
            Node::Sin(a) | Node::Cos(a) if known(src, a, trig).is_some() => {
                let (s, c) = known(src, a, trig).expect("just seen");
                if matches!(node, Node::Sin(_)) { s } else { c }
            }
            Node::Sin(a) => unary(ops, x(a), Node::Sin),
            Node::Cos(a) => unary(ops, x(a), Node::Cos),
            Node::Sqrt(a) => unary(ops, x(a), Node::Sqrt),
            Node::Atan2(a, b) => {
                let (y, x) = (ops.id(x(a)), ops.id(x(b)));
                Folded::node(ops.prog.add_node(Node::Atan2(y, x)))
            }
        };
    }
    values.iter().map(|v| image[v.0 as usize]).collect()
}

/// The sine and cosine `trig` gives for node `a` of `src`, when it is an input.
fn known(
    src: &Program,
    a: Id,
    trig: &dyn Fn(Arg, usize) -> Option<(Folded, Folded)>,
) -> Option<(Folded, Folded)> {
    match src.nodes[a.0 as usize] {
        Node::Input(arg, j) => trig(arg, j as usize),
        _ => None,
    }
}

/// `a / b`, folded when both are exact (a constant divisor `b` is exact).
pub(crate) fn divide(ops: &mut Ops, a: Folded, b: Folded) -> Folded {
    match b {
        Folded::Const(c) if !c.is_zero() => match c.recip() {
            Ok(r) => ops.mul(a, Folded::Const(r)),
            Err(_) => {
                let (a, b) = (ops.id(a), ops.id(b));
                Folded::node(ops.prog.add_node(Node::Div(a, b)))
            }
        },
        _ => {
            if let Folded::Const(c) = a
                && c == Rational::ONE
            {
                return ops.recip(b);
            }
            let (a, b) = (ops.id(a), ops.id(b));
            Folded::node(ops.prog.add_node(Node::Div(a, b)))
        }
    }
}

fn unary(ops: &mut Ops, a: Folded, f: fn(Id) -> Node) -> Folded {
    let a = ops.id(a);
    Folded::node(ops.prog.add_node(f(a)))
}

/// The operands of a node.
pub(crate) fn operands(node: Node) -> impl Iterator<Item = Id> {
    let (a, b) = match node {
        Node::Add(a, b)
        | Node::Sub(a, b)
        | Node::Mul(a, b)
        | Node::Div(a, b)
        | Node::Atan2(a, b) => (Some(a), Some(b)),
        Node::Neg(a) | Node::Sin(a) | Node::Cos(a) | Node::Sqrt(a) => (Some(a), None),
        Node::Input(..) | Node::Const(..) => (None, None),
    };
    a.into_iter().chain(b)
}

/// Forward-mode derivatives of a program's values: for one input element at a
/// time, the tangent of every node the values need, by the chain rule on each
/// operation. The program grows by the tangents' nodes; a quotient's, a square
/// root's and an `atan2`'s reciprocal is one node shared by every direction.
pub(crate) struct Tangents {
    /// Which nodes of the program (as it was) the values need.
    needed: Vec<bool>,
    /// The shared reciprocals, by node.
    reciprocals: Vec<Option<Folded>>,
}

impl Tangents {
    /// Prepares the derivatives of `values` of the program.
    pub(crate) fn new(prog: &Program, values: &[Id]) -> Tangents {
        let n = prog.nodes.len();
        let mut needed = vec![false; n];
        for v in values {
            needed[v.0 as usize] = true;
        }
        for i in (0..n).rev() {
            if needed[i] {
                for operand in operands(prog.nodes[i]) {
                    needed[operand.0 as usize] = true;
                }
            }
        }
        Tangents {
            needed,
            reciprocals: vec![None; n],
        }
    }

    /// `∂ values / ∂ Input(arg, index)`, in the program.
    pub(crate) fn along(
        &mut self,
        ops: &mut Ops,
        values: &[Id],
        arg: Arg,
        index: usize,
    ) -> Vec<Folded> {
        let n = self.needed.len();
        let mut t: Vec<Folded> = vec![Folded::ZERO; n];
        let zero = |f: Folded| matches!(f, Folded::Const(c) if c.is_zero());
        for i in 0..n {
            if !self.needed[i] {
                continue;
            }
            let node = ops.prog.nodes[i];
            let dt = |id: Id| t[id.0 as usize];
            let v = Folded::node(Id(i as u32));
            let val = |id: Id| Folded::node(id);
            t[i] = match node {
                Node::Input(a, j) => {
                    if a == arg && j as usize == index {
                        Folded::Const(Rational::ONE)
                    } else {
                        Folded::ZERO
                    }
                }
                Node::Const(_) => Folded::ZERO,
                Node::Add(a, b) => ops.add(dt(a), dt(b)),
                Node::Sub(a, b) => ops.sub(dt(a), dt(b)),
                Node::Neg(a) => ops.neg(dt(a)),
                Node::Mul(a, b) => {
                    let (x, y) = (ops.mul(dt(a), val(b)), ops.mul(val(a), dt(b)));
                    ops.add(x, y)
                }
                Node::Div(a, b) => {
                    if zero(dt(a)) && zero(dt(b)) {
                        Folded::ZERO
                    } else {
                        // (a/b)' = (a' − (a/b) b') / b.
                        let r = self.reciprocal(ops, i, |ops| {
                            let one = Folded::Const(Rational::ONE);
                            divide(ops, one, val(b))
                        });
                        let vb = ops.mul(v, dt(b));
                        let top = ops.sub(dt(a), vb);
                        ops.mul(top, r)
                    }
                }
                Node::Sin(a) if !zero(dt(a)) => {
                    let c = ops.prog.add_node(Node::Cos(a));
                    ops.mul(Folded::node(c), dt(a))
                }
                Node::Cos(a) if !zero(dt(a)) => {
                    let s = ops.prog.add_node(Node::Sin(a));
                    let p = ops.mul(Folded::node(s), dt(a));
                    ops.neg(p)
                }
                Node::Sqrt(a) if !zero(dt(a)) => {
                    // (√a)' = a' / (2 √a).
                    let r = self.reciprocal(ops, i, |ops| {
                        let two = ops.add(v, v);
                        ops.recip(two)
                    });
                    ops.mul(dt(a), r)
                }
                Node::Atan2(y, x) if !(zero(dt(y)) && zero(dt(x))) => {
                    // atan2(y, x)' = (x y' − y x') / (x² + y²).
                    let r = self.reciprocal(ops, i, |ops| {
                        let (xx, yy) = (ops.mul(val(x), val(x)), ops.mul(val(y), val(y)));
                        let sum = ops.add(xx, yy);
                        ops.recip(sum)
                    });
                    let (a, b) = (ops.mul(val(x), dt(y)), ops.mul(val(y), dt(x)));
                    let top = ops.sub(a, b);
                    ops.mul(top, r)
                }
                Node::Sin(_) | Node::Cos(_) | Node::Sqrt(_) | Node::Atan2(..) => Folded::ZERO,
            };
        }
        values.iter().map(|v| t[v.0 as usize]).collect()
    }

    fn reciprocal(
        &mut self,
        ops: &mut Ops,
        node: usize,
        make: impl FnOnce(&mut Ops) -> Folded,
    ) -> Folded {
        if let Some(r) = self.reciprocals[node] {
            return r;
        }
        let r = make(ops);
        self.reciprocals[node] = Some(r);
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tangents of `f = atan2(q0 sin q1, sqrt(q0) / q1)` agree with central
    /// differences of the program's own values.
    #[test]
    fn tangents_agree_with_central_differences() {
        let mut prog = Program::default();
        let mut ops = Ops { prog: &mut prog };
        let (q0, q1) = (ops.prog.input(Arg::Q, 0), ops.prog.input(Arg::Q, 1));
        let s = ops.prog.add_node(Node::Sin(q1));
        let y = ops.prog.add_node(Node::Mul(q0, s));
        let r = ops.prog.add_node(Node::Sqrt(q0));
        let x = ops.prog.add_node(Node::Div(r, q1));
        let f = ops.prog.add_node(Node::Atan2(y, x));
        let mut tangents = Tangents::new(ops.prog, &[f]);
        let d: Vec<Id> = (0..2)
            .map(|i| {
                let t = tangents.along(&mut ops, &[f], Arg::Q, i)[0];
                ops.id(t)
            })
            .collect();
        prog.outputs = vec![
            super::super::arena::Output {
                name: "f",
                shape: (1, 1),
                values: vec![f],
            },
            super::super::arena::Output {
                name: "d",
                shape: (2, 1),
                values: d,
            },
        ];
        let at = [1.3, 0.7];
        let out = prog.eval(|_, i| at[i]);
        for i in 0..2 {
            let h = 1e-6;
            let mut plus = at;
            let mut minus = at;
            plus[i] += h;
            minus[i] -= h;
            let fd =
                (prog.eval(|_, j| plus[j])[0][0] - prog.eval(|_, j| minus[j])[0][0]) / (2.0 * h);
            assert!(
                (out[1][i] - fd).abs() < 1e-8,
                "d/dq{i}: {} vs {fd}",
                out[1][i]
            );
        }
    }
}
