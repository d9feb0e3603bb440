//! Errors as values: a [`Diagnostic`] names the file, line and column of what is
//! wrong, quotes the offending line and renders with a caret under it, like rustc.
//!
//! The rendering is written here, not with `annotate-snippets` (what rustc uses) or
//! `codespan-reporting`: it is thirty lines of the file, those crates render a
//! little differently (a gutter line before `= help`, their own trimming of long
//! lines), which would change every reviewed diagnostic snapshot, and they would
//! add `anstyle` and more to the proc-macro's build for no new capability.

use std::fmt;
use std::ops::Range;

/// What kind of mistake a diagnostic reports; tests and front ends match on it.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum ErrorKind {
    /// The file could not be read (missing, a folder).
    Io,
    /// The file is not UTF-8 text.
    Encoding,
    /// The file is not valid TOML.
    Toml,
    /// A field is unknown, missing or of the wrong type.
    Schema,
    /// An expression string does not follow the expression grammar.
    Syntax,
    /// A name is declared twice, or used as two kinds of symbol.
    Duplicate,
    /// An expression uses a symbol the model does not declare.
    UnknownSymbol,
    /// An expression the trigonometric normal form cannot hold (`sqrt`, `sin(th1/2)`, `1/l1`).
    Unsupported,
    /// An exact rational coefficient does not fit in 128 bits.
    Overflow,
    /// A numeric value is not finite, or not positive where it must be.
    InvalidValue,
    /// The model is structurally wrong (an empty chain, a bad input list, …).
    Model,
    /// The mechanics do not have the promised shape (not affine in `q̈` or `a`,
    /// `M` not symmetric, `C` not expressible in the velocity basis, …).
    Mechanics,
    /// A size limit of the tool was exceeded (file size, nesting depth, term count).
    Limit,
}

/// Where a diagnostic points: a file, a 1-based line and column, and the line's text.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Location {
    /// The file as the user named it (never made absolute, so output is reproducible).
    pub path: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column, counted in characters.
    pub column: usize,
    /// The text of that line, for the quote under the message.
    pub line_text: String,
    /// How many characters the caret underline covers (at least 1).
    pub width: usize,
}

/// One error found in a model, with its location when it has one.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Diagnostic {
    /// The kind of mistake.
    pub kind: ErrorKind,
    /// Lowercase, no trailing period, quotes the offending name.
    pub message: String,
    /// Where it is; `None` for errors about the file as a whole.
    pub location: Option<Location>,
    /// An optional hint on how to fix it.
    pub help: Option<String>,
}

impl Diagnostic {
    /// A diagnostic without a location.
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            kind,
            message: message.into(),
            location: None,
            help: None,
        }
    }

    /// A diagnostic at a byte range of a source file.
    pub fn at(
        kind: ErrorKind,
        message: impl Into<String>,
        source: &SourceFile,
        span: Range<usize>,
    ) -> Diagnostic {
        Diagnostic {
            kind,
            message: message.into(),
            location: Some(source.locate(span)),
            help: None,
        }
    }

    /// Adds a hint.
    pub fn with_help(mut self, help: impl Into<String>) -> Diagnostic {
        self.help = Some(help.into());
        self
    }

    /// `path:line:column: message`, on one line (for `compile_error!` and logs).
    pub fn one_line(&self) -> String {
        match &self.location {
            Some(l) => format!("{}:{}:{}: {}", l.path, l.line, l.column, self.message),
            None => self.message.clone(),
        }
    }
}

impl fmt::Display for Diagnostic {
    /// The rustc-like rendering: message, `--> path:line:col`, the quoted line and a caret.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "error: {}", self.message)?;
        if let Some(l) = &self.location {
            let gutter = l.line.to_string().len();
            let pad = " ".repeat(gutter);
            writeln!(f, "{pad}--> {}:{}:{}", l.path, l.line, l.column)?;
            writeln!(f, "{pad} |")?;
            // Quote at most a window of the line around the caret, so a hostile
            // 5000-character line does not flood the terminal.
            const WINDOW: usize = 100;
            let chars: Vec<char> = l.line_text.chars().collect();
            let start = (l.column - 1).saturating_sub(WINDOW / 2).min(chars.len());
            let end = (start + WINDOW).min(chars.len());
            let (pre, post) = (
                if start > 0 { "…" } else { "" },
                if end < chars.len() { "…" } else { "" },
            );
            let quoted: String = chars[start..end].iter().collect();
            writeln!(f, "{} | {pre}{quoted}{post}", l.line)?;
            let lead: String = chars[start..(l.column - 1).min(chars.len())]
                .iter()
                .map(|&c| if c == '\t' { '\t' } else { ' ' })
                .chain(pre.chars().map(|_| ' '))
                .collect();
            let width = l.width.max(1).min(end.saturating_sub(l.column - 1).max(1));
            writeln!(f, "{pad} | {lead}{}", "^".repeat(width))?;
        }
        if let Some(help) = &self.help {
            writeln!(f, "  = help: {help}")?;
        }
        Ok(())
    }
}

/// Every diagnostic found in one run; a model with several mistakes reports them all.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct Error {
    /// At least one diagnostic, in the order they were found.
    pub diagnostics: Vec<Diagnostic>,
}

impl Error {
    /// The kind of the first diagnostic.
    pub fn kind(&self) -> ErrorKind {
        self.diagnostics[0].kind
    }
}

impl From<Diagnostic> for Error {
    fn from(d: Diagnostic) -> Error {
        Error {
            diagnostics: vec![d],
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.diagnostics.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{d}")?;
        }
        if self.diagnostics.len() > 1 {
            writeln!(f, "\nerror: {} problems found", self.diagnostics.len())?;
        }
        Ok(())
    }
}

impl std::error::Error for Error {}

/// A source text and the name it is reported under, for turning byte spans into lines.
#[derive(Clone, Debug)]
pub struct SourceFile {
    /// The path as the user gave it.
    pub path: String,
    /// The whole text.
    pub text: String,
}

impl SourceFile {
    /// Wraps a text read from `path`.
    pub fn new(path: impl Into<String>, text: impl Into<String>) -> SourceFile {
        SourceFile {
            path: path.into(),
            text: text.into(),
        }
    }

    /// The line, column and line text of a byte range (clamped to the text).
    pub fn locate(&self, span: Range<usize>) -> Location {
        let start = floor_char_boundary(&self.text, span.start.min(self.text.len()));
        let end = floor_char_boundary(&self.text, span.end.clamp(start, self.text.len()));
        let line_start = self.text[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = self.text[start..]
            .find('\n')
            .map_or(self.text.len(), |i| start + i);
        let line = self.text[..start].matches('\n').count() + 1;
        let column = self.text[line_start..start].chars().count() + 1;
        let width = self.text[start..end.min(line_end).max(start)]
            .chars()
            .count();
        Location {
            path: self.path.clone(),
            line,
            column,
            line_text: self.text[line_start..line_end]
                .trim_end_matches('\r')
                .to_string(),
            width: width.max(1),
        }
    }
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// The closest of `candidates` to `name` by edit distance, if it is close enough
/// to be a plausible typo.
pub fn nearest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(1);
    candidates
        .into_iter()
        .map(|c| (edit_distance(name, c), c))
        .filter(|&(d, _)| d <= limit)
        .min_by_key(|&(d, c)| (d, c))
        .map(|(_, c)| c)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, &cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(!ca.eq_ignore_ascii_case(&cb));
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locates_lines_and_columns() {
        let src = SourceFile::new("m.toml", "a = 1\nbb = \"x + y\"\n");
        let loc = src.locate(10..11);
        assert_eq!((loc.line, loc.column, loc.width), (2, 5, 1));
        assert_eq!(loc.line_text, "bb = \"x + y\"");
    }

    #[test]
    fn renders_a_caret_under_the_span() {
        let src = SourceFile::new("m.toml", "mass = \"m9\"\n");
        let d = Diagnostic::at(ErrorKind::UnknownSymbol, "unknown symbol `m9`", &src, 8..10);
        assert_eq!(
            d.to_string(),
            "error: unknown symbol `m9`\n --> m.toml:1:9\n  |\n1 | mass = \"m9\"\n  |         ^^\n"
        );
    }

    #[test]
    fn quotes_a_window_of_a_long_line() {
        let line = format!("x = \"{}y{}\"", "a".repeat(300), "b".repeat(300));
        let src = SourceFile::new("m.toml", line.clone());
        let at = line.find('y').unwrap();
        let rendered = Diagnostic::at(ErrorKind::Syntax, "bad", &src, at..at + 1).to_string();
        let lines: Vec<&str> = rendered.lines().collect();
        assert!(
            lines[3].starts_with("1 | …a") && lines[3].ends_with("b…"),
            "{rendered}"
        );
        let caret = lines[4].find('^').unwrap();
        assert_eq!(lines[3].chars().nth(caret), Some('y'), "{rendered}");
    }

    #[test]
    fn suggests_near_names_only() {
        assert_eq!(nearest("x3c", ["x1c", "x2c", "l3"]), Some("x1c"));
        assert_eq!(nearest("m_thigh", ["m1", "l2"]), None);
    }
}
