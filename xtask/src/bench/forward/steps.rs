//! The steps of the forward-dynamics bench, in order, and what they measured.

use crate::bench::harness::{
    HEADER_DIR, Lagrangen, MODEL, Paths, Peer, ROUNDS, Result, compile_sources, echo, fail,
    header_ops, output, peer_script, printed, progress, script_once, show_rel, status,
};
use std::collections::HashMap;
use std::path::Path;
use std::process::Command;

/// Wall-clock seconds sympy's linearisation may take (jacobian, cse and C together),
/// unless `BENCH_PEERS_SYMPY_LIMIT_S` says otherwise.
const SYMPY_LIMIT_S: u32 = 120;
/// What forward_harness writes for pinocchio_biped.py, in the output directory.
const PINOCCHIO_STATES: &str = "pinocchio_states.txt";
/// What `wheel_legged_lqr --dump` writes for lqr_check.py, in the output directory.
const LQR_DUMP: &str = "lqr_design.json";
/// Where `lagrangen generate --trig inline` writes, under the output directory; the
/// file name is the libm header's, as `xtask/peers/lagrangen_inline.c` includes it.
pub(super) const INLINE_HEADER: &str = "inline/wheeled_biped.h";
/// The functions whose operation counts the tables show.
const COUNTED: [&str; 4] = [
    "inverse_dynamics",
    "dynamics",
    "forward_dynamics",
    "linearize",
];

/// The `sympy-forward` and `casadi-forward` steps.
pub(crate) fn scripts(paths: &Paths) -> Result<(Peer, Peer)> {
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
    pub(super) sympy: Peer,
    pub(super) casadi: Peer,
    /// (function, implementation) -> (median, min) ns per evaluation.
    pub(super) ns: HashMap<(String, String), (f64, f64)>,
    /// (function, check, largest relative error), in the harness's order.
    pub(super) checks: Vec<(String, String, String)>,
    /// The harness's tolerances: forward dynamics, linearisation.
    pub(super) tol: (String, String),
    /// Its tolerances of the inline header against the libm one: tau and qdd, A and Bx,
    /// the sin/cos-only entries.
    pub(super) inline_tol: (String, String, String),
    /// Set when the inline header's operation counts differ from the timed libm header's.
    pub(super) inline_ops_note: Option<String>,
    /// cond₁(M) over the checked states: largest, median.
    pub(super) cond: (String, String),
    pub(crate) compile_commands: Vec<String>,
    /// Pinocchio's results, or why it did not run.
    pub(super) pinocchio: std::result::Result<Peer, String>,
    pub(super) lqr: Peer,
    /// Operation counts from the timed header's comment.
    pub(super) ops: HashMap<&'static str, String>,
}

impl Forward {
    /// Whether sympy's linearisation finished within its limit.
    pub(super) fn sympy_linearized(&self) -> bool {
        self.sympy.results.get("lin_status").map(String::as_str) == Some("done")
    }
}

pub(crate) fn run(
    paths: &Paths,
    lagrangen: &Lagrangen,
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

    progress(
        "lagrangen-inline",
        "the header with inline sin/cos, `generate --trig inline`",
    );
    let (generate_command, inline_header) = inline_header(paths, lagrangen)?;

    progress("compile-forward", "gcc the forward-dynamics harness");
    let sources = [
        (paths.peers.join("forward_harness.c"), true),
        (paths.peers.join("lagrangen_inline.c"), true),
        (paths.out.join("sympy_forward.c"), false),
        (paths.out.join("casadi_forward.c"), false),
        (paths.out.join("casadi_linearize.c"), false),
    ];
    let (exe, mut compile_commands) =
        compile_sources(paths, "compile-forward", &sources, "forward_harness")?;
    compile_commands.insert(0, generate_command);

    progress(
        "forward-harness",
        "agreement check and timing, states for Pinocchio",
    );
    let states = paths.out.join(PINOCCHIO_STATES);
    let HarnessOutput {
        ns,
        checks,
        tol,
        inline_tol,
        cond,
    } = run_harness(&exe, &states)?;
    // 8 implementations (7 without sympy's linearisation), 3 with inline sin/cos, 3 of
    // sin/cos alone.
    let expected = if sympy.results["lin_status"] == "done" {
        14
    } else {
        13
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

    let (ops, inline_ops_note) = counted_ops(paths, &inline_header)?;
    Ok(Forward {
        sympy,
        casadi,
        ns,
        checks,
        tol,
        inline_tol,
        inline_ops_note,
        cond,
        compile_commands,
        pinocchio,
        lqr,
        ops,
    })
}

/// The operation counts the tables show, from the timed header's comment; and a
/// note when the inline header (of the working tree) counts differently.
fn counted_ops(
    paths: &Paths,
    inline_header: &str,
) -> Result<(HashMap<&'static str, String>, Option<String>)> {
    let header = std::fs::read_to_string(paths.root.join(HEADER_DIR).join("wheeled_biped.h"))
        .unwrap_or_default();
    let mut ops = HashMap::new();
    let mut differ = Vec::new();
    for name in COUNTED {
        let inline = header_ops(inline_header, name);
        if inline != header_ops(&header, name) {
            differ.push(format!(
                "{name} {} in the inline header",
                inline.as_deref().unwrap_or("(none)")
            ));
        }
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
    let inline_ops_note = (!differ.is_empty()).then(|| {
        format!(
            "the inline header, generated by the working tree's lagrangen, counts other operations \
             than the timed {HEADER_DIR}/wheeled_biped.h: {} (regenerate to compare like with like)",
            differ.join(", ")
        )
    });
    if let Some(note) = &inline_ops_note {
        eprintln!("bench-peers: lagrangen-inline: {note}");
    }
    Ok((ops, inline_ops_note))
}

/// `lagrangen generate MODEL --trig inline --c target/bench-peers/inline/wheeled_biped.h`
/// with the release binary of the `lagrangen` step; the command as shown and the header.
fn inline_header(paths: &Paths, l: &Lagrangen) -> Result<(String, String)> {
    const STEP: &str = "lagrangen-inline";
    let header = paths.out.join(INLINE_HEADER);
    if let Some(dir) = header.parent()
        && let Err(e) = std::fs::create_dir_all(dir)
    {
        return fail(STEP, format!("cannot create {}: {e}", dir.display()));
    }
    let _ = std::fs::remove_file(&header);
    let mut cmd = Command::new(&l.exe);
    cmd.args(["generate", MODEL, "--trig", "inline", "--c"])
        .arg(&header)
        .current_dir(&paths.root);
    let shown = show_rel(&paths.root, &cmd);
    output(STEP, &mut cmd)?;
    match std::fs::read_to_string(&header) {
        Ok(text) if text.contains("_sincos(") => Ok((shown, text)),
        Ok(_) => fail(
            STEP,
            format!(
                "{} has no inline sincos: did `--trig inline` take effect?",
                header.display()
            ),
        ),
        Err(e) => fail(
            STEP,
            format!("`{shown}` wrote no readable {}: {e}", header.display()),
        ),
    }
}

struct HarnessOutput {
    ns: HashMap<(String, String), (f64, f64)>,
    checks: Vec<(String, String, String)>,
    tol: (String, String),
    inline_tol: (String, String, String),
    cond: (String, String),
}

fn run_harness(exe: &Path, states: &Path) -> Result<HarnessOutput> {
    const STEP: &str = "forward-harness";
    let (stdout, stderr) = output(STEP, Command::new(exe).arg(ROUNDS.to_string()).arg(states))?;
    echo(&stderr);
    let lines = printed(STEP, &stdout)?;
    let mut checks = Vec::new();
    let mut tol = None;
    let mut inline_tol = None;
    let mut cond = None;
    for w in &lines.other {
        match w.as_slice() {
            ["check", function, what, err] => {
                checks.push((function.to_string(), what.to_string(), err.to_string()));
            }
            ["tol", fd, lin] => tol = Some((fd.to_string(), lin.to_string())),
            ["tol-inline", fd, lin, trig] => {
                inline_tol = Some((fd.to_string(), lin.to_string(), trig.to_string()));
            }
            ["cond", max, med] => cond = Some((max.to_string(), med.to_string())),
            _ => {}
        }
    }
    let (Some(tol), Some(inline_tol), Some(cond)) = (tol, inline_tol, cond) else {
        return fail(
            STEP,
            format!("the harness printed no `tol`, `tol-inline` or `cond` line:\n{stdout}"),
        );
    };
    if !states.is_file() {
        return fail(STEP, format!("the harness wrote no {}", states.display()));
    }
    Ok(HarnessOutput {
        ns: lines.ns,
        checks,
        tol,
        inline_tol,
        cond,
    })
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
