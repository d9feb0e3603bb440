//! The forward-dynamics tables: lagrangen's forward dynamics and linearisation
//! next to CasADi's and sympy's, and the inline sin/cos; then Pinocchio's and the
//! LQR's sections (in `peer_report.rs`).

use super::peer_report::{report_lqr, report_pinocchio};
use super::steps::{Forward, INLINE_HEADER};
use crate::bench::harness::{CFLAGS, Lagrangen, MODEL, PEER_RUNS, ROUNDS, Result, add_ops, fail};
use std::fmt::Write as _;

/// forward_harness.c's `lg_gauss` after `dynamics`, counted by hand: the right-hand
/// side u − C − G a (12 add, 9 mul) and the 3×3 elimination without pivoting, one
/// reciprocal per pivot (11 add, 17 mul, 3 div).
const ELIMINATION_OPS: &str = "23 add, 26 mul, 0 neg, 3 div, 0 sin, 0 cos";

/// The forward-dynamics tables, their notes, Pinocchio's and the LQR's.
pub(crate) fn report(f: &Forward, l: &Lagrangen) -> Result<String> {
    let mut s = String::new();
    table(&mut s, f)?;
    ratios(&mut s, f);
    report_trig(&mut s, f)?;
    method(&mut s);
    agreement(&mut s, f);
    derivation(&mut s, f, l)?;
    report_pinocchio(
        &mut s,
        f,
        f.timing("forward_dynamics", "lagrangen"),
        f.timing("linearize", "lagrangen"),
    )?;
    report_lqr(&mut s, &f.lqr)?;
    Ok(s)
}

const STEP: &str = "report";

impl Forward {
    /// (median, fastest round) ns per evaluation of `function` by `imp`.
    fn timing(&self, function: &str, imp: &str) -> Option<(f64, f64)> {
        self.ns
            .get(&(function.to_string(), imp.to_string()))
            .copied()
    }

    /// What the tables say where sympy's linearisation is missing.
    fn limit_note(&self) -> String {
        format!(
            "did not finish in {} s",
            self.sympy.get(STEP, "lin_limit_s").unwrap_or("?")
        )
    }
}

/// A row of the forward table: (function, implementation, label, the lagrangen
/// function it is compared with, operations).
type Row = (
    &'static str,
    &'static str,
    &'static str,
    &'static str,
    String,
);

/// The forward-dynamics and linearisation table.
fn table(s: &mut String, f: &Forward) -> Result<()> {
    let ns = |function: &str, imp: &str| f.timing(function, imp);
    let Some((id, _)) = ns("inverse_dynamics", "lagrangen") else {
        return fail(STEP, "no timing of lagrangen's inverse_dynamics");
    };
    let limit_note = f.limit_note();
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
    for (function, imp, label, ours, ops) in &rows(f)? {
        let ours = ns(ours, "lagrangen").map(|(m, _)| m);
        match ns(function, imp) {
            Some((med, min)) => {
                let vs_ours = match (*function, *imp) {
                    ("inverse_dynamics", "lagrangen") => "—".to_string(),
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
    Ok(())
}

fn rows(f: &Forward) -> Result<[Row; 11]> {
    let inline_ops =
        |name: &str| format!("{} (sin, cos: the header's own polynomials)", f.ops[name]);
    Ok([
        (
            "inverse_dynamics",
            "lagrangen",
            "lagrangen `inverse_dynamics` (the reference)",
            "inverse_dynamics",
            f.ops["inverse_dynamics"].clone(),
        ),
        (
            "inverse_dynamics",
            "lagrangen-inline",
            "lagrangen `inverse_dynamics`, inline sin/cos",
            "inverse_dynamics",
            inline_ops("inverse_dynamics"),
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
            "lagrangen-inline",
            "lagrangen `forward_dynamics`, inline sin/cos",
            "forward_dynamics",
            inline_ops("forward_dynamics"),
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
            "lagrangen-inline",
            "lagrangen `linearize`, inline sin/cos",
            "linearize",
            inline_ops("linearize"),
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
    ])
}

/// The ratios of the medians, with libm and with inline sin/cos.
fn ratios(s: &mut String, f: &Forward) {
    let ns = |function: &str, imp: &str| f.timing(function, imp);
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
    let _ = writeln!(
        s,
        "\nThe same with lagrangen's inline sin/cos (libm in brackets): forward_dynamics / \
         inverse_dynamics, both inline, {} ({}); forward_dynamics / CasADi's forward dynamics {} \
         ({}); linearize / inverse_dynamics, both inline, {} ({}); linearize / CasADi's \
         linearisation {} ({}).",
        ratio(
            ("forward_dynamics", "lagrangen-inline"),
            ("inverse_dynamics", "lagrangen-inline")
        ),
        ratio(
            ("forward_dynamics", "lagrangen"),
            ("inverse_dynamics", "lagrangen")
        ),
        ratio(
            ("forward_dynamics", "lagrangen-inline"),
            ("forward_dynamics", "casadi")
        ),
        ratio(
            ("forward_dynamics", "lagrangen"),
            ("forward_dynamics", "casadi")
        ),
        ratio(
            ("linearize", "lagrangen-inline"),
            ("inverse_dynamics", "lagrangen-inline")
        ),
        ratio(
            ("linearize", "lagrangen"),
            ("inverse_dynamics", "lagrangen")
        ),
        ratio(("linearize", "lagrangen-inline"), ("linearize", "casadi")),
        ratio(("linearize", "lagrangen"), ("linearize", "casadi")),
    );
    let _ = writeln!(
        s,
        "\nCasADi's and sympy's generated C calls the C library's `sin` and `cos` (gcc fuses a \
         pair into one `sincos` call where it can), as lagrangen's default header does: the \
         lagrangen rows without \"inline\" are the like-for-like comparison with them. The inline \
         rows time the header that `lagrangen generate --trig inline` writes (README, \"Inline \
         sine and cosine\"), the same code with the header's own branch-free sin/cos in place of \
         the calls: an option of lagrangen's output, not something the peers' code was given."
    );
}

fn method(s: &mut String) {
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
        "- inline sin/cos: `lagrangen generate {MODEL} --trig inline --c \
         target/bench-peers/{INLINE_HEADER}` with the release binary timed above; that header has \
         the libm header's names, so `xtask/peers/lagrangen_inline.c` includes it in a translation \
         unit of its own (the same flags) and wraps its functions in external ones, one \
         out-of-line call per evaluation like the harness's noipa wrappers of the libm header. \
         Its operation counts are the header's comment, which counts each inline pair as one sin \
         and one cos."
    );
    let _ = writeln!(
        s,
        "- operations: lagrangen's from the timed header's comment; CasADi's from each \
         Function's SX instructions; sympy's counted on the CSE'd expressions as printed (x^n as \
         n−1 products, x^−n as one division and n−1 products)."
    );
}

/// The agreement checks, against their tolerances.
fn agreement(s: &mut String, f: &Forward) {
    let limit_note = f.limit_note();
    let _ = writeln!(s, "\n### Agreement\n");
    let _ = writeln!(s, "| check | largest relative difference | tolerance |");
    let _ = writeln!(s, "| --- | ---: | ---: |");
    let (inline_fd_tol, inline_lin_tol, _) = &f.inline_tol;
    for (function, what, err) in &f.checks {
        let (label, tol) = check_label(function, what, &f.tol, &f.inline_tol);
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
    let _ = writeln!(
        s,
        "\nThe inline header's `coeffs` gives k bit for bit equal to the libm header's at every \
         parameter set (the harness stops otherwise), and its functions are the libm header's \
         with each sin/cos pair computed in the header (about 1e-16 absolute from libm's, \
         README); tau and qdd are checked against the libm header's within {inline_fd_tol}, A \
         and Bx within {inline_lin_tol}, relative to max(1, |libm's|); the sin/cos-only entry \
         over the default-parameter pass only (it has no parameters)."
    );
    if let Some(note) = &f.inline_ops_note {
        let _ = writeln!(s, "\nNote: {note}.");
    }
}

/// A check's label and tolerance, from the harness's `check FUNCTION WHAT` and its
/// tolerances (forward dynamics, linearisation; and of the inline header: tau and
/// qdd, A and Bx, the sin/cos-only entries).
fn check_label(
    function: &str,
    what: &str,
    (fd_tol, lin_tol): &(String, String),
    (inline_fd_tol, inline_lin_tol, trig_tol): &(String, String, String),
) -> (String, String) {
    match (function, what) {
        ("forward_dynamics", "inverse_dynamics(forward_dynamics)") => (
            "lagrangen: inverse_dynamics(forward_dynamics(u)) against u".to_string(),
            fd_tol.clone(),
        ),
        ("forward_dynamics", "lagrangen-dynamics+gauss") => (
            "lagrangen `dynamics` + Gaussian elimination against `forward_dynamics`".into(),
            fd_tol.clone(),
        ),
        ("inverse_dynamics", "lagrangen-inline") => (
            "lagrangen `inverse_dynamics`, inline sin/cos, against libm's".into(),
            inline_fd_tol.clone(),
        ),
        ("forward_dynamics", "lagrangen-inline") => (
            "lagrangen `forward_dynamics`, inline sin/cos, against libm's".into(),
            inline_fd_tol.clone(),
        ),
        ("linearize", "lagrangen-inline-qdd") => (
            "lagrangen `linearize`, inline sin/cos: qdd against libm's".into(),
            inline_fd_tol.clone(),
        ),
        ("linearize", "lagrangen-inline") => (
            "lagrangen `linearize`, inline sin/cos: A and Bx against libm's".into(),
            inline_lin_tol.clone(),
        ),
        ("trig", "inline") => (
            "the three sin/cos pairs alone, inline against libm (sin + cos of each angle)".into(),
            trig_tol.clone(),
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
    }
}

/// Derivation and C: each tool's time to derive and emit the forward dynamics and
/// the linearisation.
fn derivation(s: &mut String, f: &Forward, l: &Lagrangen) -> Result<()> {
    let limit_note = f.limit_note();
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
        PEER_RUNS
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

    Ok(())
}

/// The three sin/cos pairs alone, against lagrangen's forward_dynamics.
fn report_trig(s: &mut String, f: &Forward) -> Result<()> {
    const STEP: &str = "report";
    let ns = |function: &str, imp: &str| -> Result<f64> {
        match f.ns.get(&(function.to_string(), imp.to_string())) {
            Some((med, _)) => Ok(*med),
            None => fail(STEP, format!("no timing of `{function} {imp}`")),
        }
    };
    let fd = ns("forward_dynamics", "lagrangen")?;
    let fd_inline = ns("forward_dynamics", "lagrangen-inline")?;
    let fd_casadi = ns("forward_dynamics", "casadi")?;
    let fd_sympy = ns("forward_dynamics", "sympy")?;
    let _ = writeln!(s, "\n### The trigonometry alone\n");
    let _ = writeln!(
        s,
        "| entry | ns/eval f64 (median) | fastest round | share of the forward dynamics | of | what is timed |"
    );
    let _ = writeln!(s, "| --- | ---: | ---: | ---: | --- | --- |");
    let (libm, absolute, inline) = (
        ns("trig", "libm")?,
        ns("trig", "libm-absolute")?,
        ns("trig", "inline")?,
    );
    for (imp, label, share, of, what) in [
        (
            "libm",
            "the three sin/cos pairs alone (libm sincos)",
            format!("{:.2}", libm / fd),
            format!("lagrangen `forward_dynamics` ({fd:.1} ns)"),
            "sin and cos of r[0] + q[0], q[1] and q[2], the angles of lagrangen's functions; gcc \
             fuses each pair into one `sincos` call, as it does in them: 3 calls",
        ),
        (
            "libm-absolute",
            "the three sin/cos pairs of CasADi's and sympy's angles alone (libm sincos)",
            format!("{:.2}, {:.2}", absolute / fd_casadi, absolute / fd_sympy),
            format!("CasADi's ({fd_casadi:.1} ns), sympy's ({fd_sympy:.1} ns)"),
            "sin and cos of the absolute angles φ1 = r[0] + q[0], φ2 = φ1 + q[1], φ3 = φ2 + q[2] \
             (up to 4π in magnitude here), which CasADi's and sympy's code takes them of; this \
             entry makes 3 `sincos` calls (gcc need not fuse every pair in the peers' code)",
        ),
        (
            "inline",
            "the three sin/cos pairs alone (inline sin/cos)",
            format!("{:.2}", inline / fd_inline),
            format!("lagrangen `forward_dynamics`, inline sin/cos ({fd_inline:.1} ns)"),
            "the first row's angles with the inline header's `wheeled_biped_sincos`, no call",
        ),
    ] {
        let med = ns("trig", imp)?;
        let min = f.ns[&("trig".to_string(), imp.to_string())].1;
        let _ = writeln!(
            s,
            "| {label} | {med:.1} | {min:.1} | {share} | {of} | {what} |"
        );
    }
    let _ = writeln!(
        s,
        "\nEach entry is a noipa function of its own, called once per state in the same loop and \
         interleaved rounds as the functions above, adding sin and cos of each angle into its \
         three results, which the loop accumulates; so it has the same call and loop overhead as \
         the rows above. The shares do not split the forward dynamics exactly: inside it, the \
         processor overlaps the trigonometry with the arithmetic that does not wait for it. \
         lagrangen's `forward_dynamics` minus the sin/cos entry is {:.1} ns with libm and {:.1} ns \
         inline, for the same remaining arithmetic.",
        fd - libm,
        fd_inline - inline
    );
    Ok(())
}

fn peer_name(imp: &str) -> &str {
    match imp {
        "casadi" => "CasADi",
        "sympy" => "sympy",
        other => other,
    }
}
