//! What can be wrong with a data file: every problem an error value with its
//! kind and a diagnostic at the file's line and column.

use crate::front::diag::{Diagnostic, ErrorKind, SourceFile};
use std::fmt;
use std::ops::Range;

/// What is wrong with a data file.
#[derive(Clone, PartialEq, Debug)]
pub enum DataErrorKind {
    /// The file is not UTF-8 text.
    Encoding,
    /// The file has no header row: it is empty, or holds only comments and blank lines.
    Empty,
    /// A column name appears twice in the header; `first` is the 1-based column
    /// number of its first appearance.
    DuplicateColumn {
        /// The name.
        name: String,
        /// Where it appears first (1-based cell number).
        first: usize,
    },
    /// Columns the model needs are not in the header.
    MissingColumns {
        /// The names missing, in the model's order.
        missing: Vec<String>,
        /// The names the header has.
        header: Vec<String>,
    },
    /// A row has more or fewer cells than the header.
    CellCount {
        /// The header's number of cells.
        expected: usize,
        /// This row's.
        found: usize,
    },
    /// A cell of a column the model needs is not a finite number.
    NotANumber {
        /// The column's name.
        column: String,
        /// The cell's text.
        text: String,
    },
    /// Fewer equations (rows × generalized coordinates) than the fit needs: more
    /// than one per base parameter, so that the noise can be estimated.
    TooFewEquations {
        /// Data rows read.
        rows: usize,
        /// Equations they give.
        equations: usize,
        /// Base parameters to fit.
        parameters: usize,
    },
    /// A row's regressor or forces overflow (a number so large that a product of
    /// two is not finite).
    Overflow,
    /// The least-squares solve did not converge (not seen; reported, not a panic).
    Solve,
    /// The file is separated by semicolons or tabs, not commas.
    Separator,
    /// A column is named for a coordinate the model does not have.
    ForeignColumn {
        /// The column's name.
        column: String,
    },
    /// The time column's steps are not regular, or it does not increase.
    IrregularTime,
    /// The options for a log without velocities do not fit it (`--rate`,
    /// `--cutoff`, `--field`), or it is too short to filter.
    Options,
}

/// An error in a data file, at its line and column when it has one; renders like
/// the model errors, with the line quoted and a caret under the offending text.
#[derive(Clone, PartialEq, Debug)]
pub struct DataError {
    /// What is wrong.
    pub kind: DataErrorKind,
    /// The message, location and hint, rendered like a model diagnostic (boxed, so
    /// that a `Result` stays small).
    pub diagnostic: Box<Diagnostic>,
}

impl DataError {
    /// An error at a byte range of the data file.
    pub(crate) fn at(
        kind: DataErrorKind,
        message: String,
        source: &SourceFile,
        span: Range<usize>,
    ) -> DataError {
        let class = match kind {
            DataErrorKind::Encoding => ErrorKind::Encoding,
            DataErrorKind::DuplicateColumn { .. } => ErrorKind::Duplicate,
            DataErrorKind::NotANumber { .. } | DataErrorKind::Overflow => ErrorKind::InvalidValue,
            DataErrorKind::TooFewEquations { .. } | DataErrorKind::Solve => ErrorKind::Model,
            _ => ErrorKind::Schema,
        };
        DataError {
            kind,
            diagnostic: Box::new(Diagnostic::at(class, message, source, span)),
        }
    }

    pub(crate) fn help(mut self, help: String) -> DataError {
        self.diagnostic.help = Some(help);
        self
    }

    /// `path:line:column: message` on one line.
    pub fn one_line(&self) -> String {
        self.diagnostic.one_line()
    }
}

impl fmt::Display for DataError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.diagnostic)
    }
}

impl std::error::Error for DataError {}

/// A list of names as `` `a`, `b` and `c` ``.
pub(crate) fn list(names: &[String]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    match quoted.len() {
        0 => String::new(),
        1 => quoted[0].clone(),
        n => format!("{} and {}", quoted[..n - 1].join(", "), quoted[n - 1]),
    }
}
