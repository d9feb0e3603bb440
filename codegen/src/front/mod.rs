//! The front end: a model file's bytes in, a validated [`model::Model`] out. The
//! grammar of expressions ([`parse`]) and their conversion to the normal form
//! ([`convert`]), the rules for names ([`names`]), the file's schema and its
//! validation, diagnostics with file, line and column ([`diag`]), generated
//! model families ([`catalog`]) and the writer of model-file text ([`writer`]).

mod actuators;
mod bodies;
pub mod catalog;
pub mod convert;
pub mod diag;
pub mod load;
mod loop_schema;
pub mod loops;
pub mod model;
pub mod names;
pub mod parse;
pub mod points;
mod schema;
mod toml_values;
mod validate;
pub mod writer;
