//! Forward dynamics and its exact linearisation as straight-line programs.
//!
//! Both solve `M̄ α = T⁻ᵀ B u − h̄` and return `q̈ = T⁻¹ (α − B_r r̈)`, in one of two
//! forms, whichever needs fewer operations: the model's coordinates (`T = I`,
//! `M̄ = M`, `h̄ = G a + H w²`), or the velocity basis of a chain (`α` the absolute
//! angular accelerations, `M̄ = M̃` with one cosine per pair of links). `M̄` is
//! factored once by an unrolled block `LDLᵀ` without pivoting (it is positive
//! definite for a physical parameter set), specialised to its zero and constant
//! entries, its diagonal blocks of at most 3×3 inverted as adjugate over
//! determinant; the only divisions are one reciprocal per block, of its
//! determinant. The block sizes (every composition of `NQ` into parts of at most
//! three, for small `NQ`) and the form are chosen by [`super::choice::cost`], which weighs the
//! divisions by what they take, not by their number: one 3×3 block, one
//! division, beats the scalar `LDLᵀ`'s three chained ones on the biped.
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
use super::builder::{Builder, Built, ChainForm};
use super::choice::{Candidate, cheapest, cost_text};
use super::factor::{Entries, OutSpec};
use super::terms::{Along, State};
use crate::algebra::normal::{OpError, Poly};
use crate::algebra::rational::Rational;
use crate::mechanics::Dynamics;
use crate::mechanics::forms::{Form, Forms};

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
            Node::Const(c) => V::Const(self.prog.constant_value(c)),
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

    /// `Σ a_i b_i`.
    fn dot(&mut self, terms: impl IntoIterator<Item = (V, V)>) -> V {
        let mut acc = ZERO;
        for (a, b) in terms {
            let p = self.mul(a, b);
            acc = self.add(acc, p);
        }
        acc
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

/// `M̄ = L D Lᵀ` by blocks, unrolled: `D` block-diagonal with blocks of at most
/// 3×3, each inverted as its adjugate over its determinant, `L` unit lower
/// block-triangular. Blocks of one give the scalar `LDLᵀ`, whose `n` divisions
/// come one after another; one block of `n ≤ 3` gives `M̄⁻¹` itself, one division
/// and every entry independent. No pivoting: `M̄` is positive definite.
struct Factor {
    blocks: Vec<std::ops::Range<usize>>,
    /// `l[i][j]` for `i` in a later block than `j`.
    l: Vec<Vec<V>>,
    /// The inverse of each diagonal block, indexed from the block's start.
    dinv: Vec<Vec<Vec<V>>>,
}

impl Factor {
    /// Factors a symmetric matrix given by its entries (only `m[i][j]`, `i ≥ j`,
    /// are read) with diagonal blocks of the given sizes.
    fn new(ops: &mut Ops, m: &[Vec<V>], sizes: &[usize]) -> Factor {
        let n = m.len();
        let mut blocks = Vec::new();
        let mut at = 0;
        for &size in sizes {
            blocks.push(at..at + size);
            at += size;
        }
        debug_assert_eq!(at, n);
        // w[i][j] = (L D)[i][j]: an entry of L before the block's inverse.
        let mut w = vec![vec![ZERO; n]; n];
        let mut l = vec![vec![ZERO; n]; n];
        let mut dinv = Vec::new();
        for block in &blocks {
            let first = block.start;
            let mut d = vec![vec![ZERO; block.len()]; block.len()];
            for j in block.clone() {
                for i in j..n {
                    let mut s = m[i][j];
                    for k in 0..first {
                        let p = ops.mul(w[i][k], l[j][k]);
                        s = ops.sub(s, p);
                    }
                    if block.contains(&i) {
                        d[i - first][j - first] = s;
                    } else {
                        w[i][j] = s;
                    }
                }
            }
            let inv = adjugate_inverse(ops, &d);
            for i in block.end..n {
                for j in block.clone() {
                    let terms = block.clone().map(|c| (w[i][c], inv[c - first][j - first]));
                    l[i][j] = ops.dot(terms);
                }
            }
            dinv.push(inv);
        }
        Factor { blocks, l, dinv }
    }

    /// `x` with `M̄ x = b`.
    fn solve(&self, ops: &mut Ops, b: &[V]) -> Vec<V> {
        let mut y = b.to_vec();
        for block in &self.blocks {
            for i in block.clone() {
                for k in 0..block.start {
                    let p = ops.mul(self.l[i][k], y[k]);
                    y[i] = ops.sub(y[i], p);
                }
            }
        }
        let mut x = y.clone();
        for (block, inv) in self.blocks.iter().zip(&self.dinv) {
            for i in block.clone() {
                let terms = block
                    .clone()
                    .map(|c| (inv[i - block.start][c - block.start], y[c]));
                x[i] = ops.dot(terms);
            }
        }
        let n = b.len();
        for block in self.blocks.iter().rev() {
            for i in block.clone() {
                for k in block.end..n {
                    let p = ops.mul(self.l[k][i], x[k]);
                    x[i] = ops.sub(x[i], p);
                }
            }
        }
        x
    }
}

/// The inverse of a symmetric block of at most 3×3 as `adj / det`: one
/// division, and every entry independent of the others.
fn adjugate_inverse(ops: &mut Ops, m: &[Vec<V>]) -> Vec<Vec<V>> {
    let n = m.len();
    let e = |i: usize, j: usize| if i >= j { m[i][j] } else { m[j][i] };
    // Symmetric: adj[i][j] for i ≥ j, as 2×2 minors (or 1 for n = 1).
    let mut adj = vec![vec![ZERO; n]; n];
    let det = match n {
        1 => {
            adj[0][0] = V::Const(Rational::ONE);
            e(0, 0)
        }
        2 => {
            adj[0][0] = e(1, 1);
            adj[1][1] = e(0, 0);
            adj[1][0] = ops.neg(e(1, 0));
            let a = ops.mul(e(0, 0), e(1, 1));
            let b = ops.mul(e(1, 0), e(1, 0));
            ops.sub(a, b)
        }
        _ => {
            let minor = |ops: &mut Ops,
                         a: (usize, usize),
                         b: (usize, usize),
                         c: (usize, usize),
                         d: (usize, usize)| {
                let x = ops.mul(e(a.0, a.1), e(b.0, b.1));
                let y = ops.mul(e(c.0, c.1), e(d.0, d.1));
                ops.sub(x, y)
            };
            adj[0][0] = minor(ops, (1, 1), (2, 2), (2, 1), (2, 1));
            adj[1][1] = minor(ops, (0, 0), (2, 2), (2, 0), (2, 0));
            adj[2][2] = minor(ops, (0, 0), (1, 1), (1, 0), (1, 0));
            adj[1][0] = minor(ops, (2, 1), (2, 0), (1, 0), (2, 2));
            adj[2][0] = minor(ops, (1, 0), (2, 1), (1, 1), (2, 0));
            adj[2][1] = minor(ops, (1, 0), (2, 0), (0, 0), (2, 1));
            let a = ops.mul(e(0, 0), adj[0][0]);
            let b = ops.mul(e(1, 0), adj[1][0]);
            let c = ops.mul(e(2, 0), adj[2][0]);
            let ab = ops.add(a, b);
            ops.add(ab, c)
        }
    };
    let inv = ops.recip(det);
    let mut out = vec![vec![ZERO; n]; n];
    for i in 0..n {
        for j in 0..=i {
            let x = ops.mul(adj[i][j], inv);
            out[i][j] = x;
            out[j][i] = x;
        }
    }
    out
}

/// The transpose of a rational matrix applied to a vector: `Σ_b m[b][a] v_b`.
/// For a chain's `T` (ones on and below the diagonal) these are the sums from
/// each entry to the last, each the next one's plus one term.
fn transposed(ops: &mut Ops, m: &[Vec<Rational>], v: &[V]) -> Vec<V> {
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
fn applied(ops: &mut Ops, m: &[Vec<Rational>], v: &[V]) -> Vec<V> {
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

impl<'a> Builder<'a> {
    /// `B(q, r)`, `nq × nu` row-major: the actuators' columns, or the identity.
    pub(crate) fn actuation(&mut self) -> Result<Built, OpError> {
        let d = self.tables.d;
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
            return Ok(prog.into());
        }
        let b = Self::plain("B", (n, nu), Self::matrix(&d.actuation));
        self.function(vec![b]).map(Built::from)
    }

    /// `q̈ = M⁻¹ (B u − C − G a)`, in the cheaper form.
    pub(crate) fn forward_dynamics(&mut self) -> Result<Built, OpError> {
        // Beyond seven links only the articulated-body pass is built, as for the
        // linearisation: it costs less there (tests/chain_forms.rs compares both
        // up to twelve links).
        if self.chain_form == ChainForm::Cheaper
            && self.tables.d.nq() > FORWARD_FACTORED_UP_TO
            && self.articulated_applies()
            && let Some(recursive) = self.articulated_forward_dynamics()?
        {
            return Ok(Built {
                program: recursive,
                note: Some(format!(
                    "an unrolled articulated-body pass over the chain (the factorisation of M, not built beyond {FORWARD_FACTORED_UP_TO} links, would take more)"
                )),
            });
        }
        let closed = self.cheaper_form(false)?;
        if self.chain_form == ChainForm::ClosedForm || !self.articulated_applies() {
            return Ok(closed);
        }
        let Some(recursive) = self.articulated_candidate()? else {
            return Ok(closed);
        };
        // The factorisation first: it is kept on a tie.
        let chosen = match self.chain_form {
            ChainForm::Recursive => 1,
            _ => cheapest([&closed.program, &recursive.value]),
        };
        Ok(if chosen == 1 {
            let note = format!(
                "an unrolled articulated-body pass over the chain (the factorisation of M would take {})",
                cost_text(&closed.program, true)
            );
            Built {
                program: self.keep(recursive),
                note: Some(note),
            }
        } else {
            let note = format!(
                "a factorisation of M (an articulated-body pass over the chain would take {})",
                cost_text(&recursive.value, true)
            );
            Built {
                program: closed.program,
                note: Some(note),
            }
        })
    }

    /// The articulated-body `forward_dynamics` as a [`Candidate`], when the pass applies.
    fn articulated_candidate(&mut self) -> Result<Option<Candidate<Program>>, OpError> {
        let pass = self.candidate(|b| b.articulated_forward_dynamics());
        Ok(pass.transpose()?.transpose())
    }

    /// `q̈`, `A = ∂f/∂x` and `Bx = ∂f/∂u` of `ẋ = f(x, u)`, `x = (q, q̇)`.
    pub(crate) fn linearize(&mut self) -> Result<Built, OpError> {
        self.cheaper_form(true)
    }

    /// Builds in every candidate form and keeps the cheapest (the first of
    /// equals); the others leave no coefficient behind.
    fn cheaper_form(&mut self, linearize: bool) -> Result<Built, OpError> {
        let forms: &'a Forms<'a> = self.tables.forms;
        let mut candidates = Vec::with_capacity(forms.candidates.len());
        for form in &forms.candidates {
            let built = self.candidate(|b| b.solve_program(form, linearize));
            candidates.push(built.transpose()?);
        }
        let best = cheapest(candidates.iter().map(|c| &c.value.program));
        Ok(self.keep(candidates.swap_remove(best)))
    }

    fn solve_program(&mut self, form: &'a Form<'a>, linearize: bool) -> Result<Built, OpError> {
        let d = self.tables.d;
        let (n, nw) = (d.nq(), d.model.velocity_basis.len());
        let actuated = !d.model.actuators.is_empty();
        fn entry<'p>(name: &'static str, entries: Entries<'p>) -> OutSpec<'p> {
            OutSpec {
                name,
                shape: (entries.len(), 1),
                entries,
                combine: None,
                along: None,
            }
        }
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
        fn by_u(b: &[Vec<Poly>]) -> Entries<'_> {
            b.iter()
                .map(|row| {
                    row.iter()
                        .enumerate()
                        .map(|(j, p)| (p, State::U(j)))
                        .filter(|(p, _)| !p.is_zero())
                        .collect()
                })
                .collect()
        }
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
            // ∂M̄/∂φ_i α + ∂h̄/∂φ_i: the entries of M̄ α + h̄, each
            // differentiated along φ_i.
            let m_alpha_h =
                Self::equation_entries(form.mass, form.input, form.centrifugal, State::Solved);
            for i in 0..n {
                let along = Some(Along {
                    direction: i,
                    weights: &form.tinv,
                });
                specs.push(OutSpec {
                    along,
                    ..entry("v", m_alpha_h.clone())
                });
                if actuated {
                    specs.push(OutSpec {
                        along,
                        ..entry("dBu", by_u(&d.actuation))
                    });
                }
            }
        }
        let mut built = self.function_of_operands(specs)?;
        // Only copied from now on: its hash-consing tables can go.
        built.finish();
        // A chain's linearisation also solves through the articulated-body pass:
        // O(N) per right-hand side where the factorisation's solves take O(N²).
        // Up to nine links both are built and the cheaper kept (the
        // factorisation, there); from ten on the pass costs less, by a margin
        // that grows with N (tests/chain_forms.rs checks it up to twelve), so the
        // three factorisations, each as costly to build as the pass, are skipped.
        // Its lumped coefficients stay in the table only if it is chosen.
        let articulated = (linearize && self.chain_form != ChainForm::ClosedForm)
            .then(|| {
                self.candidate(|b| {
                    let (mut prog, map) = built.copy_independent(Arg::Solved);
                    let solver = b.articulated_solve(&mut prog)?;
                    Some(assemble(
                        d,
                        form,
                        &built,
                        linearize,
                        (prog, map),
                        Solve::Articulated(&solver),
                    ))
                })
                .transpose()
            })
            .flatten();
        let factor_too = match self.chain_form {
            ChainForm::ClosedForm => true,
            ChainForm::Recursive => articulated.is_none(),
            ChainForm::Cheaper => articulated.is_none() || n < FACTORED_UP_TO + 1,
        };
        // The factorisations add no coefficient: they only rearrange `built`'s.
        let factored = factor_too.then(|| {
            let mut by_blocks: Vec<Program> = partitions(n)
                .into_iter()
                .map(|sizes| {
                    let copy = built.copy_independent(Arg::Solved);
                    assemble(d, form, &built, linearize, copy, Solve::Blocks(&sizes))
                })
                .collect();
            by_blocks.swap_remove(cheapest(&by_blocks))
        });
        // The factorisation first: it is kept on a tie.
        Ok(match (factored, articulated) {
            (Some(f), Some(a)) if cheapest([&f, &a.value]) == 0 => Built {
                note: Some(format!(
                    "one factorisation of M solved for every column (the articulated-body pass would take {})",
                    cost_text(&a.value, true)
                )),
                program: f,
            },
            (Some(f), None) => f.into(),
            (factored, Some(a)) => {
                let other = factored.as_ref().map_or(
                    format!("the factorisation of M, not built beyond {FACTORED_UP_TO} links, would take more"),
                    |f| format!("the factorisation of M would take {}", cost_text(f, true)),
                );
                Built {
                    program: self.keep(a),
                    note: Some(format!(
                        "the articulated-body pass solved for every column ({other})"
                    )),
                }
            }
            (None, None) => unreachable!("the factorisation is built when the pass is not"),
        })
    }
}

/// The block sizes tried for the factorisation of an `n × n` `M̄`: every
/// composition of `n` into parts of at most 3 while there are few (`n ≤ 5`),
/// else the scalar `LDLᵀ`, blocks of two and blocks of three.
fn partitions(n: usize) -> Vec<Vec<usize>> {
    fn compositions(n: usize, prefix: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        if n == 0 {
            out.push(prefix.clone());
            return;
        }
        for part in 1..=n.min(3) {
            prefix.push(part);
            compositions(n - part, prefix, out);
            prefix.pop();
        }
    }
    let mut out = Vec::new();
    if n <= 5 {
        compositions(n, &mut Vec::new(), &mut out);
    } else {
        for size in 1..=3 {
            let mut sizes = vec![size; n / size];
            if !n.is_multiple_of(size) {
                sizes.push(n % size);
            }
            out.push(sizes);
        }
    }
    out
}

/// The longest chain whose linearisation is also built with the factorisation.
pub(crate) const FACTORED_UP_TO: usize = 9;

/// The longest chain whose forward dynamics is also built with the factorisation.
pub(crate) const FORWARD_FACTORED_UP_TO: usize = 7;

/// How `M̄ α = b` is solved: by an unrolled block `LDLᵀ` of `M̄` with blocks of
/// these sizes, or (a chain) by the articulated-body pass, `α = T M⁻¹ Tᵀ b` since
/// `M = Tᵀ M̄ T`.
enum Solve<'s> {
    Blocks(&'s [usize]),
    Articulated(&'s super::articulated::ArticulatedSolve),
}

/// [`Solve`] with the factorisation made (or the pass with the form's `T`).
enum Solver<'s> {
    Factor(Factor),
    Articulated(
        &'s super::articulated::ArticulatedSolve,
        &'s [Vec<Rational>],
    ),
}

impl Solver<'_> {
    fn solve(&self, ops: &mut Ops, b: &[V]) -> Vec<V> {
        match *self {
            Solver::Factor(ref f) => f.solve(ops, b),
            Solver::Articulated(s, t) => {
                use super::pass_values::Val;
                let tb = transposed(ops, t, b);
                let tau: Vec<Val> = tb
                    .into_iter()
                    .map(|v| match v {
                        V::Const(c) if c.is_zero() => Val::Zero,
                        V::Const(c) => Val::Of(ops.signed_constant(c)),
                        V::Node(s) => Val::Of(s),
                    })
                    .collect();
                let x: Vec<V> = s
                    .solve(ops.prog, &tau)
                    .into_iter()
                    .map(|v| match v {
                        Val::Zero => ZERO,
                        Val::Of(s) => V::Node(s),
                    })
                    .collect();
                applied(ops, t, &x)
            }
        }
    }
}

/// The solve and what follows it, around the right-hand sides in `built`, in
/// `copy` (the part of `built` independent of the solve, with its node map).
fn assemble(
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
    let read = |ops: &Ops, ids: Vec<Option<Id>>| -> Vec<V> {
        ids.into_iter()
            .map(|id| ops.of(id.expect("independent of the solve")))
            .collect()
    };
    let m_flat = read(&ops, values(&map, m_out));
    let m: Vec<Vec<V>> = m_flat.chunks(n).map(<[V]>::to_vec).collect();
    let h = read(&ops, values(&map, h_out));
    let factor = match solve {
        Solve::Blocks(sizes) => Solver::Factor(Factor::new(&mut ops, &m, sizes)),
        Solve::Articulated(s) => Solver::Articulated(s, &form.t),
    };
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
    let dalpha_dq: Vec<Vec<V>> = z
        .iter()
        .map(|row| transposed(&mut ops, &form.t, row))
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
