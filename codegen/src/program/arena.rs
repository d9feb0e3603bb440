//! The arena of a straight-line program, like egg's `RecExpr`: nodes in
//! topological order, hash-consed so that every common subexpression exists once,
//! with the outputs, liveness, operation counts, restriction to some outputs and
//! evaluation in `f64`, and the signed arithmetic that folds negations into
//! subtractions.

use crate::algebra::rational::Rational;
use crate::algebra::symbols::{SymId, SymbolKind};
use crate::front::model::Model;
use std::collections::BTreeMap;

/// A `HashMap` with rustc's FxHash: the keys of the hash-consing maps are a few
/// machine words, and SipHash's strength is not needed.
pub(crate) type FxMap<K, V> = rustc_hash::FxHashMap<K, V>;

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
    /// `u[i]`, the actuator inputs.
    U,
    /// A value solved for inside the function (the accelerations of a forward
    /// dynamics pass), read by a program built before it is known and replaced when
    /// the function is assembled; never an argument of an emitted function.
    Solved,
}

impl Arg {
    /// The argument element a coordinate or velocity of a model is read from.
    pub(crate) fn of_symbol(m: &Model, s: SymId) -> (Arg, usize) {
        let pos = |list: &[SymId], x: SymId| {
            list.iter()
                .position(|&y| y == x)
                .expect("a declared coordinate")
        };
        match m.symbols.get(s).kind {
            SymbolKind::Coordinate(crate::algebra::symbols::Role::Generalized) => {
                (Arg::Q, pos(&m.generalized, s))
            }
            SymbolKind::Coordinate(crate::algebra::symbols::Role::Prescribed) => {
                (Arg::R, pos(&m.prescribed, s))
            }
            SymbolKind::Velocity(q) if m.generalized.contains(&q) => {
                (Arg::Qd, pos(&m.generalized, q))
            }
            SymbolKind::Velocity(q) => (Arg::Rd, pos(&m.prescribed, q)),
            _ => unreachable!("only coordinates and velocities reach the hot functions"),
        }
    }
}

/// One node of a program.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    /// An argument element.
    Input(Arg, u32),
    /// A numeric constant: the index of an exact rational in the program's
    /// table ([`Program::constant_value`]), emitted as the nearest float. An
    /// index keeps every node three words long (two `i128` made it twelve),
    /// which is most of a long chain's memory and hashing.
    Const(u32),
    /// `a + b`.
    Add(Id, Id),
    /// `a - b`.
    Sub(Id, Id),
    /// `a * b`.
    Mul(Id, Id),
    /// `a / b` (only by the pivots of a factorization).
    Div(Id, Id),
    /// `-a`.
    Neg(Id),
    /// `sin(a)`.
    Sin(Id),
    /// `cos(a)`.
    Cos(Id),
    /// `sqrt(a)` (only where a loop's dyad closes, of a positive value).
    Sqrt(Id),
    /// `atan2(y, x)`, in `(−π, π]` (a loop's dependent angles, a leg's angle).
    Atan2(Id, Id),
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
    /// Divisions.
    pub div: usize,
    /// Sine calls.
    pub sin: usize,
    /// Cosine calls.
    pub cos: usize,
    /// Square roots.
    pub sqrt: usize,
    /// `atan2` calls.
    pub atan2: usize,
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
        // Divisions are named only where there are any, so that the counts of
        // the division-free functions read as they always have.
        write!(f, "{} add, {} mul, {} neg, ", self.add, self.mul, self.neg)?;
        if self.div > 0 {
            write!(f, "{} div, ", self.div)?;
        }
        write!(f, "{} sin, {} cos", self.sin, self.cos)?;
        // Square roots and `atan2` only close loops and measure legs: named
        // where there are any, like divisions.
        if self.sqrt > 0 {
            write!(f, ", {} sqrt", self.sqrt)?;
        }
        if self.atan2 > 0 {
            write!(f, ", {} atan2", self.atan2)?;
        }
        Ok(())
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
    pub(crate) nodes: Vec<Node>,
    memo: FxMap<Node, Id>,
    /// Linear combinations built so far, for [`Program::lincomb`].
    combos: Vec<(BTreeMap<Id, Rational>, Id)>,
    /// The last index in `combos` of each combination, to find the ones a term
    /// smaller than a new one without scanning them all.
    combo_index: FxMap<Vec<(Id, Rational)>, usize>,
    /// The exact values of the `Const` nodes, and the node of each.
    constants: Vec<Rational>,
    constant_ids: FxMap<Rational, Id>,
    /// The outputs, in argument order (set once, when the program is built).
    pub outputs: Vec<Output>,
    /// Which nodes the outputs need, computed once.
    live: std::cell::OnceCell<Vec<bool>>,
}

/// A value with a pending sign, so negations fold into subtractions.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) struct Signed {
    pub(crate) id: Id,
    pub(crate) negative: bool,
}

impl Program {
    pub(crate) fn with_capacity(nodes: usize) -> Program {
        Program {
            nodes: Vec::with_capacity(nodes),
            memo: FxMap::with_capacity_and_hasher(nodes, Default::default()),
            ..Program::default()
        }
    }

    /// Drops what only building needs (the hash-consing table and the linear
    /// combinations seen), once the program is complete: a long chain's
    /// programs are kept together until every function is emitted. Nodes added
    /// afterwards are still correct, only no longer shared.
    pub(crate) fn finish(&mut self) {
        self.memo = FxMap::default();
        self.combos = Vec::new();
        self.combo_index = FxMap::default();
        self.nodes.shrink_to_fit();
    }

    /// The nodes, in topological order.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    pub(crate) fn add_node(&mut self, node: Node) -> Id {
        // Commutative operations get a canonical operand order, so `a*b` and `b*a` are one node.
        let node = match node {
            Node::Add(a, b) if b < a => Node::Add(b, a),
            Node::Mul(a, b) if b < a => Node::Mul(b, a),
            n => n,
        };
        // One lookup: a node is hashed once whether it is new or not.
        match self.memo.entry(node) {
            std::collections::hash_map::Entry::Occupied(seen) => *seen.get(),
            std::collections::hash_map::Entry::Vacant(slot) => {
                let id = Id(u32::try_from(self.nodes.len()).expect("fewer than 2^32 nodes"));
                self.nodes.push(node);
                slot.insert(id);
                id
            }
        }
    }

    pub(crate) fn input(&mut self, arg: Arg, index: usize) -> Id {
        self.add_node(Node::Input(arg, index as u32))
    }

    pub(crate) fn constant(&mut self, c: Rational) -> Id {
        if let Some(&id) = self.constant_ids.get(&c) {
            return id;
        }
        let index = u32::try_from(self.constants.len()).expect("fewer than 2^32 constants");
        self.constants.push(c);
        let id = self.add_node(Node::Const(index));
        self.constant_ids.insert(c, id);
        id
    }

    /// The exact value of the constant `Const(index)`.
    pub fn constant_value(&self, index: u32) -> Rational {
        self.constants[index as usize]
    }

    /// The value of a node when it is a constant.
    pub(crate) fn constant_at(&self, id: Id) -> Option<Rational> {
        match self.nodes[id.0 as usize] {
            Node::Const(c) => Some(self.constant_value(c)),
            _ => None,
        }
    }

    /// `node` of this program added to `out` with its operands mapped (`None`
    /// when an operand has no image there yet).
    fn copy_node(&self, node: Node, map: &[Option<Id>], out: &mut Program) -> Option<Id> {
        Some(match node {
            Node::Const(c) => out.constant(self.constant_value(c)),
            n => out.add_node(remap(n, map)?),
        })
    }

    /// Which nodes the outputs need.
    pub fn live(&self) -> &[bool] {
        self.live.get_or_init(|| self.needed_by(&self.outputs))
    }

    /// Which nodes the given outputs need.
    pub(crate) fn needed_by<'o>(&self, outputs: impl IntoIterator<Item = &'o Output>) -> Vec<bool> {
        let mut live = vec![false; self.nodes.len()];
        for o in outputs {
            for v in &o.values {
                live[v.0 as usize] = true;
            }
        }
        for i in (0..self.nodes.len()).rev() {
            if !live[i] {
                continue;
            }
            match self.nodes[i] {
                Node::Add(a, b)
                | Node::Sub(a, b)
                | Node::Mul(a, b)
                | Node::Div(a, b)
                | Node::Atan2(a, b) => {
                    live[a.0 as usize] = true;
                    live[b.0 as usize] = true;
                }
                Node::Neg(a) | Node::Sin(a) | Node::Cos(a) | Node::Sqrt(a) => {
                    live[a.0 as usize] = true
                }
                Node::Input(..) | Node::Const(..) => {}
            }
        }
        live
    }

    /// The program of some of this one's outputs: only the nodes they need,
    /// renumbered in the same order, so the sharing found for the whole function
    /// carries over (the separate `M`, `C`, `G` functions come out of `dynamics`).
    pub fn restrict(&self, names: &[&str]) -> Program {
        let outputs: Vec<&Output> = self
            .outputs
            .iter()
            .filter(|o| names.contains(&o.name))
            .collect();
        let live = self.needed_by(outputs.iter().copied());
        let mut new_id: Vec<Option<Id>> = vec![None; self.nodes.len()];
        let mut prog = Program::default();
        for (i, &node) in self.nodes.iter().enumerate() {
            if live[i] {
                new_id[i] = self.copy_node(node, &new_id, &mut prog);
            }
        }
        prog.outputs = outputs
            .into_iter()
            .map(|o| Output {
                name: o.name,
                shape: o.shape,
                values: o
                    .values
                    .iter()
                    .map(|v| new_id[v.0 as usize].expect("outputs are live"))
                    .collect(),
            })
            .collect();
        prog
    }

    /// Copies the nodes that do not depend on any `Input(arg, _)` into a new program,
    /// in order; returns it and the map from this program's ids (`None` for the
    /// nodes that depend on `arg`, which [`Program::copy_dependent`] copies later).
    /// A function that solves for some values and then uses them is built in one
    /// piece with the values as inputs, and assembled in these two steps around
    /// the solve.
    pub(crate) fn copy_independent(&self, arg: Arg) -> (Program, Vec<Option<Id>>) {
        let mut out = Program::with_capacity(self.nodes.len() * 2);
        let mut map: Vec<Option<Id>> = vec![None; self.nodes.len()];
        for (i, node) in self.nodes.iter().enumerate() {
            map[i] = match *node {
                Node::Input(a, _) if a == arg => None,
                n => self.copy_node(n, &map, &mut out),
            };
        }
        (out, map)
    }

    /// Copies the rest of this program's nodes into `out` after
    /// [`Program::copy_independent`], reading `values[j]` for `Input(arg, j)`.
    pub(crate) fn copy_dependent(
        &self,
        out: &mut Program,
        map: &mut [Option<Id>],
        arg: Arg,
        values: &[Id],
    ) {
        for (i, node) in self.nodes.iter().enumerate() {
            if map[i].is_some() {
                continue;
            }
            map[i] = Some(match *node {
                Node::Input(a, j) if a == arg => values[j as usize],
                n => self.copy_node(n, map, out).expect("operands come first"),
            });
        }
    }

    /// The operations the outputs need.
    pub fn count(&self) -> OpCount {
        let mut c = OpCount::default();
        for (node, &live) in self.nodes.iter().zip(self.live()) {
            if !live {
                continue;
            }
            match node {
                Node::Add(..) | Node::Sub(..) => c.add += 1,
                Node::Mul(..) => c.mul += 1,
                Node::Div(..) => c.div += 1,
                Node::Neg(..) => c.neg += 1,
                Node::Sin(..) => c.sin += 1,
                Node::Cos(..) => c.cos += 1,
                Node::Sqrt(..) => c.sqrt += 1,
                Node::Atan2(..) => c.atan2 += 1,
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
                Node::Const(c) => self.constant_value(c).to_f64(),
                Node::Add(a, b) => x(a) + x(b),
                Node::Sub(a, b) => x(a) - x(b),
                Node::Mul(a, b) => x(a) * x(b),
                Node::Div(a, b) => x(a) / x(b),
                Node::Neg(a) => -x(a),
                Node::Sin(a) => x(a).sin(),
                Node::Cos(a) => x(a).cos(),
                Node::Sqrt(a) => x(a).sqrt(),
                Node::Atan2(a, b) => x(a).atan2(x(b)),
            };
        }
        self.outputs
            .iter()
            .map(|o| o.values.iter().map(|id| v[id.0 as usize]).collect())
            .collect()
    }

    // ---- Signed arithmetic that folds signs into Sub ----

    pub(crate) fn materialize(&mut self, s: Signed) -> Id {
        if s.negative {
            self.add_node(Node::Neg(s.id))
        } else {
            s.id
        }
    }

    /// `Σ ±xᵢ`: positives added in a canonical order, negatives subtracted.
    pub(crate) fn sum(&mut self, mut parts: Vec<Signed>) -> Signed {
        parts.sort_by_key(|s| s.id);
        // The positive parts' sum, then the negative parts': filtered in place,
        // as sums are many and mostly short.
        let fold = |p: &mut Program, negative: bool| {
            parts
                .iter()
                .filter(|s| s.negative == negative)
                .map(|s| s.id)
                .reduce(|a, b| p.add_node(Node::Add(a, b)))
        };
        match (fold(self, false), fold(self, true)) {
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

    /// `Σ cᵢ·xᵢ` with rational `cᵢ`, reusing the largest combination built before
    /// whose terms are a subset (so `w₂ = w₁ + q̇₂` and `tau₁ = tau₂ + Q₁` share work).
    pub(crate) fn lincomb(&mut self, terms: Vec<(Rational, Id)>) -> Signed {
        let mut want: BTreeMap<Id, Rational> = BTreeMap::new();
        for (c, x) in terms {
            let e = want.entry(x).or_insert(Rational::ZERO);
            *e = e.checked_add(c).expect("small combination coefficients");
        }
        want.retain(|_, c| !c.is_zero());
        if want.is_empty() {
            // Everything cancelled (`C = B_qᵀ·0` when a column of `B_q` sums to zero).
            return Signed {
                id: self.constant(Rational::ZERO),
                negative: false,
            };
        }
        // The largest (and of those the latest) combination built before whose
        // terms are a subset. One term smaller is the largest possible, and the
        // usual case (`tau_i = tau_(i+1) + Q_i`): looked up, not scanned for.
        let terms: Vec<(Id, Rational)> = want.iter().map(|(&x, &c)| (x, c)).collect();
        let mut key: Vec<(Id, Rational)> = Vec::with_capacity(terms.len());
        let one_smaller = (0..terms.len())
            .take_while(|_| terms.len() <= 64)
            .filter_map(|skip| {
                key.clear();
                key.extend_from_slice(&terms[..skip]);
                key.extend_from_slice(&terms[skip + 1..]);
                self.combo_index.get(&key).copied()
            })
            .max();
        let best = one_smaller.or_else(|| {
            self.combos
                .iter()
                .enumerate()
                .filter(|(_, (have, _))| {
                    have.len() < want.len() && have.iter().all(|(x, c)| want.get(x) == Some(c))
                })
                .max_by_key(|(i, (have, _))| (have.len(), *i))
                .map(|(i, _)| i)
        });
        let mut parts = Vec::new();
        if let Some(i) = best {
            parts.push(Signed {
                id: self.combos[i].1,
                negative: false,
            });
        }
        for (&x, &c) in &want {
            if best.is_some_and(|i| self.combos[i].0.contains_key(&x)) {
                continue;
            }
            let mag = c.checked_abs().expect("small combination coefficients");
            let id = if mag == Rational::ONE {
                x
            } else {
                let k = self.constant(mag);
                self.add_node(Node::Mul(k, x))
            };
            parts.push(Signed {
                id,
                negative: c.is_negative(),
            });
        }
        let out = self.sum(parts);
        if !out.negative && want.len() > 1 {
            self.combo_index.insert(terms, self.combos.len());
            self.combos.push((want, out.id));
        }
        out
    }

    pub(crate) fn mul(&mut self, a: Signed, b: Signed) -> Signed {
        Signed {
            id: self.add_node(Node::Mul(a.id, b.id)),
            negative: a.negative != b.negative,
        }
    }
}

/// A node with its operands mapped, or `None` when an operand has no image yet
/// (a constant is an index into its own program's table: see [`Program::copy_node`]).
fn remap(node: Node, map: &[Option<Id>]) -> Option<Node> {
    let m = |id: Id| map[id.0 as usize];
    Some(match node {
        Node::Add(a, b) => Node::Add(m(a)?, m(b)?),
        Node::Sub(a, b) => Node::Sub(m(a)?, m(b)?),
        Node::Mul(a, b) => Node::Mul(m(a)?, m(b)?),
        Node::Div(a, b) => Node::Div(m(a)?, m(b)?),
        Node::Neg(a) => Node::Neg(m(a)?),
        Node::Sin(a) => Node::Sin(m(a)?),
        Node::Cos(a) => Node::Cos(m(a)?),
        Node::Sqrt(a) => Node::Sqrt(m(a)?),
        Node::Atan2(a, b) => Node::Atan2(m(a)?, m(b)?),
        n @ (Node::Input(..) | Node::Const(..)) => n,
    })
}
