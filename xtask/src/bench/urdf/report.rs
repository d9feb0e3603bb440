//! The URDF bench's report: Pinocchio's agreement with the imported model, and
//! both timed in C++.

use super::steps::{CXXFLAGS, DIR, IMPORT_COMMAND, TIMING_ROUNDS, Timing, URDF, Urdf};
use crate::bench::harness::Result;
use std::fmt::Write as _;

pub(crate) fn report(u: &Urdf) -> Result<String> {
    const STEP: &str = "report";
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\n## URDF import checked against Pinocchio (issue #15)\n"
    );
    let _ = writeln!(
        s,
        "`{URDF}` imported by `lagrangen::import::urdf_to_model` (plane xz, th0 prescribed, \
         field base: what `{IMPORT_COMMAND}` does), then `lagrangen::generate` and its C header \
         in `target/bench-peers/{DIR}/`. Pinocchio loads the same URDF with `buildModelFromUrdf` \
         (C++: `urdf::buildModel`): four revolute joints th0, th1, th2, th3, where lagrangen's \
         model has three coordinates th1..th3 and the prescribed base angle th0, whose value, \
         velocity and acceleration are inputs. Pinocchio's gravity is (−a1, 0, −a2) for the \
         model's field (a1, a2), the URDF's z being the model's y.\n"
    );
    match &u.compare {
        Err(why) => {
            let _ = writeln!(s, "Agreement: not run: {why}.\n");
        }
        Ok(p) => {
            let _ = writeln!(
                s,
                "Pinocchio {} against the imported header at {} random states (th0..th3 in \
                 [−π, π], velocities in [−10, 10], accelerations in [−50, 50], a1 in [−10, 10], \
                 a2 in 9.81 + [−10, 10]), the model's default parameters; \
                 `xtask/peers/pinocchio_urdf.py`:\n",
                p.get(STEP, "version")?,
                p.get(STEP, "states")?
            );
            let _ = writeln!(
                s,
                "| quantity | Pinocchio | lagrangen | largest relative difference |"
            );
            let _ = writeln!(s, "| --- | --- | --- | ---: |");
            for (what, pin, ours, key) in [
                (
                    "M",
                    "`crba(q)`, rows and columns th1..th3",
                    "`mass_matrix(q, r)`",
                    "err_M",
                ),
                (
                    "tau",
                    "`rnea(q, v, a)`, rows th1..th3",
                    "`inverse_dynamics`, a = (a1, a2, th0_ddot)",
                    "err_tau",
                ),
                (
                    "G a",
                    "`computeGeneralizedGravity(q)`, rows th1..th3",
                    "`gravity(q, r)` · (a1, a2, 0)",
                    "err_G",
                ),
            ] {
                let _ = writeln!(s, "| {what} | {pin} | {ours} | {} |", p.get(STEP, key)?);
            }
            let _ = writeln!(
                s,
                "\nEach entry x of lagrangen's against y of Pinocchio's as |x − y| / max(1, |y|); \
                 the step fails above {}. With the field's sign flipped (gravity (a1, 0, a2)) \
                 the largest differences would be {} (tau) and {} (G a). Pinocchio's joints: {}.\n",
                p.get(STEP, "tol")?,
                p.get(STEP, "flipped_tau")?,
                p.get(STEP, "flipped_G")?,
                p.get(STEP, "joint_types")?
            );
        }
    }
    match &u.timing {
        Err(why) => {
            let _ = writeln!(s, "Timing in C++: not run: {why}.\n");
        }
        Ok(t) => report_timing(&mut s, u, t),
    }
    let _ = writeln!(
        s,
        "Commands (the import and generation are library calls in the xtask; these are their CLI forms):\n\n```"
    );
    for c in &u.commands {
        let _ = writeln!(s, "{c}");
    }
    if let Ok(t) = &u.timing {
        let _ = writeln!(s, "{}", t.command);
    }
    let _ = writeln!(s, "```");
    Ok(s)
}

fn report_timing(s: &mut String, u: &Urdf, t: &Timing) {
    let info = |k: &str| t.info.get(k).map_or("?", String::as_str);
    let _ = writeln!(
        s,
        "`xtask/peers/pinocchio_timing.cpp` (Pinocchio {}, Eigen {}): both libraries in one \
         process, {TIMING_ROUNDS} interleaved rounds (order rotated each round) over 1000 random states \
         (fixed seed), median and fastest round in ns per call, each result summed into a \
         volatile sink. `g++ {}` with Pinocchio's own defines; Pinocchio's `rnea` and `aba` for \
         `double` are the explicit instantiations in the wheel's `libpinocchio_default.so` (one \
         library call each, compiled as the wheel was), lagrangen's the imported header's static \
         inline functions behind one `noipa` wrapper each. Binary {}.\n",
        info("version"),
        info("eigen"),
        CXXFLAGS.join(" "),
        t.build
    );
    let _ = writeln!(
        s,
        "| call | model | ns per call (median) | fastest round | ÷ lagrangen's | operations |"
    );
    let _ = writeln!(s, "| --- | --- | ---: | ---: | ---: | --- |");
    let ns = |f: &str, i: &str| t.ns.get(&(f.to_string(), i.to_string())).copied();
    let id = ns("inverse_dynamics", "lagrangen");
    let fd = ns("forward_dynamics", "lagrangen");
    for (label, model, (f, i), ours, ops) in [
        (
            "Pinocchio `rnea`",
            "4 joints, th0 moving",
            ("rnea", "pinocchio"),
            id,
            "",
        ),
        (
            "Pinocchio `rnea`",
            "3 joints (th0 locked at 0)",
            ("rnea", "pinocchio-th0-locked"),
            id,
            "",
        ),
        (
            "lagrangen `inverse_dynamics`",
            "3 coordinates + prescribed th0",
            ("inverse_dynamics", "lagrangen"),
            id,
            u.ops.0.as_str(),
        ),
        (
            "Pinocchio `aba`",
            "3 joints (th0 locked at 0)",
            ("aba", "pinocchio-th0-locked"),
            fd,
            "",
        ),
        (
            "lagrangen `forward_dynamics`",
            "3 coordinates + prescribed th0",
            ("forward_dynamics", "lagrangen"),
            fd,
            u.ops.1.as_str(),
        ),
    ] {
        if let Some((med, min)) = ns(f, i) {
            let ratio = ours.map_or("?".to_string(), |(o, _)| format!("{:.1}", med / o));
            let _ = writeln!(
                s,
                "| {label} | {model} | {med:.1} | {min:.1} | {ratio} | {ops} |"
            );
        }
    }
    let checks: Vec<String> = t
        .checks
        .iter()
        .map(|(what, err, tol)| format!("{what} {err} (tolerance {tol})"))
        .collect();
    let _ = writeln!(
        s,
        "\nPinocchio's `aba` runs on the model with th0 locked (`buildReducedModel`): on the \
         four-joint model the joint-space inertia is singular (the link between th0 and th1 has \
         no mass and the two joints share axis and origin, so only th0 + th1 moves anything) and \
         `aba` returns NaN. \"÷ lagrangen's\" divides by the median of `inverse_dynamics` \
         (for `rnea`) or `forward_dynamics` (for `aba`) of the same run. Checked before \
         timing, relative to max(1, |reference|): {}.\n",
        checks.join("; ")
    );
}
