//! The repository layout: which files `generated/` should hold for the models in
//! `model/`. `cargo xtask regenerate` writes them and the freshness test compares
//! them, through this one function, so the two cannot disagree.

use crate::front::diag::{Diagnostic, Error, ErrorKind};
use crate::paper::appendix;
use crate::pipeline::{EmitOptions, Generated, generate_with};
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
    /// The model's name, which names its Rust module.
    pub name: String,
    /// The Rust module's documentation, for `generated/src/lib.rs`.
    pub module_doc: Vec<String>,
}

/// The command that writes `generated/`, named in every file it writes.
pub const REGENERATE: &str = "cargo xtask regenerate";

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

/// What another crate derives from a model for `generated/` (the balance design
/// of `lagrangen-control`): files as `(path from the workspace root, contents)`,
/// written, checked and removed as orphans like the model's own. The stage's
/// name is reported with its time.
pub struct Extra<'a> {
    /// The stage's name in the timings (`"control design"`).
    pub stage: &'static str,
    /// Whether the stage has anything to make of a derived model.
    pub applies: &'a dyn Fn(&Generated) -> bool,
    /// The files for one derived model it applies to.
    pub render: &'a dyn Fn(&Generated) -> Result<Vec<Output>, Error>,
}

/// What [`render_all_with`] tells its caller while it works, so that a run that
/// takes seconds is not silent.
pub enum Progress<'a> {
    /// An extra stage of a model is about to start.
    Starting {
        /// `model/<name>.toml`.
        model_path: &'a str,
        /// The stage's name.
        stage: &'static str,
    },
    /// A model is rendered, with its timings.
    Done(&'a ModelOutputs),
}

/// Renders every output of every model in `root/model/`; all errors of all models
/// are collected before failing.
pub fn render_all(root: &Path) -> Result<Rendered, Error> {
    render_all_with(root, &[], &|_| {})
}

/// [`render_all`] with the outputs of other stages added to each model's, telling
/// `progress` as it goes.
pub fn render_all_with(
    root: &Path,
    extra: &[Extra<'_>],
    progress: &dyn Fn(Progress<'_>),
) -> Result<Rendered, Error> {
    let mut all = Vec::new();
    let mut errors = Vec::new();
    for file in model_files(root)? {
        let name = file
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let rel = format!("model/{name}");
        match render_model_with(root, &rel, extra, progress) {
            Ok(o) => {
                progress(Progress::Done(&o));
                all.push(o);
            }
            Err(e) => errors.extend(e.diagnostics),
        }
    }
    if !errors.is_empty() {
        return Err(Error {
            diagnostics: errors,
        });
    }
    let shared = vec![crate_root(&all)];
    Ok(Rendered {
        models: all,
        shared,
    })
}

/// Everything `generated/` should hold.
#[derive(Debug)]
pub struct Rendered {
    /// Per model.
    pub models: Vec<ModelOutputs>,
    /// Files that depend on the set of models (`generated/src/lib.rs`).
    pub shared: Vec<Output>,
}

impl Rendered {
    /// Every output file.
    pub fn outputs(&self) -> impl Iterator<Item = &Output> {
        self.models
            .iter()
            .flat_map(|m| &m.outputs)
            .chain(&self.shared)
    }

    /// How the files under `root` differ from what they should be: outputs that
    /// are missing or have other contents, and generated files (ones carrying the
    /// `@generated by lagrangen` line) that no model produces any more. Empty
    /// when `generated/` is fresh. The one check behind `regenerate --check` and
    /// the freshness test.
    pub fn stale(&self, root: &Path) -> Vec<Stale> {
        let mut out = Vec::new();
        for o in self.outputs() {
            let committed = std::fs::read_to_string(root.join(&o.path)).ok();
            if committed.as_deref() != Some(o.contents.as_str()) {
                let line = committed.map_or(1, |c| {
                    let (a, b) = (c.lines(), o.contents.lines());
                    a.zip(b)
                        .position(|(x, y)| x != y)
                        .unwrap_or_else(|| c.lines().count().min(o.contents.lines().count()))
                        + 1
                });
                out.push(Stale::Differs {
                    path: o.path.clone(),
                    line,
                });
            }
        }
        let mut orphans = Vec::new();
        generated_files(&root.join("generated"), root, &mut orphans);
        orphans.retain(|p| self.outputs().all(|o| o.path != *p));
        orphans.sort();
        out.extend(orphans.into_iter().map(|path| Stale::Orphan { path }));
        out
    }
}

impl Rendered {
    /// Writes every output under `root` (all or none, see [`crate::files::output::write_all`])
    /// and removes the generated files no model produces any more: what `cargo
    /// xtask regenerate` does. Returns what happened to each file, in order.
    pub fn write(&self, root: &Path) -> Result<Vec<Change>, Error> {
        let io = |message: String| Error::from(Diagnostic::new(ErrorKind::Io, message));
        let files: Vec<(PathBuf, String)> = self
            .outputs()
            .map(|o| (root.join(&o.path), o.contents.clone()))
            .collect();
        let written = crate::files::output::write_all(&files).map_err(|e| io(e.to_string()))?;
        let mut changes: Vec<Change> = self
            .outputs()
            .zip(&files)
            .map(|(o, (file, _))| Change {
                path: o.path.clone(),
                action: if written.contains(file) {
                    Action::Wrote
                } else {
                    Action::Unchanged
                },
            })
            .collect();
        // Outputs of a model that was removed or renamed.
        for s in self.stale(root) {
            if let Stale::Orphan { path } = s {
                std::fs::remove_file(root.join(&path))
                    .map_err(|e| io(format!("cannot remove `{path}`: {e}")))?;
                changes.push(Change {
                    path,
                    action: Action::Removed,
                });
            }
        }
        Ok(changes)
    }
}

/// What [`Rendered::write`] did to one file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Change {
    /// Relative to the workspace root.
    pub path: String,
    /// What was done.
    pub action: Action,
}

/// See [`Change`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    /// Written with new contents.
    Wrote,
    /// Already right, not touched.
    Unchanged,
    /// A generated file of a removed model, deleted.
    Removed,
}

impl std::fmt::Display for Change {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let what = match self.action {
            Action::Wrote => "wrote",
            Action::Unchanged => "unchanged",
            Action::Removed => "removed",
        };
        write!(f, "{what} {}", self.path)
    }
}

/// A difference between `generated/` and what the models give.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Stale {
    /// The file is missing or its contents differ, first at this line.
    Differs {
        /// Relative to the workspace root.
        path: String,
        /// 1-based.
        line: usize,
    },
    /// A generated file that no model produces (its model was removed or renamed).
    Orphan {
        /// Relative to the workspace root.
        path: String,
    },
}

impl std::fmt::Display for Stale {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Stale::Differs { path, line } => write!(f, "{path} (first difference at line {line})"),
            Stale::Orphan { path } => write!(f, "{path} (no model produces it any more)"),
        }
    }
}

/// Files below `dir` whose first lines carry the generated-file marker, as paths
/// relative to `root` with `/` separators.
fn generated_files(dir: &Path, root: &Path, out: &mut Vec<String>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for path in entries.filter_map(|e| e.ok().map(|e| e.path())) {
        if path.is_dir() {
            generated_files(&path, root, out);
            continue;
        }
        let marked = std::fs::read_to_string(&path).is_ok_and(|t| {
            t.lines()
                .take(3)
                .any(|l| l.contains("@generated by lagrangen"))
        });
        if let (true, Ok(rel)) = (marked, path.strip_prefix(root)) {
            let parts: Vec<String> = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            out.push(parts.join("/"));
        }
    }
}

/// `generated/src/lib.rs`: one module per model, each declared with its
/// documentation and its items through `include!` (so the crate itself checks that
/// every emitted file works that way, as `mod` files do too).
fn crate_root(models: &[ModelOutputs]) -> Output {
    let mut contents = String::from(
        "// @generated by lagrangen from the models in model/. Do not edit: run `cargo xtask regenerate`.\n\n\
         //! The committed output of `cargo xtask regenerate`: one module per model in `model/`, each\n\
         //! with the same API as `lagrangen_macros::model!` expands to. `no_std`; enable the `std`\n\
         //! (default) or the `libm` feature for `sin`/`cos`.\n\n#![no_std]\n",
    );
    for m in models {
        contents.push('\n');
        for line in &m.module_doc {
            let line = format!(" {line}");
            contents.push_str(&format!("#[doc = {:?}]\n", line.trim_end()));
        }
        contents.push_str(&format!(
            "#[rustfmt::skip]\n#[allow(non_snake_case, clippy::approx_constant, clippy::excessive_precision)]\npub mod {0} {{\n    include!(\"{0}.rs\");\n}}\n",
            m.name
        ));
    }
    Output {
        path: "generated/src/lib.rs".into(),
        contents,
    }
}

/// Renders the outputs of one model file, given relative to `root`.
pub fn render_model(root: &Path, rel: &str) -> Result<ModelOutputs, Error> {
    render_model_with(root, rel, &[], &|_| {})
}

/// [`render_model`] with the outputs of other stages.
pub fn render_model_with(
    root: &Path,
    rel: &str,
    extra: &[Extra<'_>],
    progress: &dyn Fn(Progress<'_>),
) -> Result<ModelOutputs, Error> {
    let io = |what: &str, e: std::io::Error| {
        Error::from(Diagnostic::new(
            ErrorKind::Io,
            format!("cannot read `{what}`: {e}"),
        ))
    };
    let bytes = crate::front::load::read_file(&root.join(rel)).map_err(|e| io(rel, e))?;
    let options = EmitOptions {
        regenerate: REGENERATE,
        ..EmitOptions::default()
    };
    let generated = generate_with(rel, &bytes, options)?;
    let mut timings = generated.timings.clone();
    let start = Instant::now();
    let name = generated.dynamics.model.name.clone();
    let mut outputs = vec![
        Output {
            path: format!("generated/src/{name}.rs"),
            contents: generated.rust_module(),
        },
        Output {
            path: format!("generated/include/{name}.h"),
            contents: generated.c_header(),
        },
        Output {
            path: format!("generated/{name}.md"),
            contents: generated.markdown_with_picture(Some(&format!("{name}.svg"))),
        },
        Output {
            path: format!("generated/{name}.svg"),
            contents: generated.svg(),
        },
    ];
    timings.push(("emit", start.elapsed()));
    for stage in extra.iter().filter(|s| (s.applies)(&generated)) {
        progress(Progress::Starting {
            model_path: rel,
            stage: stage.stage,
        });
        let start = Instant::now();
        outputs.extend((stage.render)(&generated)?);
        timings.push((stage.stage, start.elapsed()));
    }
    let module_doc = generated.rust_module_doc();
    let provenance = generated.provenance();
    let dynamics = generated.dynamics;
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
        module_doc,
        name,
    })
}
