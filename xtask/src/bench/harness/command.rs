//! Running the steps' commands: a failed step and its message, the output
//! directory's paths, progress on stderr, a command run to completion (its output
//! captured, or passed through), and C sources compiled and linked with gcc.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The model every peer bench derives.
pub(crate) const MODEL: &str = "model/wheeled_biped.toml";
/// Where the timed header (the committed one) lives.
pub(crate) const HEADER_DIR: &str = "generated/include";
pub(crate) const CFLAGS: &[&str] = &["-O2", "-std=c11"];
/// Timing rounds of the C harnesses (the median over rounds is reported).
pub(crate) const ROUNDS: usize = 31;

/// A failed step: its name and what went wrong.
pub(crate) struct Failure {
    pub(crate) step: &'static str,
    pub(crate) message: String,
}

pub(crate) type Result<T> = std::result::Result<T, Failure>;

pub(crate) fn fail<T>(step: &'static str, message: impl Into<String>) -> Result<T> {
    Err(Failure {
        step,
        message: message.into(),
    })
}

/// The workspace root, the output directory under `target/bench-peers`, the peer
/// scripts and sources in `xtask/peers`, and the venv's Python.
pub(crate) struct Paths {
    pub(crate) root: PathBuf,
    pub(crate) out: PathBuf,
    pub(crate) peers: PathBuf,
    pub(crate) python: PathBuf,
}

impl Paths {
    /// The paths, with the output directory created (a failure of the `venv` step,
    /// the first that writes there).
    pub(crate) fn new() -> Result<Paths> {
        let root = crate::root();
        let out = root.join("target/bench-peers");
        let paths = Paths {
            peers: root.join("xtask/peers"),
            python: out.join("venv/bin/python"),
            out,
            root,
        };
        if let Err(e) = std::fs::create_dir_all(&paths.out) {
            return fail(
                "venv",
                format!("cannot create {}: {e}", paths.out.display()),
            );
        }
        Ok(paths)
    }

    /// `p` relative to the workspace root, as the reports show it.
    pub(crate) fn rel(&self, p: &Path) -> String {
        p.strip_prefix(&self.root)
            .unwrap_or(p)
            .display()
            .to_string()
    }
}

pub(crate) fn progress(step: &str, what: &str) {
    eprintln!("bench-peers: [{step}] {what}");
}

/// Passes a command's stderr on to ours, when it said anything.
pub(crate) fn echo(stderr: &str) {
    if !stderr.trim().is_empty() {
        eprintln!("{}", stderr.trim_end());
    }
}

/// Runs a command to completion, capturing stdout and stderr; a spawn failure or a
/// non-zero exit fails `step`, showing the command and its stderr.
pub(crate) fn output(step: &'static str, cmd: &mut Command) -> Result<(String, String)> {
    let shown = show(cmd);
    let out = match cmd.stdin(Stdio::null()).output() {
        Ok(o) => o,
        Err(e) => return fail(step, format!("cannot run `{shown}`: {e}")),
    };
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    if !out.status.success() {
        return fail(
            step,
            format!(
                "`{shown}` exited with {}\n--- stderr ---\n{}\n--- stdout ---\n{}",
                out.status,
                tail(&stderr, 60),
                tail(&stdout, 30)
            ),
        );
    }
    Ok((stdout, stderr))
}

/// Runs a command with its output going to our stderr (for pip and cargo's progress).
pub(crate) fn status(step: &'static str, cmd: &mut Command) -> Result<()> {
    let shown = show(cmd);
    match cmd.stdin(Stdio::null()).stdout(std::io::stderr()).status() {
        Ok(s) if s.success() => Ok(()),
        Ok(s) => fail(step, format!("`{shown}` exited with {s}")),
        Err(e) => fail(step, format!("cannot run `{shown}`: {e}")),
    }
}

fn show(cmd: &Command) -> String {
    std::iter::once(cmd.get_program())
        .chain(cmd.get_args())
        .map(|a| a.to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join(" ")
}

/// The command as run from the workspace root, for the reports.
pub(crate) fn show_rel(root: &Path, cmd: &Command) -> String {
    let root = format!("{}/", root.display());
    show(cmd).replace(&root, "")
}

fn tail(s: &str, lines: usize) -> String {
    let all: Vec<&str> = s.lines().collect();
    all[all.len().saturating_sub(lines)..].join("\n")
}

/// Compiles each (source, ours) to an object in the output directory (ours with
/// warnings on) and links them into `exe`; returns it and the commands, as run.
pub(crate) fn compile_sources(
    paths: &Paths,
    step: &'static str,
    sources: &[(PathBuf, bool)],
    exe: &str,
) -> Result<(PathBuf, Vec<String>)> {
    let gcc = std::env::var("CC").unwrap_or_else(|_| "gcc".into());
    let include = paths.root.join(HEADER_DIR);
    let mut commands = Vec::new();
    let mut objects = Vec::new();
    for (src, ours) in sources {
        let obj = paths
            .out
            .join(src.file_name().unwrap_or_default())
            .with_extension("o");
        let mut cmd = Command::new(&gcc);
        cmd.args(CFLAGS);
        if *ours {
            cmd.args(["-Wall", "-Wextra"]);
        }
        cmd.arg("-I")
            .arg(&include)
            .arg("-I")
            .arg(&paths.out)
            .arg("-c")
            .arg(src)
            .arg("-o")
            .arg(&obj)
            .current_dir(&paths.root);
        commands.push(show_rel(&paths.root, &cmd));
        let (_, stderr) = output(step, &mut cmd)?;
        if *ours {
            echo(&stderr);
        }
        objects.push(obj);
    }
    let exe = paths.out.join(exe);
    let mut cmd = Command::new(&gcc);
    cmd.args(&objects)
        .arg("-lm")
        .arg("-o")
        .arg(&exe)
        .current_dir(&paths.root);
    commands.push(show_rel(&paths.root, &cmd));
    output(step, &mut cmd)?;
    Ok((exe, commands))
}
