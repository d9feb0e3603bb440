//! `forward_dynamics` and `linearize`: `q̈ = M⁻¹ (B u − C − G a)` and its exact
//! derivatives, in whichever form costs least. The forms are the model's
//! coordinates (`T = I`, `M̄ = M`, `h̄ = G a + H w²`) or a chain's velocity basis
//! (`α` the absolute angular accelerations, `M̄ = M̃` with one cosine per pair of
//! links); the solve is the factorisation of `M̄` or, on a chain, the
//! articulated-body pass; every way is built and the cheapest kept
//! (`choice::cheapest`), up to the chain lengths where one always wins.

use super::aba;
use super::arena::{Arg, Program};
use super::builder::{Builder, Built, ChainForm};
use super::choice::{Candidate, FormNames, cheapest, cost_text};
use super::factor::{Entries, OutSpec};
use super::ldlt::partitions;
use super::linearisation::{Solve, assemble};
use super::terms::{Along, State};
use crate::algebra::normal::{OpError, Poly};
use crate::mechanics::forms::{Form, Forms};

impl<'a> Builder<'a> {
    /// `q̈ = M⁻¹ (B u − C − G a)`, in the cheaper form.
    pub(crate) fn forward_dynamics(&mut self) -> Result<Built, OpError> {
        // Beyond seven links only the articulated-body pass is built, as for the
        // linearisation: it costs less there (tests/chain_forms.rs compares both
        // up to twelve links).
        if self.chain_form == ChainForm::Cheaper
            && self.tables.d.nq() > FORWARD_FACTORED_UP_TO
            && aba::applies(&self.tables.d.model)
            && let Some(recursive) = self.articulated_forward_dynamics()?
        {
            return Ok(Built {
                program: recursive,
                note: Some(format!(
                    "an unrolled articulated-body pass over the chain (the factorisation of M, not built beyond {FORWARD_FACTORED_UP_TO} links, would take more)"
                )),
            });
        }
        let closed = self.in_cheapest_form(false)?;
        if self.chain_form == ChainForm::ClosedForm || !aba::applies(&self.tables.d.model) {
            return Ok(closed);
        }
        let Some(recursive) = self.articulated_candidate()? else {
            return Ok(closed);
        };
        const NAMES: FormNames = FormNames {
            closed: ("a factorisation of M", "the factorisation of M"),
            recursive: (
                "an unrolled articulated-body pass over the chain",
                "an articulated-body pass over the chain",
            ),
            divisions: true,
        };
        Ok(self.closed_or_recursive(closed.program, recursive, &NAMES))
    }

    /// The unrolled articulated-body `forward_dynamics` (see [`super::aba`]) on
    /// the program of the applied forces `B u`; `None` unless the pass applies
    /// and every link has an inertia about its joint.
    pub(crate) fn articulated_forward_dynamics(&mut self) -> Result<Option<Program>, OpError> {
        let d = self.tables.d;
        if !aba::applies(&d.model) {
            return Ok(None);
        }
        let entries: Entries<'_> = (0..d.nq())
            .map(|i| {
                d.actuation[i]
                    .iter()
                    .enumerate()
                    .filter(|(_, p)| !p.is_zero())
                    .map(|(j, p)| (p, State::U(j)))
                    .collect()
            })
            .collect();
        let applied = self.function_of_operands(vec![OutSpec {
            name: "Bu",
            shape: (d.nq(), 1),
            entries,
            combine: None,
            along: None,
        }])?;
        Ok(self.pass().articulated_forward_dynamics(applied))
    }

    /// The articulated-body `forward_dynamics` as a [`Candidate`], when the pass applies.
    fn articulated_candidate(&mut self) -> Result<Option<Candidate<Program>>, OpError> {
        let pass = self.candidate(|b| b.articulated_forward_dynamics());
        Ok(pass.transpose()?.transpose())
    }

    /// `q̈`, `A = ∂f/∂x` and `Bx = ∂f/∂u` of `ẋ = f(x, u)`, `x = (q, q̇)`.
    pub(crate) fn linearize(&mut self) -> Result<Built, OpError> {
        self.in_cheapest_form(true)
    }

    /// Builds in every candidate form and keeps the cheapest (the first of
    /// equals); the others leave no coefficient behind.
    fn in_cheapest_form(&mut self, linearize: bool) -> Result<Built, OpError> {
        let forms: &'a Forms<'a> = self.tables.forms;
        let mut candidates = Vec::with_capacity(forms.candidates.len());
        for form in &forms.candidates {
            let built = self.candidate(|b| b.solve_program(form, linearize));
            candidates.push(built.transpose()?);
        }
        let best = cheapest(&candidates, |c| c.value.program.count());
        Ok(self.keep(candidates.swap_remove(best)))
    }

    /// `q̈` (and, to linearise, its derivatives) in one form: the right-hand
    /// sides as one program, assembled around each solve of `M̄ α = b` worth
    /// building, and the cheapest kept with a note on the other.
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
                    let solver = b.pass().articulated_solve(&mut prog)?;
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
            by_blocks.swap_remove(cheapest(&by_blocks, Program::count))
        });
        let pass = |other: String| {
            Some(format!(
                "the articulated-body pass solved for every column ({other})"
            ))
        };
        Ok(match (factored, articulated) {
            (Some(f), Some(a)) => {
                // The factorisation first: it is kept on a tie.
                let counts = [f.count(), a.value.count()];
                if cheapest(&counts, |&c| c) == 0 {
                    let note = format!(
                        "one factorisation of M solved for every column (the articulated-body pass would take {})",
                        cost_text(&counts[1], true)
                    );
                    Built {
                        program: f,
                        note: Some(note),
                    }
                } else {
                    let other = format!(
                        "the factorisation of M would take {}",
                        cost_text(&counts[0], true)
                    );
                    Built {
                        program: self.keep(a),
                        note: pass(other),
                    }
                }
            }
            (Some(f), None) => f.into(),
            (None, Some(a)) => Built {
                program: self.keep(a),
                note: pass(format!(
                    "the factorisation of M, not built beyond {FACTORED_UP_TO} links, would take more"
                )),
            },
            (None, None) => unreachable!("the factorisation is built when the pass is not"),
        })
    }
}

/// The longest chain whose linearisation is also built with the factorisation.
const FACTORED_UP_TO: usize = 9;

/// The longest chain whose forward dynamics is also built with the factorisation.
const FORWARD_FACTORED_UP_TO: usize = 7;
