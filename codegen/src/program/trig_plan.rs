//! Sines and cosines of the angles a program needs: each computed once, from an
//! addition formula when the angle is a sum or difference of angles already
//! available, else by a call; and projections of a vector onto an angle by
//! rotation from a smaller one.

use super::arena::Arg;
use super::arena::{FxMap, Id, Node, Program, Signed};
use crate::algebra::normal::{Angle, Func};
use crate::front::model::Model;

/// Sines and cosines of the angles a program needs: each computed once, from an
/// addition formula when the angle is a sum, difference or double of angles
/// already available, else by a call.
#[derive(Default)]
pub(crate) struct Trig {
    /// Angles whose sine and cosine are available, and how, in the order they
    /// were planned (the order in which sums look for their parts).
    available: Vec<(Angle, Source)>,
    /// Each available angle's place in `available`: planning asks, for every
    /// candidate part, whether the other part is available.
    available_index: FxMap<Angle, usize>,
    memo: FxMap<(Func, Angle), Id>,
    /// Projections and rejections of `(x, y)` onto angles, for [`Trig::projection`].
    projections: FxMap<(Angle, Id, Id), (Id, Id)>,
    /// The node of each interned configuration factor built in this program
    /// (`None` for the factor 1), so a factor that many terms share is looked
    /// up by its number rather than rebuilt from its monomial and angle.
    pub(crate) config_nodes: FxMap<u32, Option<Id>>,
}

#[derive(Clone)]
pub(crate) enum Source {
    /// By `sin`/`cos` calls on the argument.
    Call,
    /// `a + b`, `a - b`.
    Sum(Angle, Angle, i64),
}

impl Trig {
    pub(crate) fn get(&mut self, m: &Model, prog: &mut Program, func: Func, angle: &Angle) -> Id {
        if let Some(&id) = self.memo.get(&(func, angle.clone())) {
            return id;
        }
        self.plan(angle);
        let source = self.source(angle);
        let id = match source {
            Source::Call => {
                let mut parts = Vec::new();
                for &(s, n) in &angle.0 {
                    let (arg, i) = Arg::of_symbol(m, s);
                    let x = prog.input(arg, i);
                    for _ in 0..n.unsigned_abs() {
                        parts.push(Signed {
                            id: x,
                            negative: n < 0,
                        });
                    }
                }
                let arg = prog.sum(parts);
                let arg = prog.materialize(arg);
                prog.add_node(if func == Func::Sin {
                    Node::Sin(arg)
                } else {
                    Node::Cos(arg)
                })
            }
            Source::Sum(x, y, sign) => {
                let (sx, cx) = (
                    self.get(m, prog, Func::Sin, &x),
                    self.get(m, prog, Func::Cos, &x),
                );
                let (sy, cy) = (
                    self.get(m, prog, Func::Sin, &y),
                    self.get(m, prog, Func::Cos, &y),
                );
                if func == Func::Sin {
                    // sin(x ± y) = sx·cy ± cx·sy
                    let (p, q) = (
                        prog.add_node(Node::Mul(sx, cy)),
                        prog.add_node(Node::Mul(cx, sy)),
                    );
                    prog.add_node(if sign > 0 {
                        Node::Add(p, q)
                    } else {
                        Node::Sub(p, q)
                    })
                } else {
                    // cos(x ± y) = cx·cy ∓ sx·sy
                    let (p, q) = (
                        prog.add_node(Node::Mul(cx, cy)),
                        prog.add_node(Node::Mul(sx, sy)),
                    );
                    prog.add_node(if sign > 0 {
                        Node::Sub(p, q)
                    } else {
                        Node::Add(p, q)
                    })
                }
            }
        };
        self.memo.insert((func, angle.clone()), id);
        id
    }

    /// `P(θ) = cos θ·x + sin θ·y`. When θ = β + γ with the projection onto β
    /// already built, `P(θ) = cos γ·P(β) + sin γ·R(β)` with the rejection
    /// `R(β) = cos β·y − sin β·x`: three operations per angle instead of six for
    /// `cos θ` and `sin θ` plus three for the projection (the rotation of the field
    /// into each link's frame, as in recursive Newton–Euler).
    pub(crate) fn projection(
        &mut self,
        m: &Model,
        prog: &mut Program,
        angle: &Angle,
        x: Id,
        y: Id,
    ) -> Id {
        self.rotated(m, prog, angle, x, y).0
    }

    /// `(P(θ), R(θ))` for [`Trig::projection`], memoized.
    pub(crate) fn rotated(
        &mut self,
        m: &Model,
        prog: &mut Program,
        angle: &Angle,
        x: Id,
        y: Id,
    ) -> (Id, Id) {
        if let Some(&pr) = self.projections.get(&(angle.clone(), x, y)) {
            return pr;
        }
        let source = self.source(angle);
        // Rotate from a part whose projection exists already; else project directly.
        let base = match &source {
            Source::Sum(u, v, 1) if self.projections.contains_key(&(v.clone(), x, y)) => {
                Some((v.clone(), u.clone()))
            }
            Source::Sum(u, v, 1) if self.projections.contains_key(&(u.clone(), x, y)) => {
                Some((u.clone(), v.clone()))
            }
            _ => None,
        };
        // When cos θ and sin θ exist already, projecting directly is as cheap and needs no rejection.
        let have_trig = self.memo.contains_key(&(Func::Cos, angle.clone()))
            && self.memo.contains_key(&(Func::Sin, angle.clone()));
        let base = if have_trig { None } else { base };
        let pr = match base {
            Some((from, by)) => {
                let (p, r) = self.rotated(m, prog, &from, x, y);
                let (c, s) = (
                    self.get(m, prog, Func::Cos, &by),
                    self.get(m, prog, Func::Sin, &by),
                );
                rotate(prog, c, s, p, r)
            }
            None => {
                let (c, s) = (
                    self.get(m, prog, Func::Cos, angle),
                    self.get(m, prog, Func::Sin, angle),
                );
                rotate(prog, c, s, x, y)
            }
        };
        self.projections.insert((angle.clone(), x, y), pr);
        pr
    }

    /// Makes an angle available: from two available angles if possible, else by a call.
    pub(crate) fn plan(&mut self, angle: &Angle) {
        if self.available_index.contains_key(angle) {
            return;
        }
        for i in 0..self.available.len() {
            let x = &self.available[i].0;
            // angle = x + sign·y  ⇒  sign·y = angle − x, and of y and −y only
            // the one with a positive first coefficient can be available.
            // On overflow no formula is used.
            let Ok(difference) = angle.combine(x, -1) else {
                continue;
            };
            let Some(&(_, first)) = difference.0.first() else {
                continue;
            };
            let (sign, y) = if first > 0 {
                (1, difference)
            } else {
                let Ok(negated) = Angle::default().combine(&difference, -1) else {
                    continue;
                };
                (-1, negated)
            };
            if self.available_index.contains_key(&y) {
                let x = x.clone();
                self.make_available(angle, Source::Sum(x, y, sign));
                return;
            }
        }
        self.make_available(angle, Source::Call);
    }

    fn make_available(&mut self, angle: &Angle, source: Source) {
        self.available_index
            .insert(angle.clone(), self.available.len());
        self.available.push((angle.clone(), source));
    }

    /// How a planned angle's sine and cosine are computed.
    fn source(&self, angle: &Angle) -> Source {
        let i = self.available_index[angle];
        self.available[i].1.clone()
    }
}

/// `(c·x + s·y, c·y − s·x)`: `(x, y)` rotated by the angle whose cosine and sine are `c`, `s`.
pub(crate) fn rotate(prog: &mut Program, c: Id, s: Id, x: Id, y: Id) -> (Id, Id) {
    let (cx, sy) = (
        prog.add_node(Node::Mul(c, x)),
        prog.add_node(Node::Mul(s, y)),
    );
    let (cy, sx) = (
        prog.add_node(Node::Mul(c, y)),
        prog.add_node(Node::Mul(s, x)),
    );
    (
        prog.add_node(Node::Add(cx, sy)),
        prog.add_node(Node::Sub(cy, sx)),
    )
}
