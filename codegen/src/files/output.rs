//! Writing outputs safely: every file goes to a temporary file in its own folder
//! first and is renamed into place only after all of them were written, so a
//! failure never leaves a half-written file or a mix of old and new outputs.

use std::io;
use std::path::{Path, PathBuf};

/// Writes every `(path, contents)` or none: on an error before the renames, the
/// temporary files are removed and every existing file is left as it was.
/// Files whose contents are already exactly right are not touched. Returns the
/// paths that were written. The error says which files, if any, were changed.
pub fn write_all(files: &[(PathBuf, String)]) -> io::Result<Vec<PathBuf>> {
    let unchanged = |e: io::Error, what: String| {
        io::Error::new(e.kind(), format!("{what}: {e}; no output file was changed"))
    };
    // Two outputs to one file would be staged into one temporary and the last would win.
    for (i, (path, _)) in files.iter().enumerate() {
        let same = |p: &Path| std::path::absolute(p).ok() == std::path::absolute(path).ok();
        if files[..i].iter().any(|(p, _)| same(p)) {
            return Err(unchanged(
                io::Error::new(io::ErrorKind::InvalidInput, "it is given for two outputs"),
                format!("cannot write `{}`", path.display()),
            ));
        }
    }
    let mut staged: Vec<(PathBuf, PathBuf)> = Vec::new();
    let cleanup = |staged: &[(PathBuf, PathBuf)]| {
        for (tmp, _) in staged {
            let _ = std::fs::remove_file(tmp);
        }
    };
    for (path, contents) in files {
        if holds(path, contents.as_bytes()) {
            continue;
        }
        match stage(path, contents) {
            Ok(tmp) => staged.push((tmp, path.clone())),
            Err(e) => {
                cleanup(&staged);
                return Err(unchanged(e, format!("cannot write `{}`", path.display())));
            }
        }
    }
    let mut written = Vec::new();
    for (i, (tmp, path)) in staged.iter().enumerate() {
        if let Err(e) = std::fs::rename(tmp, path) {
            cleanup(&staged[i..]);
            let what = format!("cannot replace `{}`", path.display());
            if written.is_empty() {
                return Err(unchanged(e, what));
            }
            let done: Vec<String> = written
                .iter()
                .map(|p: &PathBuf| format!("`{}`", p.display()))
                .collect();
            return Err(io::Error::new(
                e.kind(),
                format!("{what}: {e}; already replaced: {}", done.join(", ")),
            ));
        }
        written.push(path.clone());
    }
    Ok(written)
}

/// Writes `contents` to a temporary file beside `path` (same folder, so the
/// rename is atomic) and returns the temporary path.
fn stage(path: &Path, contents: &str) -> io::Result<PathBuf> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if path.is_dir() {
        return Err(io::Error::new(
            io::ErrorKind::IsADirectory,
            "it is a folder",
        ));
    }
    std::fs::create_dir_all(&dir)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.lagrangen-{}.tmp", std::process::id()));
    std::fs::write(&tmp, contents).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })?;
    Ok(tmp)
}

/// Whether the file at `path` holds exactly `bytes`: a file of another length
/// is not read, and one of the same length is compared a block at a time (a
/// long chain's header is tens of megabytes, and is not read into memory again).
fn holds(path: &Path, bytes: &[u8]) -> bool {
    use std::io::Read;
    if !std::fs::metadata(path).is_ok_and(|m| m.len() == bytes.len() as u64) {
        return false;
    }
    let Ok(mut file) = std::fs::File::open(path) else {
        return false;
    };
    let mut block = vec![0u8; 1 << 16];
    let mut rest = bytes;
    loop {
        match file.read(&mut block) {
            Ok(0) => return rest.is_empty(),
            Ok(n) if n <= rest.len() && block[..n] == rest[..n] => rest = &rest[n..],
            Ok(_) => return false,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(_) => return false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_all_or_nothing() {
        let dir = std::env::temp_dir().join(format!("lagrangen-output-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (a, b) = (dir.join("a.txt"), dir.join("b.txt"));
        std::fs::write(&a, "old a").unwrap();
        // The second target is a folder: nothing may change, no temporary file may remain.
        std::fs::create_dir_all(&b).unwrap();
        let err =
            write_all(&[(a.clone(), "new a".into()), (b.clone(), "new b".into())]).unwrap_err();
        assert!(err.to_string().contains("b.txt"), "{err}");
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "old a");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2);
        std::fs::remove_dir(&b).unwrap();
        let written =
            write_all(&[(a.clone(), "new a".into()), (b.clone(), "new b".into())]).unwrap();
        assert_eq!(written.len(), 2);
        assert_eq!(std::fs::read_to_string(&b).unwrap(), "new b");
        assert!(
            write_all(&[(a.clone(), "new a".into())])
                .unwrap()
                .is_empty(),
            "unchanged files are not rewritten"
        );
        // One file named twice, also through a different spelling of the path.
        let twice = dir.join(".").join("a.txt");
        let err = write_all(&[(a.clone(), "x".into()), (twice, "y".into())]).unwrap_err();
        assert!(err.to_string().contains("two outputs"), "{err}");
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "new a");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Compared a block at a time: equal, another length, and a difference in the
    /// last byte of a file longer than a block.
    #[test]
    fn holds_compares_the_whole_file() {
        let dir = std::env::temp_dir().join(format!("lagrangen-holds-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("big.txt");
        let mut text: Vec<u8> = (0..200_000u32).map(|i| b'a' + (i % 26) as u8).collect();
        std::fs::write(&path, &text).unwrap();
        assert!(holds(&path, &text));
        assert!(!holds(&path, &text[..text.len() - 1]));
        *text.last_mut().unwrap() = b'!';
        assert!(!holds(&path, &text));
        assert!(!holds(&dir.join("missing.txt"), b""));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
