//! The closed forms: `dynamics` (`M`, `C`, `G` together), `gravity`,
//! `actuation` and `inverse_dynamics = M q̈ + C + G a`, factored from the entries
//! of `M`, `C`, `G` or of the velocity basis' form. Two choices are made here:
//! `M` from its own entries or from the basis form (for a few joints), and for a
//! chain's `inverse_dynamics` the closed form or the Newton–Euler pass ([`super::rnea`]).

use super::arena::{Output, Program};
use super::builder::{Builder, Built, ChainForm};
use super::choice::{FormNames, cheapest};
use super::factor::{Combine, Entries, OutSpec};
use super::terms::State;
use crate::algebra::normal::{OpError, Poly};
use crate::algebra::rational::Rational;
use crate::mechanics::Dynamics;

impl<'a> Builder<'a> {
    /// `C = H · w²`: through the basis form (`C = B_qᵀ H̃ w²`) when there is one.
    pub(crate) fn coriolis_spec(&mut self) -> Result<OutSpec<'a>, OpError> {
        let n = self.tables.d.nq();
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
        Ok(match self.tables.basis {
            Some(b) => OutSpec {
                name: "C",
                shape: (n, 1),
                entries: rows(&b.centrifugal),
                combine: Some(Combine::Rows(b.transpose_combination())),
                along: None,
            },
            None => Self::plain("C", (n, 1), rows(self.joint()?.1)),
        })
    }

    /// Builds a function both with `M` from the basis form (`M = B_qᵀ M̃ B_q`) and
    /// with `M`'s own entries, and keeps the cheaper (the entries on a tie): for a
    /// few joints the entries can share more with the rest of the function, for
    /// many the basis form wins by far (so the entries are only tried up to four
    /// joints, where building them is cheap).
    pub(crate) fn with_cheaper_mass_matrix(
        &mut self,
        build: impl Fn(&mut Self, OutSpec<'a>) -> Result<Program, OpError>,
    ) -> Result<Program, OpError> {
        let n = self.tables.d.nq();
        let plain = |m: &'a [Vec<Poly>]| Self::plain("M", (n, n), Self::matrix(m));
        let Some(b) = self.tables.basis else {
            let (mass, _) = self.joint()?;
            return build(self, plain(mass));
        };
        let basis = OutSpec {
            name: "M",
            shape: (n, n),
            entries: Self::matrix(&b.mass),
            combine: Some(Combine::Congruence(b.bq.clone())),
            along: None,
        };
        // Beyond four joints the basis form alone: there is nothing to choose.
        if n > 4 {
            return build(self, basis);
        }
        let via_basis = self.candidate(|b| build(b, basis)).transpose()?;
        // M's own entries, when they could be mapped back (else the basis form).
        let d: &'a Dynamics = self.tables.d;
        let Ok(mass) = d.mass_matrix() else {
            return Ok(self.keep(via_basis));
        };
        let direct = self.candidate(|b| build(b, plain(mass))).transpose()?;
        Ok(
            if cheapest(&[&direct.value, &via_basis.value], |p| p.count()) == 0 {
                self.keep(direct)
            } else {
                self.keep(via_basis)
            },
        )
    }

    /// `G` alone.
    pub(crate) fn gravity(&mut self) -> Result<Built, OpError> {
        let d = self.tables.d;
        let (n, na) = (d.nq(), d.model.inputs.len());
        let g = Self::plain("G", (n, na), Self::matrix(&d.input_matrix));
        self.function(vec![g]).map(Built::from)
    }

    /// `M`, `C` and `G` together, sharing the trigonometry.
    pub(crate) fn dynamics(&mut self) -> Result<Built, OpError> {
        let d = self.tables.d;
        let (n, na) = (d.nq(), d.model.inputs.len());
        self.with_cheaper_mass_matrix(|b, m| {
            let c = b.coriolis_spec()?;
            b.function(vec![
                m,
                c,
                Self::plain("G", (n, na), Self::matrix(&d.input_matrix)),
            ])
        })
        .map(Built::from)
    }

    /// `tau`: the closed form, or for a chain the recursive Newton–Euler pass
    /// when that costs less (or when the build asks for one form), with a note
    /// saying which was chosen and what the other costs.
    pub(crate) fn inverse_dynamics(&mut self) -> Result<Built, OpError> {
        let closed = self.closed_form_inverse_dynamics()?;
        if self.chain_form == ChainForm::ClosedForm {
            return Ok(closed.into());
        }
        let recursive = self.candidate(|b| b.pass().newton_euler_inverse_dynamics());
        let Some(recursive) = recursive.transpose() else {
            return Ok(closed.into());
        };
        const NAMES: FormNames = FormNames {
            closed: (
                "the closed form M qdd + C + G a",
                "the closed form M qdd + C + G a",
            ),
            recursive: (
                "an unrolled recursive Newton–Euler pass over the chain",
                "a recursive Newton–Euler pass over the chain",
            ),
            divisions: false,
        };
        Ok(self.closed_or_recursive(closed, recursive, &NAMES))
    }

    /// `tau = M q̈ + C + G a`, through the basis form when there is one.
    pub(crate) fn closed_form_inverse_dynamics(&mut self) -> Result<Program, OpError> {
        let d = self.tables.d;
        let n = d.nq();
        let rows = Self::equation_entries;
        let spec = match self.tables.basis {
            Some(b) => OutSpec {
                name: "tau",
                shape: (n, 1),
                entries: rows(&b.mass, &b.input, &b.centrifugal, State::Alpha),
                combine: Some(Combine::Rows(b.transpose_combination())),
                along: None,
            },
            None => {
                let (mass, centrifugal) = self.joint()?;
                Self::plain(
                    "tau",
                    (n, 1),
                    rows(mass, &d.input_matrix, centrifugal, State::Qdd),
                )
            }
        };
        self.function(vec![spec])
    }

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
}
