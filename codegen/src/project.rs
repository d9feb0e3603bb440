//! The repository layout: which files `generated/` should hold for the models in
//! `model/`. `cargo xtask regenerate` writes them and the freshness test compares
//! them, through this one function, so the two cannot disagree.

use crate::appendix;
use crate::diag::{Diagnostic, Error, ErrorKind};
use crate::generate::{Generated, generate};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// One file of `generated/`, relative to the workspace root.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Output {
    /// Path relative to the workspace root, with `/` separators.
    pub path: String,
    /// The full contents.
    pub contents: String,
}

/// What rendering one model produced.
#[derive(Debug)]
pub struct ModelOutputs {
    /// `model/<name>.toml`.
    pub model_path: String,
    /// The files for `generated/`.
    pub outputs: Vec<Output>,
    /// Stage timings, including the appendix check when there is one.
    pub timings: Vec<(&'static str, Duration)>,
}

/// A published appendix for a model is kept verbatim at this path, if the model has one.
pub fn appendix_path(model_name: &str) -> String {
    format!("tests/reference/{model_name}.appendix.md")
}

/// The model files of a workspace, sorted by name.
pub fn model_files(root: &Path) -> Result<Vec<PathBuf>, Error> {
    let dir = root.join("model");
    let io = |e: std::io::Error| {
        Error::from(Diagnostic::new(
            ErrorKind::Io,
            format!("cannot read `model/`: {e}"),
        ))
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(io)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    Ok(files)
}

/// Renders every output of every model in `root/model/`; all errors of all models
/// are collected before failing.
pub fn render_all(root: &Path) -> Result<Vec<ModelOutputs>, Error> {
    let mut all = Vec::new();
    let mut errors = Vec::new();
    for file in model_files(root)? {
        let name = file
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let rel = format!("model/{name}");
        match render_model(root, &rel) {
            Ok(o) => all.push(o),
            Err(e) => errors.extend(e.diagnostics),
        }
    }
    if errors.is_empty() {
        Ok(all)
    } else {
        Err(Error {
            diagnostics: errors,
        })
    }
}

/// Renders the outputs of one model file, given relative to `root`.
pub fn render_model(root: &Path, rel: &str) -> Result<ModelOutputs, Error> {
    let io = |what: &str, e: std::io::Error| {
        Error::from(Diagnostic::new(
            ErrorKind::Io,
            format!("cannot read `{what}`: {e}"),
        ))
    };
    let bytes = std::fs::read(root.join(rel)).map_err(|e| io(rel, e))?;
    let Generated {
        dynamics,
        provenance,
        markdown,
        mut timings,
    } = generate(rel, &bytes)?;
    let name = dynamics.model.name.clone();
    let mut outputs = vec![Output {
        path: format!("generated/{name}.md"),
        contents: markdown,
    }];
    let reference = appendix_path(&name);
    if root.join(&reference).exists() {
        let start = Instant::now();
        let text = std::fs::read_to_string(root.join(&reference)).map_err(|e| io(&reference, e))?;
        let comparison = appendix::compare(&dynamics, &text).map_err(|e| {
            Error::from(Diagnostic::new(
                ErrorKind::Syntax,
                format!("{reference}: cannot read the appendix: {e}"),
            ))
        })?;
        let contents = appendix::render(&comparison, &dynamics, &provenance.markdown(), &reference);
        outputs.push(Output {
            path: format!("generated/{name}.appendix-check.md"),
            contents,
        });
        timings.push(("appendix check", start.elapsed()));
    }
    Ok(ModelOutputs {
        model_path: rel.to_string(),
        outputs,
        timings,
    })
}

/// Writes `contents` to `path` through a temporary file in the same folder and a
/// rename, so a reader never sees a half-written file; does nothing when the file
/// already has exactly these contents. Returns whether it wrote.
pub fn write_if_changed(path: &Path, contents: &str) -> std::io::Result<bool> {
    if std::fs::read(path).is_ok_and(|old| old == contents.as_bytes()) {
        return Ok(false);
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    std::fs::write(&tmp, contents)?;
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })?;
    Ok(true)
}
