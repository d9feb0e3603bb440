//! Published equations: the appendix's LaTeX read into the normal form
//! ([`reader`]) and compared with a derivation, entry by entry, into a report
//! ([`appendix`]).

pub mod appendix;
pub mod reader;
