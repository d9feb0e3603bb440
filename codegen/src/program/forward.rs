//! Forward dynamics and its exact linearisation as straight-line programs.
//!
//! Both solve `M̄ α = T⁻ᵀ B u − h̄` and return `q̈ = T⁻¹ (α − B_r r̈)`, in one of two
//! forms, whichever needs fewer operations: the model's coordinates (`T = I`,
//! `M̄ = M`, `h̄ = G a + H w²`), or the velocity basis of a chain (`α` the absolute
//! angular accelerations, `M̄ = M̃` with one cosine per pair of links). `M̄` is
//! factored once by an unrolled `LDLᵀ` without pivoting (it is positive definite
//! for a physical parameter set), specialised to its zero and constant entries;
//! the only divisions are the `NQ` reciprocals of its pivots.
//!
//! The linearisation differentiates exactly, in the normal form: with `φ = T q`,
//! `∂α/∂φ_i = −M̄⁻¹ (∂M̄/∂φ_i α + ∂h̄/∂φ_i − T⁻ᵀ ∂B/∂φ_i u)`, `∂h̄/∂w_k = 2 H̄_k w_k`,
//! and `∂α/∂u = M̄⁻¹ T⁻ᵀ B`, every solve reusing the one factorisation; then
//! `∂q̈/∂q = T⁻¹ (∂α/∂φ) T`, and `∂q̈/∂q̇ = T⁻¹ (∂α/∂w) C_w` with `w = C_w q̇ + …`.
//! The program that forms the right-hand sides is built with the accelerations
//! as inputs ([`Arg::Solved`]) and assembled around the solve
//! ([`Program::copy_independent`]), so every sine, cosine and coefficient product
//! is shared between the two halves.

use super::arena::{Arg, Id, Node, Output, Program, Signed};
use super::builder::{Builder, Entries, OutSpec, State};
use super::forms::Form;
use crate::algebra::normal::Poly;
use crate::algebra::rational::Rational;

/// A value while the solve is unrolled: an exact constant, folded at build time,
/// or a node with a pending sign.
#[derive(Clone, Copy, Debug)]
enum V {
    Const(Rational),
    Node(Signed),
}

const ZERO: V = V::Const(Rational::ZERO);

fn node(id: Id) -> V {
    V::Node(Signed {
        id,
        negative: false,
    })
}

/// Arithmetic on [`V`]s that emits no operation for a zero, a one or a sign.
struct Ops<'p> {
    prog: &'p mut Program,
}

impl Ops<'_> {
    fn of(&self, id: Id) -> V {
        match self.prog.nodes[id.0 as usize] {
            Node::Const(n, d) => Rational::new(n, d).map_or(node(id), V::Const),
            // The sign folds into whatever uses the value.
            Node::Neg(x) => V::Node(Signed {
                id: x,
                negative: true,
            }),
            _ => node(id),
        }
    }

    /// A constant as a node with a sign, its magnitude the node.
    fn signed_constant(&mut self, c: Rational) -> Signed {
        let mag = c.checked_abs().expect("a reduced rational has a magnitude");
        Signed {
            id: self.prog.constant(mag),
            negative: c.is_negative(),
        }
    }

    fn neg(&mut self, a: V) -> V {
        match a {
            V::Const(c) => c.checked_neg().map_or_else(
                |_| {
                    let s = self.signed_constant(c);
                    V::Node(Signed {
                        negative: !s.negative,
                        ..s
                    })
                },
                V::Const,
            ),
            V::Node(s) => V::Node(Signed {
                negative: !s.negative,
                ..s
            }),
        }
    }

    fn add(&mut self, a: V, b: V) -> V {
        match (a, b) {
            (V::Const(x), V::Const(y)) => match x.checked_add(y) {
                Ok(c) => V::Const(c),
                Err(_) => {
                    let (x, y) = (self.signed_constant(x), self.signed_constant(y));
                    self.add(V::Node(x), V::Node(y))
                }
            },
            (V::Const(c), other) | (other, V::Const(c)) if c.is_zero() => other,
            (V::Const(c), V::Node(s)) | (V::Node(s), V::Const(c)) => {
                let k = self.signed_constant(c);
                self.add(V::Node(k), V::Node(s))
            }
            (V::Node(x), V::Node(y)) => {
                let (id, negative) = match (x.negative, y.negative) {
                    (false, false) => (self.prog.add_node(Node::Add(x.id, y.id)), false),
                    (false, true) => (self.prog.add_node(Node::Sub(x.id, y.id)), false),
                    (true, false) => (self.prog.add_node(Node::Sub(y.id, x.id)), false),
                    (true, true) => (self.prog.add_node(Node::Add(x.id, y.id)), true),
                };
                V::Node(Signed { id, negative })
            }
        }
    }

    fn sub(&mut self, a: V, b: V) -> V {
        let b = self.neg(b);
        self.add(a, b)
    }

    fn mul(&mut self, a: V, b: V) -> V {
        match (a, b) {
            (V::Const(x), V::Const(y)) => match x.checked_mul(y) {
                Ok(c) => V::Const(c),
                Err(_) => {
                    let (x, y) = (self.signed_constant(x), self.signed_constant(y));
                    self.mul(V::Node(x), V::Node(y))
                }
            },
            (V::Const(c), V::Node(s)) | (V::Node(s), V::Const(c)) => {
                if c.is_zero() {
                    ZERO
                } else if c.checked_abs() == Ok(Rational::ONE) {
                    V::Node(Signed {
                        negative: s.negative != c.is_negative(),
                        ..s
                    })
                } else {
                    let k = self.signed_constant(c);
                    V::Node(self.prog.mul(k, s))
                }
            }
            (V::Node(x), V::Node(y)) => V::Node(self.prog.mul(x, y)),
        }
    }

    /// `1/a`: the one kind of division.
    fn recip(&mut self, a: V) -> V {
        match a {
            V::Const(c) if !c.is_zero() => c.recip().map_or_else(
                |_| {
                    let s = self.signed_constant(c);
                    self.recip(V::Node(s))
                },
                V::Const,
            ),
            V::Const(c) => {
                let s = self.signed_constant(c);
                self.recip(V::Node(s))
            }
            V::Node(s) => {
                let one = self.prog.constant(Rational::ONE);
                V::Node(Signed {
                    id: self.prog.add_node(Node::Div(one, s.id)),
                    negative: s.negative,
                })
            }
        }
    }

    /// `Σ c_i v_i` with rational `c_i`.
    fn combine(&mut self, terms: impl IntoIterator<Item = (Rational, V)>) -> V {
        let mut acc = ZERO;
        for (c, v) in terms {
            if c.is_zero() {
                continue;
            }
            let term = self.mul(V::Const(c), v);
            acc = self.add(acc, term);
        }
        acc
    }

    /// The value as a node, for an output.
    fn id(&mut self, v: V) -> Id {
        match v {
            V::Const(c) => {
                let s = self.signed_constant(c);
                self.prog.materialize(s)
            }
            V::Node(s) => self.prog.materialize(s),
        }
    }
}

/// `M̄ = L D Lᵀ`, unrolled: `l[i][j]` for `i > j` and the reciprocals of the pivots.
struct Factor {
    l: Vec<Vec<V>>,
    inv_d: Vec<V>,
}

impl Factor {
    /// Factors a symmetric matrix given by its entries (only `m[i][j]`, `i ≥ j`, are read).
    fn new(ops: &mut Ops, m: &[Vec<V>]) -> Factor {
        let n = m.len();
        let mut l = vec![vec![ZERO; n]; n];
        // w[i][k] = l[i][k]·d[k]: the entry before its division by the pivot.
        let mut w = vec![vec![ZERO; n]; n];
        let mut inv_d = vec![ZERO; n];
        for j in 0..n {
            for i in j..n {
                let mut s = m[i][j];
                for k in 0..j {
                    let p = ops.mul(w[i][k], l[j][k]);
                    s = ops.sub(s, p);
                }
                if i == j {
                    inv_d[j] = ops.recip(s);
                } else {
                    w[i][j] = s;
                    l[i][j] = ops.mul(s, inv_d[j]);
                }
            }
        }
        Factor { l, inv_d }
    }

    /// `x` with `M̄ x = b`.
    fn solve(&self, ops: &mut Ops, b: &[V]) -> Vec<V> {
        let n = b.len();
        let mut y = b.to_vec();
        for i in 0..n {
            for k in 0..i {
                let p = ops.mul(self.l[i][k], y[k]);
                y[i] = ops.sub(y[i], p);
            }
        }
        let mut x: Vec<V> = (0..n).map(|i| ops.mul(y[i], self.inv_d[i])).collect();
        for i in (0..n).rev() {
            for k in i + 1..n {
                let p = ops.mul(self.l[k][i], x[k]);
                x[i] = ops.sub(x[i], p);
            }
        }
        x
    }
}

/// The transpose of a rational matrix applied to a vector: `Σ_b m[b][a] v_b`.
fn transposed(ops: &mut Ops, m: &[Vec<Rational>], v: &[V]) -> Vec<V> {
    (0..v.len())
        .map(|a| ops.combine((0..v.len()).map(|b| (m[b][a], v[b]))))
        .collect()
}

/// A rational matrix applied to a vector: `Σ_b m[a][b] v_b`.
fn applied(ops: &mut Ops, m: &[Vec<Rational>], v: &[V]) -> Vec<V> {
    m.iter()
        .map(|row| ops.combine(row.iter().copied().zip(v.iter().copied())))
        .collect()
}

impl<'a> Builder<'a> {
    /// `B(q, r)`, `nq × nu` row-major: the actuators' columns, or the identity.
    pub(crate) fn actuation(&mut self) -> Program {
        let d = self.d;
        let (n, nu) = (d.nq(), d.nu());
        if d.model.actuators.is_empty() {
            // The identity, as literals: no coefficient needed.
            let mut prog = Program::default();
            let (zero, one) = (prog.constant(Rational::ZERO), prog.constant(Rational::ONE));
            let values = (0..n * nu)
                .map(|i| if i / nu == i % nu { one } else { zero })
                .collect();
            prog.outputs = vec![Output {
                name: "B",
                shape: (n, nu),
                values,
            }];
            return prog;
        }
        self.function(vec![Self::plain("B", (n, nu), Self::matrix(&d.actuation))])
    }

    /// `q̈ = M⁻¹ (B u − C − G a)`, in the cheaper form.
    pub(crate) fn forward_dynamics(&mut self) -> Program {
        self.cheaper_form(false)
    }

    /// `q̈`, `A = ∂f/∂x` and `Bx = ∂f/∂u` of `ẋ = f(x, u)`, `x = (q, q̇)`.
    pub(crate) fn linearize(&mut self) -> Program {
        self.cheaper_form(true)
    }

    /// Builds in every form and keeps the one with fewer operations; the rejected
    /// builds leave no coefficient behind.
    fn cheaper_form(&mut self, linearize: bool) -> Program {
        let forms = self.forms;
        let before = self.coefficients.clone();
        let plain = self.solve_program(&forms.plain, linearize);
        let Some(basis) = &forms.basis else {
            return plain;
        };
        let after_plain = std::mem::replace(&mut self.coefficients, before);
        let in_basis = self.solve_program(basis, linearize);
        let cost = |p: &Program| {
            let c = p.count();
            c.arithmetic() + c.div + c.sin + c.cos
        };
        if cost(&in_basis) < cost(&plain) {
            in_basis
        } else {
            self.coefficients = after_plain;
            plain
        }
    }

    fn solve_program(&mut self, form: &'a Form<'a>, linearize: bool) -> Program {
        let d = self.d;
        let (n, nu, nw) = (d.nq(), d.nu(), d.model.velocity_basis.len());
        let actuated = !d.model.actuators.is_empty();
        let entry = |name: &'static str, entries: Entries<'a>| OutSpec {
            name,
            shape: (entries.len(), 1),
            entries,
            combine: None,
        };
        let h_entries: Entries<'a> = (0..n)
            .map(|a| {
                let g = form.input[a]
                    .iter()
                    .enumerate()
                    .map(|(c, p)| (p, State::A(c)));
                let w = form.centrifugal[a]
                    .iter()
                    .enumerate()
                    .map(|(k, p)| (p, State::W2(k)));
                g.chain(w).filter(|(p, _)| !p.is_zero()).collect()
            })
            .collect();
        let by_u = |b: &'a [Vec<Poly>]| -> Entries<'a> {
            b.iter()
                .map(|row| {
                    row.iter()
                        .enumerate()
                        .map(|(j, p)| (p, State::U(j)))
                        .filter(|(p, _)| !p.is_zero())
                        .collect()
                })
                .collect()
        };
        let mut specs = vec![entry("M", Self::matrix(form.mass)), entry("h", h_entries)];
        if actuated {
            specs.push(entry("Bu", by_u(&d.actuation)));
        }
        if linearize {
            for k in 0..nw {
                specs.push(entry(
                    "g",
                    (0..n)
                        .map(|a| vec![(&form.two_h[a][k], State::W(k))])
                        .collect(),
                ));
            }
            if actuated {
                specs.push(entry("B", Self::matrix(&d.actuation)));
            }
            for i in 0..n {
                let rows: Entries<'a> = (0..n)
                    .map(|a| {
                        let m = form.dmass[i][a]
                            .iter()
                            .enumerate()
                            .map(|(b, p)| (p, State::Solved(b)));
                        let g = form.dinput[i][a]
                            .iter()
                            .enumerate()
                            .map(|(c, p)| (p, State::A(c)));
                        let w = form.dcent[i][a]
                            .iter()
                            .enumerate()
                            .map(|(k, p)| (p, State::W2(k)));
                        m.chain(g).chain(w).filter(|(p, _)| !p.is_zero()).collect()
                    })
                    .collect();
                specs.push(entry("v", rows));
                if actuated {
                    specs.push(entry("dBu", by_u(&form.dact[i])));
                }
            }
        }
        let built = self.function_of_operands(specs);
        let (mut prog, mut map) = built.copy_independent(Arg::Solved);
        // The values of a built output in the new program (`None`: it depends on α).
        let values = |map: &[Option<Id>], o: &Output| -> Vec<Option<Id>> {
            o.values.iter().map(|v| map[v.0 as usize]).collect()
        };
        let mut outputs = built.outputs.iter();
        let mut next = || outputs.next().expect("one output per spec");
        let (m_out, h_out) = (next(), next());
        let bu_out = actuated.then(&mut next);
        let mut ops = Ops { prog: &mut prog };
        let read = |ops: &Ops, ids: Vec<Option<Id>>| -> Vec<V> {
            ids.into_iter()
                .map(|id| ops.of(id.expect("independent of the solve")))
                .collect()
        };
        let m_flat = read(&ops, values(&map, m_out));
        let m: Vec<Vec<V>> = m_flat.chunks(n).map(<[V]>::to_vec).collect();
        let h = read(&ops, values(&map, h_out));
        let factor = Factor::new(&mut ops, &m);
        let forces: Vec<V> = match bu_out {
            Some(o) => read(&ops, values(&map, o)),
            None => (0..n).map(|j| node(ops.prog.input(Arg::U, j))).collect(),
        };
        let qu = transposed(&mut ops, &form.tinv, &forces);
        let rhs: Vec<V> = (0..n).map(|a| ops.sub(qu[a], h[a])).collect();
        let alpha = factor.solve(&mut ops, &rhs);
        // q̈ = T⁻¹ (α − B_r r̈), with r̈ an input.
        let prescribed: Vec<V> = form
            .prescribed_input
            .iter()
            .map(|input| match input {
                Some(i) => node(ops.prog.input(Arg::A, *i)),
                None => ZERO,
            })
            .collect();
        let alpha_q: Vec<V> = (0..n)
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
        let all = |ops: &Ops, map: &[Option<Id>], o: &Output| -> Vec<V> {
            o.values
                .iter()
                .map(|v| ops.of(map[v.0 as usize].expect("copied")))
                .collect()
        };
        // ∂α/∂φ_i = −M̄⁻¹ (∂M̄/∂φ_i α + ∂h̄/∂φ_i − T⁻ᵀ ∂B/∂φ_i u).
        let mut z = vec![vec![ZERO; n]; n];
        for (i, (v, dbu)) in v_outs.iter().enumerate() {
            let mut rhs: Vec<V> = all(&ops, &map, v).into_iter().map(|x| ops.neg(x)).collect();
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
        let dalpha_dq: Vec<Vec<V>> = (0..n)
            .map(|a| {
                (0..n)
                    .map(|j| ops.combine((0..n).map(|i| (form.t[i][j], z[a][i]))))
                    .collect()
            })
            .collect();
        let dq = columns_through(&mut ops, &form.tinv, &dalpha_dq);
        // ∂α/∂q̇_j = −M̄⁻¹ Σ_k (2 H̄_k w_k) C_w[k][j].
        let g: Vec<Vec<V>> = g_outs.iter().map(|o| all(&ops, &map, o)).collect();
        let mut y = vec![vec![ZERO; n]; n];
        #[allow(clippy::needless_range_loop)] // y is filled by columns
        for j in 0..n {
            let rhs: Vec<V> = (0..n)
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
        let b: Vec<Vec<V>> = match b_out {
            Some(o) => all(&ops, &map, o).chunks(nu).map(<[V]>::to_vec).collect(),
            None => (0..n)
                .map(|i| {
                    (0..nu)
                        .map(|j| {
                            V::Const(if i == j {
                                Rational::ONE
                            } else {
                                Rational::ZERO
                            })
                        })
                        .collect()
                })
                .collect(),
        };
        let mut du = vec![vec![ZERO; nu]; n];
        for j in 0..nu {
            let column: Vec<V> = (0..n).map(|i| b[i][j]).collect();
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
                    V::Const(Rational::ONE)
                } else {
                    ZERO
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
            bx_values.push(ops.id(ZERO));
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
}

/// `T⁻¹ X` for a matrix `X` of values, column by column.
fn columns_through(ops: &mut Ops, tinv: &[Vec<Rational>], x: &[Vec<V>]) -> Vec<Vec<V>> {
    let n = x.len();
    let cols = x.first().map_or(0, Vec::len);
    let mut out = vec![vec![ZERO; cols]; n];
    for c in 0..cols {
        let column: Vec<V> = (0..n).map(|r| x[r][c]).collect();
        for (r, v) in applied(ops, tinv, &column).into_iter().enumerate() {
            out[r][c] = v;
        }
    }
    out
}
