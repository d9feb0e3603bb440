//! A loop model's closure, in straight-line code over the open tree's programs.
//!
//! Each loop is a dyad: its side `a` is `O_a + R(±φ_a) v_a` and its side `b`
//! `O_b + R(±φ_b) v_b`, with the pivots `O` and arms `v` functions of the
//! independent coordinates (`front::loops`). The point where they meet is a
//! circle intersection: with `D = O_b − O_a`, `α = (|D|² + |v_a|² − |v_b|²) / 2`
//! and `h² = |v_a|² |D|² − α²`,
//!
//! ```text
//! (P − O_a) |D|² = α D + s √h² D⊥,    (P − O_b) |D|² = (P − O_a) |D|² − |D|² D
//! ```
//!
//! with `s` the assembly mode, and each dependent angle is the `atan2` of the
//! arm and that direction: one square root and two `atan2` per loop, no division
//! (only the directions matter). The velocities come from the loop's equation
//! `Φ = a − b = 0`: `J_dep q̇_dep + J_ind (q̇, ṙ) = 0` gives
//! `S_dep = −J_dep⁻¹ J_ind` (a 2 × 2 inverse, one reciprocal), and its second
//! derivative the bias `σ = −J_dep⁻¹ J̇ q̇_all`, so that
//! `q̈_all = S (q̈, r̈) + σ`. `J` and `J̇ q̇` are the tree's point functions at the
//! loop's points, spliced in.

use super::arena::{Arg, Id, Program};
use super::compose::splice;
use super::folded::{Folded, Ops};
use crate::algebra::rational::Rational;
use crate::algebra::symbols::SymbolKind;
use crate::front::model::Model;

/// How a composed function reads the lumped coefficients.
#[derive(Clone, Copy)]
pub(crate) enum Coefficients<'v> {
    /// As its argument `k`.
    Argument,
    /// As the model file's values (the regressor, which has no `k`: the
    /// closure's lengths are fixed at the file's geometry).
    Values(&'v [Rational]),
}

/// The open tree's programs, which a loop model's functions are made of.
pub(crate) struct Tree<'t> {
    pub(crate) model: &'t Model,
    /// By index in [`super::functions::FUNCTIONS`].
    pub(crate) programs: &'t [Option<Program>],
    pub(crate) coefficients: Coefficients<'t>,
}

/// The tree's coordinates, velocities and accelerations as values of the
/// function being built.
#[derive(Clone, Default)]
pub(crate) struct Bound {
    pub(crate) q: Vec<Folded>,
    /// The sine and cosine of the coordinates that have them without a call.
    pub(crate) trig: Vec<Option<(Folded, Folded)>>,
    pub(crate) qd: Vec<Folded>,
    pub(crate) qdd: Vec<Folded>,
}

/// The closure at a configuration: the tree's coordinates and `S`.
pub(crate) struct Closed {
    /// `q_all`: the independent coordinates, then the dependent.
    pub(crate) q: Vec<Folded>,
    /// The dependent angles' sines and cosines, from the dyad's cross and dot
    /// products: `sin φ = ±(v × w) / (|v|² |D|²)`, `cos φ = (v · w) / (|v|² |D|²)`
    /// (`|w| = |v| |D|²` as `P` is on the circle), one division per loop instead
    /// of two sine and cosine calls.
    pub(crate) trig: Vec<Option<(Folded, Folded)>>,
    /// `S = ∂q_all/∂(q, r)`, `n_all × (nq + nr)`.
    pub(crate) s: Vec<Vec<Folded>>,
    /// `J_dep⁻¹` of each loop, for the bias.
    inverses: Vec<[[Folded; 2]; 2]>,
}

impl Closed {
    /// The tree's configuration as a splice reads it.
    pub(crate) fn bound(&self) -> Bound {
        Bound {
            q: self.q.clone(),
            trig: self.trig.clone(),
            ..Bound::default()
        }
    }
}

impl<'t> Tree<'t> {
    pub(crate) fn program(&self, name: &str) -> &'t Program {
        let i = super::functions::FUNCTIONS
            .iter()
            .position(|f| f.name == name)
            .expect("a function of the table");
        self.programs[i]
            .as_ref()
            .expect("the tree's function is built")
    }

    /// The values of one output of a tree function.
    pub(crate) fn output(&self, function: &str, output: &str) -> &'t [Id] {
        &self
            .program(function)
            .outputs
            .iter()
            .find(|o| o.name == output)
            .expect("an output of the function")
            .values
    }

    /// Every coordinate of the tree, `n_all`.
    pub(crate) fn n_all(&self) -> usize {
        self.model.generalized.len()
    }

    /// The independent coordinates, `nq`.
    pub(crate) fn nq(&self) -> usize {
        self.model.independent().len()
    }

    pub(crate) fn nr(&self) -> usize {
        self.model.prescribed.len()
    }

    /// The values `values` of tree function `function` with its coordinates,
    /// velocities and accelerations bound.
    pub(crate) fn at(
        &self,
        ops: &mut Ops,
        function: &str,
        values: &[Id],
        bound: &Bound,
    ) -> Vec<Folded> {
        let coefficients = self.coefficients;
        let trig = |arg: Arg, i: usize| match arg {
            Arg::Q => bound.trig.get(i).copied().flatten(),
            _ => None,
        };
        splice(
            self.program(function),
            values,
            ops,
            &mut |ops, arg, i| match arg {
                Arg::Q => bound.q[i],
                Arg::Qd => bound.qd[i],
                Arg::Qdd => bound.qdd[i],
                Arg::Coeff => match coefficients {
                    Coefficients::Argument => Folded::node(ops.prog.input(Arg::Coeff, i)),
                    Coefficients::Values(v) => Folded::Const(v[i]),
                },
                Arg::R | Arg::Rd | Arg::A | Arg::U => Folded::node(ops.prog.input(arg, i)),
                Arg::Param | Arg::Solved => unreachable!("a built function reads neither"),
            },
            &trig,
        )
    }

    /// The row in the tree's point functions of a loop's pivot (`kind` 0), arm
    /// (1) or point (2) of side `side`: after `com` and the model's points.
    fn loop_row(&self, l: usize, side: usize, kind: usize) -> usize {
        1 + self.model.points.len() + 6 * l + 3 * side + kind
    }

    /// Rows `rows` (both coordinates) of a tree point function's `NP × 2` or
    /// `2 NP × cols` output, as value ids.
    fn rows(&self, function: &str, output: &str, rows: &[usize], cols: usize) -> Vec<Id> {
        let v = self.output(function, output);
        rows.iter()
            .flat_map(|&r| (0..2 * cols).map(move |j| v[2 * r * cols + j]))
            .collect()
    }

    /// The dependent coordinates at `(q, r)` and `S` there: the independent
    /// coordinates are the arguments `q`.
    pub(crate) fn close(&self, ops: &mut Ops) -> Closed {
        let (n_all, nq) = (self.n_all(), self.nq());
        let mut q: Vec<Folded> = (0..nq)
            .map(|i| Folded::node(ops.prog.input(Arg::Q, i)))
            .collect();
        // The pivots and arms read only the independent coordinates.
        let independent = Bound {
            q: q.iter()
                .copied()
                .chain((nq..n_all).map(|_| Folded::ZERO))
                .collect(),
            ..Bound::default()
        };
        let loops = &self.model.loops;
        // Pivot and arm of side a, then of side b.
        let rows: Vec<usize> = (0..loops.len())
            .flat_map(|l| {
                [(0, 0), (0, 1), (1, 0), (1, 1)].map(|(side, kind)| self.loop_row(l, side, kind))
            })
            .collect();
        q.resize(n_all, Folded::ZERO);
        let mut trig: Vec<Option<(Folded, Folded)>> = vec![None; n_all];
        let ids = self.rows("points", "pos", &rows, 1);
        let values = self.at(ops, "points", &ids, &independent);
        for (l, lp) in loops.iter().enumerate() {
            // pivot a, arm a, pivot b, arm b: two values each.
            let v = |k: usize, c: usize| values[8 * l + 2 * k + c];
            let reach = |ops: &mut Ops, k: usize| {
                let (x, y) = (ops.mul(v(k, 0), v(k, 0)), ops.mul(v(k, 1), v(k, 1)));
                ops.add(x, y)
            };
            let d = [ops.sub(v(2, 0), v(0, 0)), ops.sub(v(2, 1), v(0, 1))];
            let d2 = {
                let (x, y) = (ops.mul(d[0], d[0]), ops.mul(d[1], d[1]));
                ops.add(x, y)
            };
            let (ra, rb) = (reach(ops, 1), reach(ops, 3));
            let half = Folded::Const(Rational::new(1, 2).expect("one half"));
            let alpha = {
                let s = ops.add(d2, ra);
                let s = ops.sub(s, rb);
                ops.mul(half, s)
            };
            let h2 = {
                let x = ops.mul(ra, d2);
                let y = ops.mul(alpha, alpha);
                ops.sub(x, y)
            };
            let root = {
                let h2 = ops.id(h2);
                Folded::node(ops.prog.add_node(super::arena::Node::Sqrt(h2)))
            };
            let root = if lp.mode < 0 { ops.neg(root) } else { root };
            // (P − O_a)|D|² = α D + s √h² D⊥ with D⊥ = (−D_y, D_x).
            let wa = {
                let (ax, ay) = (ops.mul(alpha, d[0]), ops.mul(alpha, d[1]));
                let (ry, rx) = (ops.mul(root, d[1]), ops.mul(root, d[0]));
                [ops.sub(ax, ry), ops.add(ay, rx)]
            };
            let wb = {
                let (x, y) = (ops.mul(d2, d[0]), ops.mul(d2, d[1]));
                [ops.sub(wa[0], x), ops.sub(wa[1], y)]
            };
            // 1 / (|v_a|² |v_b|² |D|²), shared by both sides' sines and cosines.
            let scale = {
                let x = ops.mul(ra, rb);
                let x = ops.mul(x, d2);
                ops.recip(x)
            };
            for (side, w, arm) in [(0, wa, 1), (1, wb, 3)] {
                let arm = [v(arm, 0), v(arm, 1)];
                // The angle from the arm to w, turned by the side's sense; the
                // cross product is written in the order that makes it positive
                // for a positive angle, so that a zero is +0 and atan2 gives π, not −π.
                let (c1, c2) = (ops.mul(arm[0], w[1]), ops.mul(arm[1], w[0]));
                let cross = if lp.sides[side].turn > 0 {
                    ops.sub(c1, c2)
                } else {
                    ops.sub(c2, c1)
                };
                let dot = {
                    let (x, y) = (ops.mul(arm[0], w[0]), ops.mul(arm[1], w[1]));
                    ops.add(x, y)
                };
                let other = if side == 0 { rb } else { ra };
                let per = ops.mul(other, scale);
                let sin_cos = (ops.mul(cross, per), ops.mul(dot, per));
                let (y, x) = (ops.id(cross), ops.id(dot));
                let angle = Folded::node(ops.prog.add_node(super::arena::Node::Atan2(y, x)));
                let index = self.dependent_index(lp.sides[side].coordinate);
                q[index] = angle;
                trig[index] = Some(sin_cos);
            }
        }
        let (s, inverses) = self.velocity_map(ops, &q, &trig);
        Closed {
            q,
            trig,
            s,
            inverses,
        }
    }

    /// The index of a dependent coordinate among the tree's.
    fn dependent_index(&self, coordinate: crate::algebra::symbols::SymId) -> usize {
        self.model
            .generalized
            .iter()
            .position(|&g| g == coordinate)
            .expect("a dependent coordinate")
    }

    /// `S` and each loop's `J_dep⁻¹` at the tree's configuration `q`.
    fn velocity_map(
        &self,
        ops: &mut Ops,
        q: &[Folded],
        trig: &[Option<(Folded, Folded)>],
    ) -> (Vec<Vec<Folded>>, Vec<[[Folded; 2]; 2]>) {
        let (n_all, nq, nr) = (self.n_all(), self.nq(), self.nr());
        let cols = n_all + nr;
        let mut s = vec![vec![Folded::ZERO; nq + nr]; n_all];
        for (i, row) in s.iter_mut().enumerate().take(nq) {
            row[i] = Folded::Const(Rational::ONE);
        }
        let bound = Bound {
            q: q.to_vec(),
            trig: trig.to_vec(),
            ..Bound::default()
        };
        let mut inverses = Vec::new();
        for (l, lp) in self.model.loops.iter().enumerate() {
            let rows = [self.loop_row(l, 0, 2), self.loop_row(l, 1, 2)];
            let ids = self.rows("point_jacobians", "J", &rows, cols);
            let j = self.at(ops, "point_jacobians", &ids, &bound);
            // Φ = a − b, row c, column k.
            let phi = |ops: &mut Ops, c: usize, k: usize| {
                ops.sub(j[c * cols + k], j[2 * cols + c * cols + k])
            };
            let dep = [0, 1].map(|k| self.dependent_index(lp.sides[k].coordinate));
            let jd = [0, 1].map(|c| [phi(ops, c, dep[0]), phi(ops, c, dep[1])]);
            let det = {
                let (x, y) = (ops.mul(jd[0][0], jd[1][1]), ops.mul(jd[0][1], jd[1][0]));
                ops.sub(x, y)
            };
            let r = ops.recip(det);
            let neg = |ops: &mut Ops, x: Folded| ops.neg(x);
            let inv = [
                [ops.mul(jd[1][1], r), {
                    let x = ops.mul(jd[0][1], r);
                    neg(ops, x)
                }],
                [
                    {
                        let x = ops.mul(jd[1][0], r);
                        neg(ops, x)
                    },
                    ops.mul(jd[0][0], r),
                ],
            ];
            // S_dep = −J_dep⁻¹ J_ind over the columns (q, r).
            for (col, k) in (0..nq).chain(n_all..n_all + nr).enumerate() {
                let jind = [phi(ops, 0, k), phi(ops, 1, k)];
                for (row, &d) in dep.iter().enumerate() {
                    let x = ops.dot([(inv[row][0], jind[0]), (inv[row][1], jind[1])]);
                    s[d][col] = ops.neg(x);
                }
            }
            inverses.push(inv);
        }
        (s, inverses)
    }

    /// `q̇_all = S (q̇, ṙ)`.
    pub(crate) fn velocities(&self, ops: &mut Ops, closed: &Closed) -> Vec<Folded> {
        let (nq, nr) = (self.nq(), self.nr());
        let mut v: Vec<Folded> = Vec::with_capacity(nq + nr);
        for i in 0..nq {
            v.push(Folded::node(ops.prog.input(Arg::Qd, i)));
        }
        for i in 0..nr {
            v.push(Folded::node(ops.prog.input(Arg::Rd, i)));
        }
        closed
            .s
            .iter()
            .map(|row| ops.dot(row.iter().copied().zip(v.iter().copied())))
            .collect()
    }

    /// `σ`, `n_all`: the tree's accelerations when `q̈ = 0` and `r̈ = 0`.
    pub(crate) fn bias(&self, ops: &mut Ops, closed: &Closed, qd: &[Folded]) -> Vec<Folded> {
        let mut sigma = vec![Folded::ZERO; self.n_all()];
        let bound = Bound {
            qd: qd.to_vec(),
            ..closed.bound()
        };
        for (l, lp) in self.model.loops.iter().enumerate() {
            let rows = [self.loop_row(l, 0, 2), self.loop_row(l, 1, 2)];
            let ids = self.rows("point_bias", "b", &rows, 1);
            let b = self.at(ops, "point_bias", &ids, &bound);
            let phi = [ops.sub(b[0], b[2]), ops.sub(b[1], b[3])];
            let inv = closed.inverses[l];
            for (row, side) in lp.sides.iter().enumerate() {
                let x = ops.dot([(inv[row][0], phi[0]), (inv[row][1], phi[1])]);
                sigma[self.dependent_index(side.coordinate)] = ops.neg(x);
            }
        }
        sigma
    }

    /// `q̈_all = S_q q̈ + S_r r̈ + σ`, with `r̈` read from `a` where it is an
    /// input (else zero, as the tree takes it).
    pub(crate) fn accelerations(
        &self,
        ops: &mut Ops,
        closed: &Closed,
        sigma: &[Folded],
    ) -> Vec<Folded> {
        let (nq, nr) = (self.nq(), self.nr());
        let m = self.model;
        let rdd: Vec<Folded> = m
            .prescribed
            .iter()
            .map(|&r| {
                let acc = m.symbols.acceleration(r);
                match m.inputs.iter().position(|&a| a == acc) {
                    Some(j) => Folded::node(ops.prog.input(Arg::A, j)),
                    None => Folded::ZERO,
                }
            })
            .collect();
        let a: Vec<Folded> = (0..nq)
            .map(|i| Folded::node(ops.prog.input(Arg::Qdd, i)))
            .chain(rdd)
            .collect();
        debug_assert_eq!(a.len(), nq + nr);
        closed
            .s
            .iter()
            .zip(sigma)
            .map(|(row, &b)| {
                let x = ops.dot(row.iter().copied().zip(a.iter().copied()));
                ops.add(x, b)
            })
            .collect()
    }

    /// Whether input `a_j` is the acceleration of prescribed coordinate `k`.
    pub(crate) fn prescribed_acceleration(&self, j: usize) -> Option<usize> {
        let m = self.model;
        match m.symbols.get(m.inputs[j]).kind {
            SymbolKind::Acceleration(r) => m.prescribed.iter().position(|&p| p == r),
            _ => None,
        }
    }
}
