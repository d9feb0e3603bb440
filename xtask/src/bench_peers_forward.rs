//! The forward-dynamics half of `cargo xtask bench-peers` (the order of all steps is in
//! `bench_peers.rs`): qdd = M⁻¹ (u − C − G a) and the exact linearisation A = ∂f/∂x,
//! Bx = ∂f/∂u of xdot = f(x, u) = (qd, qdd), x = (q, qd), of lagrangen's wheeled biped
//! next to CasADi's, sympy's and Pinocchio's; and lagrangen-control's LQR gains next
//! to python-control's `lqr`.
//!
//! - `sympy-forward`, `casadi-forward`: `xtask/peers/{sympy,casadi}_forward.py` write
//!   C into `target/bench-peers/`; sympy's linearisation has `SYMPY_LIMIT_S` seconds
//!   (`BENCH_PEERS_SYMPY_LIMIT_S` in the environment overrides it, to try the time-out).
//! - `compile-forward`, `forward-harness`: `xtask/peers/forward_harness.c` checks that
//!   the three agree, times them and writes states for Pinocchio.
//! - `pinocchio`: `xtask/peers/pinocchio_biped.py` at those states (skipped, and said
//!   so, when Pinocchio is not installed).
//! - `lqr`: `wheel_legged_lqr <root> --dump FILE`, then `xtask/peers/lqr_check.py`.

use crate::bench_peers::{
    CFLAGS, HEADER_DIR, Lagrangen, Paths, Peer, ROUNDS, Result, add_ops, compile_sources, fail,
    header_ops, output, peer_script, progress, script_once, status,
};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

/// Wall-clock seconds sympy's linearisation may take (jacobian, cse and C together),
/// unless `BENCH_PEERS_SYMPY_LIMIT_S` says otherwise.
const SYMPY_LIMIT_S: u32 = 120;
/// What forward_harness writes for pinocchio_biped.py, in the output directory.
const PINOCCHIO_STATES: &str = "pinocchio_states.txt";
/// What `wheel_legged_lqr --dump` writes for lqr_check.py, in the output directory.
const LQR_DUMP: &str = "lqr_design.json";
/// forward_harness.c's `lg_gauss` after `dynamics`, counted by hand: the right-hand
/// side u − C − G a (12 add, 9 mul) and the 3×3 elimination without pivoting, one
/// reciprocal per pivot (11 add, 17 mul, 3 div).
const ELIMINATION_OPS: &str = "23 add, 26 mul, 0 neg, 3 div, 0 sin, 0 cos";

pub(crate) fn peers(paths: &Paths) -> Result<(Peer, Peer)> {
    progress(
        "sympy-forward",
        "forward dynamics and linearisation, C with sympy",
    );
    let limit = match std::env::var("BENCH_PEERS_SYMPY_LIMIT_S") {
        Ok(v) if v.parse::<u32>().is_ok_and(|n| n > 0) => v,
        Ok(v) => {
            return fail(
                "sympy-forward",
                format!("BENCH_PEERS_SYMPY_LIMIT_S={v} is not a positive number of seconds"),
            );
        }
        Err(_) => SYMPY_LIMIT_S.to_string(),
    };
    let sympy = peer_script(paths, "sympy-forward", "sympy_forward.py", &[&limit])?;
    progress(
        "casadi-forward",
        "forward dynamics and linearisation, C with CasADi",
    );
    let casadi = peer_script(paths, "casadi-forward", "casadi_forward.py", &[])?;
    Ok((sympy, casadi))
}

/// Everything the forward tables show.
pub(crate) struct Forward {
    sympy: Peer,
    casadi: Peer,
    /// (function, implementation) -> (median, min) ns per evaluation.
    ns: HashMap<(String, String), (f64, f64)>,
    /// (function, check, largest relative error), in the harness's order.
    checks: Vec<(String, String, String)>,
    /// The harness's tolerances: forward dynamics, linearisation.
    tol: (String, String),
    /// cond₁(M) over the checked states: largest, median.
    cond: (String, String),
    pub(crate) compile_commands: Vec<String>,
    /// Pinocchio's results, or why it did not run.
    pinocchio: std::result::Result<Peer, String>,
    lqr: Peer,
    /// Operation counts from the timed header's comment.
    ops: HashMap<&'static str, String>,
}

impl Forward {
    /// Whether sympy's linearisation finished within its limit.
    fn sympy_linearized(&self) -> bool {
        self.sympy.results.get("lin_status").map(String::as_str) == Some("done")
    }
}

pub(crate) fn run(
    paths: &Paths,
    sympy: Peer,
    casadi: Peer,
    missing_optional: Option<&str>,
) -> Result<Forward> {
    match sympy.get("sympy-forward", "lin_status")? {
        "done" => {}
        "timeout" => eprintln!(
            "bench-peers: sympy-forward: the linearisation did not finish in {} s; it is left out",
            sympy.get("sympy-forward", "lin_limit_s")?
        ),
        other => return fail("sympy-forward", format!("`result lin_status {other}`?")),
    }

    progress("compile-forward", "gcc the forward-dynamics harness");
    let sources = [
        (paths.peers.join("forward_harness.c"), true),
        (paths.out.join("sympy_forward.c"), false),
        (paths.out.join("casadi_forward.c"), false),
        (paths.out.join("casadi_linearize.c"), false),
    ];
    let (exe, compile_commands) =
        compile_sources(paths, "compile-forward", &sources, "forward_harness")?;

    progress(
        "forward-harness",
        "agreement check and timing, states for Pinocchio",
    );
    let states = paths.out.join(PINOCCHIO_STATES);
    let (ns, checks, tol, cond) = run_harness(&exe, &states)?;
    let expected = if sympy.results["lin_status"] == "done" {
        8
    } else {
        7
    };
    if ns.len() != expected {
        return fail(
            "forward-harness",
            format!("expected {expected} timings, got {}", ns.len()),
        );
    }

    progress("pinocchio", "ABA and its derivatives against lagrangen's");
    let pinocchio = pinocchio(paths, &states, missing_optional)?;

    progress(
        "lqr",
        "lagrangen-control's LQR gains against python-control",
    );
    let lqr = lqr(paths)?;

    let header = std::fs::read_to_string(paths.root.join(HEADER_DIR).join("wheeled_biped.h"))
        .unwrap_or_default();
    let mut ops = HashMap::new();
    for name in [
        "inverse_dynamics",
        "dynamics",
        "forward_dynamics",
        "linearize",
    ] {
        match header_ops(&header, name) {
            Some(o) => ops.insert(name, o),
            None => {
                return fail(
                    "forward-harness",
                    format!("{HEADER_DIR}/wheeled_biped.h states no operation count of {name}"),
                );
            }
        };
    }
    Ok(Forward {
        sympy,
        casadi,
        ns,
        checks,
        tol,
        cond,
        compile_commands,
        pinocchio,
        lqr,
        ops,
    })
}

type HarnessOutput = (
    HashMap<(String, String), (f64, f64)>,
    Vec<(String, String, String)>,
    (String, String),
    (String, String),
);

fn run_harness(exe: &Path, states: &Path) -> Result<HarnessOutput> {
    const STEP: &str = "forward-harness";
    let (stdout, stderr) = output(STEP, Command::new(exe).arg(ROUNDS.to_string()).arg(states))?;
    if !stderr.trim().is_empty() {
        eprintln!("{}", stderr.trim_end());
    }
    let mut ns = HashMap::new();
    let mut checks = Vec::new();
    let mut tol = None;
    let mut cond = None;
    for line in stdout.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.as_slice() {
            ["time", function, imp, med, min] => match (med.parse(), min.parse()) {
                (Ok(med), Ok(min)) => {
                    ns.insert((function.to_string(), imp.to_string()), (med, min));
                }
                _ => return fail(STEP, format!("cannot read `{line}`")),
            },
            ["check", function, what, err] => {
                checks.push((function.to_string(), what.to_string(), err.to_string()));
            }
            ["tol", fd, lin] => tol = Some((fd.to_string(), lin.to_string())),
            ["cond", max, med] => cond = Some((max.to_string(), med.to_string())),
            _ => {}
        }
    }
    let (Some(tol), Some(cond)) = (tol, cond) else {
        return fail(
            STEP,
            format!("the harness printed no `tol` or `cond` line:\n{stdout}"),
        );
    };
    if !states.is_file() {
        return fail(STEP, format!("the harness wrote no {}", states.display()));
    }
    Ok((ns, checks, tol, cond))
}

/// Pinocchio at the harness's states; Err(why) when it is not installed.
fn pinocchio(
    paths: &Paths,
    states: &Path,
    missing_optional: Option<&str>,
) -> Result<std::result::Result<Peer, String>> {
    const STEP: &str = "pinocchio";
    if let Some(why) = missing_optional {
        eprintln!("bench-peers: pinocchio: not run: {why}");
        return Ok(Err(why.to_string()));
    }
    let peer = script_once(paths, STEP, "pinocchio_biped.py", &[states.as_os_str()])?;
    if let Some(why) = peer.results.get("unavailable") {
        eprintln!("bench-peers: pinocchio: not run: {why}");
        return Ok(Err(why.clone()));
    }
    eprintln!(
        "bench-peers: pinocchio: {} states, largest relative difference {} (tolerance {})",
        peer.get(STEP, "states")?,
        peer.get(STEP, "err_max")?,
        peer.get(STEP, "tol")?
    );
    Ok(Ok(peer))
}

fn lqr(paths: &Paths) -> Result<Peer> {
    const STEP: &str = "lqr";
    let dump = paths.out.join(LQR_DUMP);
    let _ = std::fs::remove_file(&dump);
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    status(
        STEP,
        Command::new(&cargo)
            .args([
                "run",
                "--release",
                "-p",
                "lagrangen-control",
                "--example",
                "wheel_legged_lqr",
                "--",
            ])
            .arg(&paths.root)
            .arg("--dump")
            .arg(&dump)
            .current_dir(&paths.root),
    )?;
    if !dump.is_file() {
        return fail(
            STEP,
            format!("wheel_legged_lqr --dump wrote no {}", dump.display()),
        );
    }
    let peer = script_once(paths, STEP, "lqr_check.py", &[dump.as_os_str()])?;
    eprintln!(
        "bench-peers: lqr: {} schedule points, largest relative difference {} (tolerance {})",
        peer.get(STEP, "points")?,
        peer.get(STEP, "err_max")?,
        peer.get(STEP, "tol")?
    );
    Ok(peer)
}

// ---- report ----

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

pub(crate) fn report(f: &Forward, l: &Lagrangen) -> Result<String> {
    const STEP: &str = "report";
    let ns = |function: &str, imp: &str| -> Option<(f64, f64)> {
        f.ns.get(&(function.to_string(), imp.to_string())).copied()
    };
    let Some((id, _)) = ns("inverse_dynamics", "lagrangen") else {
        return fail(STEP, "no timing of lagrangen's inverse_dynamics");
    };
    let limit_note = format!(
        "did not finish in {} s",
        f.sympy.get(STEP, "lin_limit_s").unwrap_or("?")
    );
    let mut s = String::new();
    let _ = writeln!(s, "\n## Forward dynamics and linearisation\n");
    let _ = writeln!(
        s,
        "qdd = M⁻¹ (u − C − G a) (the biped has no actuators: B = I, u = tau) and, for \
         x = (q, qd), xdot = f(x, u) = (qd, qdd): A = ∂f/∂x (6 × 6) and Bx = ∂f/∂u (6 × 3), \
         exact. CasADi and sympy take M and h = tau at qdd = 0 from the inverse dynamics above, \
         solve M qdd = u − h symbolically (`ca.solve`, `M.LUsolve`, nothing simplified beyond \
         sympy's `expand` of tau) and differentiate that; lagrangen's `forward_dynamics` and \
         `linearize` are the generated header's (M factored once by a block LDLᵀ, one \
         division; the derivatives reuse that factorisation). Double precision only.\n"
    );
    let _ = writeln!(
        s,
        "| function | implementation | ns/eval f64 (median) | fastest round | ÷ lagrangen inverse_dynamics | lagrangen ÷ this | operations per evaluation |"
    );
    let _ = writeln!(s, "| --- | --- | ---: | ---: | ---: | ---: | --- |");
    let rows: [(&str, &str, &str, &str, String); 8] = [
        (
            "inverse_dynamics",
            "lagrangen",
            "lagrangen `inverse_dynamics` (the reference)",
            "inverse_dynamics",
            f.ops["inverse_dynamics"].clone(),
        ),
        (
            "forward_dynamics",
            "lagrangen",
            "lagrangen `forward_dynamics`",
            "forward_dynamics",
            f.ops["forward_dynamics"].clone(),
        ),
        (
            "forward_dynamics",
            "lagrangen-dynamics+gauss",
            "lagrangen `dynamics`, then 3 × 3 Gaussian elimination",
            "forward_dynamics",
            add_ops(&f.ops["dynamics"], ELIMINATION_OPS),
        ),
        (
            "forward_dynamics",
            "casadi",
            "CasADi (SX, `solve`, cse)",
            "forward_dynamics",
            f.casadi.get(STEP, "fd_ops")?.to_string(),
        ),
        (
            "forward_dynamics",
            "sympy",
            "sympy (`LUsolve`, cse)",
            "forward_dynamics",
            f.sympy.get(STEP, "fd_ops")?.to_string(),
        ),
        (
            "linearize",
            "lagrangen",
            "lagrangen `linearize`",
            "linearize",
            f.ops["linearize"].clone(),
        ),
        (
            "linearize",
            "casadi",
            "CasADi (`jacobian`, cse)",
            "linearize",
            f.casadi.get(STEP, "lin_ops")?.to_string(),
        ),
        (
            "linearize",
            "sympy",
            "sympy (`jacobian`, cse)",
            "linearize",
            if f.sympy_linearized() {
                f.sympy.get(STEP, "lin_ops")?.to_string()
            } else {
                "—".into()
            },
        ),
    ];
    for (function, imp, label, ours, ops) in &rows {
        let ours = ns(ours, "lagrangen").map(|(m, _)| m);
        match ns(function, imp) {
            Some((med, min)) => {
                let vs_ours = match (*function, *imp) {
                    ("inverse_dynamics", _) => "—".to_string(),
                    _ => ours.map_or("?".into(), |o| format!("{:.2}", o / med)),
                };
                let _ = writeln!(
                    s,
                    "| {function} | {label} | {med:.1} | {min:.1} | {:.2} | {vs_ours} | {ops} |",
                    med / id
                );
            }
            None => {
                let _ = writeln!(s, "| {function} | {label} | {limit_note} | | | | {ops} |");
            }
        }
    }
    let ratio = |a: (&str, &str), b: (&str, &str)| -> String {
        match (ns(a.0, a.1), ns(b.0, b.1)) {
            (Some((x, _)), Some((y, _))) => format!("{:.2}", x / y),
            _ => "?".into(),
        }
    };
    let _ = writeln!(
        s,
        "\nRatios of medians: forward_dynamics / inverse_dynamics {}, forward_dynamics / CasADi's \
         forward dynamics {}, linearize / inverse_dynamics {}, linearize / CasADi's \
         linearisation {}.",
        ratio(
            ("forward_dynamics", "lagrangen"),
            ("inverse_dynamics", "lagrangen")
        ),
        ratio(
            ("forward_dynamics", "lagrangen"),
            ("forward_dynamics", "casadi")
        ),
        ratio(
            ("linearize", "lagrangen"),
            ("inverse_dynamics", "lagrangen")
        ),
        ratio(("linearize", "lagrangen"), ("linearize", "casadi")),
    );

    let _ = writeln!(s, "\n### How the numbers were taken\n");
    let _ = writeln!(
        s,
        "- ns/eval: as for the inverse dynamics (median over {ROUNDS} interleaved rounds of the \
         mean over 1000 random states, the same seed and ranges, one out-of-line call per \
         evaluation, `gcc {}`), in `xtask/peers/forward_harness.c`, with random u in [−5, 5] \
         where that harness has qdd; inverse_dynamics is timed again there as the reference. \
         The Gaussian elimination is written by hand in the harness, without pivoting (M is \
         symmetric positive definite), one reciprocal per pivot; its operations are counted by \
         hand ({ELIMINATION_OPS} on top of `dynamics`). CasADi's calls pass the argument and \
         result pointer arrays.",
        CFLAGS.join(" ")
    );
    let _ = writeln!(
        s,
        "- operations: lagrangen's from the timed header's comment; CasADi's from each \
         Function's SX instructions; sympy's counted on the CSE'd expressions as printed (x^n as \
         n−1 products, x^−n as one division and n−1 products)."
    );

    let _ = writeln!(s, "\n### Agreement\n");
    let _ = writeln!(s, "| check | largest relative difference | tolerance |");
    let _ = writeln!(s, "| --- | ---: | ---: |");
    let (fd_tol, lin_tol) = &f.tol;
    for (function, what, err) in &f.checks {
        let (label, tol) = match (function.as_str(), what.as_str()) {
            ("forward_dynamics", "inverse_dynamics(forward_dynamics)") => (
                "lagrangen: inverse_dynamics(forward_dynamics(u)) against u".to_string(),
                fd_tol.clone(),
            ),
            ("forward_dynamics", "lagrangen-dynamics+gauss") => (
                "lagrangen `dynamics` + Gaussian elimination against `forward_dynamics`".into(),
                fd_tol.clone(),
            ),
            ("linearize", "lagrangen-qdd") => (
                "lagrangen `linearize`'s qdd against `forward_dynamics`".into(),
                fd_tol.clone(),
            ),
            ("forward_dynamics", peer) => (
                format!("{} forward dynamics against lagrangen", peer_name(peer)),
                fd_tol.clone(),
            ),
            ("linearize", peer) => (
                format!(
                    "{} linearisation (qdd, A and Bx) against lagrangen",
                    peer_name(peer)
                ),
                format!("{fd_tol} (qdd), {lin_tol} (A, Bx)"),
            ),
            _ => (format!("{function} {what}"), "?".into()),
        };
        let _ = writeln!(s, "| {label} | {err} | {tol} |");
    }
    if !f.sympy_linearized() {
        let _ = writeln!(
            s,
            "| sympy linearisation against lagrangen | not checked: it {limit_note} | |"
        );
    }
    let _ = writeln!(
        s,
        "\nOver the 1000 states at the default parameters and again at parameters scaled \
         randomly (0.5 to 1.5) per state; each entry relative to max(1, |lagrangen's|). The \
         1-norm condition number of M over these states is {} at the median and {} at most; \
         with rounding errors of the order of cond(M) × 1e-16 × |qdd|, the unscaled tolerances \
         hold with a wide margin, so none is scaled.",
        f.cond.1, f.cond.0
    );

    let _ = writeln!(s, "\n### Derivation and C\n");
    let _ = writeln!(
        s,
        "| tool | version | forward dynamics: derive + emit C, in-process (ms) | linearisation: derive + emit C, in-process (ms) | whole script, process (ms) | forward_dynamics operations | linearize operations |"
    );
    let _ = writeln!(s, "| --- | --- | ---: | ---: | ---: | --- | --- |");
    let _ = writeln!(
        s,
        "| lagrangen (`generate --c`: every function, f64 and f32, in one run) | {} | {:.2} | (the same run) | {:.1} | {} | {} |",
        l.version, l.generate_ms, l.generate_wall_ms, f.ops["forward_dynamics"], f.ops["linearize"]
    );
    let _ = writeln!(
        s,
        "| CasADi (SX + solve + jacobian + cse + CodeGenerator) | {} | {:.1} | {:.1} | {:.1} | {} | {} |",
        f.casadi.get(STEP, "version")?,
        f.casadi.ms(STEP, "fd_total_ms")?,
        f.casadi.ms(STEP, "lin_total_ms")?,
        f.casadi.wall_ms,
        f.casadi.get(STEP, "fd_ops")?,
        f.casadi.get(STEP, "lin_ops")?
    );
    let (sympy_lin_ms, sympy_lin_ops) = if f.sympy_linearized() {
        (
            format!("{:.1}", f.sympy.ms(STEP, "lin_total_ms")?),
            f.sympy.get(STEP, "lin_ops")?.to_string(),
        )
    } else {
        (limit_note.clone(), "—".into())
    };
    let _ = writeln!(
        s,
        "| sympy (expand + LUsolve + jacobian + cse + ccode) | {} | {:.1} | {sympy_lin_ms} | {:.1} | {} | {sympy_lin_ops} |",
        f.sympy.get(STEP, "version")?,
        f.sympy.ms(STEP, "fd_total_ms")?,
        f.sympy.wall_ms,
        f.sympy.get(STEP, "fd_ops")?,
    );
    let _ = writeln!(
        s,
        "\n- Each peer's median run of {} (fresh interpreters), timed inside the script after \
         `import`; each column from scratch (the Lagrangian, Euler–Lagrange, M and h, the solve; \
         then that function's own steps); the whole-script column is both functions with \
         interpreter start and import. lagrangen's `generate` derives and emits every function \
         of the header (coeffs, mass_matrix … forward_dynamics, linearize, in f64 and f32) in \
         one run, so its time covers both columns.",
        crate::bench_peers::PEER_RUNS
    );
    let _ = writeln!(
        s,
        "- CasADi: Lagrangian and Euler–Lagrange {} ms, M, h and solve {} ms, jacobians {} ms; \
         forward dynamics cse + Function {} ms, CodeGenerator {} ms; linearisation cse + \
         Function {} ms, CodeGenerator {} ms.",
        f.casadi.get(STEP, "derive_ms")?,
        f.casadi.get(STEP, "solve_ms")?,
        f.casadi.get(STEP, "jacobian_ms")?,
        f.casadi.get(STEP, "fd_function_ms")?,
        f.casadi.get(STEP, "fd_codegen_ms")?,
        f.casadi.get(STEP, "lin_function_ms")?,
        f.casadi.get(STEP, "lin_codegen_ms")?,
    );
    let sympy_lin = if f.sympy_linearized() {
        format!(
            "linearisation jacobian {} ms, cse {} ms, ccode {} ms, {} temporaries (limit {} s)",
            f.sympy.get(STEP, "lin_jacobian_ms")?,
            f.sympy.get(STEP, "lin_cse_ms")?,
            f.sympy.get(STEP, "lin_ccode_ms")?,
            f.sympy.get(STEP, "lin_temporaries")?,
            f.sympy.get(STEP, "lin_limit_s")?
        )
    } else {
        format!("the linearisation {limit_note}")
    };
    let _ = writeln!(
        s,
        "- sympy: Euler–Lagrange {} ms, expand {} ms, M, h and LUsolve {} ms; forward dynamics \
         cse {} ms, ccode {} ms, {} temporaries; {sympy_lin}.",
        f.sympy.get(STEP, "derive_ms")?,
        f.sympy.get(STEP, "simplify_ms")?,
        f.sympy.get(STEP, "solve_ms")?,
        f.sympy.get(STEP, "fd_cse_ms")?,
        f.sympy.get(STEP, "fd_ccode_ms")?,
        f.sympy.get(STEP, "fd_temporaries")?,
    );

    report_pinocchio(
        &mut s,
        f,
        ns("forward_dynamics", "lagrangen"),
        ns("linearize", "lagrangen"),
    )?;
    report_lqr(&mut s, &f.lqr)?;
    Ok(s)
}

fn peer_name(imp: &str) -> &str {
    match imp {
        "casadi" => "CasADi",
        "sympy" => "sympy",
        other => other,
    }
}

fn report_pinocchio(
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

fn report_lqr(s: &mut String, p: &Peer) -> Result<()> {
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
