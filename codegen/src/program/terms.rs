//! Entries split into terms: each entry of `M`, `C`, `G` (or of another form) is
//! `Σ ±P · config · state` with `P` a parameter polynomial, lumped into a
//! coefficient `k`, and `config` a monomial in coordinates times `1`, `sin` or
//! `cos`. The splits, the parameter polynomials and the configurations are kept
//! for the whole model ([`Terms`]): every function splits the same entries.

use super::arena::FxMap;
use super::coefficients::Coefficients;
use crate::algebra::normal::{Angle, Func, Key, Monomial, OpError, Poly};
use crate::algebra::rational::Rational;
use crate::algebra::symbols::{SymId, SymbolKind};
use crate::front::model::Model;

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
    /// The `j`-th value solved for inside the function ([`super::arena::Arg::Solved`]).
    Solved(usize),
}

/// One term of a factored sum, or of a regressor entry: `±k[coeff] · config ·
/// state` (a regressor entry is `±config · state`, what multiplies `k[coeff]`).
pub(crate) struct Term {
    pub(crate) negative: bool,
    pub(crate) coeff: usize,
    /// Index into [`Terms::configs`].
    pub(crate) config: u32,
    pub(crate) state: State,
}

/// An entry polynomial split by configuration factor: for each factor, the
/// parameter polynomial (an index into [`Terms::parameter_polys`]) with its
/// sign made canonical (see [`Coefficients::lump`]), and the factor.
type Split = Vec<(u32, bool, u32)>;

/// The direction `∂/∂φ_i = Σ_j w[j][i] ∂/∂q_j` of a form's coordinates `φ`.
#[derive(Clone, Copy)]
pub(crate) struct Along<'p> {
    pub(crate) direction: usize,
    /// `w = T⁻¹`, `nq × nq`.
    pub(crate) weights: &'p [Vec<Rational>],
}

/// `∂config/∂φ_i` as `Σ c · config'`, by configuration and `i`, for one form's
/// weights: made afresh for each function, which reads one form.
pub(crate) type ConfigDerivatives = FxMap<(u32, usize), Vec<(Rational, u32)>>;

/// The model's entries split into terms, and what the terms are made of,
/// interned: filled as the functions need them and shared by all.
pub(crate) struct Terms<'a> {
    model: &'a Model,
    /// Each entry polynomial's split, by address: every function splits the
    /// same entries of the dynamics and its forms. Keying by address is sound
    /// because only entries borrowed for `'a` are split, so no address is freed
    /// and reused while the table lives.
    splits: FxMap<*const Poly, Split>,
    /// The parameter polynomials of the splits, interned: a long chain's
    /// entries have a few hundred distinct ones among a million parts.
    parameter_polys: Vec<Poly>,
    parameter_ids: FxMap<Poly, u32>,
    /// Every configuration factor seen, interned: terms carry an index, so the
    /// grouping maps are keyed by small integers rather than by monomials and angles.
    pub(crate) configs: Vec<Config>,
    pub(crate) config_ids: FxMap<Config, u32>,
}

/// Whether a symbol is a parameter (the inverse total mass included): what a
/// term's coefficient is made of.
pub(crate) fn is_parameter(m: &Model, s: SymId) -> bool {
    matches!(
        m.symbols.get(s).kind,
        SymbolKind::Parameter | SymbolKind::InverseMass
    )
}

impl<'a> Terms<'a> {
    pub(crate) fn new(model: &'a Model) -> Terms<'a> {
        Terms {
            model,
            splits: FxMap::default(),
            parameter_polys: Vec::new(),
            parameter_ids: FxMap::default(),
            configs: Vec::new(),
            config_ids: FxMap::default(),
        }
    }

    /// The split of an entry, made on first use and kept (see [`Terms::splits`]).
    fn cached_split(&mut self, p: &'a Poly) -> &Split {
        let key: *const Poly = p;
        if !self.splits.contains_key(&key) {
            let split = self.split_poly(p);
            self.splits.insert(key, split);
        }
        &self.splits[&key]
    }

    /// Splits an entry (parameters and configuration only) into `±k · config`
    /// terms, numbering their coefficients in `coefficients`.
    pub(crate) fn split(
        &mut self,
        coefficients: &mut Coefficients,
        p: &'a Poly,
        state: State,
        out: &mut Vec<Term>,
    ) {
        self.cached_split(p);
        for &(poly, negative, config) in &self.splits[&(p as *const Poly)] {
            let coeff = coefficients.lump_numbered(poly, &self.parameter_polys[poly as usize]);
            out.push(Term {
                negative,
                coeff,
                config,
                state,
            });
        }
    }

    /// `p = Σ ±P · config` with `P` a parameter polynomial whose first term is positive.
    fn split_poly(&mut self, p: &Poly) -> Split {
        // Each term's configuration interned first, so that grouping sorts small
        // integers (the terms themselves are large) and only the groups are
        // ordered by their configurations.
        let mut parameter_terms: Vec<Option<(Key, Rational)>> = Vec::with_capacity(p.term_count());
        let mut order: Vec<(u32, u32)> = Vec::with_capacity(p.term_count());
        let m = self.model;
        for (index, (k, c)) in p.terms().enumerate() {
            let params = k
                .mono
                .0
                .iter()
                .filter(|(s, _)| is_parameter(m, *s))
                .copied();
            let config = k
                .mono
                .0
                .iter()
                .filter(|(s, _)| !is_parameter(m, *s))
                .copied();
            let key = Key {
                mono: Monomial(params.collect()),
                func: Func::One,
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
    /// a configuration are summed, giving the terms that [`Terms::split`]
    /// makes of the derivative (tested against it for every model); an error
    /// when an exact derivative overflows. `derivatives` holds for `along`'s weights.
    pub(crate) fn split_along(
        &mut self,
        coefficients: &mut Coefficients,
        derivatives: &mut ConfigDerivatives,
        p: &'a Poly,
        along: Along<'_>,
        state: State,
        out: &mut Vec<Term>,
    ) -> Result<(), OpError> {
        let split = self.cached_split(p).clone();
        // (derived configuration, signed factor, parameter polynomial)
        let mut parts: Vec<(u32, Rational, u32)> = Vec::new();
        for (poly, negative, config) in split {
            for (c, derived) in self.config_derivative(derivatives, config, along)? {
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
                coeff: coefficients.lump_numbered(poly, &self.parameter_polys[poly as usize]),
                config: group[0].0,
                state,
            });
        }
        Ok(())
    }

    /// `∂config/∂φ_i = Σ c · config'`, for every `i` at once on first use.
    fn config_derivative(
        &mut self,
        derivatives: &mut ConfigDerivatives,
        config: u32,
        along: Along<'_>,
    ) -> Result<Vec<(Rational, u32)>, OpError> {
        if let Some(d) = derivatives.get(&(config, along.direction)) {
            return Ok(d.clone());
        }
        let poly = self.config_poly(config);
        let diffs = poly.directional_diffs(&self.model.generalized, along.weights)?;
        for (i, d) in diffs.iter().enumerate() {
            let terms = d
                .terms()
                .map(|(k, c)| (c, self.intern((k.mono.clone(), k.func, k.angle.clone()))))
                .collect();
            derivatives.insert((config, i), terms);
        }
        Ok(derivatives[&(config, along.direction)].clone())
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

    /// The configuration of a term as a polynomial of the coordinates and velocities.
    pub(crate) fn config_poly(&self, config: u32) -> Poly {
        let (mono, func, angle) = &self.configs[config as usize];
        Poly::from_terms([(
            Key {
                mono: mono.clone(),
                func: *func,
                angle: angle.clone(),
            },
            Rational::ONE,
        )])
        .expect("a single term is reduced")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanics::forms::{BasisForm, Forms};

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
            let mut terms = Terms::new(&d.model);
            let mut coefficients = Coefficients::default();
            let mut derivatives = ConfigDerivatives::default();
            let mut nonzero = 0;
            let mut form = usize::MAX;
            for (f, p, diffs) in &entries {
                if *f != form {
                    // The derivatives of configurations hold for one form's weights.
                    derivatives.clear();
                    form = *f;
                }
                for (i, derivative) in diffs.iter().enumerate() {
                    let (mut direct, mut from_split) = (Vec::new(), Vec::new());
                    terms.split(&mut coefficients, derivative, State::One, &mut direct);
                    let along = Along {
                        direction: i,
                        weights: sets[*f].1,
                    };
                    terms
                        .split_along(
                            &mut coefficients,
                            &mut derivatives,
                            p,
                            along,
                            State::One,
                            &mut from_split,
                        )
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
        let mut terms = Terms::new(&d.model);
        let mut coefficients = Coefficients::default();
        let (mut direct, mut from_split) = (Vec::new(), Vec::new());
        terms.split(&mut coefficients, &derivative, State::One, &mut direct);
        let along = Along {
            direction: 0,
            weights: &identity,
        };
        let mut derivatives = ConfigDerivatives::default();
        terms
            .split_along(
                &mut coefficients,
                &mut derivatives,
                &p,
                along,
                State::One,
                &mut from_split,
            )
            .expect("differentiates");
        let key = |t: &Term| (t.negative, t.coeff, t.config);
        assert_eq!(direct.len(), 3);
        assert_eq!(
            direct.iter().map(key).collect::<Vec<_>>(),
            from_split.iter().map(key).collect::<Vec<_>>()
        );
    }
}
