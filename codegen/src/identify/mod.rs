//! Parameter identification from logged data, behind `lagrangen identify`: a CSV
//! of `q, q̇, q̈, r, ṙ, a` and the forces ([`data`]), the least-squares fit of the
//! base parameters `β` in `tau = Y_b β` ([`solve`]), what each `β` is in the
//! model's parameters ([`formula`]) and the printed table ([`report`]).
//!
//! The lumped coefficients `k` are linear in `tau` (`tau = Y k`), but some of them
//! multiply columns of `Y` that are the same function of the state or combinations
//! of others, and no data tells those apart; the base parameters are the `NB`
//! combinations of the `NK` coefficients that data can identify, and `Y_b` their
//! columns (`base_regressor`, `base_parameters`).

mod checks;
pub mod data;
pub mod error;
pub mod formula;
mod json;
pub mod logs;
pub mod report;
pub mod signal;
pub mod solve;
mod write_model;

pub use data::{DataError, DataErrorKind, Forces, Layout};
pub use formula::BaseFormula;
pub use solve::{BaseParameter, Identification};

use crate::pipeline::Generated;

/// Reads a data file (its bytes; `path` is only used in messages) and fits the
/// model's base parameters to it.
pub fn from_csv(g: &Generated, path: &str, bytes: &[u8]) -> Result<Identification, DataError> {
    from_csv_with(g, path, bytes, &logs::Options::default())
}

/// [`from_csv`] for a log that may leave out velocities and accelerations (and
/// entries of `a`), made as `options` say ([`logs`]).
pub fn from_csv_with(
    g: &Generated,
    path: &str,
    bytes: &[u8],
    options: &logs::Options,
) -> Result<Identification, DataError> {
    let left_out = data::LeftOut {
        rate: options.rate.is_some(),
        field: options.field.is_some(),
    };
    let mut d = data::read_with(g, path, bytes, left_out)?;
    logs::complete(&mut d, options)?;
    let mut fit = solve::solve(g, &d)?;
    fit.derived = d.derived.clone();
    Ok(fit)
}
