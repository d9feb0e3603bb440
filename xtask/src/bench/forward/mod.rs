//! The forward-dynamics bench of `cargo xtask bench-peers` (the order of all steps is in
//! `bench/mod.rs`): qdd = M⁻¹ (u − C − G a) and the exact linearisation A = ∂f/∂x,
//! Bx = ∂f/∂u of xdot = f(x, u) = (qd, qdd), x = (q, qd), of lagrangen's wheeled biped
//! next to CasADi's, sympy's and Pinocchio's; and lagrangen-control's LQR gains next
//! to python-control's `lqr`.
//!
//! - `sympy-forward`, `casadi-forward`: `xtask/peers/{sympy,casadi}_forward.py` write
//!   C into `target/bench-peers/`; sympy's linearisation has `SYMPY_LIMIT_S` seconds
//!   (`BENCH_PEERS_SYMPY_LIMIT_S` in the environment overrides it, to try the time-out).
//! - `lagrangen-inline`: the release `lagrangen generate --trig inline` writes the biped's
//!   header with its own branch-free sin/cos to `target/bench-peers/inline/wheeled_biped.h`
//!   (the same names as the libm header, so `xtask/peers/lagrangen_inline.c` wraps it in a
//!   translation unit of its own).
//! - `compile-forward`, `forward-harness`: `xtask/peers/forward_harness.c` checks that
//!   the three agree, and the inline header with the libm one, times them (and the three
//!   sin/cos pairs alone) and writes states for Pinocchio.
//! - `pinocchio`: `xtask/peers/pinocchio_biped.py` at those states (skipped, and said
//!   so, when Pinocchio is not installed).
//! - `lqr`: `wheel_legged_lqr <root> --dump FILE`, then `xtask/peers/lqr_check.py`.
//!
//! [`steps`] runs them and gathers what the tables show; [`report`] writes the tables
//! ([`peer_report`] Pinocchio's and the LQR's).

mod peer_report;
mod report;
mod steps;

pub(crate) use report::report;
pub(crate) use steps::{run, scripts};
