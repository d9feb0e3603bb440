//! The forward bench's last two sections: Pinocchio's ABA and its derivatives
//! next to lagrangen's forward dynamics and linearisation, and lagrangen-control's
//! LQR gains next to python-control's.

use super::steps::Forward;
use crate::bench::harness::{Peer, Result, fail};
use std::fmt::Write as _;

/// "X Y" (median, min) of a `result KEY X Y` line.
fn pair(p: &Peer, step: &'static str, key: &str) -> Result<(f64, f64)> {
    let v = p.get(step, key)?;
    let nums: Vec<f64> = v
        .split_whitespace()
        .filter_map(|x| x.parse().ok())
        .collect();
    match nums.as_slice() {
        [a, b] => Ok((*a, *b)),
        _ => fail(step, format!("`result {key} {v}` is not two numbers")),
    }
}

pub(super) fn report_pinocchio(
    s: &mut String,
    f: &Forward,
    fd: Option<(f64, f64)>,
    lin: Option<(f64, f64)>,
) -> Result<()> {
    const STEP: &str = "report";
    let _ = writeln!(s, "\n## Pinocchio\n");
    let p = match &f.pinocchio {
        Ok(p) => p,
        Err(why) => {
            let _ = writeln!(s, "Not run: {why}.");
            return Ok(());
        }
    };
    let _ = writeln!(
        s,
        "Pinocchio {} (Python bindings): the biped as a chain of three revolute-Z joints \
         (`JointModelRZ`, relative angles, link k's centre of mass at (0, d_k, 0) and the next \
         joint at (0, l_k, 0) in its frame, inertia diag(1e-9, 1e-9, I_k)), gravity (−a1, −a2, 0). \
         A fixed-base model cannot prescribe the rotating, accelerating base, so the {} states \
         have r = rd = 0 and th0_ddot = 0, with random q, qd, u, a1 and a2, half at the default \
         parameters and half at randomly scaled ones (a model built for each); \
         `xtask/peers/forward_harness.c` writes them with lagrangen's results.\n",
        p.get(STEP, "version")?,
        p.get(STEP, "states")?,
    );
    let _ = writeln!(
        s,
        "| quantity | Pinocchio | lagrangen | largest relative difference |"
    );
    let _ = writeln!(s, "| --- | --- | --- | ---: |");
    for (what, pin, ours, key) in [
        (
            "qdd",
            "`aba(model, data, q, v, tau)`",
            "`linearize`'s qdd",
            "err_qdd",
        ),
        (
            "∂qdd/∂q",
            "`computeABADerivatives`: `data.ddq_dq`",
            "A, rows 3–5, columns 0–2",
            "err_ddq_dq",
        ),
        (
            "∂qdd/∂qd",
            "`data.ddq_dv`",
            "A, rows 3–5, columns 3–5",
            "err_ddq_dv",
        ),
        ("∂qdd/∂u", "`data.Minv`", "Bx, rows 3–5", "err_Minv"),
    ] {
        let _ = writeln!(s, "| {what} | {pin} | {ours} | {} |", p.get(STEP, key)?);
    }
    let _ = writeln!(
        s,
        "\nEach entry relative to max(1, |lagrangen's|); the step fails above {}.\n",
        p.get(STEP, "tol")?
    );
    let _ = writeln!(
        s,
        "| call | ns per call (median) | fastest round | what is timed |"
    );
    let _ = writeln!(s, "| --- | ---: | ---: | --- |");
    let (rounds, calls) = (p.get(STEP, "rounds")?, p.get(STEP, "calls")?);
    for (label, key, note) in [
        (
            "`pinocchio.aba`",
            "aba_ns",
            "through the Python bindings: includes the Python call overhead",
        ),
        (
            "`pinocchio.computeABADerivatives`",
            "aba_derivatives_ns",
            "the same; qdd's derivatives and M⁻¹",
        ),
        (
            "`pinocchio.neutral(model)`",
            "neutral_ns",
            "almost no work: a reference for the binding's call overhead",
        ),
    ] {
        let (med, min) = pair(p, STEP, key)?;
        let _ = writeln!(s, "| {label} | {med:.0} | {min:.0} | {note} |");
    }
    for (label, t, note) in [
        (
            "lagrangen `forward_dynamics` (C)",
            fd,
            "one C call, from the harness above",
        ),
        (
            "lagrangen `linearize` (C)",
            lin,
            "one C call: qdd, A and Bx",
        ),
    ] {
        if let Some((med, min)) = t {
            let _ = writeln!(s, "| {label} | {med:.1} | {min:.1} | {note} |");
        }
    }
    let _ = writeln!(
        s,
        "\nPinocchio's calls: `time.perf_counter` over {rounds} rounds of {calls} calls, cycling \
         through the default-parameter states, in gravity (a = (0, 9.81)); ns per call of the \
         median and the fastest round. Pinocchio's C++ is not timed without Python here."
    );
    Ok(())
}

pub(super) fn report_lqr(s: &mut String, p: &Peer) -> Result<()> {
    const STEP: &str = "report";
    let size: Vec<&str> = p.get(STEP, "size")?.split_whitespace().collect();
    let (nx, nu) = match size.as_slice() {
        [nx, nu] => (*nx, *nu),
        _ => ("?", "?"),
    };
    let (med, min) = pair(p, STEP, "solve_us")?;
    let _ = writeln!(s, "\n## LQR gains against python-control\n");
    let _ = writeln!(
        s,
        "`cargo run --release -p lagrangen-control --example wheel_legged_lqr -- . --dump FILE` \
         writes the wheel-legged robot's balance design (`model/wheel_legged.toml`): at each \
         schedule point, A and B of `Robot::linearize` at the equilibrium, Q and R \
         (`Settings::default()`) and lagrangen-control's gain K; `xtask/peers/lqr_check.py` \
         solves `control.lqr(A, B, Q, R)` for each.\n"
    );
    let _ = writeln!(s, "| | |");
    let _ = writeln!(s, "| --- | --- |");
    let _ = writeln!(
        s,
        "| python-control | {} (method `{}`, scipy {}) |",
        p.get(STEP, "version")?,
        p.get(STEP, "method")?,
        p.get(STEP, "scipy")?
    );
    let _ = writeln!(
        s,
        "| schedule points | {} (A {nx} × {nx}, B {nx} × {nu}) |",
        p.get(STEP, "points")?
    );
    let _ = writeln!(
        s,
        "| largest \\|K − K_control\\| / max(1, \\|K_control\\|) | {} (fails above {}) |",
        p.get(STEP, "err_max")?,
        p.get(STEP, "tol")?
    );
    let _ = writeln!(
        s,
        "| largest \\|K − K_control\\| / max \\|K\\|, per point | {} |",
        p.get(STEP, "err_scaled")?
    );
    let _ = writeln!(
        s,
        "| python-control, time per `lqr` solve | {med:.0} µs median, {min:.0} µs fastest pass ({} passes over all points, `time.perf_counter`, in Python) |",
        p.get(STEP, "rounds")?
    );
    Ok(())
}
