//! The programs of `regressor`, `base_regressor` and `base_parameters`, with the
//! base parameters found by [`super::regressor::reduce`].

use super::arena::{Arg, Program};
use super::builder::{Builder, Built, Combination, Entries, RegressorTerm, State};
use super::regressor::{Base, Column, reduce};
use crate::algebra::normal::{OpError, Poly};
use crate::algebra::rational::Rational;
use crate::algebra::symbols::SymbolKind;

impl<'a> Builder<'a> {
    /// `tau`'s entries in the model's coordinates: `M q̈ + G a + H w²`.
    fn tau_entries(&self) -> Result<Entries<'a>, OpError> {
        let d = self.d;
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
    /// [`Builder::cheaper`] decides, so its coefficients are tau's already) and no
    /// prescribed rates in the basis (so `α` is `B_q q̈` and independent of `a`).
    /// A chain's `Q` has O(N²) terms where `tau`'s entries have O(N⁴), and since
    /// `B_qᵀ` is invertible, `Y k = 0` exactly when `Ỹ k = 0`: the base
    /// parameters of `Ỹ` are those of `Y`.
    fn basis_entries(&self) -> Option<(Entries<'a>, Combination)> {
        let b = self.basis?;
        if self.d.nq() <= 4 || b.br.iter().flatten().any(|c| !c.is_zero()) {
            return None;
        }
        let entries = Self::equation_entries(&b.mass, &b.input, &b.centrifugal, State::Alpha);
        Some((entries, b.transpose_combination()))
    }

    /// The regressor's rows (`tau`'s, or `Q`'s with the map to `tau`), split once
    /// for the two functions that read them (each puts them back when done).
    fn regressor_rows(
        &mut self,
    ) -> Result<(Vec<Vec<RegressorTerm>>, Option<Combination>), OpError> {
        if let Some(rows) = self.regressor_rows.take() {
            return Ok(rows);
        }
        let (entries, combine) = match self.basis_entries() {
            Some((entries, combine)) => (entries, Some(combine)),
            None => (self.tau_entries()?, None),
        };
        Ok((self.regressor_terms(&entries), combine))
    }

    /// A state variable as a polynomial.
    fn state_poly(&self, s: State) -> Poly {
        let m = &self.d.model;
        match s {
            State::One => Poly::constant(Rational::ONE),
            State::Qdd(i) => Poly::symbol(m.symbols.acceleration(m.generalized[i])),
            State::A(c) => Poly::symbol(m.inputs[c]),
            State::W2(k) => m.velocity_basis[k]
                .mul(&m.velocity_basis[k])
                .expect("a velocity combination squares"),
            State::Alpha(l) => {
                // `α_l = Σ B_q[l][j] q̈_j` (no prescribed rates: see `basis_entries`).
                let b = self.basis.expect("basis states only in the basis form");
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
    fn base_of(&self, rows: &[Vec<RegressorTerm>], nk: usize) -> Option<Base> {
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
            reduce(&columns)
        } else {
            reduce(&self.columns(rows, nk)?)
        }
    }

    /// See [`Builder::base_of`]: configurations without rates, and `w²` independent.
    fn factored_keys_are_independent(&self, rows: &[Vec<RegressorTerm>]) -> bool {
        let s = &self.d.model.symbols;
        let rate_free = rows.iter().flatten().all(|t| {
            self.configs[t.config as usize].0.0.iter().all(|&(x, _)| {
                !matches!(
                    s.get(x).kind,
                    SymbolKind::Velocity(_) | SymbolKind::Acceleration(_)
                )
            })
        });
        let squares: Option<Vec<Column>> = self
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
                .and_then(|sq| reduce(&sq).map(|b| b.columns.len() == sq.len()))
                .unwrap_or(false)
    }

    /// The columns of `Y` as sparse vectors, from the regressor terms.
    fn columns(&self, rows: &[Vec<RegressorTerm>], nk: usize) -> Option<Vec<Column>> {
        let mut columns = vec![Column::new(); nk];
        for (i, row) in rows.iter().enumerate() {
            for t in row {
                let term = self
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

    /// `Y`, `NQ × NK`, and the base parameters (kept for the two functions after it).
    /// Built last but for those, so that `NK` is final.
    pub(crate) fn regressor(&mut self) -> Result<Built, OpError> {
        let (rows, combine) = self.regressor_rows()?;
        let nk = self.coefficients.polys.len();
        let all: Vec<usize> = (0..nk).collect();
        self.base = self
            .base_of(&rows, nk)
            // On overflow (none seen), every column is kept: a regressor that can
            // still be solved by least squares with a rank check.
            .unwrap_or_else(|| Base {
                columns: all.clone(),
                combination: all.iter().map(|&j| vec![(j, Rational::ONE)]).collect(),
            });
        let program = self.regressor_program("Y", &rows, combine.as_deref(), &all);
        // Kept for base_regressor, which reads the same rows.
        self.regressor_rows = Some((rows, combine));
        Ok(program.into())
    }

    /// `Y_b`, `NQ × NB`: the base columns.
    pub(crate) fn base_regressor(&mut self) -> Result<Built, OpError> {
        let (rows, combine) = self.regressor_rows()?;
        let columns = self.base.columns.clone();
        let program = self.regressor_program("Yb", &rows, combine.as_deref(), &columns);
        self.regressor_rows = Some((rows, combine));
        Ok(program.into())
    }

    /// `β = base_parameters(k)`, `NB`.
    pub(crate) fn base_parameters(&mut self) -> Result<Built, OpError> {
        let mut prog = Program::default();
        let values = self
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
        prog.outputs = vec![super::arena::Output {
            name: "beta",
            shape: (values.len(), 1),
            values,
        }];
        Ok(prog.into())
    }
}
