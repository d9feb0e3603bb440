//! What every report ends with or does: the machine's description, and the
//! Markdown written to stdout and to a results file.

use super::command::{Paths, Result, fail};
use std::process::{Command, Stdio};
use std::time::Instant;

pub(crate) fn machine_info() -> Vec<(String, String)> {
    let run = |prog: &str, args: &[&str]| -> Option<String> {
        let o = Command::new(prog)
            .args(args)
            .stdin(Stdio::null())
            .output()
            .ok()?;
        o.status
            .success()
            .then(|| String::from_utf8_lossy(&o.stdout).into_owned())
    };
    let cpu = run("lscpu", &[])
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("Model name:").map(|m| m.trim().to_string()))
        })
        .unwrap_or_else(|| "unknown (no lscpu)".into());
    let cores = std::thread::available_parallelism().map_or(0, usize::from);
    let gcc = std::env::var("CC").unwrap_or_else(|_| "gcc".into());
    let gcc_version = run(&gcc, &["--version"])
        .and_then(|s| s.lines().next().map(str::to_string))
        .unwrap_or_default();
    let rustc = run("rustc", &["--version"])
        .map(|s| s.trim().to_string())
        .unwrap_or_default();
    let os = std::fs::read_to_string("/etc/os-release")
        .ok()
        .and_then(|s| {
            s.lines().find_map(|l| {
                l.strip_prefix("PRETTY_NAME=")
                    .map(|v| v.trim_matches('"').to_string())
            })
        })
        .unwrap_or_default();
    vec![
        ("CPU".into(), format!("{cpu} ({cores} cores available)")),
        ("OS".into(), os),
        ("C compiler".into(), gcc_version),
        ("Rust".into(), rustc),
    ]
}

/// Prints the report and writes it to `name` in the output directory.
pub(crate) fn write_results(paths: &Paths, name: &str, table: &str, start: Instant) -> Result<()> {
    print!("{table}");
    let results = paths.out.join(name);
    if let Err(e) = std::fs::write(&results, table) {
        return fail("report", format!("cannot write {}: {e}", results.display()));
    }
    eprintln!(
        "bench-peers: wrote {} ({:.1} s in all)",
        paths.rel(&results),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
