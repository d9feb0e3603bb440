//! Writing the design's files, or checking that the committed ones are what the
//! design gives: all or nothing, each file replaced by a rename.

use std::path::Path;

/// Writes each `(name, contents)` into `dir` (each to a temporary file first,
/// then renamed, so a failure leaves no half-written file), or with `check`
/// writes nothing and fails naming every stale file. Returns one line per file.
pub fn write_or_check(
    dir: &Path,
    files: &[(&str, String)],
    check: bool,
) -> Result<Vec<String>, String> {
    let stale: Vec<&str> = files
        .iter()
        .filter(|(name, text)| {
            std::fs::read_to_string(dir.join(name)).ok().as_deref() != Some(text.as_str())
        })
        .map(|(name, _)| *name)
        .collect();
    let shown = |name: &str| format!("generated/control/{name}");
    if check {
        if stale.is_empty() {
            return Ok(vec![format!(
                "generated/control/ is fresh ({} files)",
                files.len()
            )]);
        }
        return Err(format!(
            "stale: {}; run `cargo xtask lqr` and commit the result",
            stale
                .iter()
                .map(|n| shown(n))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut temporaries = Vec::new();
    for (name, text) in files.iter().filter(|(n, _)| stale.contains(n)) {
        let tmp = dir.join(format!(".{name}.tmp"));
        if let Err(e) = std::fs::write(&tmp, text) {
            for t in &temporaries {
                let _ = std::fs::remove_file(t);
            }
            return Err(format!("{}: {e}", tmp.display()));
        }
        temporaries.push(tmp);
    }
    for (tmp, name) in temporaries.iter().zip(
        files
            .iter()
            .filter(|(n, _)| stale.contains(n))
            .map(|(n, _)| n),
    ) {
        std::fs::rename(tmp, dir.join(name))
            .map_err(|e| format!("{}: {e}", dir.join(name).display()))?;
    }
    Ok(files
        .iter()
        .map(|(name, _)| {
            let verb = if stale.contains(name) {
                "wrote"
            } else {
                "unchanged"
            };
            format!("  {verb} {}", shown(name))
        })
        .collect())
}
