//! Arithmetic while a solve is unrolled into a program: values that are exact
//! constants fold at build time, and zeros, ones and signs emit no operation
//! ([`Ops`]); and the rational maps between a form's coordinates and the
//! model's (`T`, `T⁻¹`, their transposes), as running sums for a chain.

use super::arena::{Id, Node, Program, Signed};
use crate::algebra::rational::Rational;

/// A value while a solve is unrolled: an exact constant, folded at build time,
/// or a node with a pending sign. Unlike the recursive passes' values
/// (`pass_values::Val`, exactly zero or a node), every constant stays exact: the
/// factorisation reads `M̄`'s constant entries and folds whole products of them.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Folded {
    Const(Rational),
    Node(Signed),
}

impl Folded {
    pub(crate) const ZERO: Folded = Folded::Const(Rational::ZERO);

    /// A node as a positive value.
    pub(crate) fn node(id: Id) -> Folded {
        Folded::Node(Signed {
            id,
            negative: false,
        })
    }
}

/// Arithmetic on [`Folded`]s that emits no operation for a zero, a one or a sign.
pub(crate) struct Ops<'p> {
    pub(crate) prog: &'p mut Program,
}

impl Ops<'_> {
    pub(crate) fn of(&self, id: Id) -> Folded {
        match self.prog.nodes[id.0 as usize] {
            Node::Const(c) => Folded::Const(self.prog.constant_value(c)),
            // The sign folds into whatever uses the value.
            Node::Neg(x) => Folded::Node(Signed {
                id: x,
                negative: true,
            }),
            _ => Folded::node(id),
        }
    }

    /// A constant as a node with a sign, its magnitude the node.
    pub(crate) fn signed_constant(&mut self, c: Rational) -> Signed {
        let mag = c.checked_abs().expect("a reduced rational has a magnitude");
        Signed {
            id: self.prog.constant(mag),
            negative: c.is_negative(),
        }
    }

    pub(crate) fn neg(&mut self, a: Folded) -> Folded {
        match a {
            Folded::Const(c) => c.checked_neg().map_or_else(
                |_| {
                    let s = self.signed_constant(c);
                    Folded::Node(Signed {
                        negative: !s.negative,
                        ..s
                    })
                },
                Folded::Const,
            ),
            Folded::Node(s) => Folded::Node(Signed {
                negative: !s.negative,
                ..s
            }),
        }
    }

    pub(crate) fn add(&mut self, a: Folded, b: Folded) -> Folded {
        match (a, b) {
            (Folded::Const(x), Folded::Const(y)) => match x.checked_add(y) {
                Ok(c) => Folded::Const(c),
                Err(_) => {
                    let (x, y) = (self.signed_constant(x), self.signed_constant(y));
                    self.add(Folded::Node(x), Folded::Node(y))
                }
            },
            (Folded::Const(c), other) | (other, Folded::Const(c)) if c.is_zero() => other,
            (Folded::Const(c), Folded::Node(s)) | (Folded::Node(s), Folded::Const(c)) => {
                let k = self.signed_constant(c);
                self.add(Folded::Node(k), Folded::Node(s))
            }
            // x − x: exactly zero for every finite x.
            (Folded::Node(x), Folded::Node(y)) if x.id == y.id && x.negative != y.negative => {
                Folded::ZERO
            }
            (Folded::Node(x), Folded::Node(y)) => {
                let (id, negative) = match (x.negative, y.negative) {
                    (false, false) => (self.prog.add_node(Node::Add(x.id, y.id)), false),
                    (false, true) => (self.prog.add_node(Node::Sub(x.id, y.id)), false),
                    (true, false) => (self.prog.add_node(Node::Sub(y.id, x.id)), false),
                    (true, true) => (self.prog.add_node(Node::Add(x.id, y.id)), true),
                };
                Folded::Node(Signed { id, negative })
            }
        }
    }

    pub(crate) fn sub(&mut self, a: Folded, b: Folded) -> Folded {
        let b = self.neg(b);
        self.add(a, b)
    }

    pub(crate) fn mul(&mut self, a: Folded, b: Folded) -> Folded {
        match (a, b) {
            (Folded::Const(x), Folded::Const(y)) => match x.checked_mul(y) {
                Ok(c) => Folded::Const(c),
                Err(_) => {
                    let (x, y) = (self.signed_constant(x), self.signed_constant(y));
                    self.mul(Folded::Node(x), Folded::Node(y))
                }
            },
            (Folded::Const(c), Folded::Node(s)) | (Folded::Node(s), Folded::Const(c)) => {
                if c.is_zero() {
                    Folded::ZERO
                } else if c.checked_abs() == Ok(Rational::ONE) {
                    Folded::Node(Signed {
                        negative: s.negative != c.is_negative(),
                        ..s
                    })
                } else {
                    let k = self.signed_constant(c);
                    Folded::Node(self.prog.mul(k, s))
                }
            }
            (Folded::Node(x), Folded::Node(y)) => Folded::Node(self.prog.mul(x, y)),
        }
    }

    /// `1/a`: the one kind of division.
    pub(crate) fn recip(&mut self, a: Folded) -> Folded {
        match a {
            Folded::Const(c) if !c.is_zero() => c.recip().map_or_else(
                |_| {
                    let s = self.signed_constant(c);
                    self.recip(Folded::Node(s))
                },
                Folded::Const,
            ),
            Folded::Const(c) => {
                let s = self.signed_constant(c);
                self.recip(Folded::Node(s))
            }
            Folded::Node(s) => {
                let one = self.prog.constant(Rational::ONE);
                Folded::Node(Signed {
                    id: self.prog.add_node(Node::Div(one, s.id)),
                    negative: s.negative,
                })
            }
        }
    }

    /// `Σ a_i b_i`.
    pub(crate) fn dot(&mut self, terms: impl IntoIterator<Item = (Folded, Folded)>) -> Folded {
        let mut acc = Folded::ZERO;
        for (a, b) in terms {
            let p = self.mul(a, b);
            acc = self.add(acc, p);
        }
        acc
    }

    /// `Σ c_i v_i` with rational `c_i`.
    pub(crate) fn combine(
        &mut self,
        terms: impl IntoIterator<Item = (Rational, Folded)>,
    ) -> Folded {
        let mut acc = Folded::ZERO;
        for (c, v) in terms {
            if c.is_zero() {
                continue;
            }
            let term = self.mul(Folded::Const(c), v);
            acc = self.add(acc, term);
        }
        acc
    }

    /// The value as a node, for an output.
    pub(crate) fn id(&mut self, v: Folded) -> Id {
        match v {
            Folded::Const(c) => {
                let s = self.signed_constant(c);
                self.prog.materialize(s)
            }
            Folded::Node(s) => self.prog.materialize(s),
        }
    }
}

/// The transpose of a rational matrix applied to a vector: `Σ_b m[b][a] v_b`.
/// For a chain's `T` (ones on and below the diagonal) these are the sums from
/// each entry to the last, each the next one's plus one term.
pub(crate) fn transposed(ops: &mut Ops, m: &[Vec<Rational>], v: &[Folded]) -> Vec<Folded> {
    if cumulative(m) {
        let mut out = v.to_vec();
        for a in (0..v.len().saturating_sub(1)).rev() {
            out[a] = ops.add(out[a + 1], v[a]);
        }
        return out;
    }
    (0..v.len())
        .map(|a| ops.combine((0..v.len()).map(|b| (m[b][a], v[b]))))
        .collect()
}

/// A rational matrix applied to a vector: `Σ_b m[a][b] v_b` (for a chain's `T`,
/// running sums).
pub(crate) fn applied(ops: &mut Ops, m: &[Vec<Rational>], v: &[Folded]) -> Vec<Folded> {
    if cumulative(m) {
        let mut out = v.to_vec();
        for a in 1..v.len() {
            out[a] = ops.add(out[a - 1], v[a]);
        }
        return out;
    }
    m.iter()
        .map(|row| ops.combine(row.iter().copied().zip(v.iter().copied())))
        .collect()
}

/// Whether a square matrix has ones on and below the diagonal and zeros above
/// (a chain's map from joint to absolute angles), with more than one row.
fn cumulative(m: &[Vec<Rational>]) -> bool {
    m.len() > 1
        && m.iter().enumerate().all(|(i, row)| {
            row.len() == m.len()
                && row.iter().enumerate().all(|(j, &c)| {
                    c == if j <= i {
                        Rational::ONE
                    } else {
                        Rational::ZERO
                    }
                })
        })
}

/// `T⁻¹ X` for a matrix `X` of values, column by column.
pub(crate) fn columns_through(
    ops: &mut Ops,
    tinv: &[Vec<Rational>],
    x: &[Vec<Folded>],
) -> Vec<Vec<Folded>> {
    let n = x.len();
    let cols = x.first().map_or(0, Vec::len);
    let mut out = vec![vec![Folded::ZERO; cols]; n];
    for c in 0..cols {
        let column: Vec<Folded> = (0..n).map(|r| x[r][c]).collect();
        for (r, v) in applied(ops, tinv, &column).into_iter().enumerate() {
            out[r][c] = v;
        }
    }
    out
}
