//! The harness every bench shares, and the only module the benches have in
//! common: running commands and failing a step ([`command`]), reading what the
//! programs print ([`lines`]: the one timing-line parser), the Python venv and the
//! peer scripts ([`python`]), the release lagrangen binary timed ([`lagrangen`]),
//! and the report's common parts ([`report`]). Its modules use one another only
//! downwards (`command` < `lines` < the rest); this file only gathers them.

mod command;
mod lagrangen;
mod lines;
mod python;
mod report;

pub(crate) use command::{
    CFLAGS, Failure, HEADER_DIR, MODEL, Paths, ROUNDS, Result, compile_sources, echo, fail, output,
    progress, show_rel, status,
};
pub(crate) use lagrangen::{LAGRANGEN_RUNS, Lagrangen, lagrangen};
pub(crate) use lines::{add_ops, header_ops, median, printed};
pub(crate) use python::{PEER_RUNS, Peer, Venv, peer_script, script_once, venv};
pub(crate) use report::{machine_info, write_results};
