//! What the recursive passes (`rnea`, `aba`) share: their values, exactly zero or
//! a signed node, with arithmetic that folds zeros, signs and unit constants;
//! parameter polynomials as constants or lumped coefficients; and the chain's
//! coordinates, rates and base ([`ChainPass`]).

use super::arena::{Arg, Id, Node, Program, Signed};
use super::coefficients::Coefficients;
use crate::algebra::normal::Poly;
use crate::algebra::rational::Rational;
use crate::algebra::symbols::{Role, SymId, SymbolKind};
use crate::front::model::{Chain, Model};

/// A chain's base as both passes start from it: the base angle's terms (to which
/// each link adds its joint), its rates, and the field as the base's acceleration.
pub(crate) struct ChainBase {
    pub(crate) angle_terms: Vec<(Rational, Id)>,
    pub(crate) omega: Val,
    pub(crate) alpha: Val,
    pub(crate) field: [Val; 2],
}

/// A value of a pass: exactly zero, or a signed node. The passes' constants
/// are nodes, and only zeros and unit factors fold (the solves' values,
/// `folded::Folded`, keep every constant exact, as the factorisation folds
/// whole products of `M̄`'s constant entries).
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
                if let Some(c) = p.constant_at(k.id)
                    && c.checked_abs() == Ok(Rational::ONE)
                {
                    return Val::Of(Signed {
                        id: v.id,
                        negative: v.negative != (k.negative != c.is_negative()),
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

/// What a recursive pass reads and adds to: the model, whose chain it walks,
/// and the lumped coefficients, which its parameters join. The passes need
/// nothing else of a build, so they take this rather than the builder.
pub(crate) struct ChainPass<'p> {
    pub(crate) model: &'p Model,
    pub(crate) coefficients: &'p mut Coefficients,
}

impl ChainPass<'_> {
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

    /// A coordinate's value as a program input.
    pub(crate) fn coordinate_of(&self, prog: &mut Program, x: SymId) -> Id {
        let m = self.model;
        match m.symbols.get(x).kind {
            SymbolKind::Coordinate(Role::Generalized) => prog.input(
                Arg::Q,
                m.generalized
                    .iter()
                    .position(|&g| g == x)
                    .expect("declared"),
            ),
            _ => prog.input(
                Arg::R,
                m.prescribed.iter().position(|&r| r == x).expect("declared"),
            ),
        }
    }

    /// A coordinate's velocity.
    pub(crate) fn velocity_of(&self, prog: &mut Program, x: SymId) -> Val {
        let m = self.model;
        match m.symbols.get(x).kind {
            SymbolKind::Coordinate(Role::Generalized) => val(prog.input(
                Arg::Qd,
                m.generalized
                    .iter()
                    .position(|&g| g == x)
                    .expect("declared"),
            )),
            _ => val(prog.input(
                Arg::Rd,
                m.prescribed.iter().position(|&r| r == x).expect("declared"),
            )),
        }
    }

    /// A coordinate's acceleration: `qdd` for a generalized one, its input in `a`
    /// for a prescribed one (zero when the model declares none).
    pub(crate) fn acceleration_of(&self, prog: &mut Program, x: SymId) -> Val {
        let m = self.model;
        match m.symbols.get(x).kind {
            SymbolKind::Coordinate(Role::Generalized) => val(prog.input(
                Arg::Qdd,
                m.generalized
                    .iter()
                    .position(|&g| g == x)
                    .expect("declared"),
            )),
            _ => {
                let acc = m.symbols.acceleration(x);
                m.inputs
                    .iter()
                    .position(|&s| s == acc)
                    .map_or(Val::Zero, |j| val(prog.input(Arg::A, j)))
            }
        }
    }

    /// The base angle's terms and rates, and the field.
    pub(crate) fn chain_base(&self, prog: &mut Program, chain: &Chain) -> ChainBase {
        let m = self.model;
        let mut angle_terms = Vec::new();
        let (mut omega, mut alpha) = (Val::Zero, Val::Zero);
        for &(x, c) in chain.base_angle.0.iter() {
            let k = Rational::int(c.into());
            angle_terms.push((k, self.coordinate_of(prog, x)));
            let kv = Val::Of(Signed {
                id: prog.constant(k.checked_abs().expect("small")),
                negative: k.is_negative(),
            });
            let (w, a) = (self.velocity_of(prog, x), self.acceleration_of(prog, x));
            let (kw, ka) = (mul(prog, kv, w), mul(prog, kv, a));
            omega = add(prog, omega, kw);
            alpha = add(prog, alpha, ka);
        }
        let field = |prog: &mut Program, axis: usize| -> Val {
            m.field
                .and_then(|f| m.inputs.iter().position(|&s| s == f[axis]))
                .map_or(Val::Zero, |j| val(prog.input(Arg::A, j)))
        };
        ChainBase {
            angle_terms,
            omega,
            alpha,
            field: [field(prog, 0), field(prog, 1)],
        }
    }

    /// The next link's absolute angle `φ_k = φ_{k−1} + joint_k` (added to
    /// `angle_terms`) and its sine and cosine.
    pub(crate) fn next_link_angle(
        &self,
        prog: &mut Program,
        angle_terms: &mut Vec<(Rational, Id)>,
        joint: SymId,
    ) -> (Val, Val) {
        angle_terms.push((Rational::ONE, self.coordinate_of(prog, joint)));
        let phi = prog.lincomb(angle_terms.clone());
        let phi = prog.materialize(phi);
        (
            val(prog.add_node(Node::Sin(phi))),
            val(prog.add_node(Node::Cos(phi))),
        )
    }
}
