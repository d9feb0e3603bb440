//! A loop model's functions: the open tree's, reduced to the independent
//! coordinates by the closure (`super::closure`). With `S = ∂q_all/∂q` and `σ`
//! the tree's accelerations when `q̈ = 0`,
//!
//! ```text
//! M = Sᵀ M_tree S,   C = Sᵀ (M_tree σ + C_tree),   G = Sᵀ G_tree,   B = Sᵀ B_tree
//! tau = Sᵀ tau_tree(q_all, S q̇, S q̈ + σ),   J = J_tree S,   b = b_tree + J_tree σ
//! ```
//!
//! each entry of the tree's functions spliced in at the closed configuration,
//! so every function stays straight-line code: the tree's trigonometric
//! polynomials, the dyad's square root, one 2 × 2 inverse per loop. The forward
//! dynamics factors the reduced `M` (`super::ldlt`) and the linearisation is its
//! forward-mode derivative ([`super::compose::Tangents`]), exact like the
//! tree's, not a finite difference.

use super::arena::{Arg, Id, Output, Program};
use super::choice::cost;
use super::closure::{Bound, Closed, Tree};
use super::compose::Tangents;
use super::folded::{Folded, Ops};
use super::ldlt::{Factor, partitions};
use crate::algebra::rational::Rational;

/// The reduced `M` (`nq × nq`), `C` (`nq`), `G` (`nq × na`) at the closed
/// configuration, with what the other functions reuse.
struct Reduced {
    closed: Closed,
    m: Vec<Vec<Folded>>,
    c: Vec<Folded>,
    g: Vec<Vec<Folded>>,
}

/// `Sᵀ v` over the `q` columns of `S`.
fn project(s: &[Vec<Folded>], nq: usize, ops: &mut Ops, v: &[Folded]) -> Vec<Folded> {
    (0..nq)
        .map(|i| ops.dot(s.iter().zip(v).map(|(row, &x)| (row[i], x))))
        .collect()
}

/// `Sᵀ V` for `V` (`n_all × width`, row-major), `nq × width`.
fn project_columns(
    s: &[Vec<Folded>],
    nq: usize,
    ops: &mut Ops,
    v: &[Folded],
    width: usize,
) -> Vec<Folded> {
    let mut out = vec![Folded::ZERO; nq * width];
    for j in 0..width {
        let column: Vec<Folded> = (0..s.len()).map(|i| v[i * width + j]).collect();
        for (i, x) in project(s, nq, ops, &column).into_iter().enumerate() {
            out[i * width + j] = x;
        }
    }
    out
}

impl Tree<'_> {
    /// `M`, `C` (with velocities) and `G` reduced.
    fn reduced(&self, ops: &mut Ops, with_velocities: bool) -> Reduced {
        let (n, nq) = (self.n_all(), self.nq());
        let na = self.model.inputs.len();
        let closed = self.close(ops);
        let mut bound = closed.bound();
        let mut wanted: Vec<Id> = self.output("dynamics", "M").to_vec();
        wanted.extend(self.output("dynamics", "G"));
        let (mut c, mut sigma) = (Vec::new(), Vec::new());
        if with_velocities {
            bound.qd = self.velocities(ops, &closed);
            sigma = self.bias(ops, &closed, &bound.qd);
            wanted.extend(self.output("dynamics", "C"));
        }
        let v = self.at(ops, "dynamics", &wanted, &bound);
        let m_tree: Vec<&[Folded]> = v[..n * n].chunks(n).collect();
        let g_tree = &v[n * n..n * n + n * na];
        // M = Sᵀ M_tree S: first M_tree S (n × nq), then Sᵀ of that.
        let ms: Vec<Vec<Folded>> = m_tree
            .iter()
            .map(|row| {
                (0..nq)
                    .map(|j| ops.dot(row.iter().zip(&closed.s).map(|(&x, srow)| (x, srow[j]))))
                    .collect()
            })
            .collect();
        let m: Vec<Vec<Folded>> = (0..nq)
            .map(|i| {
                (0..nq)
                    .map(|j| {
                        ops.dot(
                            closed
                                .s
                                .iter()
                                .zip(&ms)
                                .map(|(srow, msrow)| (srow[i], msrow[j])),
                        )
                    })
                    .collect()
            })
            .collect();
        // G's columns; a column of r̈ also takes M_tree S_r r̈.
        let mut g = vec![vec![Folded::ZERO; na]; nq];
        for j in 0..na {
            let mut column: Vec<Folded> = (0..n).map(|i| g_tree[i * na + j]).collect();
            if let Some(k) = self.prescribed_acceleration(j) {
                for (i, row) in m_tree.iter().enumerate() {
                    let extra = ops.dot(
                        row.iter()
                            .zip(&closed.s)
                            .map(|(&x, srow)| (x, srow[nq + k])),
                    );
                    column[i] = ops.add(column[i], extra);
                }
            }
            for (i, x) in project(&closed.s, nq, ops, &column).into_iter().enumerate() {
                g[i][j] = x;
            }
        }
        if with_velocities {
            let c_tree = &v[n * n + n * na..];
            let full: Vec<Folded> = m_tree
                .iter()
                .zip(c_tree)
                .map(|(row, &ct)| {
                    let x = ops.dot(row.iter().copied().zip(sigma.iter().copied()));
                    ops.add(x, ct)
                })
                .collect();
            c = project(&closed.s, nq, ops, &full);
        }
        Reduced { closed, m, c, g }
    }

    /// `M`, `C`, `G`.
    pub(crate) fn dynamics(&self) -> Program {
        let mut prog = Program::default();
        let mut ops = Ops { prog: &mut prog };
        let r = self.reduced(&mut ops, true);
        let (nq, na) = (self.nq(), self.model.inputs.len());
        let m = flat(&mut ops, &r.m);
        let c = ids(&mut ops, &r.c);
        let g = flat(&mut ops, &r.g);
        prog.outputs = vec![
            output("M", (nq, nq), m),
            output("C", (nq, 1), c),
            output("G", (nq, na), g),
        ];
        prog
    }

    /// `tau = Sᵀ tau_tree(q_all, q̇_all, q̈_all)`.
    pub(crate) fn inverse_dynamics(&self) -> Program {
        self.torques("inverse_dynamics", "tau", 1)
    }

    /// `Y = Sᵀ Y_tree` (or `Yb`), `nq × cols`: the tree's regressor at the
    /// reduced state, row by row projected.
    pub(crate) fn regressor(&self, function: &str, output: &'static str) -> Program {
        let cols = self.output(function, output).len() / self.n_all();
        self.torques(function, output, cols)
    }

    /// `Sᵀ f` for a tree function `f` of the whole state with `width` columns.
    fn torques(&self, function: &str, output: &'static str, width: usize) -> Program {
        let mut prog = Program::default();
        let mut ops = Ops { prog: &mut prog };
        let nq = self.nq();
        let closed = self.close(&mut ops);
        let qd = self.velocities(&mut ops, &closed);
        let sigma = self.bias(&mut ops, &closed, &qd);
        let qdd = self.accelerations(&mut ops, &closed, &sigma);
        let bound = Bound {
            qd,
            qdd,
            ..closed.bound()
        };
        let v = self.at(&mut ops, function, self.output(function, output), &bound);
        let out = project_columns(&closed.s, nq, &mut ops, &v, width);
        let values = ids(&mut ops, &out);
        prog.outputs = vec![Output {
            name: output,
            shape: (nq, width),
            values,
        }];
        prog
    }

    /// `B = Sᵀ B_tree`.
    pub(crate) fn actuation(&self) -> Program {
        let mut prog = Program::default();
        let mut ops = Ops { prog: &mut prog };
        let (n, nq) = (self.n_all(), self.nq());
        let closed = self.close(&mut ops);
        let bound = closed.bound();
        let tree = self.output("actuation", "B");
        let nu = tree.len() / n;
        let v = self.at(&mut ops, "actuation", tree, &bound);
        let b = project_columns(&closed.s, nq, &mut ops, &v, nu);
        let values = ids(&mut ops, &b);
        prog.outputs = vec![output("B", (nq, nu), values)];
        prog
    }

    /// `q̈ = M⁻¹ (B u − C − G a)` with the given blocks of the factorisation,
    /// and the ids of `q̈`.
    fn forward_with(&self, sizes: &[usize]) -> (Program, Vec<Id>) {
        let mut prog = Program::default();
        let mut ops = Ops { prog: &mut prog };
        let r = self.reduced(&mut ops, true);
        let nq = self.nq();
        let na = self.model.inputs.len();
        let bound = r.closed.bound();
        let tree_b = self.output("actuation", "B");
        let nu = tree_b.len() / self.n_all();
        let bt = self.at(&mut ops, "actuation", tree_b, &bound);
        let u: Vec<Folded> = (0..nu)
            .map(|j| Folded::node(ops.prog.input(Arg::U, j)))
            .collect();
        let a: Vec<Folded> = (0..na)
            .map(|j| Folded::node(ops.prog.input(Arg::A, j)))
            .collect();
        // B u in the tree's coordinates, then projected.
        let bu_tree: Vec<Folded> = (0..self.n_all())
            .map(|i| ops.dot((0..nu).map(|j| (bt[i * nu + j], u[j]))))
            .collect();
        let bu = project(&r.closed.s, nq, &mut ops, &bu_tree);
        let rhs: Vec<Folded> = (0..nq)
            .map(|i| {
                let ga = ops.dot(r.g[i].iter().copied().zip(a.iter().copied()));
                let x = ops.sub(bu[i], r.c[i]);
                ops.sub(x, ga)
            })
            .collect();
        let factor = Factor::new(&mut ops, &r.m, sizes);
        let qdd = factor.solve(&mut ops, &rhs);
        let qdd = ids(&mut ops, &qdd);
        prog.outputs = vec![output("qdd", (nq, 1), qdd.clone())];
        (prog, qdd)
    }

    /// The forward dynamics with the cheapest blocks, and those blocks.
    pub(crate) fn forward_dynamics(&self) -> (Program, Vec<usize>) {
        partitions(self.nq())
            .into_iter()
            .map(|sizes| (self.forward_with(&sizes).0, sizes))
            .min_by_key(|(p, _)| cost(&p.count()))
            .expect("at least one partition")
    }

    /// `q̈`, `A = ∂f/∂x`, `Bx = ∂f/∂u` of `ẋ = f(x, u)`, `x = (q, q̇)`: the
    /// forward dynamics' program differentiated along each `q`, `q̇` and `u`.
    pub(crate) fn linearize(&self, sizes: &[usize]) -> Program {
        let (mut prog, qdd) = self.forward_with(sizes);
        let nq = self.nq();
        let nu = prog
            .nodes()
            .iter()
            .filter_map(|n| match n {
                super::arena::Node::Input(Arg::U, j) => Some(*j as usize + 1),
                _ => None,
            })
            .max()
            .unwrap_or(0)
            .max(self.output("actuation", "B").len() / self.n_all());
        let mut tangents = Tangents::new(&prog, &qdd);
        let mut ops = Ops { prog: &mut prog };
        let nx = 2 * nq;
        let mut a = vec![Folded::ZERO; nx * nx];
        let mut bx = vec![Folded::ZERO; nx * nu];
        for i in 0..nq {
            a[i * nx + nq + i] = Folded::Const(Rational::ONE);
        }
        let directions = (0..nq)
            .map(|j| (Arg::Q, j, j))
            .chain((0..nq).map(|j| (Arg::Qd, j, nq + j)));
        for (arg, j, col) in directions {
            let d = tangents.along(&mut ops, &qdd, arg, j);
            for (i, x) in d.into_iter().enumerate() {
                a[(nq + i) * nx + col] = x;
            }
        }
        for j in 0..nu {
            let d = tangents.along(&mut ops, &qdd, Arg::U, j);
            for (i, x) in d.into_iter().enumerate() {
                bx[(nq + i) * nu + j] = x;
            }
        }
        let a = ids(&mut ops, &a);
        let bx = ids(&mut ops, &bx);
        prog.outputs = vec![
            output("qdd", (nq, 1), qdd),
            output("A", (nx, nx), a),
            output("Bx", (nx, nu), bx),
        ];
        prog
    }

    /// The dependent coordinates.
    pub(crate) fn closure(&self) -> Program {
        let mut prog = Program::default();
        let mut ops = Ops { prog: &mut prog };
        let closed = self.close(&mut ops);
        let dependent = closed.q[self.nq()..].to_vec();
        let values = ids(&mut ops, &dependent);
        let n = values.len();
        prog.outputs = vec![output("qdep", (n, 1), values)];
        prog
    }

    /// The model's points (not the loops' rows), `NP × 2`.
    pub(crate) fn points(&self) -> Program {
        let mut prog = Program::default();
        let mut ops = Ops { prog: &mut prog };
        let closed = self.close(&mut ops);
        let np = 1 + self.model.points.len();
        let wanted = &self.output("points", "pos")[..2 * np];
        let bound = closed.bound();
        let v = self.at(&mut ops, "points", wanted, &bound);
        let values = ids(&mut ops, &v);
        prog.outputs = vec![output("pos", (np, 2), values)];
        prog
    }

    /// `J = J_tree S_full`, `2 NP × (NQ + NR)`.
    pub(crate) fn point_jacobians(&self) -> Program {
        let mut prog = Program::default();
        let mut ops = Ops { prog: &mut prog };
        let (n, nq, nr) = (self.n_all(), self.nq(), self.nr());
        let closed = self.close(&mut ops);
        let np = 1 + self.model.points.len();
        let cols = n + nr;
        let wanted = &self.output("point_jacobians", "J")[..2 * np * cols];
        let bound = closed.bound();
        let j = self.at(&mut ops, "point_jacobians", wanted, &bound);
        let width = nq + nr;
        let mut out = Vec::with_capacity(2 * np * width);
        for row in j.chunks(cols) {
            for c in 0..width {
                // Through the tree's coordinates, then r's own column.
                let mut x = ops.dot(
                    row[..n]
                        .iter()
                        .zip(&closed.s)
                        .map(|(&jx, srow)| (jx, srow[c])),
                );
                if c >= nq {
                    x = ops.add(x, row[n + c - nq]);
                }
                out.push(x);
            }
        }
        let values = ids(&mut ops, &out);
        prog.outputs = vec![output("J", (2 * np, width), values)];
        prog
    }

    /// `b = b_tree(q_all, q̇_all) + J_tree σ`, `NP × 2`.
    pub(crate) fn point_bias(&self) -> Program {
        let mut prog = Program::default();
        let mut ops = Ops { prog: &mut prog };
        let (n, nr) = (self.n_all(), self.nr());
        let closed = self.close(&mut ops);
        let qd = self.velocities(&mut ops, &closed);
        let sigma = self.bias(&mut ops, &closed, &qd);
        let np = 1 + self.model.points.len();
        let cols = n + nr;
        let bound = Bound {
            qd,
            ..closed.bound()
        };
        let b = self.at(
            &mut ops,
            "point_bias",
            &self.output("point_bias", "b")[..2 * np],
            &bound,
        );
        let j = self.at(
            &mut ops,
            "point_jacobians",
            &self.output("point_jacobians", "J")[..2 * np * cols],
            &bound,
        );
        let out: Vec<Folded> = b
            .iter()
            .zip(j.chunks(cols))
            .map(|(&bi, row)| {
                let x = ops.dot(row[..n].iter().copied().zip(sigma.iter().copied()));
                ops.add(bi, x)
            })
            .collect();
        let values = ids(&mut ops, &out);
        prog.outputs = vec![output("b", (np, 2), values)];
        prog
    }

    /// `T` and `V` of the tree at the reduced state.
    pub(crate) fn energy(&self) -> Program {
        let mut prog = Program::default();
        let mut ops = Ops { prog: &mut prog };
        let closed = self.close(&mut ops);
        let qd = self.velocities(&mut ops, &closed);
        let bound = Bound {
            qd,
            ..closed.bound()
        };
        let tree = self.program("energy");
        let wanted: Vec<Id> = tree
            .outputs
            .iter()
            .flat_map(|o| o.values.iter().copied())
            .collect();
        let v = self.at(&mut ops, "energy", &wanted, &bound);
        let values = ids(&mut ops, &v);
        prog.outputs = vec![
            output("T", (1, 1), vec![values[0]]),
            output("V", (1, 1), vec![values[1]]),
        ];
        prog
    }
}

/// The regressor's coefficients fixed at the model file's values, as exact
/// rationals of their `f64` values.
pub(crate) fn coefficient_values(values: &[f64]) -> Vec<Rational> {
    values
        .iter()
        .map(|&x| super::base_reduction::nearest_rational(x))
        .collect()
}

fn ids(ops: &mut Ops, v: &[Folded]) -> Vec<Id> {
    v.iter().map(|&x| ops.id(x)).collect()
}

fn flat(ops: &mut Ops, m: &[Vec<Folded>]) -> Vec<Id> {
    m.iter()
        .flat_map(|row| row.iter().copied())
        .collect::<Vec<_>>()
        .iter()
        .map(|&x| ops.id(x))
        .collect()
}

fn output(name: &'static str, shape: (usize, usize), values: Vec<Id>) -> Output {
    Output {
        name,
        shape,
        values,
    }
}
