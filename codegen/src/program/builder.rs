//! The builder: splits each entry of `M`, `C`, `G` (or of the basis form) into
//! `±k · configuration · state` terms and factors every output of a function into
//! one program, sharing coefficients, configuration factors, sines and cosines.

use super::arena::{Arg, FxMap, Id, Node, Output, Program, Signed};
use super::coefficients::Coefficients;
use super::trig_plan::Trig;
use crate::algebra::linear::ColumnBasis;
use crate::algebra::normal::{Angle, Func, Key, Monomial, OpError, Poly};
use crate::algebra::rational::Rational;
use crate::algebra::symbols::{SymId, SymbolKind};
use crate::mechanics::Dynamics;
use crate::mechanics::forms::{BasisForm, Forms};
use crate::mechanics::kinematics::Kinematics;

/// A configuration factor: a monomial in coordinates times `1`, `sin` or `cos`.
pub(crate) type Config = (Monomial, Func, Angle);

/// A state variable a term is linear in: `q̈ⱼ`, `aⱼ`, `wⱼ²`, the basis
/// acceleration `ẇⱼ`, or none.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub(crate) enum State {
    One,
    Qdd(usize),
    A(usize),
    W2(usize),
    Alpha(usize),
    /// The actuator input `u_j`.
    U(usize),
    /// The velocity basis entry `w_j` itself (for derivatives of `H w²`).
    W(usize),
    /// The `j`-th value solved for inside the function ([`Arg::Solved`]).
    Solved(usize),
}

/// The entries of one output: each entry is a list of `(polynomial, state)` parts to be
/// summed. The polynomials are borrowed from the dynamics (or the basis form), so
/// that their splits can be cached by address across functions.
pub(crate) type Entries<'p> = Vec<Vec<(&'p Poly, State)>>;

/// One output of a function: factored entries, optionally recombined as
/// `value_i = Σ c · entry_j` (the transpose of the basis map, for `tau = Bᵀ Q`).
pub(crate) struct OutSpec<'p> {
    pub(crate) name: &'static str,
    pub(crate) shape: (usize, usize),
    pub(crate) entries: Entries<'p>,
    pub(crate) combine: Option<Combine>,
    /// Every entry differentiated along one direction first (the
    /// linearisation's right-hand sides), by [`Builder::split_along`].
    pub(crate) along: Option<Along<'p>>,
}

/// The direction `∂/∂φ_i = Σ_j w[j][i] ∂/∂q_j` of a form's coordinates `φ`.
#[derive(Clone, Copy)]
pub(crate) struct Along<'p> {
    pub(crate) direction: usize,
    /// `w = T⁻¹`, `nq × nq`.
    pub(crate) weights: &'p [Vec<Rational>],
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
pub(crate) struct ConfigGroup {
    config: u32,
    /// `(negative, state)` of each term.
    states: Vec<(bool, State)>,
    /// Not yet emitted as part of a projection.
    pending: bool,
}

/// One term of a factored sum, or of a regressor entry: `±k[coeff] · config ·
/// state` (a regressor entry is `±config · state`, what multiplies `k[coeff]`).
pub(crate) struct Term {
    pub(crate) negative: bool,
    pub(crate) coeff: usize,
    /// Index into [`Builder::configs`].
    pub(crate) config: u32,
    pub(crate) state: State,
}

/// Which form `inverse_dynamics` and `forward_dynamics` take for a chain.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum ChainForm {
    /// Whichever costs fewer operations (what every front end uses).
    Cheaper,
    /// Always the closed forms: `M q̈ + C + G a` and the factorisation of `M`.
    ClosedForm,
    /// The recursive passes (Newton–Euler, articulated body) wherever the model
    /// is a chain they apply to.
    Recursive,
}

/// An entry polynomial split by configuration factor: for each factor, the
/// parameter polynomial (an index into [`Builder::parameter_polys`]) with its
/// sign made canonical (see [`Coefficients::lump`]), and the factor.
pub(crate) type Split = Vec<(u32, bool, u32)>;

/// Builds the programs of one model, sharing one coefficient table.
pub(crate) struct Builder<'a> {
    pub(crate) d: &'a Dynamics,
    pub(crate) basis: Option<&'a BasisForm>,
    /// The forward dynamics' forms, with their derivatives.
    pub(crate) forms: &'a Forms<'a>,
    /// The points, their derivatives and the energy.
    pub(crate) kinematics: &'a Kinematics,
    /// The lumped coefficients every function uses.
    pub(crate) coefficients: Coefficients,
    /// Each entry polynomial's split, by address: every function splits the
    /// same entries of `d` and the basis form. Keying by address is sound
    /// because [`Builder::function`] only takes entries borrowed for `'a`, so no
    /// address is freed and reused while the builder lives.
    pub(crate) splits: FxMap<*const Poly, Split>,
    /// The parameter polynomials of the splits, interned: a long chain's
    /// entries have a few hundred distinct ones among a million parts.
    pub(crate) parameter_polys: Vec<Poly>,
    pub(crate) parameter_ids: FxMap<Poly, u32>,
    /// `∂config/∂φ_i` as `Σ c · config'`, by configuration and `i`, for the
    /// weights of the function being built (cleared before each function).
    pub(crate) config_diffs: FxMap<(u32, usize), Vec<(Rational, u32)>>,
    /// The current function's state variables, each built once.
    pub(crate) states: FxMap<State, Option<Id>>,
    /// Every configuration factor seen, interned: terms carry an index, so the
    /// grouping maps are keyed by small integers rather than by monomials and angles.
    pub(crate) configs: Vec<Config>,
    pub(crate) config_ids: FxMap<Config, u32>,
    /// Which forms `inverse_dynamics` and `forward_dynamics` take.
    pub(crate) chain_form: ChainForm,
    /// The regressor's rows and the base parameters, made by the first function
    /// that reads them (see `Builder::regression`).
    pub(crate) regression: Option<Regression>,
}

/// The regressor's rows, split once for the three functions that read them,
/// and the base parameters found from them.
pub(crate) struct Regression {
    /// `tau`'s terms by row, or `Q`'s with the map to `tau`.
    pub(crate) rows: Vec<Vec<Term>>,
    pub(crate) combine: Option<Combination>,
    /// Which lumped coefficients the regressor can tell apart.
    pub(crate) base: ColumnBasis,
}

/// `M` and `H` in the model's coordinates.
pub(crate) type JointMatrices<'a> = (&'a [Vec<Poly>], &'a [Vec<Poly>]);

/// What a function's builder returns: its program and, when its form was chosen
/// among others, a note saying which and what the others would take (for the
/// emitted comments). A failure is the builder's `Err`, never an empty program.
pub(crate) struct Built {
    pub(crate) program: Program,
    pub(crate) note: Option<String>,
}

impl From<Program> for Built {
    fn from(program: Program) -> Built {
        Built {
            program,
            note: None,
        }
    }
}

/// `value_i = Σ c · entry_j` over `(c, j)`: the map from the velocity basis's rows to
/// the model's coordinates (`B_qᵀ`).
pub(crate) type Combination = Vec<Vec<(Rational, usize)>>;

impl<'a> Builder<'a> {
    /// `M` and `H` in the model's coordinates, mapped back from the velocity
    /// basis on first use (which can overflow or grow too large).
    pub(crate) fn joint(&self) -> Result<JointMatrices<'a>, OpError> {
        let d: &'a Dynamics = self.d;
        Ok((d.mass_matrix()?, d.centrifugal()?))
    }

    pub(crate) fn new(
        d: &'a Dynamics,
        basis: Option<&'a BasisForm>,
        forms: &'a Forms<'a>,
        kinematics: &'a Kinematics,
    ) -> Builder<'a> {
        Builder {
            d,
            basis,
            forms,
            kinematics,
            coefficients: Coefficients::default(),
            splits: FxMap::default(),
            parameter_polys: Vec::new(),
            parameter_ids: FxMap::default(),
            config_diffs: FxMap::default(),
            states: FxMap::default(),
            configs: Vec::new(),
            config_ids: FxMap::default(),
            chain_form: ChainForm::Cheaper,
            regression: None,
        }
    }

    pub(crate) fn is_param(&self, s: SymId) -> bool {
        matches!(
            self.d.model.symbols.get(s).kind,
            SymbolKind::Parameter | SymbolKind::InverseMass
        )
    }

    /// The split of an entry, made on first use and kept (see [`Builder::splits`]).
    fn cached_split(&mut self, p: &'a Poly) -> &Split {
        let key: *const Poly = p;
        if !self.splits.contains_key(&key) {
            let split = self.split_poly(p);
            self.splits.insert(key, split);
        }
        &self.splits[&key]
    }

    /// Splits an entry (parameters and configuration only) into `±k · config` terms.
    pub(crate) fn split(&mut self, p: &'a Poly, state: State, out: &mut Vec<Term>) {
        self.cached_split(p);
        for &(poly, negative, config) in &self.splits[&(p as *const Poly)] {
            let coeff = self
                .coefficients
                .lump_numbered(poly, &self.parameter_polys[poly as usize]);
            out.push(Term {
                negative,
                coeff,
                config,
                state,
            });
        }
    }

    /// `p = Σ ±P · config` with `P` a parameter polynomial whose first term is positive.
    pub(crate) fn split_poly(&mut self, p: &Poly) -> Split {
        // Each term's configuration interned first, so that grouping sorts small
        // integers (the terms themselves are large) and only the groups are
        // ordered by their configurations.
        let mut parameter_terms: Vec<Option<(Key, Rational)>> = Vec::with_capacity(p.term_count());
        let mut order: Vec<(u32, u32)> = Vec::with_capacity(p.term_count());
        for (index, (k, c)) in p.terms().enumerate() {
            let params = k.mono.0.iter().filter(|(s, _)| self.is_param(*s)).copied();
            let config = k.mono.0.iter().filter(|(s, _)| !self.is_param(*s)).copied();
            let key = Key {
                mono: Monomial(params.collect()),
                func: crate::algebra::normal::Func::One,
                angle: Angle::default(),
            };
            let config = self.intern((Monomial(config.collect()), k.func, k.angle.clone()));
            parameter_terms.push(Some((key, c)));
            order.push((config, index as u32));
        }
        // (configuration, term index) pairs are distinct: a group keeps the
        // polynomial's order of its terms.
        order.sort_unstable();
        let mut groups: Vec<&[(u32, u32)]> = order.chunk_by(|a, b| a.0 == b.0).collect();
        groups.sort_by(|a, b| self.config_order(a[0].0, b[0].0));
        let mut split = Vec::with_capacity(groups.len());
        for group in groups {
            let terms = group.iter().map(|&(_, i)| {
                parameter_terms[i as usize]
                    .take()
                    .expect("each term is in one group")
            });
            let poly = Poly::from_terms(terms).expect("regrouping existing terms cannot overflow");
            let negative = poly.terms().next().is_some_and(|(_, c)| c.is_negative());
            let poly = if negative {
                poly.neg()
                    .expect("negating a reduced coefficient cannot overflow")
            } else {
                poly
            };
            split.push((self.parameter_poly(poly), negative, group[0].0));
        }
        split
    }

    fn parameter_poly(&mut self, p: Poly) -> u32 {
        if let Some(&i) = self.parameter_ids.get(&p) {
            return i;
        }
        let i = u32::try_from(self.parameter_polys.len()).expect("fewer than 2^32 polynomials");
        self.parameter_polys.push(p.clone());
        self.parameter_ids.insert(p, i);
        i
    }

    /// Splits `∂p/∂φ_i` into `±k · config` terms from the split of `p`, without
    /// the derivative in the normal form: the parameters are constants, so each
    /// part's configuration is differentiated and parts whose derivatives share
    /// a configuration are summed, giving the terms that [`Builder::split`]
    /// makes of the derivative (tested against it for every model); an error
    /// when an exact derivative overflows.
    pub(crate) fn split_along(
        &mut self,
        p: &'a Poly,
        along: Along<'_>,
        state: State,
        out: &mut Vec<Term>,
    ) -> Result<(), OpError> {
        let split = self.cached_split(p).clone();
        // (derived configuration, signed factor, parameter polynomial)
        let mut parts: Vec<(u32, Rational, u32)> = Vec::new();
        for (poly, negative, config) in split {
            for (c, derived) in self.config_derivative(config, along)? {
                let c = if negative { c.checked_neg()? } else { c };
                parts.push((derived, c, poly));
            }
        }
        // In the order of the configurations, as `split_poly` makes them.
        parts.sort_by(|a, b| self.config_order(a.0, b.0));
        for group in parts.chunk_by(|a, b| a.0 == b.0) {
            let (poly, negative) = match *group {
                [(_, c, poly)] if c.checked_abs()? == Rational::ONE => (poly, c.is_negative()),
                _ => {
                    let sum = Poly::sum(
                        group
                            .iter()
                            .map(|&(_, c, poly)| self.parameter_polys[poly as usize].scale(c))
                            .collect::<Result<Vec<_>, _>>()?,
                    )?;
                    let Some((_, first)) = sum.terms().next() else {
                        continue;
                    };
                    let negative = first.is_negative();
                    let sum = if negative { sum.neg()? } else { sum };
                    (self.parameter_poly(sum), negative)
                }
            };
            out.push(Term {
                negative,
                coeff: self
                    .coefficients
                    .lump_numbered(poly, &self.parameter_polys[poly as usize]),
                config: group[0].0,
                state,
            });
        }
        Ok(())
    }

    /// `∂config/∂φ_i = Σ c · config'`, for every `i` at once on first use.
    fn config_derivative(
        &mut self,
        config: u32,
        along: Along<'_>,
    ) -> Result<Vec<(Rational, u32)>, OpError> {
        if let Some(d) = self.config_diffs.get(&(config, along.direction)) {
            return Ok(d.clone());
        }
        let (mono, func, angle) = self.configs[config as usize].clone();
        let poly = Poly::from_terms([(Key { mono, func, angle }, Rational::ONE)])?;
        let diffs = poly.directional_diffs(&self.d.model.generalized, along.weights)?;
        for (i, d) in diffs.iter().enumerate() {
            let terms = d
                .terms()
                .map(|(k, c)| (c, self.intern((k.mono.clone(), k.func, k.angle.clone()))))
                .collect();
            self.config_diffs.insert((config, i), terms);
        }
        Ok(self.config_diffs[&(config, along.direction)].clone())
    }

    pub(crate) fn intern(&mut self, config: Config) -> u32 {
        if let Some(&i) = self.config_ids.get(&config) {
            return i;
        }
        let i = u32::try_from(self.configs.len()).expect("fewer than 2^32 factors");
        self.configs.push(config.clone());
        self.config_ids.insert(config, i);
        i
    }

    /// The nonzero angles of some configurations, each once, in the angles'
    /// order: the distinct configurations are found first, as terms repeat
    /// them many times over.
    pub(crate) fn distinct_angles(&self, configs: impl Iterator<Item = u32>) -> Vec<Angle> {
        let mut ids: Vec<u32> = configs.collect();
        ids.sort_unstable();
        ids.dedup();
        let mut angles: Vec<Angle> = ids
            .into_iter()
            .map(|c| &self.configs[c as usize].2)
            .filter(|a| !a.is_zero())
            .cloned()
            .collect();
        angles.sort_unstable();
        angles.dedup();
        angles
    }

    /// Orders interned configurations as the configurations themselves.
    pub(crate) fn config_order(&self, a: u32, b: u32) -> std::cmp::Ordering {
        self.configs[a as usize].cmp(&self.configs[b as usize])
    }

    pub(crate) fn symbol_input(&self, s: SymId) -> (Arg, usize) {
        Arg::of_symbol(&self.d.model, s)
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
        self.states.clear();
        // The derivatives of configurations hold for one form's weights, and a
        // function reads one form.
        self.config_diffs.clear();
        let mut split = Vec::new();
        for spec in outputs {
            let mut terms_of_entries = Vec::new();
            for parts in &spec.entries {
                let mut terms = Vec::new();
                for &(p, state) in parts {
                    match spec.along {
                        None => self.split(p, state, &mut terms),
                        Some(along) => self.split_along(p, along, state, &mut terms)?,
                    }
                }
                terms_of_entries.push(terms);
            }
            split.push((spec, terms_of_entries));
        }
        // Plan every needed angle before building, smallest first, so that sums
        // find their parts available and come from addition formulas.
        let mut angles = self.distinct_angles(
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
            let plain = negate_coefficients && spec.combine.is_none();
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
    pub(crate) fn factor(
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
                    id: trig.projection(&self.d.model, prog, &angle, x, y),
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
        let (mono, func, angle) = &self.configs[config as usize];
        let mut factors = Vec::new();
        for &(s, e) in &mono.0 {
            let (arg, i) = self.symbol_input(s);
            let x = prog.input(arg, i);
            factors.extend(std::iter::repeat_n(x, e as usize));
        }
        if *func != Func::One {
            factors.push(trig.get(&self.d.model, prog, *func, angle));
        }
        factors
            .into_iter()
            .reduce(|a, b| prog.add_node(Node::Mul(a, b)))
    }

    /// The node of a state variable (`None` for `One`), built once per function.
    pub(crate) fn state(&mut self, prog: &mut Program, s: State) -> Option<Id> {
        if let Some(&id) = self.states.get(&s) {
            return id;
        }
        let id = self.build_state(prog, s);
        self.states.insert(s, id);
        id
    }

    /// `w_j = Σ c·velocity` (every velocity basis entry is linear in velocities).
    fn velocity(&self, prog: &mut Program, j: usize) -> Signed {
        let parts = self.d.model.velocity_basis[j]
            .terms()
            .map(|(k, c)| {
                let (arg, i) = self.symbol_input(k.mono.0[0].0);
                (c, prog.input(arg, i))
            })
            .collect();
        prog.lincomb(parts)
    }

    pub(crate) fn build_state(&mut self, prog: &mut Program, s: State) -> Option<Id> {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A derivative split from the entry's split has the terms of the
    /// derivative taken in the normal form and split, for every entry of every
    /// form the linearisation builds, along every direction.
    #[test]
    fn derivatives_split_from_the_split_match_the_normal_form() {
        let fixture = |name: &str| {
            let path = format!("{}/../tests/fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
            std::fs::read_to_string(path).expect("a fixture")
        };
        let models = [
            fixture("acrobot.toml"),
            fixture("cart_pole.toml"),
            fixture("wheel_legged.toml"),
            fixture("wheeled_biped.toml"),
            fixture("wheeled_biped_bodies.toml"),
            fixture("planar_chain_3.toml"),
            crate::front::catalog::planar_chain(6).expect("a chain"),
        ];
        let mut summed = 0;
        for text in models {
            let g = crate::generate("model.toml", text.as_bytes()).expect("derives");
            let d = &g.dynamics;
            let basis = BasisForm::new(d);
            let forms = Forms::new(d, basis.as_ref()).expect("forms");
            let kinematics = Kinematics::new(d).expect("kinematics");
            let q = &d.model.generalized;
            let n = q.len();
            // Every form the build has, and the model's own coordinates (whose
            // entries have several configurations each: the basis form's have one).
            let identity: Vec<Vec<Rational>> = (0..n)
                .map(|i| (0..n).map(|j| Rational::int((i == j).into())).collect())
                .collect();
            let (mass, centrifugal) = (d.mass_matrix().unwrap(), d.centrifugal().unwrap());
            // Each set's M̄, Ḡ, H̄, B and its weights T⁻¹.
            type Set<'s> = ([&'s [Vec<Poly>]; 4], &'s [Vec<Rational>]);
            let mut sets: Vec<Set<'_>> = forms
                .candidates
                .iter()
                .map(|f| ([f.mass, f.input, f.centrifugal, &d.actuation], &f.tinv[..]))
                .collect();
            sets.push((
                [mass, &d.input_matrix, centrifugal, &d.actuation],
                &identity,
            ));
            // (set, entry, its derivative along every direction)
            let mut entries: Vec<(usize, &Poly, Vec<Poly>)> = Vec::new();
            for (f, (matrices, weights)) in sets.iter().enumerate() {
                for p in matrices.iter().copied().flatten().flatten() {
                    let diffs = p.directional_diffs(q, weights).expect("differentiates");
                    entries.push((f, p, diffs));
                }
            }
            let mut b = Builder::new(d, basis.as_ref(), &forms, &kinematics);
            let mut nonzero = 0;
            let mut form = usize::MAX;
            for (f, p, diffs) in &entries {
                if *f != form {
                    // The derivatives of configurations hold for one form's weights.
                    b.config_diffs.clear();
                    form = *f;
                }
                for (i, derivative) in diffs.iter().enumerate() {
                    let (mut direct, mut from_split) = (Vec::new(), Vec::new());
                    b.split(derivative, State::One, &mut direct);
                    let along = Along {
                        direction: i,
                        weights: sets[*f].1,
                    };
                    b.split_along(p, along, State::One, &mut from_split)
                        .expect("differentiates");
                    let key = |t: &Term| (t.negative, t.coeff, t.config);
                    assert_eq!(
                        direct.iter().map(key).collect::<Vec<_>>(),
                        from_split.iter().map(key).collect::<Vec<_>>(),
                        "{}: ∂/∂φ_{i} of an entry",
                        d.model.name
                    );
                    nonzero += direct.len();
                    summed += usize::from(direct.len() > 1);
                }
            }
            assert!(nonzero > 0, "{}: every derivative vanished", d.model.name);
        }
        assert!(summed > 0, "no derivative of several parts");
    }

    /// Parts whose derivatives meet in one configuration are summed, with the
    /// sum's sign made canonical, and factors other than ±1 are kept:
    /// `∂/∂q₁ (a q₁ sin q₁ + 3 b cos q₁ + b cos 2q₁)` is
    /// `(a − 3 b) sin q₁ + a q₁ cos q₁ − 2 b sin 2q₁`.
    #[test]
    fn derivatives_meeting_in_one_configuration_are_summed() {
        let text = std::fs::read_to_string(format!(
            "{}/../tests/fixtures/acrobot.toml",
            env!("CARGO_MANIFEST_DIR")
        ))
        .expect("a fixture");
        let g = crate::generate("acrobot.toml", text.as_bytes()).expect("derives");
        let d = &g.dynamics;
        let (q1, n) = (d.model.generalized[0], d.model.generalized.len());
        let (a, b) = (d.model.parameters[0].symbol, d.model.parameters[1].symbol);
        let sym = Poly::symbol;
        let twice = Angle(vec![(q1, 2)].into());
        let terms = [
            sym(a)
                .mul(&sym(q1))
                .unwrap()
                .mul(&Poly::trig(Func::Sin, Angle::of(q1))),
            sym(b)
                .scale(Rational::int(3))
                .unwrap()
                .mul(&Poly::trig(Func::Cos, Angle::of(q1))),
            sym(b).mul(&Poly::trig(Func::Cos, twice.clone())),
        ];
        let p = Poly::sum(terms.into_iter().map(Result::unwrap)).unwrap();
        let identity: Vec<Vec<Rational>> = (0..n)
            .map(|i| (0..n).map(|j| Rational::int((i == j).into())).collect())
            .collect();
        let derivative = p.diff(q1).unwrap();
        // The derivative by hand.
        let by_hand = [
            sym(a)
                .sub(&sym(b).scale(Rational::int(3)).unwrap())
                .unwrap()
                .mul(&Poly::trig(Func::Sin, Angle::of(q1))),
            sym(a)
                .mul(&sym(q1))
                .unwrap()
                .mul(&Poly::trig(Func::Cos, Angle::of(q1))),
            sym(b)
                .scale(Rational::int(-2))
                .unwrap()
                .mul(&Poly::trig(Func::Sin, twice)),
        ];
        assert_eq!(
            derivative,
            Poly::sum(by_hand.into_iter().map(Result::unwrap)).unwrap()
        );
        let forms = Forms {
            candidates: Vec::new(),
        };
        let kinematics = Kinematics::new(d).expect("kinematics");
        let mut b = Builder::new(d, None, &forms, &kinematics);
        let (mut direct, mut from_split) = (Vec::new(), Vec::new());
        b.split(&derivative, State::One, &mut direct);
        let along = Along {
            direction: 0,
            weights: &identity,
        };
        b.split_along(&p, along, State::One, &mut from_split)
            .expect("differentiates");
        let key = |t: &Term| (t.negative, t.coeff, t.config);
        assert_eq!(direct.len(), 3);
        assert_eq!(
            direct.iter().map(key).collect::<Vec<_>>(),
            from_split.iter().map(key).collect::<Vec<_>>()
        );
    }
}
