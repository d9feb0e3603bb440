//! The inverse-dynamics bench of `cargo xtask bench-peers`: lagrangen's wheeled
//! biped next to the same inverse dynamics derived with sympy and with CasADi.
//!
//! - `sympy`, `casadi`: `xtask/peers/{sympy,casadi}_biped.py` derive the biped and
//!   write C into `target/bench-peers/`, reporting their own timings.
//! - `compile`, `harness`: `xtask/peers/harness.c` with `gcc -O2` against
//!   `generated/include/wheeled_biped.h` and the peers' C; it checks that all three
//!   agree and times them.

use super::harness::{
    CFLAGS, LAGRANGEN_RUNS, Lagrangen, MODEL, PEER_RUNS, Paths, Peer, ROUNDS, Result, add_ops,
    compile_sources, echo, fail, output, peer_script, printed, progress,
};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

/// What the inverse-dynamics table shows, besides the lagrangen step's numbers.
pub(crate) struct Inverse {
    sympy: Peer,
    casadi: Peer,
    timing: Timing,
    pub(crate) compile_commands: Vec<String>,
}

/// The `sympy` and `casadi` steps.
pub(crate) fn scripts(paths: &Paths) -> Result<(Peer, Peer)> {
    progress("sympy", "derivation and C with sympy");
    let sympy = peer_script(paths, "sympy", "sympy_biped.py", &[])?;
    progress("casadi", "derivation and C with CasADi");
    let casadi = peer_script(paths, "casadi", "casadi_biped.py", &[])?;
    Ok((sympy, casadi))
}

/// The `compile` and `harness` steps, with the peers' results.
pub(crate) fn run(paths: &Paths, (sympy, casadi): (Peer, Peer)) -> Result<Inverse> {
    progress("compile", "gcc the timing harness");
    let (harness, compile_commands) = compile(paths)?;
    progress("harness", "agreement check and timing");
    let timing = run_harness(&harness)?;
    Ok(Inverse {
        sympy,
        casadi,
        timing,
        compile_commands,
    })
}

fn compile(paths: &Paths) -> Result<(PathBuf, Vec<String>)> {
    let sources = [
        (paths.peers.join("harness.c"), true),
        (paths.out.join("sympy_biped.c"), false),
        (paths.out.join("casadi_biped.c"), false),
        (paths.out.join("casadi_biped_f32.c"), false),
    ];
    compile_sources(paths, "compile", &sources, "harness")
}

/// ns per evaluation: (precision, implementation) -> (median, min); and the agreement
/// check's largest relative error per (precision, implementation).
struct Timing {
    ns: HashMap<(String, String), (f64, f64)>,
    max_err: Vec<(String, String, String)>,
}

fn run_harness(exe: &Path) -> Result<Timing> {
    const STEP: &str = "harness";
    let (stdout, stderr) = output(STEP, Command::new(exe).arg(ROUNDS.to_string()))?;
    echo(&stderr);
    let lines = printed(STEP, &stdout)?;
    let mut max_err = Vec::new();
    for w in &lines.other {
        if let ["check", prec, imp, err] = w.as_slice() {
            max_err.push((prec.to_string(), imp.to_string(), err.to_string()));
        }
    }
    if lines.ns.len() != 8 {
        return fail(
            STEP,
            format!("expected 8 timings, got {}:\n{stdout}", lines.ns.len()),
        );
    }
    Ok(Timing {
        ns: lines.ns,
        max_err,
    })
}

/// The inverse-dynamics table and how its numbers were taken.
pub(crate) fn report(r: &Inverse, l: &Lagrangen) -> Result<String> {
    let mut s = table(r, l)?;
    method(&mut s, r, l)?;
    Ok(s)
}

const STEP: &str = "report";

impl Inverse {
    /// The median ns per evaluation of `imp` at `prec`, as shown.
    fn ns(&self, prec: &str, imp: &str) -> String {
        self.timing
            .ns
            .get(&(prec.to_string(), imp.to_string()))
            .map_or("?".into(), |(med, _)| format!("{med:.1}"))
    }
}

fn table(r: &Inverse, l: &Lagrangen) -> Result<String> {
    let ns = |prec: &str, imp: &str| r.ns(prec, imp);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Peer benchmark: wheeled biped inverse dynamics, forward dynamics and linearisation\n"
    );
    let _ = writeln!(
        s,
        "tau = M(q, r) qdd + C(q, qd, r, rd) + G(q, r) a for `{MODEL}` (3 joints, prescribed base \
         angle, 11 parameters), derived from the same Lagrangian by each tool and emitted as C.\n"
    );
    let _ = writeln!(
        s,
        "| tool | version | derive + emit C, in-process (ms) | same, whole process (ms) | ns/eval f64 | ns/eval f32 | operations per evaluation |"
    );
    let _ = writeln!(s, "| --- | --- | ---: | ---: | ---: | ---: | --- |");
    let _ = writeln!(
        s,
        "| lagrangen (k = coeffs(params) once) | {} | {:.2} | {:.1} | {} | {} | {} |",
        l.version,
        l.generate_ms,
        l.generate_wall_ms,
        ns("f64", "lagrangen"),
        ns("f32", "lagrangen"),
        l.ops
    );
    let _ = writeln!(
        s,
        "| lagrangen, coeffs(params) every evaluation | | | | {} | {} | {} |",
        ns("f64", "lagrangen+coeffs"),
        ns("f32", "lagrangen+coeffs"),
        add_ops(&l.ops, &l.coeffs_ops)
    );
    let _ = writeln!(
        s,
        "| sympy (expand + cse + ccode) | {} | {:.1} | {:.1} | {} | {} | {} |",
        r.sympy.get(STEP, "version")?,
        r.sympy.ms(STEP, "total_ms")?,
        r.sympy.wall_ms,
        ns("f64", "sympy"),
        ns("f32", "sympy"),
        r.sympy.get(STEP, "ops")?
    );
    let _ = writeln!(
        s,
        "| CasADi (SX + cse + CodeGenerator) | {} | {:.1} | {:.1} | {} | {} | {} |",
        r.casadi.get(STEP, "version")?,
        r.casadi.ms(STEP, "total_ms")?,
        r.casadi.wall_ms,
        ns("f64", "casadi"),
        ns("f32", "casadi"),
        r.casadi.get(STEP, "ops")?
    );
    Ok(s)
}

fn method(s: &mut String, r: &Inverse, l: &Lagrangen) -> Result<()> {
    let stages: Vec<String> = l
        .stages
        .iter()
        .map(|(n, ms)| format!("{n} {ms:.2} ms"))
        .collect();
    let _ = writeln!(s, "\n## How the numbers were taken\n");
    let _ = writeln!(
        s,
        "- ns/eval: median over {ROUNDS} interleaved rounds (order rotated each round) of the \
         mean over 1000 random states (fixed seed), default parameters, one out-of-line call per \
         evaluation; `gcc {}`, no `-march`, no `-ffast-math`.",
        CFLAGS.join(" ")
    );
    let mins: Vec<String> = ["lagrangen", "lagrangen+coeffs", "sympy", "casadi"]
        .iter()
        .flat_map(|imp| ["f64", "f32"].map(|p| (p, *imp)))
        .filter_map(|(p, imp)| {
            r.timing
                .ns
                .get(&(p.to_string(), imp.to_string()))
                .map(|(_, min)| format!("{imp} {p} {min:.1}"))
        })
        .collect();
    let _ = writeln!(s, "- fastest round (ns/eval): {}.", mins.join(", "));
    let _ = writeln!(
        s,
        "- derive + emit C: lagrangen is the median of {LAGRANGEN_RUNS} runs of \
         `lagrangen generate {MODEL} --c OUT.h` (release build; its own `done in` time: parse, \
         derive, program, render both f64 and f32, write); `lagrangen check` stages (median): {}. \
         sympy and CasADi: the median of {PEER_RUNS} runs of each script, each in a fresh \
         interpreter, timed inside the script after `import` (derivation, simplification, CSE, \
         C for f64 and f32, writing the files); the whole-process column is that run's wall time \
         with interpreter start and import.",
        stages.join(", ")
    );
    let _ = writeln!(
        s,
        "- sympy {:.0} ms: Euler–Lagrange {} ms, expand {} ms, cse {} ms, ccode {} ms; {} temporaries. \
         CasADi {:.0} ms: SX Lagrangian and Euler–Lagrange {} ms, cse + Function {} ms, \
         CodeGenerator {} ms.",
        r.sympy.ms(STEP, "total_ms")?,
        r.sympy.get(STEP, "derive_ms")?,
        r.sympy.get(STEP, "simplify_ms")?,
        r.sympy.get(STEP, "cse_ms")?,
        r.sympy.get(STEP, "ccode_ms")?,
        r.sympy.get(STEP, "temporaries")?,
        r.casadi.ms(STEP, "total_ms")?,
        r.casadi.get(STEP, "derive_ms")?,
        r.casadi.get(STEP, "function_ms")?,
        r.casadi.get(STEP, "codegen_ms")?,
    );
    let _ = writeln!(
        s,
        "- operations: lagrangen's from the timed header's comment (the same as `lagrangen check`); sympy's counted on the CSE'd \
         expressions (x^n as n-1 products); CasADi's from the Function's SX instructions. \
         CasADi's float code keeps double literals and calls double `sin`/`cos`."
    );
    if let Some(note) = &l.ops_note {
        let _ = writeln!(s, "- note: {note}.");
    }
    let errs: Vec<String> = r
        .timing
        .max_err
        .iter()
        .map(|(p, imp, e)| format!("{imp} {p} {e}"))
        .collect();
    let _ = writeln!(
        s,
        "- agreement (checked before timing, at the default and at randomly scaled parameters; \
         f64 tolerance 1e-9, f32 1e-3, relative to max(1, |tau|) of lagrangen f64): largest \
         error {}.",
        errs.join(", ")
    );
    Ok(())
}
