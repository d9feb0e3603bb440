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

/// A small multiplicative hasher (like rustc's FxHash) for the hash-consing maps:
/// their keys are a few machine words, and SipHash's strength is not needed.
#[derive(Default, Clone, Copy)]
pub(crate) struct FxHasher(u64);

impl std::hash::Hasher for FxHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(word));
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_u32(&mut self, x: u32) {
        self.write_u64(u64::from(x));
    }
    fn write_usize(&mut self, x: usize) {
        self.write_u64(x as u64);
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

/// A `HashMap` with [`FxHasher`].
pub(crate) type FxMap<K, V> = HashMap<K, V, std::hash::BuildHasherDefault<FxHasher>>;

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
    memo: FxMap<Node, Id>,
    /// Linear combinations built so far, for [`Program::lincomb`].
    combos: Vec<(BTreeMap<Id, Rational>, Id)>,
    /// The outputs, in argument order (set once, when the program is built).
    pub outputs: Vec<Output>,
    /// Which nodes the outputs need, computed once.
    live: std::cell::OnceCell<Vec<bool>>,
}

/// A value with a pending sign, so negations fold into subtractions.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
struct Signed {
    id: Id,
    negative: bool,
}

impl Program {
    fn with_capacity(nodes: usize) -> Program {
        Program {
            nodes: Vec::with_capacity(nodes),
            memo: FxMap::with_capacity_and_hasher(nodes, Default::default()),
            ..Program::default()
        }
    }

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
    pub fn live(&self) -> &[bool] {
        self.live.get_or_init(|| self.needed_by(&self.outputs))
    }

    /// Which nodes the given outputs need.
    fn needed_by<'o>(&self, outputs: impl IntoIterator<Item = &'o Output>) -> Vec<bool> {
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
        let mut new_id = vec![Id(u32::MAX); self.nodes.len()];
        let mut prog = Program::default();
        for (i, node) in self.nodes.iter().enumerate() {
            if !live[i] {
                continue;
            }
            let m = |id: Id| new_id[id.0 as usize];
            let node = match *node {
                Node::Add(a, b) => Node::Add(m(a), m(b)),
                Node::Sub(a, b) => Node::Sub(m(a), m(b)),
                Node::Mul(a, b) => Node::Mul(m(a), m(b)),
                Node::Neg(a) => Node::Neg(m(a)),
                Node::Sin(a) => Node::Sin(m(a)),
                Node::Cos(a) => Node::Cos(m(a)),
                n @ (Node::Input(..) | Node::Const(..)) => n,
            };
            new_id[i] = prog.add_node(node);
        }
        prog.outputs = outputs
            .into_iter()
            .map(|o| Output {
                name: o.name,
                shape: o.shape,
                values: o.values.iter().map(|v| new_id[v.0 as usize]).collect(),
            })
            .collect();
        prog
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

    /// `Σ cᵢ·xᵢ` with rational `cᵢ`, reusing the largest combination built before
    /// whose terms are a subset (so `w₂ = w₁ + q̇₂` and `tau₁ = tau₂ + Q₁` share work).
    fn lincomb(&mut self, terms: Vec<(Rational, Id)>) -> Signed {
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
        let best = self
            .combos
            .iter()
            .filter(|(have, _)| {
                have.len() < want.len() && have.iter().all(|(x, c)| want.get(x) == Some(c))
            })
            .max_by_key(|(have, _)| have.len())
            .cloned();
        let mut parts = Vec::new();
        let mut rest = want.clone();
        if let Some((have, id)) = best {
            for x in have.keys() {
                rest.remove(x);
            }
            parts.push(Signed {
                id,
                negative: false,
            });
        }
        for (x, c) in rest {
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
            self.combos.push((want, out.id));
        }
        out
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
    index: FxMap<Poly, usize>,
    negations: HashMap<usize, usize>,
}

impl Coefficients {
    /// The index of a coefficient equal to `−k[i]`, added on first use: an entry
    /// whose every term is negative uses these instead of a negation at run time.
    fn negated(&mut self, i: usize) -> usize {
        if let Some(&j) = self.negations.get(&i) {
            return j;
        }
        let p = self.polys[i]
            .neg()
            .expect("negating a reduced coefficient cannot overflow");
        self.polys.push(p);
        self.negations.insert(i, self.polys.len() - 1);
        self.polys.len() - 1
    }

    /// The index of `p` (whose first term is positive), added on first use.
    fn lump(&mut self, p: &Poly) -> usize {
        if let Some(&i) = self.index.get(p) {
            return i;
        }
        self.polys.push(p.clone());
        self.index.insert(p.clone(), self.polys.len() - 1);
        self.polys.len() - 1
    }
}

/// A configuration factor: a monomial in coordinates times `1`, `sin` or `cos`.
type Config = (Monomial, Func, Angle);

/// A state variable a term is linear in: `q̈ⱼ`, `aⱼ`, `wⱼ²`, the basis
/// acceleration `ẇⱼ`, or none.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
enum State {
    One,
    Qdd(usize),
    A(usize),
    W2(usize),
    Alpha(usize),
}

/// The entries of one output: each entry is a list of `(polynomial, state)` parts to be
/// summed. The polynomials are borrowed from the dynamics (or the basis form), so
/// that their splits can be cached by address across functions.
type Entries<'p> = Vec<Vec<(&'p Poly, State)>>;

/// One output of a function: factored entries, optionally recombined as
/// `value_i = Σ c · entry_j` (the transpose of the basis map, for `tau = Bᵀ Q`).
struct OutSpec<'p> {
    name: &'static str,
    shape: (usize, usize),
    entries: Entries<'p>,
    combine: Option<Vec<Vec<(Rational, usize)>>>,
}

/// The equations in the velocity basis `w = B_q q̇ + B_r ṙ`, when `B_q` is square and
/// invertible: with `ẇ = α`, `tau = B_qᵀ Q` where `Q = M̃ α + G̃ a + H̃ w²`. For a chain
/// whose basis is the absolute angular velocities, `M̃` couples each pair of links
/// by one cosine and `H̃` by one sine, so this form needs far fewer operations.
struct BasisForm {
    /// `B_q`, `nq × nq`.
    bq: Vec<Vec<Rational>>,
    /// `B_r`, `nq × nr`.
    br: Vec<Vec<Rational>>,
    /// For each prescribed coordinate, the input index of its acceleration.
    prescribed_input: Vec<Option<usize>>,
    /// `M̃ = B_q⁻ᵀ M B_q⁻¹`.
    mass: Vec<Vec<Poly>>,
    /// `G̃ = B_q⁻ᵀ (G − M B_q⁻¹ B_r S)`.
    input: Vec<Vec<Poly>>,
    /// `H̃ = B_q⁻ᵀ H`.
    centrifugal: Vec<Vec<Poly>>,
}

impl BasisForm {
    /// `None` when the basis is not square or not invertible over `q`, a
    /// prescribed acceleration the basis needs is not an input, or an exact
    /// coefficient would overflow; the functions then use the plain form.
    fn new(d: &Dynamics) -> Option<BasisForm> {
        let m = &d.model;
        let (nq, nr) = (m.generalized.len(), m.prescribed.len());
        let (bq, br) = crate::basis::basis_matrices(m)?;
        let prescribed_input: Vec<Option<usize>> = m
            .prescribed
            .iter()
            .map(|&r| {
                m.inputs
                    .iter()
                    .position(|&a| a == m.symbols.acceleration(r))
            })
            .collect();
        for j in 0..nr {
            if (0..nq).any(|k| !br[k][j].is_zero()) && prescribed_input[j].is_none() {
                return None;
            }
        }
        // Derived in the basis already: the transformed matrices come with the
        // dynamics (and `B_q` is known to be invertible).
        if let Some([mass, input, centrifugal]) = &d.basis {
            return Some(BasisForm {
                mass: mass.clone(),
                input: input.clone(),
                centrifugal: centrifugal.clone(),
                bq,
                br,
                prescribed_input,
            });
        }
        let binv = invert(&bq)?;
        let lin = |rows: &[Vec<Poly>],
                   coef: &dyn Fn(usize, usize) -> Rational,
                   i: usize,
                   j: usize,
                   n: usize| {
            (0..n).try_fold(Poly::zero(), |acc, l| {
                let c = coef(i, l);
                if c.is_zero() {
                    Ok(acc)
                } else {
                    acc.add(&rows[l][j].scale(c)?)
                }
            })
        };
        let transpose_inv = |x: &[Vec<Poly>]| -> Option<Vec<Vec<Poly>>> {
            let cols = x.first().map_or(0, Vec::len);
            (0..nq)
                .map(|i| {
                    (0..cols)
                        .map(|j| lin(x, &|i, l| binv[l][i], i, j, nq).ok())
                        .collect()
                })
                .collect()
        };
        // X = M B_q⁻¹.
        let x: Vec<Vec<Poly>> = (0..nq)
            .map(|i| {
                (0..nq)
                    .map(|j| {
                        (0..nq).try_fold(Poly::zero(), |acc, l| {
                            if binv[l][j].is_zero() {
                                Ok(acc)
                            } else {
                                acc.add(&d.mass_matrix[i][l].scale(binv[l][j])?)
                            }
                        })
                    })
                    .collect::<Result<Vec<_>, _>>()
                    .ok()
            })
            .collect::<Option<_>>()?;
        let mut geff = d.input_matrix.clone();
        for (j, input) in prescribed_input.iter().enumerate() {
            let Some(col) = *input else { continue };
            for i in 0..nq {
                for l in 0..nq {
                    if !br[l][j].is_zero() {
                        geff[i][col] = geff[i][col].sub(&x[i][l].scale(br[l][j]).ok()?).ok()?;
                    }
                }
            }
        }
        Some(BasisForm {
            mass: transpose_inv(&x)?,
            input: transpose_inv(&geff)?,
            centrifugal: transpose_inv(&d.centrifugal)?,
            bq,
            br,
            prescribed_input,
        })
    }

    /// `M_ij = Σ_ab B_q[a][i] B_q[b][j] · M̃_ab` over the row-major entries of `M̃`.
    fn mass_combination(&self) -> Vec<Vec<(Rational, usize)>> {
        let n = self.bq.len();
        let mut rows = Vec::new();
        for i in 0..n {
            for j in 0..n {
                let mut row = Vec::new();
                for a in (0..n).filter(|&a| !self.bq[a][i].is_zero()) {
                    for b in (0..n).filter(|&b| !self.bq[b][j].is_zero()) {
                        row.push((
                            self.bq[a][i]
                                .checked_mul(self.bq[b][j])
                                .expect("small basis coefficients"),
                            a * n + b,
                        ));
                    }
                }
                rows.push(row);
            }
        }
        rows
    }

    /// `value_i = Σ_k B_q[k][i] · entry_k`: `tau = B_qᵀ Q`.
    fn transpose_combination(&self) -> Vec<Vec<(Rational, usize)>> {
        let n = self.bq.len();
        (0..n)
            .map(|i| {
                (0..n)
                    .filter(|&k| !self.bq[k][i].is_zero())
                    .map(|k| (self.bq[k][i], k))
                    .collect()
            })
            .collect()
    }
}

/// The inverse of a square rational matrix by Gauss–Jordan elimination.
pub(crate) fn invert(a: &[Vec<Rational>]) -> Option<Vec<Vec<Rational>>> {
    let n = a.len();
    let mut m: Vec<Vec<Rational>> = a
        .iter()
        .enumerate()
        .map(|(i, row)| {
            row.iter()
                .copied()
                .chain((0..n).map(|j| {
                    if i == j {
                        Rational::ONE
                    } else {
                        Rational::ZERO
                    }
                }))
                .collect()
        })
        .collect();
    for col in 0..n {
        let pivot = (col..n).find(|&r| !m[r][col].is_zero())?;
        m.swap(col, pivot);
        let inv = m[col][col].recip().ok()?;
        for x in m[col].iter_mut() {
            *x = x.checked_mul(inv).ok()?;
        }
        let pivot_row = m[col].clone();
        for (r, row) in m.iter_mut().enumerate() {
            let f = row[col];
            if r == col || f.is_zero() {
                continue;
            }
            for (x, p) in row.iter_mut().zip(&pivot_row) {
                *x = x.checked_sub(f.checked_mul(*p).ok()?).ok()?;
            }
        }
    }
    Some(m.into_iter().map(|row| row[n..].to_vec()).collect())
}

/// The terms of one coefficient and configuration in a factored sum.
struct ConfigGroup {
    config: u32,
    /// `(negative, state)` of each term.
    states: Vec<(bool, State)>,
    /// Not yet emitted as part of a projection.
    pending: bool,
}

/// One term of a factored sum: `±k[coeff] · config · state`.
struct Term {
    negative: bool,
    coeff: usize,
    /// Index into [`Builder::configs`].
    config: u32,
    state: State,
}

/// An entry polynomial split by configuration factor: for each factor, the
/// parameter polynomial with its sign made canonical (see [`Coefficients::lump`]).
type Split = Vec<(Poly, bool, u32)>;

/// Builds the programs of one model, sharing one coefficient table.
struct Builder<'a> {
    d: &'a Dynamics,
    basis: Option<&'a BasisForm>,
    /// The lumped coefficients every function uses.
    coefficients: Coefficients,
    /// Each entry polynomial's split, by address: every function splits the
    /// same entries of `d` and the basis form. Keying by address is sound
    /// because [`Builder::function`] only takes entries borrowed for `'a`, so no
    /// address is freed and reused while the builder lives.
    splits: FxMap<*const Poly, Split>,
    /// The current function's state variables, each built once.
    states: FxMap<State, Option<Id>>,
    /// Every configuration factor seen, interned: terms carry an index, so the
    /// grouping maps are keyed by small integers rather than by monomials and angles.
    configs: Vec<Config>,
    config_ids: FxMap<Config, u32>,
}

impl<'a> Builder<'a> {
    fn new(d: &'a Dynamics, basis: Option<&'a BasisForm>) -> Builder<'a> {
        Builder {
            d,
            basis,
            coefficients: Coefficients::default(),
            splits: FxMap::default(),
            states: FxMap::default(),
            configs: Vec::new(),
            config_ids: FxMap::default(),
        }
    }

    fn is_param(&self, s: SymId) -> bool {
        self.d.model.symbols.get(s).kind == SymbolKind::Parameter
    }

    /// Splits an entry (parameters and configuration only) into `±k · config` terms.
    fn split(&mut self, p: &Poly, state: State, out: &mut Vec<Term>) {
        let key: *const Poly = p;
        if !self.splits.contains_key(&key) {
            let split = self.split_poly(p);
            self.splits.insert(key, split);
        }
        for (poly, negative, config) in &self.splits[&key] {
            let coeff = self.coefficients.lump(poly);
            out.push(Term {
                negative: *negative,
                coeff,
                config: *config,
                state,
            });
        }
    }

    /// `p = Σ ±P · config` with `P` a parameter polynomial whose first term is positive.
    fn split_poly(&mut self, p: &Poly) -> Split {
        let mut by_config: BTreeMap<Config, Vec<(Key, Rational)>> = BTreeMap::new();
        for (k, c) in p.terms() {
            let params = k.mono.0.iter().filter(|(s, _)| self.is_param(*s)).copied();
            let config = k.mono.0.iter().filter(|(s, _)| !self.is_param(*s)).copied();
            let key = Key {
                mono: Monomial(params.collect()),
                func: crate::normal::Func::One,
                angle: Angle::default(),
            };
            by_config
                .entry((Monomial(config.collect()), k.func, k.angle.clone()))
                .or_default()
                .push((key, c));
        }
        by_config
            .into_iter()
            .map(|(config, terms)| {
                let poly =
                    Poly::from_terms(terms).expect("regrouping existing terms cannot overflow");
                let negative = poly.terms().next().is_some_and(|(_, c)| c.is_negative());
                let poly = if negative {
                    poly.neg()
                        .expect("negating a reduced coefficient cannot overflow")
                } else {
                    poly
                };
                (poly, negative, self.intern(config))
            })
            .collect()
    }

    fn intern(&mut self, config: Config) -> u32 {
        if let Some(&i) = self.config_ids.get(&config) {
            return i;
        }
        let i = u32::try_from(self.configs.len()).expect("fewer than 2^32 factors");
        self.configs.push(config.clone());
        self.config_ids.insert(config, i);
        i
    }

    /// Orders interned configurations as the configurations themselves.
    fn config_order(&self, a: u32, b: u32) -> std::cmp::Ordering {
        self.configs[a as usize].cmp(&self.configs[b as usize])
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

    /// Builds a function from its outputs' entries.
    fn function(&mut self, outputs: Vec<OutSpec<'a>>) -> Program {
        // Sized for a few entries' worth of nodes, so the hash-consing table
        // does not rehash several times while small.
        let mut prog = Program::with_capacity(256);
        self.states.clear();
        let mut split = Vec::new();
        for spec in outputs {
            let mut terms_of_entries = Vec::new();
            for parts in &spec.entries {
                let mut terms = Vec::new();
                for &(p, state) in parts {
                    self.split(p, state, &mut terms);
                }
                terms_of_entries.push(terms);
            }
            split.push((spec, terms_of_entries));
        }
        // Plan every needed angle before building, smallest first, so that sums
        // find their parts available and come from addition formulas.
        let mut angles: Vec<Angle> = split
            .iter()
            .flat_map(|(_, es)| es.iter().flatten())
            .map(|t| self.configs[t.config as usize].2.clone())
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
        // How many entries use each (coefficient, configuration) pair.
        let mut shared: FxMap<(usize, u32), usize> = FxMap::default();
        let mut pairs: Vec<(usize, u32)> = Vec::new();
        for (_, entries) in &split {
            for terms in entries {
                pairs.clear();
                pairs.extend(terms.iter().map(|t| (t.coeff, t.config)));
                pairs.sort_unstable();
                pairs.dedup();
                for &p in &pairs {
                    *shared.entry(p).or_default() += 1;
                }
            }
        }
        // Basis velocities and accelerations in order, so each builds on the one before.
        let mut states: Vec<State> = split
            .iter()
            .flat_map(|(_, es)| es.iter().flatten())
            .map(|t| t.state)
            .collect();
        states.sort_unstable();
        states.dedup();
        for s in states {
            self.state(&mut prog, s);
        }
        let mut built = Vec::new();
        for (spec, entries) in split {
            let plain = spec.combine.is_none();
            let values: Vec<Signed> = entries
                .into_iter()
                .map(|mut terms| {
                    if plain && !terms.is_empty() && terms.iter().all(|t| t.negative) {
                        for t in &mut terms {
                            (t.coeff, t.negative) = (self.coefficients.negated(t.coeff), false);
                        }
                    }
                    self.factor(&mut prog, &mut trig, terms, &shared)
                })
                .collect();
            let values: Vec<Id> = match &spec.combine {
                None => values.into_iter().map(|v| prog.materialize(v)).collect(),
                Some(rows) => {
                    // Smallest combinations first, so larger ones build on them (tau₁ = Q₁ + tau₂).
                    let mut order: Vec<usize> = (0..rows.len()).collect();
                    order.sort_by_key(|&i| rows[i].len());
                    let mut out = vec![Id(0); rows.len()];
                    for i in order {
                        let terms = rows[i]
                            .iter()
                            .map(|&(c, j)| {
                                (
                                    if values[j].negative {
                                        c.checked_neg().expect("small")
                                    } else {
                                        c
                                    },
                                    values[j].id,
                                )
                            })
                            .collect();
                        let s = prog.lincomb(terms);
                        out[i] = prog.materialize(s);
                    }
                    out
                }
            };
            built.push(Output {
                name: spec.name,
                shape: spec.shape,
                values,
            });
        }
        prog.outputs = built;
        prog
    }

    /// `Σ ±k · config · state`, factored as `Σ_k k · Σ_config config · Σ_state ±state`,
    /// with two refinements: a `(k, config)` pair that other entries of the
    /// function use too is computed once as `k·config` and multiplied into its
    /// states, and `cos θ·x + sin θ·y` is a projection of `(x, y)` computed by
    /// rotation from the projection onto a smaller angle (see [`Trig::projection`]).
    fn factor(
        &mut self,
        prog: &mut Program,
        trig: &mut Trig,
        terms: Vec<Term>,
        shared: &FxMap<(usize, u32), usize>,
    ) -> Signed {
        if terms.is_empty() {
            return Signed {
                id: prog.constant(Rational::ZERO),
                negative: false,
            };
        }
        // By coefficient, then by configuration in the configurations' own order;
        // the sort is stable, so each group's states keep the entry's order.
        let mut terms = terms;
        terms.sort_by(|a, b| {
            a.coeff
                .cmp(&b.coeff)
                .then_with(|| self.config_order(a.config, b.config))
        });
        let positive = |id| Signed {
            id,
            negative: false,
        };
        let mut groups = Vec::new();
        for same_coeff in terms.chunk_by(|a, b| a.coeff == b.coeff) {
            let coeff = same_coeff[0].coeff;
            let mut configs: Vec<ConfigGroup> = Vec::new();
            for same in same_coeff.chunk_by(|a, b| a.config == b.config) {
                configs.push(ConfigGroup {
                    config: same[0].config,
                    states: same.iter().map(|t| (t.negative, t.state)).collect(),
                    pending: true,
                });
            }
            let k = prog.input(Arg::Coeff, coeff);
            let mut inner = Vec::new();
            let id_of = |b: &Self, f: Func, angle: &Angle| {
                b.config_ids
                    .get(&(Monomial::one(), f, angle.clone()))
                    .copied()
            };
            // Projections: cos θ·x and sin θ·y with the same sign.
            let mut pairs: Vec<(Angle, State, State, bool, usize, usize)> = Vec::new();
            for (ci, group) in configs.iter().enumerate() {
                let states = &group.states;
                let (mono, func, angle) = &self.configs[group.config as usize];
                if *func != Func::Cos
                    || !mono.0.is_empty()
                    || states.len() != 1
                    || states[0].1 == State::One
                {
                    continue;
                }
                // A pair that other entries share is better computed once as k·cos, k·sin.
                let single = |f| {
                    id_of(self, f, angle)
                        .and_then(|id| shared.get(&(coeff, id)))
                        .is_none_or(|&n| n < 2)
                };
                if !single(Func::Cos) || !single(Func::Sin) {
                    continue;
                }
                let Some(sin_id) = id_of(self, Func::Sin, angle) else {
                    continue;
                };
                let Some(si) = configs.iter().position(|g| g.config == sin_id) else {
                    continue;
                };
                let sin = &configs[si].states;
                if sin.len() == 1
                    && sin[0].0 == states[0].0
                    && sin[0].1 != State::One
                    && sin[0].1 != states[0].1
                {
                    pairs.push((angle.clone(), states[0].1, sin[0].1, states[0].0, ci, si));
                }
            }
            for (angle, x, y, negative, ci, si) in pairs {
                configs[ci].pending = false;
                configs[si].pending = false;
                let (x, y) = (
                    self.state(prog, x).expect("a state"),
                    self.state(prog, y).expect("a state"),
                );
                inner.push(Signed {
                    id: trig.projection(self, prog, &angle, x, y),
                    negative,
                });
            }
            for ConfigGroup { config, states, .. } in configs.into_iter().filter(|g| g.pending) {
                let cfg = self.config(prog, trig, config);
                let is_shared = shared.get(&(coeff, config)).is_some_and(|&n| n > 1);
                if states[0].1 == State::One {
                    // A state-free term: there is exactly one per config.
                    let negative = states[0].0;
                    match (cfg, is_shared) {
                        (Some(c), true) => {
                            groups.push(prog.mul(positive(k), Signed { id: c, negative }))
                        }
                        (None, _) => groups.push(Signed { id: k, negative }),
                        (Some(c), false) => inner.push(Signed { id: c, negative }),
                    }
                    continue;
                }
                let lin: Vec<Signed> = states
                    .iter()
                    .map(|&(negative, s)| Signed {
                        id: self.state(prog, s).expect("a state"),
                        negative,
                    })
                    .collect();
                let lin = prog.sum(lin);
                if is_shared {
                    // (k·config) is computed once for every entry that uses it.
                    let kc = match cfg {
                        Some(c) => prog.add_node(Node::Mul(k, c)),
                        None => k,
                    };
                    groups.push(prog.mul(positive(kc), lin));
                } else {
                    inner.push(match cfg {
                        Some(c) => prog.mul(positive(c), lin),
                        None => lin,
                    });
                }
            }
            if inner.is_empty() {
                continue;
            }
            let inner = prog.sum(inner);
            let is_one = prog.nodes[inner.id.0 as usize] == Node::Const(1, 1);
            groups.push(if is_one {
                Signed {
                    id: k,
                    negative: inner.negative,
                }
            } else {
                prog.mul(positive(k), inner)
            });
        }
        prog.sum(groups)
    }

    /// The node of a configuration factor, or `None` for the factor 1.
    fn config(&self, prog: &mut Program, trig: &mut Trig, config: u32) -> Option<Id> {
        let (mono, func, angle) = &self.configs[config as usize];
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

    /// The node of a state variable (`None` for `One`), built once per function.
    fn state(&mut self, prog: &mut Program, s: State) -> Option<Id> {
        if let Some(&id) = self.states.get(&s) {
            return id;
        }
        let id = self.build_state(prog, s);
        self.states.insert(s, id);
        id
    }

    fn build_state(&mut self, prog: &mut Program, s: State) -> Option<Id> {
        match s {
            State::One => None,
            State::Qdd(j) => Some(prog.input(Arg::Qdd, j)),
            State::A(j) => Some(prog.input(Arg::A, j)),
            State::W2(j) => {
                // w_j = Σ c·velocity; every velocity basis entry is linear in velocities.
                let basis = self.d.model.velocity_basis[j].clone();
                let parts = basis
                    .terms()
                    .map(|(k, c)| {
                        let (arg, i) = self.symbol_input(k.mono.0[0].0);
                        (c, prog.input(arg, i))
                    })
                    .collect();
                let w = prog.lincomb(parts);
                // The sign of w does not matter once squared.
                Some(prog.add_node(Node::Mul(w.id, w.id)))
            }
            State::Alpha(j) => {
                // ẇ_j = Σ B_q[j][l] q̈_l + Σ B_r[j][l] r̈_l, with r̈_l an input.
                let b = self.basis.expect("basis states only in the basis form");
                let mut parts: Vec<(Rational, Id)> = b.bq[j]
                    .iter()
                    .enumerate()
                    .filter(|(_, c)| !c.is_zero())
                    .map(|(l, &c)| (c, prog.input(Arg::Qdd, l)))
                    .collect();
                for (l, &c) in b.br[j].iter().enumerate().filter(|(_, c)| !c.is_zero()) {
                    let input =
                        b.prescribed_input[l].expect("checked when the basis form was built");
                    parts.push((c, prog.input(Arg::A, input)));
                }
                let alpha = prog.lincomb(parts);
                Some(prog.materialize(alpha))
            }
        }
    }

    fn matrix(m: &[Vec<Poly>]) -> Entries<'_> {
        m.iter().flatten().map(|p| vec![(p, State::One)]).collect()
    }

    fn plain<'p>(name: &'static str, shape: (usize, usize), entries: Entries<'p>) -> OutSpec<'p> {
        OutSpec {
            name,
            shape,
            entries,
            combine: None,
        }
    }

    /// `C = H · w²`: through the basis form (`C = B_qᵀ H̃ w²`) when there is one.
    fn coriolis_spec(&self) -> OutSpec<'a> {
        let n = self.d.nq();
        let rows = |h: &'a [Vec<Poly>]| -> Entries<'a> {
            h.iter()
                .map(|row| {
                    row.iter()
                        .enumerate()
                        .map(|(j, p)| (p, State::W2(j)))
                        .collect()
                })
                .collect()
        };
        match self.basis {
            Some(b) => OutSpec {
                name: "C",
                shape: (n, 1),
                entries: rows(&b.centrifugal),
                combine: Some(b.transpose_combination()),
            },
            None => Self::plain("C", (n, 1), rows(&self.d.centrifugal)),
        }
    }

    /// Builds a function both with `M` from the basis form (`M = B_qᵀ M̃ B_q`) and
    /// with `M`'s own entries, and keeps the one with fewer operations: for a few
    /// joints the entries can share more with the rest of the function, for many
    /// the basis form wins by far (so the entries are only tried up to four joints,
    /// where building them is cheap).
    fn cheaper(&mut self, build: impl Fn(&mut Self, OutSpec<'a>) -> Program) -> Program {
        let n = self.d.nq();
        let d = self.d;
        let plain = || Self::plain("M", (n, n), Self::matrix(&d.mass_matrix));
        let Some(b) = self.basis else {
            return build(self, plain());
        };
        let basis = OutSpec {
            name: "M",
            shape: (n, n),
            entries: Self::matrix(&b.mass),
            combine: Some(b.mass_combination()),
        };
        let before = self.coefficients.clone();
        let via_basis = build(self, basis);
        if n > 4 {
            return via_basis;
        }
        // The rejected variant must not leave its coefficients in the table.
        let after_basis = std::mem::replace(&mut self.coefficients, before);
        let direct = build(self, plain());
        if direct.count().arithmetic() <= via_basis.count().arithmetic() {
            direct
        } else {
            self.coefficients = after_basis;
            via_basis
        }
    }

    /// `G` alone.
    fn gravity(&mut self) -> Program {
        let d = self.d;
        let (n, na) = (d.nq(), d.model.inputs.len());
        self.function(vec![Self::plain(
            "G",
            (n, na),
            Self::matrix(&d.input_matrix),
        )])
    }

    /// `M`, `C` and `G` together, sharing the trigonometry.
    fn dynamics(&mut self) -> Program {
        let d = self.d;
        let (n, na) = (d.nq(), d.model.inputs.len());
        self.cheaper(|b, m| {
            let c = b.coriolis_spec();
            b.function(vec![
                m,
                c,
                Self::plain("G", (n, na), Self::matrix(&d.input_matrix)),
            ])
        })
    }

    /// `tau = M q̈ + C + G a`, through the basis form when there is one.
    fn inverse_dynamics(&mut self) -> Program {
        let d = self.d;
        let n = d.nq();
        let rows = |m: &'a [Vec<Poly>],
                    g: &'a [Vec<Poly>],
                    h: &'a [Vec<Poly>],
                    acc: fn(usize) -> State|
         -> Entries<'a> {
            (0..n)
                .map(|i| {
                    let m = m[i].iter().enumerate().map(|(j, p)| (p, acc(j)));
                    let g = g[i].iter().enumerate().map(|(j, p)| (p, State::A(j)));
                    let c = h[i].iter().enumerate().map(|(j, p)| (p, State::W2(j)));
                    m.chain(g).chain(c).filter(|(p, _)| !p.is_zero()).collect()
                })
                .collect()
        };
        let spec = match self.basis {
            Some(b) => OutSpec {
                name: "tau",
                shape: (n, 1),
                entries: rows(&b.mass, &b.input, &b.centrifugal, State::Alpha),
                combine: Some(b.transpose_combination()),
            },
            None => Self::plain(
                "tau",
                (n, 1),
                rows(&d.mass_matrix, &d.input_matrix, &d.centrifugal, State::Qdd),
            ),
        };
        self.function(vec![spec])
    }

    /// `k = coeffs(params)`: every lumped coefficient from the physical parameters.
    /// Call it after building the hot functions, which define the coefficients.
    fn coeffs(&self) -> Program {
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
    memo: FxMap<(Func, Angle), Id>,
    /// Projections and rejections of `(x, y)` onto angles, for [`Trig::projection`].
    projections: FxMap<(Angle, Id, Id), (Id, Id)>,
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

    /// `P(θ) = cos θ·x + sin θ·y`. When θ = β + γ with the projection onto β
    /// already built, `P(θ) = cos γ·P(β) + sin γ·R(β)` with the rejection
    /// `R(β) = cos β·y − sin β·x`: three operations per angle instead of six for
    /// `cos θ` and `sin θ` plus three for the projection (the rotation of the field
    /// into each link's frame, as in recursive Newton–Euler).
    fn projection(&mut self, b: &Builder, prog: &mut Program, angle: &Angle, x: Id, y: Id) -> Id {
        self.rotated(b, prog, angle, x, y).0
    }

    /// `(P(θ), R(θ))` for [`Trig::projection`], memoized.
    fn rotated(
        &mut self,
        b: &Builder,
        prog: &mut Program,
        angle: &Angle,
        x: Id,
        y: Id,
    ) -> (Id, Id) {
        if let Some(&pr) = self.projections.get(&(angle.clone(), x, y)) {
            return pr;
        }
        let source = self
            .available
            .iter()
            .find(|(a, _)| a == angle)
            .map(|(_, s)| s.clone())
            .expect("planned");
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
                let (p, r) = self.rotated(b, prog, &from, x, y);
                let (c, s) = (
                    self.get(b, prog, Func::Cos, &by),
                    self.get(b, prog, Func::Sin, &by),
                );
                rotate(prog, c, s, p, r)
            }
            None => {
                let (c, s) = (
                    self.get(b, prog, Func::Cos, angle),
                    self.get(b, prog, Func::Sin, angle),
                );
                rotate(prog, c, s, x, y)
            }
        };
        self.projections.insert((angle.clone(), x, y), pr);
        pr
    }

    /// Makes an angle available: from two available angles if possible, else by a call.
    fn plan(&mut self, angle: &Angle) {
        if self.available.iter().any(|(a, _)| a == angle) {
            return;
        }
        for i in 0..self.available.len() {
            let x = &self.available[i].0;
            for sign in [1i64, -1] {
                // angle = x + sign·y  ⇒  y = sign·(angle − x)
                // On overflow no formula is used.
                let y = angle
                    .combine(x, -1)
                    .and_then(|d| Angle::default().combine(&d, sign));
                let Ok(y) = y else {
                    continue;
                };
                if !y.0.is_empty() && y.0[0].1 > 0 && self.available.iter().any(|(a, _)| *a == y) {
                    let x = x.clone();
                    self.available
                        .push((angle.clone(), Source::Sum(x, y, sign)));
                    return;
                }
            }
        }
        self.available.push((angle.clone(), Source::Call));
    }
}

/// `(c·x + s·y, c·y − s·x)`: `(x, y)` rotated by the angle whose cosine and sine are `c`, `s`.
fn rotate(prog: &mut Program, c: Id, s: Id, x: Id, y: Id) -> (Id, Id) {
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

impl Programs {
    /// The nodes of all six programs together (emitters size their output by it).
    pub fn node_count(&self) -> usize {
        [
            &self.coeffs,
            &self.mass_matrix,
            &self.coriolis,
            &self.gravity,
            &self.dynamics,
            &self.inverse_dynamics,
        ]
        .iter()
        .map(|prog| prog.nodes().len())
        .sum()
    }
}

/// Builds every program of a model.
pub fn build(d: &Dynamics) -> Programs {
    let basis = BasisForm::new(d);
    let mut b = Builder::new(d, basis.as_ref());
    // inverse_dynamics and dynamics first: they define the coefficients in the
    // order of M, G, H entries, which reads well in the header.
    let dynamics = b.dynamics();
    let inverse_dynamics = b.inverse_dynamics();
    // Built alone, M and C cost what they cost inside `dynamics` (the same counts
    // for every model in `model/` and the chains up to N = 10 when this changed),
    // so they are cut out of it rather than built again.
    // G is not: alone it projects the field by rotations, which is cheaper than
    // reusing the sines and cosines `dynamics` computes for M.
    let mass_matrix = dynamics.restrict(&["M"]);
    let coriolis = dynamics.restrict(&["C"]);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// `restrict` keeps exactly what its outputs need and computes the same values.
    #[test]
    fn restrict_keeps_only_the_needed_nodes_and_the_values() {
        let text = crate::catalog::planar_chain(3).expect("a chain");
        let g = crate::generate("chain.toml", text.as_bytes()).expect("derives");
        let full = &g.programs.dynamics;
        // Inputs from a fixed pseudo-random sequence, the same for both programs.
        let input = |a: Arg, i: usize| ((a as usize * 7 + i * 13) % 17) as f64 / 5.0 - 1.5;
        let all = full.eval(input);
        for (k, name) in ["M", "C", "G"].into_iter().enumerate() {
            let part = full.restrict(&[name]);
            assert_eq!(part.outputs.len(), 1);
            assert_eq!(part.outputs[0].name, name);
            assert!(part.live().iter().all(|&l| l), "{name} has dead nodes");
            assert!(part.nodes().len() < full.nodes().len());
            assert_eq!(part.eval(input)[0], all[k], "{name}");
        }
    }
}
