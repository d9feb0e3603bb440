//! The program stage: `Dynamics` → straight-line programs, one per emitted function.
//!
//! Like egg's `RecExpr`, a program is an arena of nodes in topological order,
//! hash-consed so that every common subexpression exists once. On top of that:
//!
//! - parameter-only factors are hoisted into lumped coefficients `k` (computed once
//!   by `coeffs(params)`), so the hot functions do no parameter arithmetic and
//!   `tau` is linear in `k`;
//! - each entry is factored as `Σ_k k · Σ_T T · Σ_z ±z` (coefficient, then
//!   trigonometric factor, then state variable `q̈`, `a` or `w²`);
//! - `sin`/`cos` are computed once per needed angle, and angles that are sums or
//!   differences of cheaper ones come from addition formulas;
//! - only what the outputs use is emitted, and every operation is counted.

use crate::lagrange::Dynamics;
use crate::normal::{Angle, Func, Key, Monomial, Poly};
use crate::rational::Rational;
use crate::symbols::{SymId, SymbolKind};
use std::collections::{BTreeMap, HashMap};

/// An index into a program's node arena.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct Id(pub u32);

/// The argument arrays of the emitted functions.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub enum Arg {
    /// A physical parameter (only in `coeffs`), by index in the model's parameter list.
    Param,
    /// A lumped coefficient `k[i]`.
    Coeff,
    /// `q[i]`.
    Q,
    /// `qd[i]`.
    Qd,
    /// `qdd[i]`.
    Qdd,
    /// `r[i]`.
    R,
    /// `rd[i]`.
    Rd,
    /// `a[i]`.
    A,
}

/// One node of a program.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    /// An argument element.
    Input(Arg, u32),
    /// A numeric constant (an exact rational, emitted as the nearest float).
    Const(i128, i128),
    /// `a + b`.
    Add(Id, Id),
    /// `a - b`.
    Sub(Id, Id),
    /// `a * b`.
    Mul(Id, Id),
    /// `-a`.
    Neg(Id),
    /// `sin(a)`.
    Sin(Id),
    /// `cos(a)`.
    Cos(Id),
}

/// How many operations of each kind a function performs.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub struct OpCount {
    /// Additions and subtractions.
    pub add: usize,
    /// Multiplications.
    pub mul: usize,
    /// Negations.
    pub neg: usize,
    /// Sine calls.
    pub sin: usize,
    /// Cosine calls.
    pub cos: usize,
}

impl OpCount {
    /// Additions, multiplications and negations together: the floating-point
    /// arithmetic besides `sin`/`cos`.
    pub fn arithmetic(&self) -> usize {
        self.add + self.mul + self.neg
    }
}

impl std::fmt::Display for OpCount {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} add, {} mul, {} neg, {} sin, {} cos",
            self.add, self.mul, self.neg, self.sin, self.cos
        )
    }
}

/// A named output array of a function.
#[derive(Clone, Debug)]
pub struct Output {
    /// The array's name (`M`, `C`, `G`, `tau`, `k`).
    pub name: &'static str,
    /// Rows and columns (`rows × 1` for vectors); values are row-major.
    pub shape: (usize, usize),
    /// One node per element.
    pub values: Vec<Id>,
}

/// A straight-line program: nodes in topological order and the outputs.
#[derive(Clone, Debug, Default)]
pub struct Program {
    nodes: Vec<Node>,
    memo: HashMap<Node, Id>,
    /// The outputs, in argument order.
    pub outputs: Vec<Output>,
}

/// A value with a pending sign, so negations fold into subtractions.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
struct Signed {
    id: Id,
    negative: bool,
}

impl Program {
    /// The nodes, in topological order.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    fn add_node(&mut self, node: Node) -> Id {
        // Commutative operations get a canonical operand order, so `a*b` and `b*a` are one node.
        let node = match node {
            Node::Add(a, b) if b < a => Node::Add(b, a),
            Node::Mul(a, b) if b < a => Node::Mul(b, a),
            n => n,
        };
        if let Some(&id) = self.memo.get(&node) {
            return id;
        }
        let id = Id(u32::try_from(self.nodes.len()).expect("fewer than 2^32 nodes"));
        self.nodes.push(node);
        self.memo.insert(node, id);
        id
    }

    fn input(&mut self, arg: Arg, index: usize) -> Id {
        self.add_node(Node::Input(arg, index as u32))
    }

    fn constant(&mut self, c: Rational) -> Id {
        self.add_node(Node::Const(c.numer(), c.denom()))
    }

    /// Which nodes the outputs need.
    pub fn live(&self) -> Vec<bool> {
        let mut live = vec![false; self.nodes.len()];
        for o in &self.outputs {
            for v in &o.values {
                live[v.0 as usize] = true;
            }
        }
        for i in (0..self.nodes.len()).rev() {
            if !live[i] {
                continue;
            }
            match self.nodes[i] {
                Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) => {
                    live[a.0 as usize] = true;
                    live[b.0 as usize] = true;
                }
                Node::Neg(a) | Node::Sin(a) | Node::Cos(a) => live[a.0 as usize] = true,
                Node::Input(..) | Node::Const(..) => {}
            }
        }
        live
    }

    /// The operations the outputs need.
    pub fn count(&self) -> OpCount {
        let mut c = OpCount::default();
        for (node, live) in self.nodes.iter().zip(self.live()) {
            if !live {
                continue;
            }
            match node {
                Node::Add(..) | Node::Sub(..) => c.add += 1,
                Node::Mul(..) => c.mul += 1,
                Node::Neg(..) => c.neg += 1,
                Node::Sin(..) => c.sin += 1,
                Node::Cos(..) => c.cos += 1,
                Node::Input(..) | Node::Const(..) => {}
            }
        }
        c
    }

    /// Runs the program in `f64`: `input(arg, i)` gives argument elements; the
    /// result has one vector per output, row-major. For tests and tools that check
    /// the straight-line code without compiling it.
    pub fn eval(&self, input: impl Fn(Arg, usize) -> f64) -> Vec<Vec<f64>> {
        let mut v = vec![0.0; self.nodes.len()];
        for (i, node) in self.nodes.iter().enumerate() {
            let x = |id: Id| v[id.0 as usize];
            v[i] = match *node {
                Node::Input(a, j) => input(a, j as usize),
                Node::Const(n, d) => n as f64 / d as f64,
                Node::Add(a, b) => x(a) + x(b),
                Node::Sub(a, b) => x(a) - x(b),
                Node::Mul(a, b) => x(a) * x(b),
                Node::Neg(a) => -x(a),
                Node::Sin(a) => x(a).sin(),
                Node::Cos(a) => x(a).cos(),
            };
        }
        self.outputs
            .iter()
            .map(|o| o.values.iter().map(|id| v[id.0 as usize]).collect())
            .collect()
    }

    // ---- Signed arithmetic that folds signs into Sub ----

    fn materialize(&mut self, s: Signed) -> Id {
        if s.negative {
            self.add_node(Node::Neg(s.id))
        } else {
            s.id
        }
    }

    /// `Σ ±xᵢ`: positives added in a canonical order, negatives subtracted.
    fn sum(&mut self, mut parts: Vec<Signed>) -> Signed {
        parts.sort_by_key(|s| s.id);
        let (pos, neg): (Vec<Signed>, Vec<Signed>) = parts.into_iter().partition(|s| !s.negative);
        let fold = |p: &mut Program, xs: &[Signed]| {
            xs.iter()
                .map(|s| s.id)
                .reduce(|a, b| p.add_node(Node::Add(a, b)))
        };
        match (fold(self, &pos), fold(self, &neg)) {
            (Some(p), Some(n)) => Signed {
                id: self.add_node(Node::Sub(p, n)),
                negative: false,
            },
            (Some(p), None) => Signed {
                id: p,
                negative: false,
            },
            (None, Some(n)) => Signed {
                id: n,
                negative: true,
            },
            (None, None) => unreachable!("sums are never empty"),
        }
    }

    fn mul(&mut self, a: Signed, b: Signed) -> Signed {
        Signed {
            id: self.add_node(Node::Mul(a.id, b.id)),
            negative: a.negative != b.negative,
        }
    }
}

/// The lumped coefficients: parameter polynomials, each with a canonical sign
/// (first term positive), numbered in order of first use.
#[derive(Clone, Debug, Default)]
pub struct Coefficients {
    /// `k[i]` as a polynomial in the parameters.
    pub polys: Vec<Poly>,
    index: HashMap<Poly, usize>,
}

impl Coefficients {
    /// `(index, negative)` with `p = ±k[index]`.
    fn lump(&mut self, p: Poly) -> (usize, bool) {
        let negative = p.terms().next().is_some_and(|(_, c)| c.is_negative());
        let p = if negative {
            p.neg()
                .expect("negating a reduced coefficient cannot overflow")
        } else {
            p
        };
        if let Some(&i) = self.index.get(&p) {
            return (i, negative);
        }
        self.polys.push(p.clone());
        self.index.insert(p, self.polys.len() - 1);
        (self.polys.len() - 1, negative)
    }
}

/// A configuration factor: a monomial in coordinates times `1`, `sin` or `cos`.
type Config = (Monomial, Func, Angle);

/// A state variable a term is linear in: `q̈ⱼ`, `aⱼ` or `wⱼ²`, or none.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
enum State {
    One,
    Qdd(usize),
    A(usize),
    W2(usize),
}

/// The entries of one output: each entry is a list of `(polynomial, state)` parts to be summed.
type Entries<'p> = Vec<Vec<(&'p Poly, State)>>;

/// One term of a factored sum: `±k[coeff] · config · state`.
struct Term {
    negative: bool,
    coeff: usize,
    config: Config,
    state: State,
}

/// Builds the programs of one model, sharing one coefficient table.
pub struct Builder<'a> {
    d: &'a Dynamics,
    /// The lumped coefficients every function uses.
    pub coefficients: Coefficients,
}

impl<'a> Builder<'a> {
    /// A builder for derived dynamics.
    pub fn new(d: &'a Dynamics) -> Builder<'a> {
        Builder {
            d,
            coefficients: Coefficients::default(),
        }
    }

    fn is_param(&self, s: SymId) -> bool {
        self.d.model.symbols.get(s).kind == SymbolKind::Parameter
    }

    /// Splits an entry (parameters and configuration only) into `±k · config` terms.
    fn split(&mut self, p: &Poly, state: State, out: &mut Vec<Term>) {
        let mut by_config: BTreeMap<Config, Vec<(Key, Rational)>> = BTreeMap::new();
        for (k, c) in p.terms() {
            let (params, config): (Vec<_>, Vec<_>) =
                k.mono.0.iter().partition(|(s, _)| self.is_param(*s));
            let key = Key {
                mono: Monomial(params),
                func: crate::normal::Func::One,
                angle: Angle::default(),
            };
            by_config
                .entry((Monomial(config), k.func, k.angle.clone()))
                .or_default()
                .push((key, c));
        }
        for (config, terms) in by_config {
            let poly = Poly::from_terms(terms).expect("regrouping existing terms cannot overflow");
            let (coeff, negative) = self.coefficients.lump(poly);
            out.push(Term {
                negative,
                coeff,
                config,
                state,
            });
        }
    }

    fn symbol_input(&self, s: SymId) -> (Arg, usize) {
        let m = &self.d.model;
        let pos = |list: &[SymId], x: SymId| {
            list.iter()
                .position(|&y| y == x)
                .expect("a declared coordinate")
        };
        match m.symbols.get(s).kind {
            SymbolKind::Coordinate(crate::Role::Generalized) => (Arg::Q, pos(&m.generalized, s)),
            SymbolKind::Coordinate(crate::Role::Prescribed) => (Arg::R, pos(&m.prescribed, s)),
            SymbolKind::Velocity(q) if m.generalized.contains(&q) => {
                (Arg::Qd, pos(&m.generalized, q))
            }
            SymbolKind::Velocity(q) => (Arg::Rd, pos(&m.prescribed, q)),
            _ => unreachable!("only coordinates and velocities reach the hot functions"),
        }
    }

    /// Builds a function: each output is a list of entries, each entry a list of
    /// `(entry polynomial, state)` pairs to be summed.
    fn function(&mut self, outputs: Vec<(&'static str, (usize, usize), Entries<'_>)>) -> Program {
        let mut prog = Program::default();
        let mut split = Vec::new();
        for (name, shape, entries) in outputs {
            let mut terms_of_entries = Vec::new();
            for parts in entries {
                let mut terms = Vec::new();
                for (p, state) in parts {
                    self.split(p, state, &mut terms);
                }
                terms_of_entries.push(terms);
            }
            split.push((name, shape, terms_of_entries));
        }
        // Plan every needed angle before building, smallest first, so that sums
        // find their parts available and come from addition formulas.
        let mut angles: Vec<Angle> = split
            .iter()
            .flat_map(|(_, _, es)| es.iter().flatten())
            .map(|t| t.config.2.clone())
            .filter(|a| !a.is_zero())
            .collect();
        angles.sort_by_key(|a| {
            (
                a.0.len(),
                a.0.iter().map(|(_, n)| n.unsigned_abs()).sum::<u64>(),
                a.clone(),
            )
        });
        angles.dedup();
        let mut trig = Trig::default();
        for a in &angles {
            trig.plan(a);
        }
        let mut built = Vec::new();
        for (name, shape, entries) in split {
            let values = entries
                .into_iter()
                .map(|terms| self.factor(&mut prog, &mut trig, terms))
                .collect();
            built.push(Output {
                name,
                shape,
                values,
            });
        }
        prog.outputs = built;
        prog
    }

    /// `Σ ±k · config · state`, factored as `Σ_k k · Σ_config config · Σ_state ±state`.
    fn factor(&mut self, prog: &mut Program, trig: &mut Trig, terms: Vec<Term>) -> Id {
        if terms.is_empty() {
            return prog.constant(Rational::ZERO);
        }
        let mut by_coeff: BTreeMap<usize, BTreeMap<Config, Vec<(bool, State)>>> = BTreeMap::new();
        for t in terms {
            by_coeff
                .entry(t.coeff)
                .or_default()
                .entry(t.config)
                .or_default()
                .push((t.negative, t.state));
        }
        let mut groups = Vec::new();
        for (coeff, configs) in by_coeff {
            let mut inner = Vec::new();
            for (config, states) in configs {
                let cfg = self.config(prog, trig, &config);
                let lin: Vec<Option<Signed>> = states
                    .iter()
                    .map(|&(negative, s)| self.state(prog, s).map(|id| Signed { id, negative }))
                    .collect();
                let value = if lin.iter().all(Option::is_some) {
                    let lin = prog.sum(lin.into_iter().flatten().collect());
                    match cfg {
                        Some(c) => prog.mul(
                            Signed {
                                id: c,
                                negative: false,
                            },
                            lin,
                        ),
                        None => lin,
                    }
                } else {
                    // A state-free term (state `One`): there is exactly one per config.
                    let negative = states[0].0;
                    match cfg {
                        Some(c) => Signed { id: c, negative },
                        None => Signed {
                            id: prog.constant(Rational::ONE),
                            negative,
                        },
                    }
                };
                inner.push(value);
            }
            let inner = prog.sum(inner);
            let k = prog.input(Arg::Coeff, coeff);
            let is_one = prog.nodes[inner.id.0 as usize] == Node::Const(1, 1);
            groups.push(if is_one {
                Signed {
                    id: k,
                    negative: inner.negative,
                }
            } else {
                prog.mul(
                    Signed {
                        id: k,
                        negative: false,
                    },
                    inner,
                )
            });
        }
        let total = prog.sum(groups);
        prog.materialize(total)
    }

    /// The node of a configuration factor, or `None` for the factor 1.
    fn config(
        &mut self,
        prog: &mut Program,
        trig: &mut Trig,
        (mono, func, angle): &Config,
    ) -> Option<Id> {
        let mut factors = Vec::new();
        for &(s, e) in &mono.0 {
            let (arg, i) = self.symbol_input(s);
            let x = prog.input(arg, i);
            factors.extend(std::iter::repeat_n(x, e as usize));
        }
        if *func != Func::One {
            factors.push(trig.get(self, prog, *func, angle));
        }
        factors
            .into_iter()
            .reduce(|a, b| prog.add_node(Node::Mul(a, b)))
    }

    /// The node of a state variable (`None` for `One`).
    fn state(&mut self, prog: &mut Program, s: State) -> Option<Id> {
        match s {
            State::One => None,
            State::Qdd(j) => Some(prog.input(Arg::Qdd, j)),
            State::A(j) => Some(prog.input(Arg::A, j)),
            State::W2(j) => {
                // w_j = Σ c·velocity; every velocity basis entry is linear in velocities.
                let basis = self.d.model.velocity_basis[j].clone();
                let mut parts = Vec::new();
                for (k, c) in basis.terms() {
                    let (arg, i) = self.symbol_input(k.mono.0[0].0);
                    let v = prog.input(arg, i);
                    let mag = c.checked_abs().expect("small basis coefficients");
                    let v = if mag == Rational::ONE {
                        v
                    } else {
                        let c = prog.constant(mag);
                        prog.add_node(Node::Mul(c, v))
                    };
                    parts.push(Signed {
                        id: v,
                        negative: c.is_negative(),
                    });
                }
                let w = prog.sum(parts);
                // The sign of w does not matter once squared.
                Some(prog.add_node(Node::Mul(w.id, w.id)))
            }
        }
    }

    fn matrix(m: &[Vec<Poly>]) -> Entries<'_> {
        m.iter().flatten().map(|p| vec![(p, State::One)]).collect()
    }

    fn coriolis_entries(&self) -> Entries<'a> {
        self.d
            .centrifugal
            .iter()
            .map(|row| {
                row.iter()
                    .enumerate()
                    .map(|(j, h)| (h, State::W2(j)))
                    .collect()
            })
            .collect()
    }

    /// `M` alone.
    pub fn mass_matrix(&mut self) -> Program {
        let n = self.d.nq();
        self.function(vec![("M", (n, n), Self::matrix(&self.d.mass_matrix))])
    }

    /// `C = H · w²` alone.
    pub fn coriolis(&mut self) -> Program {
        let entries = self.coriolis_entries();
        self.function(vec![("C", (self.d.nq(), 1), entries)])
    }

    /// `G` alone.
    pub fn gravity(&mut self) -> Program {
        let (n, na) = (self.d.nq(), self.d.model.inputs.len());
        self.function(vec![("G", (n, na), Self::matrix(&self.d.input_matrix))])
    }

    /// `M`, `C` and `G` together, sharing the trigonometry.
    pub fn dynamics(&mut self) -> Program {
        let (n, na) = (self.d.nq(), self.d.model.inputs.len());
        let c = self.coriolis_entries();
        self.function(vec![
            ("M", (n, n), Self::matrix(&self.d.mass_matrix)),
            ("C", (n, 1), c),
            ("G", (n, na), Self::matrix(&self.d.input_matrix)),
        ])
    }

    /// `tau = M q̈ + C + G a`.
    pub fn inverse_dynamics(&mut self) -> Program {
        let d = self.d;
        let entries: Entries = (0..d.nq())
            .map(|i| {
                let m = d.mass_matrix[i]
                    .iter()
                    .enumerate()
                    .map(|(j, p)| (p, State::Qdd(j)));
                let g = d.input_matrix[i]
                    .iter()
                    .enumerate()
                    .map(|(j, p)| (p, State::A(j)));
                let c = d.centrifugal[i]
                    .iter()
                    .enumerate()
                    .map(|(j, p)| (p, State::W2(j)));
                m.chain(g).chain(c).collect()
            })
            .collect();
        self.function(vec![("tau", (d.nq(), 1), entries)])
    }

    /// `k = coeffs(params)`: every lumped coefficient from the physical parameters.
    /// Call it after building the hot functions, which define the coefficients.
    pub fn coeffs(&self) -> Program {
        let mut prog = Program::default();
        let params = &self.d.model.parameters;
        let index: HashMap<SymId, usize> = params
            .iter()
            .enumerate()
            .map(|(i, p)| (p.symbol, i))
            .collect();
        let mut values = Vec::new();
        for poly in &self.coefficients.polys {
            let mut parts = Vec::new();
            for (k, c) in poly.terms() {
                let mut factors: Vec<Id> = Vec::new();
                for &(s, e) in &k.mono.0 {
                    let x = prog.input(Arg::Param, index[&s]);
                    factors.extend(std::iter::repeat_n(x, e as usize));
                }
                let mag = c.checked_abs().expect("reduced coefficients");
                if mag != Rational::ONE || factors.is_empty() {
                    factors.insert(0, prog.constant(mag));
                }
                let id = factors
                    .into_iter()
                    .reduce(|a, b| prog.add_node(Node::Mul(a, b)))
                    .expect("at least one factor");
                parts.push(Signed {
                    id,
                    negative: c.is_negative(),
                });
            }
            let s = prog.sum(parts);
            values.push(prog.materialize(s));
        }
        prog.outputs = vec![Output {
            name: "k",
            shape: (values.len(), 1),
            values,
        }];
        prog
    }
}

/// Sines and cosines of the angles a program needs: each computed once, from an
/// addition formula when the angle is a sum, difference or double of angles
/// already available, else by a call.
#[derive(Default)]
struct Trig {
    /// Angles whose sine and cosine are available, and how.
    available: Vec<(Angle, Source)>,
    memo: HashMap<(Func, Angle), Id>,
}

#[derive(Clone)]
enum Source {
    /// By `sin`/`cos` calls on the argument.
    Call,
    /// `a + b`, `a - b`.
    Sum(Angle, Angle, i64),
}

impl Trig {
    fn get(&mut self, b: &Builder, prog: &mut Program, func: Func, angle: &Angle) -> Id {
        if let Some(&id) = self.memo.get(&(func, angle.clone())) {
            return id;
        }
        self.plan(angle);
        let source = self
            .available
            .iter()
            .find(|(a, _)| a == angle)
            .map(|(_, s)| s.clone())
            .expect("planned");
        let id = match source {
            Source::Call => {
                let mut parts = Vec::new();
                for &(s, n) in &angle.0 {
                    let (arg, i) = b.symbol_input(s);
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
                    self.get(b, prog, Func::Sin, &x),
                    self.get(b, prog, Func::Cos, &x),
                );
                let (sy, cy) = (
                    self.get(b, prog, Func::Sin, &y),
                    self.get(b, prog, Func::Cos, &y),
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

    /// Makes an angle available: from two available angles if possible, else by a call.
    fn plan(&mut self, angle: &Angle) {
        if self.available.iter().any(|(a, _)| a == angle) {
            return;
        }
        for (x, _) in self.available.clone() {
            for sign in [1i64, -1] {
                // angle = x + sign·y  ⇒  y = sign·(angle − x)
                let y = scale(&combine(angle, &x, -1), sign);
                if !y.0.is_empty() && y.0[0].1 > 0 && self.available.iter().any(|(a, _)| *a == y) {
                    self.available
                        .push((angle.clone(), Source::Sum(x, y, sign)));
                    return;
                }
            }
        }
        self.available.push((angle.clone(), Source::Call));
    }
}

fn combine(a: &Angle, b: &Angle, sign: i64) -> Angle {
    let mut map: BTreeMap<SymId, i64> = a.0.iter().copied().collect();
    for &(s, n) in &b.0 {
        *map.entry(s).or_insert(0) += sign * n;
    }
    Angle(map.into_iter().filter(|&(_, n)| n != 0).collect())
}

fn scale(a: &Angle, sign: i64) -> Angle {
    Angle(a.0.iter().map(|&(s, n)| (s, n * sign)).collect())
}

/// The programs of one model: the coefficient function and the five hot functions.
#[derive(Clone, Debug)]
pub struct Programs {
    /// `coeffs(params) -> k`.
    pub coeffs: Program,
    /// `mass_matrix`.
    pub mass_matrix: Program,
    /// `coriolis`.
    pub coriolis: Program,
    /// `gravity`.
    pub gravity: Program,
    /// `dynamics` (M, C, G).
    pub dynamics: Program,
    /// `inverse_dynamics` (tau).
    pub inverse_dynamics: Program,
    /// The lumped coefficients as parameter polynomials.
    pub coefficients: Vec<Poly>,
}

/// Builds every program of a model.
pub fn build(d: &Dynamics) -> Programs {
    let mut b = Builder::new(d);
    // inverse_dynamics and dynamics first: they define the coefficients in the
    // order of M, G, H entries, which reads well in the header.
    let dynamics = b.dynamics();
    let inverse_dynamics = b.inverse_dynamics();
    let mass_matrix = b.mass_matrix();
    let coriolis = b.coriolis();
    let gravity = b.gravity();
    let coeffs = b.coeffs();
    Programs {
        coeffs,
        mass_matrix,
        coriolis,
        gravity,
        dynamics,
        inverse_dynamics,
        coefficients: b.coefficients.polys,
    }
}
