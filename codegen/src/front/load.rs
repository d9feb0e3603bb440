//! Loading a model file: its bytes in (at most [`MAX_FILE_BYTES`]), a validated
//! [`Model`] out, through the file's schema (`schema.rs`) and its validation
//! (`validate.rs`); every problem a diagnostic with file, line and column.

use super::diag::{Diagnostic, Error, ErrorKind, SourceFile};
use super::model::Model;
use super::schema::RawModel;

/// Model files larger than this are rejected before parsing.
pub const MAX_FILE_BYTES: usize = 1024 * 1024;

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
    // serde's and toml's words, said in the terms of a model file.
    let diagnostic = |message: &str, span: Option<std::ops::Range<usize>>| -> Error {
        let mut message = message
            .trim_end_matches('.')
            .replace("expected f64", "expected a number")
            .replace("a sequence", "an array");
        if message == "duplicate key"
            && let Some(key) = span.clone().and_then(|s| text.get(s))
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
        match span {
            Some(span) => Error::from(Diagnostic::at(kind, message, &source, span)),
            None => Error::from(Diagnostic::new(kind, format!("{path}: {message}"))),
        }
    };
    let doc = toml::de::DeTable::parse(text).map_err(|e| diagnostic(e.message(), e.span()))?;
    let raw: RawModel = super::schema::read(&doc).map_err(|problems| Error {
        diagnostics: problems
            .into_iter()
            .flat_map(|e| diagnostic(&e.message, Some(e.span)).diagnostics)
            .collect(),
    })?;
    super::validate::validate(raw, &source)
}
