//! The Python side of the peer benches: the virtual environment with the pins of
//! `xtask/peers/requirements.txt` (reused when it already has them; the pins
//! marked `# optional` may fail to install, and the steps that need them then say
//! so), and the peer scripts run in it, each printing `result KEY VALUE` lines.

use super::command::{Paths, Result, fail, output, status};
use std::collections::HashMap;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Instant;

/// Runs of each peer script (fresh processes); the median run is reported.
pub(crate) const PEER_RUNS: usize = 3;

/// The `name==version` pins of the requirements file, each with whether it is marked
/// `# optional`.
fn pins(requirements: &Path) -> Result<Vec<(String, String, bool)>> {
    let text = match std::fs::read_to_string(requirements) {
        Ok(t) => t,
        Err(e) => {
            return fail(
                "venv",
                format!("cannot read {}: {e}", requirements.display()),
            );
        }
    };
    let mut pins = Vec::new();
    for line in text.lines() {
        let (line, comment) = line.split_once('#').unwrap_or((line, ""));
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let optional = comment.trim() == "optional";
        match line.split_once("==") {
            Some((name, version)) => pins.push((
                name.trim().to_string(),
                version.trim().to_string(),
                optional,
            )),
            None => {
                return fail(
                    "venv",
                    format!(
                        "{}: `{line}` is not an exact `name==version` pin",
                        requirements.display()
                    ),
                );
            }
        }
    }
    Ok(pins)
}

/// Installed versions of `names` in the venv, or None when its Python does not run.
fn installed(python: &Path, names: &[&str]) -> Option<HashMap<String, String>> {
    const SCRIPT: &str = "import importlib.metadata as m, sys\n\
        for n in sys.argv[1:]:\n    \
            try:\n        print(n, m.version(n))\n    \
            except m.PackageNotFoundError:\n        print(n, '-')\n";
    let out = Command::new(python)
        .arg("-c")
        .arg(SCRIPT)
        .args(names)
        .stdin(Stdio::null())
        .stderr(Stdio::null())
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    Some(
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .filter_map(|l| l.split_once(' '))
            .map(|(n, v)| (n.to_string(), v.to_string()))
            .collect(),
    )
}

fn missing_pins(python: &Path, pins: &[(String, String, bool)]) -> Option<Vec<String>> {
    let names: Vec<&str> = pins.iter().map(|(n, _, _)| n.as_str()).collect();
    let have = installed(python, &names)?;
    Some(
        pins.iter()
            .filter(|(n, v, _)| have.get(n) != Some(v))
            .map(|(n, v, _)| {
                format!(
                    "{n}=={v} (have {})",
                    have.get(n).map_or("-", String::as_str)
                )
            })
            .collect(),
    )
}

/// The venv's pins (name, version) and the Python version; and, when pins marked
/// `# optional` could not be installed, which.
pub(crate) struct Venv {
    pub(crate) versions: Vec<(String, String)>,
    pub(crate) missing_optional: Option<String>,
}

fn pip_install(paths: &Paths, requirements: &Path) -> Result<()> {
    status(
        "venv",
        Command::new(&paths.python)
            .args([
                "-m",
                "pip",
                "install",
                "--disable-pip-version-check",
                "--no-input",
                "--only-binary=:all:",
                "-r",
            ])
            .arg(requirements),
    )
}

/// Makes sure the venv has the pinned versions (all of them, or at least those not
/// marked optional).
pub(crate) fn venv(paths: &Paths) -> Result<Venv> {
    let requirements = paths.peers.join("requirements.txt");
    let pins = pins(&requirements)?;
    let required: Vec<(String, String, bool)> = pins.iter().filter(|p| !p.2).cloned().collect();
    let venv_dir = paths.out.join("venv");
    let mut missing_optional = None;
    match missing_pins(&paths.python, &pins) {
        Some(missing) if missing.is_empty() => {
            eprintln!("bench-peers: reusing {}", paths.rel(&venv_dir));
        }
        state => {
            if state.is_none() {
                let python3 = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
                eprintln!(
                    "bench-peers: creating {} with {python3} -m venv",
                    paths.rel(&venv_dir)
                );
                status(
                    "venv",
                    Command::new(&python3)
                        .args(["-m", "venv", "--clear"])
                        .arg(&venv_dir),
                )?;
            } else if let Some(missing) = state {
                eprintln!("bench-peers: installing {}", missing.join(", "));
            }
            if let Err(all) = pip_install(paths, &requirements) {
                if required.len() == pins.len() {
                    return Err(all);
                }
                // Without the optional pins: write the others to a file of their own.
                let subset = paths.out.join("requirements-required.txt");
                let text: String = required
                    .iter()
                    .map(|(n, v, _)| format!("{n}=={v}\n"))
                    .collect();
                if let Err(e) = std::fs::write(&subset, text) {
                    return fail("venv", format!("cannot write {}: {e}", subset.display()));
                }
                eprintln!(
                    "bench-peers: {}; installing without the pins marked optional",
                    all.message
                );
                pip_install(paths, &subset)?;
            }
            match missing_pins(&paths.python, &required) {
                Some(m) if m.is_empty() => {}
                Some(m) => {
                    return fail(
                        "venv",
                        format!("after pip install, still not installed: {}", m.join(", ")),
                    );
                }
                None => return fail("venv", "the venv's python does not run after pip install"),
            }
            if let Some(m) = missing_pins(&paths.python, &pins).filter(|m| !m.is_empty()) {
                eprintln!("bench-peers: optional pins not installed: {}", m.join(", "));
                missing_optional = Some(format!(
                    "pip could not install the optional pins of xtask/peers/requirements.txt \
                     (see pip's output on stderr): {}",
                    m.join(", ")
                ));
            }
        }
    }
    let (py_out, py_err) = output("venv", Command::new(&paths.python).arg("--version"))?;
    let mut versions: Vec<(String, String)> = pins.into_iter().map(|(n, v, _)| (n, v)).collect();
    versions.push((
        "python".into(),
        format!("{}{}", py_out.trim(), py_err.trim()),
    ));
    Ok(Venv {
        versions,
        missing_optional,
    })
}

/// What a peer script printed as `result KEY VALUE`, plus its process wall time.
pub(crate) struct Peer {
    pub(crate) results: HashMap<String, String>,
    pub(crate) wall_ms: f64,
}

impl Peer {
    pub(crate) fn get(&self, step: &'static str, key: &str) -> Result<&str> {
        match self.results.get(key) {
            Some(v) => Ok(v),
            None => fail(step, format!("the script printed no `result {key} …` line")),
        }
    }

    pub(crate) fn ms(&self, step: &'static str, key: &str) -> Result<f64> {
        let v = self.get(step, key)?;
        match v.parse() {
            Ok(x) => Ok(x),
            Err(_) => fail(step, format!("`result {key} {v}` is not a number")),
        }
    }
}

/// Runs `xtask/peers/SCRIPT ARGS…` once in the venv (PYTHONHASHSEED fixed) and reads its
/// `result KEY VALUE` lines.
pub(crate) fn script_once(
    paths: &Paths,
    step: &'static str,
    script: &str,
    args: &[&std::ffi::OsStr],
) -> Result<Peer> {
    let start = Instant::now();
    let (stdout, stderr) = output(
        step,
        Command::new(&paths.python)
            .arg(paths.peers.join(script))
            .args(args)
            .env("PYTHONHASHSEED", "0"),
    )?;
    let wall_ms = start.elapsed().as_secs_f64() * 1e3;
    if !stderr.trim().is_empty() {
        eprintln!("{}", stderr.trim_end());
    }
    let results: HashMap<String, String> = stdout
        .lines()
        .filter_map(|l| l.strip_prefix("result "))
        .filter_map(|l| l.split_once(' '))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    Ok(Peer { results, wall_ms })
}

/// Runs a peer script (`SCRIPT OUT_DIR EXTRA…`) `PEER_RUNS` times (each a fresh
/// interpreter, so no warm caches) and keeps the run with the median in-process time.
/// PYTHONHASHSEED is fixed so that every run writes the same C.
pub(crate) fn peer_script(
    paths: &Paths,
    step: &'static str,
    script: &str,
    extra: &[&str],
) -> Result<Peer> {
    let mut args = vec![paths.out.as_os_str()];
    args.extend(extra.iter().map(std::ffi::OsStr::new));
    let mut runs = Vec::new();
    for _ in 0..PEER_RUNS {
        let peer = script_once(paths, step, script, &args)?;
        let wall_ms = peer.wall_ms;
        let total = peer.ms(step, "total_ms")?;
        eprintln!(
            "bench-peers: {step}: {total:.1} ms in-process ({wall_ms:.1} ms with interpreter start and import)"
        );
        runs.push((total, peer));
    }
    runs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mid = runs.len() / 2;
    Ok(runs.swap_remove(mid).1)
}
