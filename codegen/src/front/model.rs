//! Model files: a validated [`Model`] (symbols, parameters, bodies, expressions in
//! normal form) from the bytes of `model/*.toml`, through [`super::schema`] and
//! [`super::validate`].

use super::diag::{Diagnostic, Error, ErrorKind, SourceFile};
use super::schema::RawModel;
use crate::algebra::normal::Poly;
use crate::algebra::symbols::{SymId, Symbols};
use std::ops::Range;

/// Model files larger than this are rejected before parsing.
pub const MAX_FILE_BYTES: usize = 1024 * 1024;

/// A validated model: symbols, parameters and bodies, expressions in normal form.
#[derive(Clone, Debug)]
pub struct Model {
    /// The model's name: a C identifier, the prefix of every emitted C name.
    pub name: String,
    /// A one-line title.
    pub title: String,
    /// Free text on the model's conventions, copied into generated documentation.
    pub notes: Option<String>,
    /// The file it was read from.
    pub source: SourceFile,
    /// Every symbol.
    pub symbols: Symbols,
    /// Generalized coordinates `q`, in order.
    pub generalized: Vec<SymId>,
    /// Prescribed coordinates `r`, in order.
    pub prescribed: Vec<SymId>,
    /// Parameters in declaration order.
    pub parameters: Vec<Parameter>,
    /// The uniform acceleration field `(a1, a2)`, if the model has one.
    pub field: Option<[SymId; 2]>,
    /// The input vector `a` of the `G a` term.
    pub inputs: Vec<SymId>,
    /// The velocity basis `w` in which `C = H · w²` is printed (linear in velocities):
    /// as declared, or else the bodies' absolute angular velocities, which the
    /// derivation completes when `C` needs more (see [`crate::velocity_basis`]).
    pub velocity_basis: Vec<Poly>,
    /// Whether the model file declares `velocity_basis`.
    pub velocity_basis_declared: bool,
    /// The rigid bodies.
    pub bodies: Vec<Body>,
    /// Spans of declarations that derivation errors point at.
    pub spans: ModelSpans,
    /// How emitted code computes sines and cosines (`[emit] trig`).
    pub trig: TrigMode,
}

/// How the emitted code computes sines and cosines.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub enum TrigMode {
    /// Calls `sin`/`cos` (`sinf`/`cosf`), or `T::sin`/`T::cos` in Rust.
    #[default]
    Libm,
    /// The branch-free inline polynomial of `emit::inline_trig`.
    Inline,
}

impl TrigMode {
    /// Reads `"libm"` or `"inline"`.
    pub fn parse(s: &str) -> Option<TrigMode> {
        match s {
            "libm" => Some(TrigMode::Libm),
            "inline" => Some(TrigMode::Inline),
            _ => None,
        }
    }
}

/// Byte ranges in the model file of the declarations that later stages report on.
#[derive(Clone, Debug, Default)]
pub struct ModelSpans {
    /// The `name` value.
    pub name: Range<usize>,
    /// The `inputs` array.
    pub inputs: Range<usize>,
    /// The `velocity_basis` array, or the bodies when it is implied.
    pub velocity_basis: Range<usize>,
    /// The kinetic-energy declarations: the chain, or the first body.
    pub bodies: Range<usize>,
    /// Each generalized coordinate's name in `[coordinates]`.
    pub generalized: Vec<Range<usize>>,
}

/// A physical parameter.
#[derive(Clone, Debug)]
pub struct Parameter {
    /// Its symbol.
    pub symbol: SymId,
    /// Its name.
    pub name: String,
    /// The model file's value.
    pub value: f64,
    /// The unit, as written.
    pub unit: String,
    /// A one-line description.
    pub description: String,
}

/// A rigid body in the plane.
#[derive(Clone, Debug)]
pub struct Body {
    /// Its name.
    pub name: String,
    /// Mass.
    pub mass: Poly,
    /// Moment of inertia about the centre of mass.
    pub inertia: Poly,
    /// Absolute angle.
    pub angle: Poly,
    /// Centre of mass `(x, y)` in the base frame.
    pub position: [Poly; 2],
}

// ---- Loading and validation ----

/// Reads a model file's bytes, at most [`MAX_FILE_BYTES`] + 1 of them, so that an
/// absurdly large file is rejected by [`load`] without being read whole.
pub fn read_file(path: &std::path::Path) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let file = std::fs::File::open(path)?;
    if file.metadata()?.is_dir() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::IsADirectory,
            "it is a folder, not a model file",
        ));
    }
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES as u64 + 1)
        .read_to_end(&mut bytes)?;
    Ok(bytes)
}

/// Reads a model from the bytes of a file; `path` is only used in diagnostics.
pub fn load(path: &str, bytes: &[u8]) -> Result<Model, Error> {
    let whole = |kind, msg: String| Error::from(Diagnostic::new(kind, format!("{path}: {msg}")));
    if bytes.len() > MAX_FILE_BYTES {
        return Err(whole(
            ErrorKind::Limit,
            format!("the model file is larger than the limit of {MAX_FILE_BYTES} bytes"),
        ));
    }
    let text = match std::str::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => {
            return Err(whole(
                ErrorKind::Encoding,
                format!(
                    "the model file is not UTF-8 text (invalid byte at offset {})",
                    e.valid_up_to()
                ),
            ));
        }
    };
    if text.trim().is_empty() {
        return Err(whole(ErrorKind::Schema, "the model file is empty".into()));
    }
    let source = SourceFile::new(path, text);
    let raw: RawModel = toml::from_str(text).map_err(|e| {
        // Say what serde's Rust type names mean in a model file.
        let mut message = e
            .message()
            .trim_end_matches('.')
            .replace("expected f64", "expected a number")
            .replace("a sequence", "an array");
        if message == "duplicate key"
            && let Some(key) = e.span().and_then(|s| text.get(s))
        {
            message = format!("duplicate key `{}`", key.trim().trim_matches('"'));
        }
        let schema = [
            "unknown field",
            "missing field",
            "invalid type",
            "invalid value",
            "invalid length",
            "unknown variant",
        ];
        let kind = if schema.iter().any(|p| message.starts_with(p)) {
            ErrorKind::Schema
        } else {
            ErrorKind::Toml
        };
        match e.span() {
            Some(span) => Error::from(Diagnostic::at(kind, message, &source, span)),
            None => Error::from(Diagnostic::new(kind, format!("{path}: {message}"))),
        }
    })?;
    super::validate::validate(raw, &source)
}
