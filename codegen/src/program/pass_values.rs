//! Values of the recursive passes (`newton_euler`, `articulated`): exactly zero or
//! a signed node, with arithmetic that folds zeros, signs and unit constants, and
//! parameter polynomials as constants or lumped coefficients.

use super::arena::{Arg, Id, Node, Program, Signed};
use super::builder::Builder;
use crate::algebra::normal::Poly;

/// A value of the program: exactly zero, or a signed node.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Val {
    Zero,
    Of(Signed),
}

/// A node as a positive value.
pub(crate) fn val(id: Id) -> Val {
    Val::Of(Signed {
        id,
        negative: false,
    })
}

pub(crate) fn add(p: &mut Program, a: Val, b: Val) -> Val {
    match (a, b) {
        (Val::Zero, x) | (x, Val::Zero) => x,
        (Val::Of(x), Val::Of(y)) => Val::Of(p.sum(vec![x, y])),
    }
}

pub(crate) fn neg(a: Val) -> Val {
    match a {
        Val::Zero => Val::Zero,
        Val::Of(s) => Val::Of(Signed {
            negative: !s.negative,
            ..s
        }),
    }
}

pub(crate) fn sub(p: &mut Program, a: Val, b: Val) -> Val {
    add(p, a, neg(b))
}

pub(crate) fn mul(p: &mut Program, a: Val, b: Val) -> Val {
    match (a, b) {
        (Val::Zero, _) | (_, Val::Zero) => Val::Zero,
        (Val::Of(x), Val::Of(y)) => {
            // A constant ±1 factor is no multiplication.
            for (k, v) in [(x, y), (y, x)] {
                if let Node::Const(n, 1) = p.nodes()[k.id.0 as usize]
                    && n.abs() == 1
                {
                    return Val::Of(Signed {
                        id: v.id,
                        negative: v.negative != (k.negative != (n < 0)),
                    });
                }
            }
            Val::Of(p.mul(x, y))
        }
    }
}

/// A value as a node (`0` for zero).
pub(crate) fn node(p: &mut Program, v: Val) -> Id {
    match v {
        Val::Zero => p.constant(crate::algebra::rational::Rational::ZERO),
        Val::Of(s) => p.materialize(s),
    }
}

impl Builder<'_> {
    /// A parameter polynomial as a value: a constant, or a lumped coefficient
    /// (with its sign made canonical).
    pub(crate) fn parameter_value(&mut self, prog: &mut Program, p: &Poly) -> Val {
        if let Some(c) = p.as_constant() {
            return if c.is_zero() {
                Val::Zero
            } else {
                Val::Of(Signed {
                    id: prog.constant(c.checked_abs().expect("a small constant")),
                    negative: c.is_negative(),
                })
            };
        }
        let negative = p.terms().next().is_some_and(|(_, c)| c.is_negative());
        let canonical = if negative {
            p.neg().expect("negating a parameter polynomial")
        } else {
            p.clone()
        };
        let index = self.coefficients.lump(&canonical);
        Val::Of(Signed {
            id: prog.input(Arg::Coeff, index),
            negative,
        })
    }
}
