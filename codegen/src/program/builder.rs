//! The builder of one model's programs: what every function reads, made once
//! ([`ModelTables`]); what the functions fill and share (the split terms and the
//! lumped coefficients); the policy for a chain's forms; and what each
//! function's builder returns ([`Built`]). The builders themselves are in the
//! files named for what they build, each a `Builder` method in the
//! [`super::functions::FUNCTIONS`] table.

use super::arena::Program;
use super::coefficients::Coefficients;
use super::pass_values::ChainPass;
use super::terms::{Term, Terms};
use crate::algebra::linear::ColumnBasis;
use crate::algebra::normal::{OpError, Poly};
use crate::algebra::rational::Rational;
use crate::mechanics::Dynamics;
use crate::mechanics::forms::{BasisForm, Forms};
use crate::mechanics::kinematics::Kinematics;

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

/// What every function of a model reads, made once before any is built.
#[derive(Clone, Copy)]
pub(crate) struct ModelTables<'a> {
    /// `M`, `C = H w²`, `G` and `B`, exact.
    pub(crate) d: &'a Dynamics,
    /// The equations in the velocity basis, when it is a change of coordinates.
    pub(crate) basis: Option<&'a BasisForm>,
    /// The forward dynamics' forms, with their derivatives.
    pub(crate) forms: &'a Forms<'a>,
    /// The points, their derivatives and the energy.
    pub(crate) kinematics: &'a Kinematics,
}

/// Builds the programs of one model, sharing one coefficient table.
pub(crate) struct Builder<'a> {
    pub(crate) tables: ModelTables<'a>,
    /// The entries' splits into terms, shared by every function.
    pub(crate) terms: Terms<'a>,
    /// The lumped coefficients every function uses; a function built in
    /// several forms keeps only the chosen one's (see `choice::Candidate`).
    pub(crate) coefficients: Coefficients,
    /// Which forms `inverse_dynamics` and `forward_dynamics` take.
    pub(crate) chain_form: ChainForm,
    /// The regressor's rows and the base parameters, made by the first function
    /// that reads them (see `Builder::with_regression`).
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

/// `value_i = Σ c · entry_j` over `(c, j)`: the map from the velocity basis's rows to
/// the model's coordinates (`B_qᵀ`).
pub(crate) type Combination = Vec<Vec<(Rational, usize)>>;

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

impl<'a> Builder<'a> {
    pub(crate) fn new(tables: ModelTables<'a>, chain_form: ChainForm) -> Builder<'a> {
        Builder {
            tables,
            terms: Terms::new(&tables.d.model),
            coefficients: Coefficients::default(),
            chain_form,
            regression: None,
        }
    }

    /// The model and the coefficient table, as a recursive pass reads and adds
    /// to them.
    pub(crate) fn pass(&mut self) -> ChainPass<'_> {
        ChainPass {
            model: &self.tables.d.model,
            coefficients: &mut self.coefficients,
        }
    }

    /// `M` and `H` in the model's coordinates, mapped back from the velocity
    /// basis on first use (which can overflow or grow too large).
    pub(crate) fn joint(&self) -> Result<JointMatrices<'a>, OpError> {
        let d: &'a Dynamics = self.tables.d;
        Ok((d.mass_matrix()?, d.centrifugal()?))
    }
}
