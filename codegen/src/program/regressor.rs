//! The regressor: `tau = Y(q, q̇, q̈, r, ṙ, a) k`, exactly, with the lumped
//! coefficients `k` as the regression parameters; `Y_b`, the columns data can tell
//! apart, and `β`, the base parameters they multiply (found by
//! [`crate::algebra::linear::column_basis`]).

use super::arena::{Arg, Node, Output, Program, Signed};
use super::builder::{Builder, Built, Combination, Regression};
use super::factor::{Entries, StateNodes};
use super::terms::{State, Term};
use super::trig_plan::Trig;
use crate::algebra::linear::{Column, ColumnBasis, column_basis};
use crate::algebra::normal::{OpError, Poly};
use crate::algebra::rational::Rational;
use crate::algebra::symbols::SymbolKind;
use std::collections::BTreeMap;

impl<'a> Builder<'a> {
    /// `tau`'s entries in the model's coordinates: `M q̈ + G a + H w²`.
    fn tau_entries(&self) -> Result<Entries<'a>, OpError> {
        let d = self.tables.d;
        let (mass, centrifugal) = self.joint()?;
        Ok(Self::equation_entries(
            mass,
            &d.input_matrix,
            centrifugal,
            State::Qdd,
        ))
    }

    /// `Q`'s entries in the velocity basis, `M̃ α + G̃ a + H̃ w²`, with the map
    /// `tau = B_qᵀ Q`, when the regressor is better built from them: for more than
    /// four joints (where every function reads the basis form, as
    /// [`Builder::with_cheaper_mass_matrix`] decides, so its coefficients are
    /// tau's already) and no prescribed rates in the basis (so `α` is `B_q q̈`
    /// and independent of `a`).
    /// A chain's `Q` has O(N²) terms where `tau`'s entries have O(N⁴), and since
    /// `B_qᵀ` is invertible, `Y k = 0` exactly when `Ỹ k = 0`: the base
    /// parameters of `Ỹ` are those of `Y`.
    fn basis_entries(&self) -> Option<(Entries<'a>, Combination)> {
        let b = self.tables.basis?;
        if self.tables.d.nq() <= 4 || b.br.iter().flatten().any(|c| !c.is_zero()) {
            return None;
        }
        let entries = Self::equation_entries(&b.mass, &b.input, &b.centrifugal, State::Alpha);
        Some((entries, b.transpose_combination()))
    }

    /// The regressor's rows (`tau`'s, or `Q`'s with the map to `tau`) and the
    /// base parameters: every lumped coefficient is numbered by then (the rows'
    /// own included), as `regressor` is built after every function but the two
    /// that read the same rows.
    fn make_regression(&mut self) -> Result<Regression, OpError> {
        let (entries, combine) = match self.basis_entries() {
            Some((entries, combine)) => (entries, Some(combine)),
            None => (self.tau_entries()?, None),
        };
        let rows = self.regressor_terms(&entries);
        let nk = self.coefficients.polys.len();
        // On overflow (none seen), every column is kept: a regressor that can
        // still be solved by least squares with a rank check.
        let base = self.base_of(&rows, nk).unwrap_or_else(|| ColumnBasis {
            columns: (0..nk).collect(),
            combination: (0..nk).map(|j| vec![(j, Rational::ONE)]).collect(),
        });
        Ok(Regression {
            rows,
            combine,
            base,
        })
    }

    /// Runs `read` on the regression, made on first use and kept for the
    /// functions after it.
    fn with_regression<T>(
        &mut self,
        read: impl FnOnce(&Self, &Regression) -> T,
    ) -> Result<T, OpError> {
        if self.regression.is_none() {
            self.regression = Some(self.make_regression()?);
        }
        let regression = self.regression.as_ref().expect("made above");
        Ok(read(self, regression))
    }

    /// A state variable as a polynomial.
    fn state_poly(&self, s: State) -> Poly {
        let m = &self.tables.d.model;
        match s {
            State::One => Poly::constant(Rational::ONE),
            State::Qdd(i) => Poly::symbol(m.symbols.acceleration(m.generalized[i])),
            State::A(c) => Poly::symbol(m.inputs[c]),
            State::W2(k) => m.velocity_basis[k]
                .mul(&m.velocity_basis[k])
                .expect("a velocity combination squares"),
            State::Alpha(l) => {
                // `α_l = Σ B_q[l][j] q̈_j` (no prescribed rates: see `basis_entries`).
                let b = self
                    .tables
                    .basis
                    .expect("basis states only in the basis form");
                Poly::sum(b.bq[l].iter().enumerate().map(|(j, &c)| {
                    Poly::symbol(m.symbols.acceleration(m.generalized[j]))
                        .scale(c)
                        .expect("small basis coefficients")
                }))
                .expect("a sum of accelerations")
            }
            other => unreachable!("tau has no {other:?} terms"),
        }
    }

    /// The base parameters of the regressor terms. When every configuration
    /// factor is free of velocities and accelerations and the squares `w_j²` are
    /// independent quadratic forms, the functions `config · state` of distinct
    /// `(config, state)` pairs are independent (products of independent functions
    /// of the coordinates and of the rates), so a column is a sparse vector over
    /// `(row, config, state)` and nothing is expanded; otherwise every product is
    /// expanded in the normal form. `None` when the exact reduction overflows.
    fn base_of(&self, rows: &[Vec<Term>], nk: usize) -> Option<ColumnBasis> {
        if self.factored_keys_are_independent(rows) {
            let mut columns: Vec<Column<(usize, u32, State)>> = vec![Column::new(); nk];
            for (i, row) in rows.iter().enumerate() {
                for t in row {
                    let sign = if t.negative {
                        Rational::ONE.checked_neg().ok()?
                    } else {
                        Rational::ONE
                    };
                    let key = (i, t.config, t.state);
                    let e = columns[t.coeff].entry(key).or_insert(Rational::ZERO);
                    *e = e.checked_add(sign).ok()?;
                    if e.is_zero() {
                        columns[t.coeff].remove(&key);
                    }
                }
            }
            column_basis(&columns)
        } else {
            column_basis(&self.columns(rows, nk)?)
        }
    }

    /// See [`Builder::base_of`]: configurations without rates, and `w²` independent.
    fn factored_keys_are_independent(&self, rows: &[Vec<Term>]) -> bool {
        let s = &self.tables.d.model.symbols;
        let rate_free = rows.iter().flatten().all(|t| {
            self.terms.configs[t.config as usize]
                .0
                .0
                .iter()
                .all(|&(x, _)| {
                    !matches!(
                        s.get(x).kind,
                        SymbolKind::Velocity(_) | SymbolKind::Acceleration(_)
                    )
                })
        });
        let squares: Option<Vec<Column>> = self
            .tables
            .d
            .model
            .velocity_basis
            .iter()
            .map(|w| {
                let w2 = w.mul(w).ok()?;
                Some(w2.terms().map(|(k, c)| ((0, k.clone()), c)).collect())
            })
            .collect();
        rate_free
            && squares
                .and_then(|sq| column_basis(&sq).map(|b| b.columns.len() == sq.len()))
                .unwrap_or(false)
    }

    /// The columns of `Y` as sparse vectors, from the regressor terms.
    fn columns(&self, rows: &[Vec<Term>], nk: usize) -> Option<Vec<Column>> {
        let mut columns = vec![Column::new(); nk];
        for (i, row) in rows.iter().enumerate() {
            for t in row {
                let term = self
                    .terms
                    .config_poly(t.config)
                    .mul(&self.state_poly(t.state))
                    .ok()?;
                let sign = if t.negative {
                    Rational::ONE.checked_neg().ok()?
                } else {
                    Rational::ONE
                };
                for (key, c) in term.terms() {
                    let e = columns[t.coeff]
                        .entry((i, key.clone()))
                        .or_insert(Rational::ZERO);
                    *e = e.checked_add(sign.checked_mul(c).ok()?).ok()?;
                    if e.is_zero() {
                        columns[t.coeff].remove(&(i, key.clone()));
                    }
                }
            }
        }
        Some(columns)
    }

    /// `Y`, `NQ × NK`.
    pub(crate) fn regressor(&mut self) -> Result<Built, OpError> {
        self.with_regression(|b, r| {
            let all: Vec<usize> = (0..b.coefficients.polys.len()).collect();
            b.regressor_program("Y", &r.rows, r.combine.as_deref(), &all)
                .into()
        })
    }

    /// `Y_b`, `NQ × NB`: the base columns.
    pub(crate) fn base_regressor(&mut self) -> Result<Built, OpError> {
        self.with_regression(|b, r| {
            b.regressor_program("Yb", &r.rows, r.combine.as_deref(), &r.base.columns)
                .into()
        })
    }

    /// `β = base_parameters(k)`, `NB`.
    pub(crate) fn base_parameters(&mut self) -> Result<Built, OpError> {
        self.with_regression(|_, r| {
            let mut prog = Program::default();
            let values = r
                .base
                .combination
                .iter()
                .map(|terms| {
                    let terms = terms
                        .iter()
                        .map(|&(j, c)| (c, prog.input(Arg::Coeff, j)))
                        .collect();
                    let s = prog.lincomb(terms);
                    prog.materialize(s)
                })
                .collect::<Vec<_>>();
            prog.outputs = vec![Output {
                name: "beta",
                shape: (values.len(), 1),
                values,
            }];
            prog.into()
        })
    }

    /// The terms of each entry as `Σ_j k_j Σ ±config · state`, every lumped
    /// coefficient numbered (new ones added to the table).
    fn regressor_terms(&mut self, entries: &Entries<'a>) -> Vec<Vec<Term>> {
        entries
            .iter()
            .map(|parts| {
                let mut terms = Vec::new();
                for &(p, state) in parts {
                    self.split(p, state, &mut terms);
                }
                terms
            })
            .collect()
    }

    /// A program with one output `name` of `rows × columns.len()`: entry `(i, c)` is
    /// `Σ ±config · state` over the terms of row `i` whose coefficient is `columns[c]`
    /// (the regressor: what multiplies each `k`); with `combine`, those are the
    /// rows of `Q` and entry `(i, c)` is `Σ_(w, l) w · Ỹ[l][c]` instead.
    fn regressor_program(
        &self,
        name: &'static str,
        rows: &[Vec<Term>],
        combine: Option<&[Vec<(Rational, usize)>]>,
        columns: &[usize],
    ) -> Program {
        let mut prog = Program::with_capacity(256);
        let mut state_nodes = StateNodes::default();
        let mut angles = self
            .terms
            .distinct_angles(rows.iter().flatten().map(|t| t.config));
        angles.sort_by(|a, b| a.0.len().cmp(&b.0.len()).then_with(|| a.cmp(b)));
        let mut trig = Trig::default();
        for a in &angles {
            trig.plan(a);
        }
        let mut states: Vec<State> = rows.iter().flatten().map(|t| t.state).collect();
        states.sort_unstable();
        states.dedup();
        for s in states {
            self.state(&mut state_nodes, &mut prog, s);
        }
        let mut values: Vec<Option<Signed>> = Vec::with_capacity(rows.len() * columns.len());
        for row in rows {
            // The row's terms by coefficient, so each entry reads only its own.
            let mut by_coeff: BTreeMap<usize, Vec<&Term>> = BTreeMap::new();
            for t in row {
                by_coeff.entry(t.coeff).or_default().push(t);
            }
            for &column in columns {
                let mut parts = Vec::new();
                for t in by_coeff.get(&column).into_iter().flatten() {
                    let config = self.config(&mut prog, &mut trig, t.config);
                    let state = self.state(&mut state_nodes, &mut prog, t.state);
                    let id = match (config, state) {
                        (Some(c), Some(s)) => prog.add_node(Node::Mul(c, s)),
                        (Some(x), None) | (None, Some(x)) => x,
                        (None, None) => prog.constant(Rational::ONE),
                    };
                    parts.push(Signed {
                        id,
                        negative: t.negative,
                    });
                }
                let value = (!parts.is_empty()).then(|| prog.sum(parts));
                // Without a map the entries are the outputs, finished in order.
                values.push(match (combine, value) {
                    (None, Some(s)) => Some(Signed {
                        id: prog.materialize(s),
                        negative: false,
                    }),
                    (None, None) => Some(Signed {
                        id: prog.constant(Rational::ZERO),
                        negative: false,
                    }),
                    (Some(_), v) => v,
                });
            }
        }
        if let Some(combine) = combine {
            values = combined(&mut prog, &values, combine, columns.len());
        }
        let out_rows = combine.map_or(rows.len(), <[_]>::len);
        let values = values
            .into_iter()
            .map(|v| match v {
                Some(s) => prog.materialize(s),
                None => prog.constant(Rational::ZERO),
            })
            .collect::<Vec<_>>();
        prog.outputs = vec![Output {
            name,
            shape: (out_rows, columns.len()),
            values,
        }];
        prog
    }
}

/// `value_(i, c) = Σ_(w, l) w · entry_(l, c)` over `combine[i]`, each sum folded
/// from the highest `l` down: for a chain (`tau_i = Σ_(l ≥ i) Q_l`) row `i`'s sum is
/// then row `i + 1`'s plus one term, which the arena shares, so `Y` costs one
/// addition per nonzero entry of `Ỹ` rather than one per term of the sum.
fn combined(
    prog: &mut Program,
    entries: &[Option<Signed>],
    combine: &[Vec<(Rational, usize)>],
    columns: usize,
) -> Vec<Option<Signed>> {
    let mut out = Vec::with_capacity(combine.len() * columns);
    for terms in combine {
        let mut terms = terms.clone();
        terms.sort_by_key(|&(_, l)| std::cmp::Reverse(l));
        for c in 0..columns {
            let mut acc: Option<Signed> = None;
            for &(w, l) in &terms {
                let Some(x) = entries[l * columns + c] else {
                    continue;
                };
                let mag = w.checked_abs().expect("small basis coefficients");
                let x = Signed {
                    id: if mag == Rational::ONE {
                        x.id
                    } else {
                        let k = prog.constant(mag);
                        prog.add_node(Node::Mul(k, x.id))
                    },
                    negative: x.negative != w.is_negative(),
                };
                acc = Some(match acc {
                    None => x,
                    Some(a) if a.negative == x.negative => Signed {
                        id: prog.add_node(Node::Add(a.id, x.id)),
                        negative: a.negative,
                    },
                    Some(a) if x.negative => Signed {
                        id: prog.add_node(Node::Sub(a.id, x.id)),
                        negative: false,
                    },
                    Some(a) => Signed {
                        id: prog.add_node(Node::Sub(x.id, a.id)),
                        negative: false,
                    },
                });
            }
            out.push(acc);
        }
    }
    out
}
