//! The logged data: a CSV file whose columns are named after the model's symbols,
//! read by hand (the format is a header row and rows of numbers; no quoting, no
//! escapes), with every problem an error value at its line and column.
//!
//! The columns, for a model with generalized coordinates `q`, prescribed
//! coordinates `r` and the input vector `a`:
//!
//! - `q`, `q_dot`, `q_ddot` for every generalized coordinate;
//! - `r`, `r_dot` for every prescribed coordinate (its acceleration `r_ddot` is an
//!   entry of `a`);
//! - every entry of `a` by its name (`a1`, `a2`, `th0_ddot`);
//! - the generalized forces: `tau_<q>` for every generalized coordinate or, for a
//!   model with `[[actuator]]` tables, one column per actuator named after it (then
//!   `tau = B(q, r) u`, with `B` at the model file's parameter values). An
//!   actuator whose name is already a state column's is read from `u_<name>`.
//!
//! Columns may come in any order; others (a time stamp, a note) are ignored and
//! listed in [`Data::ignored`]. Cells are separated by commas and may carry spaces
//! around them; a header name may be quoted (`"th1"`). Lines whose first
//! non-blank character is `#` and blank lines are skipped; `\r\n` line ends and a
//! leading byte-order mark are accepted.

pub(crate) use super::error::list;
pub use super::error::{DataError, DataErrorKind};
use crate::front::diag::{SourceFile, nearest};
use crate::pipeline::Generated;
use std::ops::Range;

/// Where a data file's generalized forces come from.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Forces {
    /// The columns `tau_<q>`, one per generalized coordinate.
    Tau,
    /// One column per actuator: `tau = B(q, r) u` through the `actuation` program.
    Actuators,
}

/// The column names a model's data file uses.
#[derive(Clone, Debug)]
pub struct Layout {
    /// `q`, `q_dot`, `q_ddot`, `r`, `r_dot`, `a`, in that order (the state part of a row).
    pub state: Vec<String>,
    /// `tau_<q>`, one per generalized coordinate.
    pub tau: Vec<String>,
    /// One per actuator (empty when the model declares none).
    pub actuators: Vec<String>,
    /// Number of generalized coordinates.
    pub nq: usize,
    /// Number of prescribed coordinates.
    pub nr: usize,
    /// Number of entries of `a`.
    pub na: usize,
}

impl Layout {
    /// The column names of a model.
    pub fn new(g: &Generated) -> Layout {
        let m = &g.dynamics.model;
        let s = &m.symbols;
        let name = |id| s.name(id).to_string();
        let mut state = Vec::new();
        // The independent coordinates: a loop's dependent ones are not logged.
        let q = m.independent();
        state.extend(q.iter().map(|&q| name(q)));
        state.extend(q.iter().map(|&q| name(s.velocity(q))));
        state.extend(q.iter().map(|&q| name(s.acceleration(q))));
        state.extend(m.prescribed.iter().map(|&r| name(r)));
        state.extend(m.prescribed.iter().map(|&r| name(s.velocity(r))));
        state.extend(m.inputs.iter().map(|&a| name(a)));
        let tau: Vec<String> = q.iter().map(|&q| format!("tau_{}", s.name(q))).collect();
        let mut actuators: Vec<String> = Vec::new();
        for a in &m.actuators {
            let mut col = a.name.clone();
            while state.contains(&col) || tau.contains(&col) || actuators.contains(&col) {
                col = format!("u_{col}");
            }
            actuators.push(col);
        }
        Layout {
            state,
            tau,
            actuators,
            nq: q.len(),
            nr: m.prescribed.len(),
            na: m.inputs.len(),
        }
    }

    /// Whether state column `i` is a velocity or an acceleration (`q_dot`,
    /// `q_ddot`, `r_dot`): what a timed log may leave out.
    pub fn is_rate(&self, i: usize) -> bool {
        let (nq, nr) = (self.nq, self.nr);
        (nq..3 * nq).contains(&i) || (3 * nq + nr..3 * nq + 2 * nr).contains(&i)
    }

    /// Whether state column `i` is an entry of `a`.
    pub fn is_field(&self, i: usize) -> bool {
        let start = 3 * self.nq + 2 * self.nr;
        (start..start + self.na).contains(&i)
    }

    /// The velocity and acceleration columns' names.
    pub fn rate_names(&self) -> Vec<String> {
        (0..self.state.len())
            .filter(|&i| self.is_rate(i))
            .map(|i| self.state[i].clone())
            .collect()
    }

    /// The force columns of one kind.
    pub fn forces(&self, forces: Forces) -> &[String] {
        match forces {
            Forces::Tau => &self.tau,
            Forces::Actuators => &self.actuators,
        }
    }

    /// A complete header: the state columns, then the force columns of one kind.
    pub fn header(&self, forces: Forces) -> Vec<String> {
        self.state
            .iter()
            .chain(self.forces(forces))
            .cloned()
            .collect()
    }
}

/// The rows of a data file, in the order of [`Layout::state`] then the forces.
#[derive(Clone, Debug)]
pub struct Data {
    /// The file, for locating a row in later errors.
    pub source: SourceFile,
    /// Where the forces come from.
    pub forces: Forces,
    /// The header's columns that the model does not use, in file order.
    pub ignored: Vec<String>,
    /// The column names of the model.
    pub layout: Layout,
    /// Values per row (the state, then the forces).
    pub(crate) width: usize,
    pub(crate) values: Vec<f64>,
    /// Each row's line, as a byte range of the file.
    pub(crate) spans: Vec<Range<usize>>,
    /// Which columns of a row the file gives (the others are made by
    /// the logs module's `complete`).
    pub(crate) given: Vec<bool>,
    /// The time column, when rates are made from it.
    pub(crate) times: Option<Vec<f64>>,
    /// How the columns the file leaves out were made, if it leaves any out.
    pub derived: Option<Derived>,
    /// What the reader found suspicious (angles that look like degrees).
    pub warnings: Vec<String>,
}

impl Data {
    /// Number of data rows.
    pub fn rows(&self) -> usize {
        self.spans.len()
    }

    /// One row's values: the state (see [`Layout::state`]), then the forces.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.values[i * self.width..(i + 1) * self.width]
    }

    /// The byte range of a row's line in the file.
    pub fn span(&self, i: usize) -> Range<usize> {
        self.spans[i].clone()
    }
}

/// What was made, for the report.
#[derive(Clone, Debug, PartialEq)]
pub struct Derived {
    /// The columns made by differentiation.
    pub differentiated: Vec<String>,
    /// The entries of `a` set to constants, with their values.
    pub constants: Vec<(String, f64)>,
    /// The sampling rate, Hz.
    pub rate: f64,
    /// The filter's cut-off, Hz, and whether it was chosen from the data.
    pub cutoff: Option<(f64, bool)>,
    /// Rows cut off at each end.
    pub trimmed: usize,
}

impl std::fmt::Display for Derived {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if let Some((cutoff, chosen)) = self.cutoff {
            write!(
                f,
                "{} from the angles at {:.6} Hz: the angles low-passed at {:.3} Hz and differentiated by central differences, then every column of the regressor and the forces low-passed alike at {cutoff:.3} Hz ({}; Butterworth filters of order {} run forwards and backwards, no delay), {} rows cut off at each end where the filters have not settled",
                list(&self.differentiated),
                self.rate,
                super::signal::DIFFERENTIATE * cutoff,
                if chosen {
                    "chosen from the angles' spectrum: three times the band of 99 % of their power; --cutoff HZ sets it"
                } else {
                    "as --cutoff says"
                },
                super::signal::ORDER,
                self.trimmed
            )?;
        }
        if !self.constants.is_empty() {
            if self.cutoff.is_some() {
                write!(f, "; ")?;
            }
            let c: Vec<String> = self
                .constants
                .iter()
                .map(|(n, v)| format!("{n} = {v}"))
                .collect();
            write!(f, "constant {} (--field)", c.join(", "))?;
        }
        Ok(())
    }
}

/// One comma-separated cell: its trimmed text and byte range in the file.
struct Cell<'t> {
    text: &'t str,
    span: Range<usize>,
}

/// Splits a line (without its line end) that starts at byte `at` into trimmed cells.
fn cells(line: &str, at: usize) -> Vec<Cell<'_>> {
    let mut out = Vec::new();
    let mut start = 0;
    for piece in line.split(',') {
        let lead = piece.len() - piece.trim_start().len();
        let text = piece.trim();
        let from = at + start + lead;
        out.push(Cell {
            text,
            span: from..from + text.len(),
        });
        start += piece.len() + 1;
    }
    out
}

/// The lines of a text that hold data: `(byte offset, text without line end)`,
/// skipping blank lines and `#` comments.
fn content_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut at = 0;
    text.split_inclusive('\n').filter_map(move |raw| {
        let start = at;
        at += raw.len();
        let line = raw.strip_suffix('\n').unwrap_or(raw);
        let line = line.strip_suffix('\r').unwrap_or(line);
        let body = line.trim_start();
        (!body.is_empty() && !body.starts_with('#')).then_some((start, line))
    })
}

/// Reads a data file for a model; `path` is only used in messages.
pub fn read(g: &Generated, path: &str, bytes: &[u8]) -> Result<Data, DataError> {
    read_with(g, path, bytes, LeftOut::default())
}

/// The name of the time column, in seconds.
pub const TIME: &str = "t";

/// What a file may leave out: with `rate` (a rate is given) the velocities and
/// accelerations, with `field` (constants are given) the entries of `a`; they
/// are made by the logs module's `complete`.
#[derive(Clone, Copy, Debug, Default)]
pub struct LeftOut {
    /// A rate is given: the velocities and accelerations may be left out
    /// (with a time column they may be anyway).
    pub rate: bool,
    /// Constants of `a` are given: its entries may be left out.
    pub field: bool,
}

/// [`read`] of a file that may leave out what `left_out` says (NaN in their
/// cells until the logs module's `complete` makes them).
pub fn read_with(
    g: &Generated,
    path: &str,
    bytes: &[u8],
    left_out: LeftOut,
) -> Result<Data, DataError> {
    let (text, bad_byte) = match std::str::from_utf8(bytes) {
        Ok(t) => (t.to_string(), None),
        Err(e) => (
            String::from_utf8_lossy(bytes).into_owned(),
            Some(e.valid_up_to()),
        ),
    };
    let source = SourceFile::new(path, text);
    if let Some(at) = bad_byte {
        return Err(DataError::at(
            DataErrorKind::Encoding,
            format!("the data file is not UTF-8 text (invalid byte at offset {at})"),
            &source,
            at..at + 1,
        ));
    }
    let layout = Layout::new(g);
    let text = source.text.as_str();
    // A byte-order mark is not part of the first name.
    let bom = if text.starts_with('\u{feff}') { 3 } else { 0 };
    let mut lines = content_lines(&text[bom..]).map(|(at, l)| (at + bom, l));
    let Some((header_at, header_line)) = lines.next() else {
        let message = if text.trim().is_empty() {
            format!("{path}: the data file is empty")
        } else {
            format!("{path}: the data file has no header row (only comments and blank lines)")
        };
        let mut e = DataError::at(DataErrorKind::Empty, message, &source, 0..0);
        e.diagnostic.location = None;
        return Err(e.help(format!(
            "the first line that is not a comment names the columns: {}",
            layout
                .header(if layout.actuators.is_empty() {
                    Forces::Tau
                } else {
                    Forces::Actuators
                })
                .join(",")
        )));
    };
    let header_line_span = header_at..header_at + header_line.len();
    super::checks::separator(header_line, header_line_span.clone(), &source)?;
    let header: Vec<Cell> = cells(header_line, header_at)
        .into_iter()
        .map(|c| {
            // A quoted name: `"th1"`.
            match c.text.strip_prefix('"').and_then(|t| t.strip_suffix('"')) {
                Some(inner) => Cell {
                    text: inner,
                    span: c.span.start + 1..c.span.end - 1,
                },
                None => c,
            }
        })
        .collect();
    let names: Vec<String> = header.iter().map(|c| c.text.to_string()).collect();
    for (i, c) in header.iter().enumerate() {
        if c.text.is_empty() {
            continue;
        }
        if let Some(first) = header[..i].iter().position(|d| d.text == c.text) {
            return Err(DataError::at(
                DataErrorKind::DuplicateColumn {
                    name: c.text.to_string(),
                    first: first + 1,
                },
                format!(
                    "column `{}` appears twice in the header (cells {} and {})",
                    c.text,
                    first + 1,
                    i + 1
                ),
                &source,
                c.span.clone(),
            ));
        }
    }
    let find = |name: &str| names.iter().position(|n| n == name);
    let present = |cols: &[String]| cols.iter().filter(|c| find(c).is_some()).count();
    let (n_tau, n_act) = (present(&layout.tau), present(&layout.actuators));
    let has_actuators = !layout.actuators.is_empty();
    // Every tau column: tau. Otherwise the actuators when the model has them and
    // the header has all their columns, or at least as many of them as of tau (so
    // that an error lists the set the file was meant to have).
    let forces = if n_tau == layout.tau.len() {
        Forces::Tau
    } else if has_actuators && (n_act == layout.actuators.len() || n_act >= n_tau) {
        Forces::Actuators
    } else {
        Forces::Tau
    };
    let wanted = layout.header(forces);
    // Velocities and accelerations may be left out when the rows are timed, and
    // the field's entries when they are given as constants.
    let time_column = find(TIME).filter(|_| !wanted.iter().any(|w| w == TIME));
    let timed = time_column.is_some() || left_out.rate;
    // A column is made only when nothing in the header looks like a misspelling of it.
    let spare: Vec<&str> = names
        .iter()
        .filter(|n| !n.is_empty() && !wanted.contains(n) && n.as_str() != TIME)
        .map(String::as_str)
        .collect();
    let fillable = |i: usize| {
        let kind = (timed && layout.is_rate(i)) || (left_out.field && layout.is_field(i));
        kind && nearest(&wanted[i], spare.iter().copied()).is_none()
    };
    let missing: Vec<String> = wanted
        .iter()
        .enumerate()
        .filter(|&(i, c)| find(c).is_none() && !fillable(i))
        .map(|(_, c)| c.clone())
        .collect();
    // The time column is read only when rates are made from it; else it is ignored.
    let time = time_column
        .filter(|_| (0..wanted.len()).any(|i| find(&wanted[i]).is_none() && layout.is_rate(i)));
    if !missing.is_empty() {
        let unused: Vec<&str> = names
            .iter()
            .filter(|n| !n.is_empty() && !wanted.contains(n))
            .map(String::as_str)
            .collect();
        let pairs: Vec<(&String, &str)> = missing
            .iter()
            .filter_map(|m| nearest(m, unused.iter().copied()).map(|n| (m, n)))
            .collect();
        let near: Vec<String> = pairs
            .iter()
            .map(|(m, n)| format!("`{n}` for `{m}`"))
            .collect();
        // The caret goes under the first near name, or after the header's last cell.
        let span = pairs
            .first()
            .and_then(|(_, n)| header.iter().find(|c| c.text == *n))
            .map_or(header_line_span.end..header_line_span.end, |c| {
                c.span.clone()
            });
        let shown: Vec<String> = names
            .iter()
            .map(|n| {
                if n.is_empty() {
                    "(unnamed)".into()
                } else {
                    n.clone()
                }
            })
            .collect();
        let mut help = format!("the header has {}", list(&shown));
        if !timed && missing.iter().all(|m| layout.rate_names().contains(m)) {
            help.push_str(&format!(
                "; without velocity and acceleration columns, give a time column `{}` (seconds) or `--rate HZ`, and lagrangen derives them from the filtered angles",
                TIME
            ));
        }
        if !near.is_empty() {
            help.push_str(&format!("; did you mean {}?", near.join(", ")));
        }
        let other = match forces {
            Forces::Tau if has_actuators => Some(("actuator inputs", &layout.actuators)),
            Forces::Actuators => Some(("generalized forces", &layout.tau)),
            Forces::Tau => None,
        };
        if let Some((what, cols)) = other {
            help.push_str(&format!(
                "; the forces may also be given as the {what} {}",
                list(cols)
            ));
        }
        let model = &g.dynamics.model.name;
        let s = if missing.len() == 1 { "" } else { "s" };
        return Err(DataError::at(
            DataErrorKind::MissingColumns {
                missing: missing.clone(),
                header: names.clone(),
            },
            format!(
                "missing column{s} {}, which model `{model}` needs",
                list(&missing)
            ),
            &source,
            span,
        )
        .help(help));
    }
    let index: Vec<Option<usize>> = wanted.iter().map(|c| find(c)).collect();
    let ignored: Vec<String> = names
        .iter()
        .enumerate()
        .filter(|(i, _)| !index.contains(&Some(*i)) && Some(*i) != time)
        .map(|(i, n)| {
            if n.is_empty() {
                format!("(unnamed column {})", i + 1)
            } else {
                n.clone()
            }
        })
        .collect();
    let unused_cells: Vec<(String, Range<usize>)> = header
        .iter()
        .enumerate()
        .filter(|&(i, c)| !c.text.is_empty() && !index.contains(&Some(i)) && Some(i) != time)
        .map(|(_, c)| (c.text.to_string(), c.span.clone()))
        .collect();
    let coordinates: Vec<String> = layout.state[..layout.nq]
        .iter()
        .chain(&layout.state[3 * layout.nq..3 * layout.nq + layout.nr])
        .cloned()
        .collect();
    super::checks::foreign_columns(&unused_cells, &coordinates, &g.dynamics.model.name, &source)?;
    let width = wanted.len();
    let mut values = Vec::new();
    let mut spans = Vec::new();
    let mut times = Vec::new();
    let mut last = header_line_span.clone();
    for (at, line) in lines {
        let row = cells(line, at);
        let line_span = at..at + line.len();
        last = line_span.clone();
        if row.len() != header.len() {
            let span = match row.get(header.len()) {
                // The first cell too many.
                Some(extra) => extra.span.start..line_span.end,
                None => line_span.end..line_span.end,
            };
            return Err(DataError::at(
                DataErrorKind::CellCount {
                    expected: header.len(),
                    found: row.len(),
                },
                format!(
                    "this row has {} cells, the header has {}",
                    row.len(),
                    header.len()
                ),
                &source,
                span,
            ));
        }
        let columns = index.iter().zip(&wanted).map(|(i, n)| (*i, n.as_str()));
        for (i, name) in time.map(|t| (Some(t), TIME)).into_iter().chain(columns) {
            let Some(i) = i else {
                // Made from the other columns below.
                values.push(f64::NAN);
                continue;
            };
            let cell = &row[i];
            match cell.text.parse::<f64>() {
                Ok(x) if x.is_finite() && name == TIME && Some(i) == time => times.push(x),
                Ok(x) if x.is_finite() => values.push(x),
                _ => {
                    let what = if cell.text.is_empty() {
                        format!("the cell of column `{name}` is empty")
                    } else {
                        format!(
                            "the cell of column `{name}` is not a finite number: `{}`",
                            cell.text
                        )
                    };
                    let span = if cell.text.is_empty() {
                        cell.span.start..cell.span.start + 1
                    } else {
                        cell.span.clone()
                    };
                    return Err(DataError::at(
                        DataErrorKind::NotANumber {
                            column: name.to_string(),
                            text: cell.text.to_string(),
                        },
                        what,
                        &source,
                        span,
                    ));
                }
            }
        }
        spans.push(line_span);
    }
    let given: Vec<bool> = index.iter().map(Option::is_some).collect();
    let n = spans.len();
    let warnings: Vec<String> = (0..layout.nq)
        .filter_map(|j| super::checks::degrees(&wanted[j], (0..n).map(|i| values[i * width + j])))
        .collect();
    let times = time.map(|_| times);
    let rows = spans.len();
    let nb = g.programs.base.len();
    let equations = rows.saturating_mul(layout.nq);
    if equations <= nb {
        let need = nb / layout.nq.max(1) + 1;
        let message = format!(
            "{rows} data row{} give{} {equations} equation{} ({} per row, one per generalized coordinate), but fitting {nb} base parameters and the noise needs more than {nb}: at least {need} rows",
            if rows == 1 { "" } else { "s" },
            if rows == 1 { "s" } else { "" },
            if equations == 1 { "" } else { "s" },
            layout.nq
        );
        return Err(DataError::at(
            DataErrorKind::TooFewEquations {
                rows,
                equations,
                parameters: nb,
            },
            message,
            &source,
            last.start..last.start,
        ));
    }
    Ok(Data {
        source,
        forces,
        ignored,
        layout,
        width,
        values,
        spans,
        given,
        times,
        derived: None,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_are_trimmed_with_their_spans() {
        let line = "a, b ,,c";
        let c = cells(line, 10);
        let got: Vec<(&str, Range<usize>)> = c.iter().map(|c| (c.text, c.span.clone())).collect();
        assert_eq!(
            got,
            [("a", 10..11), ("b", 13..14), ("", 16..16), ("c", 17..18)]
        );
    }

    #[test]
    fn comments_blank_lines_and_crlf_are_skipped() {
        let text = "# a comment\r\n\r\n  \nx,y\r\n  # indented comment\n1,2";
        let got: Vec<(usize, &str)> = content_lines(text).collect();
        assert_eq!(got, [(18, "x,y"), (44, "1,2")]);
    }

    #[test]
    fn lists_read_as_prose() {
        let n = |v: &[&str]| list(&v.iter().map(|s| s.to_string()).collect::<Vec<_>>());
        assert_eq!(n(&["a"]), "`a`");
        assert_eq!(n(&["a", "b", "c"]), "`a`, `b` and `c`");
    }
}
