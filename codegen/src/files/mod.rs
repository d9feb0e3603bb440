//! Files: what `generated/` should hold for the models in `model/`, the freshness
//! check and `regenerate` ([`project`]), and writing outputs all or nothing
//! ([`output`]).

pub mod output;
#[cfg(feature = "render")]
pub mod project;
