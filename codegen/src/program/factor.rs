//! Factoring a function's entries into one program: each entry's terms
//! `±k · config · state` are grouped as `Σ_k k · Σ_config config · Σ_state ±state`,
//! sharing coefficients, configuration factors, sines and cosines across every
//! output of the function, and recombined when the entries are in another form
//! (`tau = B_qᵀ Q`, `M = B_qᵀ M̃ B_q`).

use super::arena::{Arg, FxMap, Id, Node, Output, Program, Signed};
use super::builder::Builder;
use super::terms::{Along, ConfigDerivatives, State, Term};
use super::trig_plan::Trig;
use crate::algebra::normal::{Angle, Func, Monomial, OpError, Poly};
use crate::algebra::rational::Rational;
use crate::algebra::symbols::SymId;

/// The entries of one output: each entry is a list of `(polynomial, state)` parts to be
/// summed. The polynomials are borrowed from the dynamics (or a form), so that
/// their splits can be cached by address across functions (see [`super::terms::Terms`]).
pub(crate) type Entries<'p> = Vec<Vec<(&'p Poly, State)>>;

/// One output of a function: factored entries, optionally recombined as
/// `value_i = Σ c · entry_j` (the transpose of the basis map, for `tau = Bᵀ Q`).
pub(crate) struct OutSpec<'p> {
    pub(crate) name: &'static str,
    pub(crate) shape: (usize, usize),
    pub(crate) entries: Entries<'p>,
    pub(crate) combine: Option<Combine>,
    /// Every entry differentiated along one direction first (the
    /// linearisation's right-hand sides), by [`super::terms::Terms::split_along`].
    pub(crate) along: Option<Along<'p>>,
}

/// How an output's values come from its entries.
pub(crate) enum Combine {
    /// `value_i = Σ c · entry_j` over `(c, j)` of row `i`.
    Rows(Vec<Vec<(Rational, usize)>>),
    /// `value = Bᵀ X B` for the `n × n` entries `X` (row-major): `M = B_qᵀ M̃ B_q`,
    /// as `R = X B` and then `Bᵀ R`, each entry a combination one term larger
    /// than one before it for a chain (O(N²) additions, where the sums over
    /// both indices at once take O(N³)).
    Congruence(Vec<Vec<Rational>>),
}

/// The terms of one coefficient and configuration in a factored sum.
struct ConfigGroup {
    config: u32,
    /// `(negative, state)` of each term.
    states: Vec<(bool, State)>,
    /// Not yet emitted as part of a projection.
    pending: bool,
}

/// The nodes of one function's state variables, each built once.
pub(crate) type StateNodes = FxMap<State, Option<Id>>;

impl<'a> Builder<'a> {
    /// A matrix's entries as they are, each one part.
    pub(crate) fn matrix(m: &[Vec<Poly>]) -> Entries<'_> {
        m.iter().flatten().map(|p| vec![(p, State::One)]).collect()
    }

    /// The rows of `X ẍ + G a + H w²`: `mass[i][j]` times `acc(j)` (`q̈`, `α` or
    /// the solved accelerations), `input[i][c]` times `a_c`, `centrifugal[i][k]`
    /// times `w_k²`, zero entries left out (`tau`, `Q` in the basis, the
    /// linearisation's `M̄ α + h̄`).
    pub(crate) fn equation_entries<'p>(
        mass: &'p [Vec<Poly>],
        input: &'p [Vec<Poly>],
        centrifugal: &'p [Vec<Poly>],
        acc: fn(usize) -> State,
    ) -> Entries<'p> {
        (0..mass.len())
            .map(|i| {
                let m = mass[i].iter().enumerate().map(|(j, p)| (p, acc(j)));
                let g = input[i].iter().enumerate().map(|(c, p)| (p, State::A(c)));
                let h = centrifugal[i].iter().enumerate();
                let h = h.map(|(k, p)| (p, State::W2(k)));
                m.chain(g).chain(h).filter(|(p, _)| !p.is_zero()).collect()
            })
            .collect()
    }

    /// An output of entries as they are: neither recombined nor differentiated.
    pub(crate) fn plain<'p>(
        name: &'static str,
        shape: (usize, usize),
        entries: Entries<'p>,
    ) -> OutSpec<'p> {
        OutSpec {
            name,
            shape,
            entries,
            combine: None,
            along: None,
        }
    }

    /// Splits an entry into terms (see [`super::terms::Terms::split`]).
    pub(crate) fn split(&mut self, p: &'a Poly, state: State, out: &mut Vec<Term>) {
        self.terms.split(&mut self.coefficients, p, state, out);
    }

    /// The argument element a coordinate or velocity is read from.
    pub(crate) fn symbol_input(&self, s: SymId) -> (Arg, usize) {
        Arg::of_symbol(&self.tables.d.model, s)
    }

    /// Builds a function from its outputs' entries; an error only when an
    /// output is differentiated ([`OutSpec::along`]) and the derivative overflows.
    pub(crate) fn function(&mut self, outputs: Vec<OutSpec<'a>>) -> Result<Program, OpError> {
        self.function_with(outputs, true)
    }

    /// As [`Builder::function`], but an entry whose terms are all negative is
    /// built as a negation rather than from negated coefficients: for programs
    /// whose outputs are operands of further arithmetic (the forward dynamics),
    /// where the sign folds into an addition and the table `k` stays as it is.
    pub(crate) fn function_of_operands(
        &mut self,
        outputs: Vec<OutSpec<'a>>,
    ) -> Result<Program, OpError> {
        self.function_with(outputs, false)
    }

    fn function_with(
        &mut self,
        outputs: Vec<OutSpec<'a>>,
        negate_coefficients: bool,
    ) -> Result<Program, OpError> {
        // Sized for a few entries' worth of nodes, so the hash-consing table
        // does not rehash several times while small.
        let mut prog = Program::with_capacity(256);
        let mut states = StateNodes::default();
        // The derivatives of configurations hold for one form's weights, and a
        // function reads one form.
        let mut derivatives = ConfigDerivatives::default();
        let mut split = Vec::new();
        for spec in outputs {
            let mut terms_of_entries = Vec::new();
            for parts in &spec.entries {
                let mut terms = Vec::new();
                for &(p, state) in parts {
                    match spec.along {
                        None => self.split(p, state, &mut terms),
                        Some(along) => self.terms.split_along(
                            &mut self.coefficients,
                            &mut derivatives,
                            p,
                            along,
                            state,
                            &mut terms,
                        )?,
                    }
                }
                terms_of_entries.push(terms);
            }
            split.push((spec, terms_of_entries));
        }
        // Plan every needed angle before building, smallest first, so that sums
        // find their parts available and come from addition formulas.
        let mut angles = self.terms.distinct_angles(
            split
                .iter()
                .flat_map(|(_, es)| es.iter().flatten())
                .map(|t| t.config),
        );
        let size = |a: &Angle| {
            (
                a.0.len(),
                a.0.iter().map(|(_, n)| n.unsigned_abs()).sum::<u64>(),
            )
        };
        angles.sort_by(|a, b| size(a).cmp(&size(b)).then_with(|| a.cmp(b)));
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
        let mut needed: Vec<State> = split
            .iter()
            .flat_map(|(_, es)| es.iter().flatten())
            .map(|t| t.state)
            .collect();
        needed.sort_unstable();
        needed.dedup();
        for s in needed {
            self.state(&mut states, &mut prog, s);
        }
        let mut built = Vec::new();
        for (spec, entries) in split {
            let plain = negate_coefficients && spec.combine.is_none();
            let values: Vec<Signed> = entries
                .into_iter()
                .map(|mut terms| {
                    if plain && !terms.is_empty() && terms.iter().all(|t| t.negative) {
                        for t in &mut terms {
                            (t.coeff, t.negative) = (self.coefficients.negated(t.coeff), false);
                        }
                    }
                    self.factor(&mut states, &mut prog, &mut trig, terms, &shared)
                })
                .collect();
            let values: Vec<Id> = match &spec.combine {
                None => values.into_iter().map(|v| prog.materialize(v)).collect(),
                Some(Combine::Rows(rows)) => combine_rows(&mut prog, &values, rows),
                Some(Combine::Congruence(b)) => {
                    let n = b.len();
                    // R = X B, by columns of B: R[a][j] = Σ_k B[k][j] X[a][k].
                    let by_columns: Vec<Vec<(Rational, usize)>> = (0..n)
                        .flat_map(|a| {
                            (0..n).map(move |j| {
                                (0..n)
                                    .filter(|&k| !b[k][j].is_zero())
                                    .map(|k| (b[k][j], a * n + k))
                                    .collect()
                            })
                        })
                        .collect();
                    let r: Vec<Signed> = combine_rows(&mut prog, &values, &by_columns)
                        .into_iter()
                        .map(|id| Signed {
                            id,
                            negative: false,
                        })
                        .collect();
                    // Bᵀ R: M[i][j] = Σ_a B[a][i] R[a][j]; a symmetric X gives a
                    // symmetric M, whose upper triangle mirrors the lower.
                    let symmetric =
                        (0..n).all(|a| (0..a).all(|c| values[a * n + c] == values[c * n + a]));
                    let rows: Vec<Vec<(Rational, usize)>> = (0..n)
                        .flat_map(|i| {
                            (0..n).map(move |j| {
                                if symmetric && j > i {
                                    return Vec::new();
                                }
                                (0..n)
                                    .filter(|&a| !b[a][i].is_zero())
                                    .map(|a| (b[a][i], a * n + j))
                                    .collect()
                            })
                        })
                        .collect();
                    let mut m = combine_rows(&mut prog, &r, &rows);
                    if symmetric {
                        for i in 0..n {
                            for j in i + 1..n {
                                m[i * n + j] = m[j * n + i];
                            }
                        }
                    }
                    m
                }
            };
            built.push(Output {
                name: spec.name,
                shape: spec.shape,
                values,
            });
        }
        prog.outputs = built;
        Ok(prog)
    }

    /// `Σ ±k · config · state`, factored as `Σ_k k · Σ_config config · Σ_state ±state`,
    /// with two refinements: a `(k, config)` pair that other entries of the
    /// function use too is computed once as `k·config` and multiplied into its
    /// states, and `cos θ·x + sin θ·y` is a projection of `(x, y)` computed by
    /// rotation from the projection onto a smaller angle (see [`Trig::projection`]).
    fn factor(
        &self,
        state_nodes: &mut StateNodes,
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
                .then_with(|| self.terms.config_order(a.config, b.config))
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
                b.terms
                    .config_ids
                    .get(&(Monomial::one(), f, angle.clone()))
                    .copied()
            };
            // Projections: cos θ·x and sin θ·y with the same sign.
            let mut pairs: Vec<(Angle, State, State, bool, usize, usize)> = Vec::new();
            for (ci, group) in configs.iter().enumerate() {
                let states = &group.states;
                let (mono, func, angle) = &self.terms.configs[group.config as usize];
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
                    self.state(state_nodes, prog, x).expect("a state"),
                    self.state(state_nodes, prog, y).expect("a state"),
                );
                inner.push(Signed {
                    id: trig.projection(&self.tables.d.model, prog, &angle, x, y),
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
                        id: self.state(state_nodes, prog, s).expect("a state"),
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
            let is_one = prog.constant_at(inner.id) == Some(Rational::ONE);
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
    pub(crate) fn config(&self, prog: &mut Program, trig: &mut Trig, config: u32) -> Option<Id> {
        if let Some(&id) = trig.config_nodes.get(&config) {
            return id;
        }
        let id = self.build_config(prog, trig, config);
        trig.config_nodes.insert(config, id);
        id
    }

    fn build_config(&self, prog: &mut Program, trig: &mut Trig, config: u32) -> Option<Id> {
        let (mono, func, angle) = &self.terms.configs[config as usize];
        let mut factors = Vec::new();
        for &(s, e) in &mono.0 {
            let (arg, i) = self.symbol_input(s);
            let x = prog.input(arg, i);
            factors.extend(std::iter::repeat_n(x, e as usize));
        }
        if *func != Func::One {
            factors.push(trig.get(&self.tables.d.model, prog, *func, angle));
        }
        factors
            .into_iter()
            .reduce(|a, b| prog.add_node(Node::Mul(a, b)))
    }

    /// The node of a state variable (`None` for `One`), built once per function.
    pub(crate) fn state(
        &self,
        states: &mut StateNodes,
        prog: &mut Program,
        s: State,
    ) -> Option<Id> {
        if let Some(&id) = states.get(&s) {
            return id;
        }
        let id = self.build_state(prog, s);
        states.insert(s, id);
        id
    }

    /// `w_j = Σ c·velocity` (every velocity basis entry is linear in velocities).
    fn velocity(&self, prog: &mut Program, j: usize) -> Signed {
        let parts = self.tables.d.model.velocity_basis[j]
            .terms()
            .map(|(k, c)| {
                let (arg, i) = self.symbol_input(k.mono.0[0].0);
                (c, prog.input(arg, i))
            })
            .collect();
        prog.lincomb(parts)
    }

    fn build_state(&self, prog: &mut Program, s: State) -> Option<Id> {
        match s {
            State::One => None,
            State::Qdd(j) => Some(prog.input(Arg::Qdd, j)),
            State::A(j) => Some(prog.input(Arg::A, j)),
            State::W2(j) => {
                let w = self.velocity(prog, j);
                // The sign of w does not matter once squared.
                Some(prog.add_node(Node::Mul(w.id, w.id)))
            }
            State::W(j) => {
                let w = self.velocity(prog, j);
                Some(prog.materialize(w))
            }
            State::U(j) => Some(prog.input(Arg::U, j)),
            State::Solved(j) => Some(prog.input(Arg::Solved, j)),
            State::Alpha(j) => {
                // ẇ_j = Σ B_q[j][l] q̈_l + Σ B_r[j][l] r̈_l, with r̈_l an input.
                let b = self
                    .tables
                    .basis
                    .expect("basis states only in the basis form");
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
}

/// `value_i = lincomb(rows[i])` over signed entries, the smallest combinations
/// first so that larger ones build on them (`tau₁ = Q₁ + tau₂`).
fn combine_rows(prog: &mut Program, values: &[Signed], rows: &[Vec<(Rational, usize)>]) -> Vec<Id> {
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
