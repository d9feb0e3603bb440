//! Compares published equations, read from the appendix's LaTeX by
//! [`super::reader`], entry by entry with a derivation, and renders the report.
//!
//! The reader understands exactly the notation [`crate::emit::latex`] prints: symbols such
//! as `m_3`, `x_{2c}`, `\dot{\theta}_0`, abbreviations `s_{23}` / `c_{0123}` for the
//! sine and cosine of a sum of coordinates, juxtaposition as multiplication, `+ -`,
//! parentheses, integer powers, and `aligned` / `pmatrix` environments. Symbols the
//! model does not declare (a typo such as `x_{3c}`) are read as free symbols, so the
//! comparison reports them instead of failing.

use super::reader::{Reader, op};
use crate::algebra::normal::Poly;
use crate::algebra::symbols::SymbolKind;
use crate::emit::latex::Notation;
use crate::mechanics::Dynamics;
use std::fmt::Write;

/// A failure to read the published equations.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct ReadError {
    /// 1-based line of the `$$` block in the appendix file.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

impl std::error::Error for ReadError {}

/// Whether a printed entry equals the derived one.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Verdict {
    /// Equal normal forms.
    Matches,
    /// Different normal forms.
    Differs,
}

/// One printed entry and its comparison.
#[derive(Clone, Debug)]
pub struct Row {
    /// The entry's name as printed (`m_{21}`, `C_{12}`, `g_{31}`).
    pub name: String,
    /// The verdict.
    pub verdict: Verdict,
    /// The printed LaTeX, whitespace collapsed.
    pub printed: String,
    /// The derived entry in the same notation.
    pub derived: String,
    /// `printed − derived` in normal form, in the same notation.
    pub difference: String,
    /// Symbols of the printed entry that the model does not declare, as LaTeX.
    pub undeclared: Vec<String>,
}

/// The result of comparing an appendix with a derivation.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// One row per printed entry of M, of the C matrix and of G, in that order.
    pub rows: Vec<Row>,
    /// Whether the printed `G` matched better transposed (inputs × joints).
    pub g_transposed: bool,
    /// Matching `g` entries when compared transposed, and as printed.
    pub g_matches: (usize, usize),
    /// Whether the printed velocity vector equals the squares of the model's basis.
    pub velocity_vector_matches: Vec<bool>,
}

impl Comparison {
    /// The names of the entries that differ.
    pub fn differing(&self) -> Vec<&str> {
        self.rows
            .iter()
            .filter(|r| r.verdict == Verdict::Differs)
            .map(|r| r.name.as_str())
            .collect()
    }
}

struct Block {
    line: usize,
    text: String,
}

fn blocks(text: &str) -> Vec<Block> {
    let mut out = Vec::new();
    let mut rest = text;
    let mut offset = 0;
    while let Some(start) = rest.find("$$") {
        let after = &rest[start + 2..];
        let Some(end) = after.find("$$") else { break };
        let line = text[..offset + start].matches('\n').count() + 1;
        out.push(Block {
            line,
            text: after[..end].to_string(),
        });
        let consumed = start + 2 + end + 2;
        offset += consumed;
        rest = &rest[consumed..];
    }
    out
}

/// Splits `\begin{pmatrix} … \end{pmatrix}` bodies out of a block, in order.
fn matrices(text: &str) -> Vec<Vec<Vec<String>>> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(s) = rest.find("\\begin{pmatrix}") {
        let body_start = s + "\\begin{pmatrix}".len();
        let Some(e) = rest[body_start..].find("\\end{pmatrix}") else {
            break;
        };
        let body = &rest[body_start..body_start + e];
        let rows = body
            .split("\\\\")
            .map(|r| r.split('&').map(|c| c.trim().to_string()).collect())
            .collect();
        out.push(rows);
        rest = &rest[body_start + e..];
    }
    out
}

/// The printed LaTeX of an entry on one line, without alignment markup.
fn collapse(s: &str) -> String {
    s.replace("\\begin{aligned}", " ")
        .replace("\\end{aligned}", " ")
        .replace("\\\\", " ")
        .replace('&', " ")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

/// Reads every printed entry of `appendix` (LaTeX in Markdown) and compares it with `dynamics`.
pub fn compare(dynamics: &Dynamics, appendix: &str) -> Result<Comparison, ReadError> {
    let model = &dynamics.model;
    let mut reader = Reader::new(&model.symbols);
    let mut entries: Vec<(char, usize, usize, String, Poly)> = Vec::new();
    let mut velocity_vector_matches = Vec::new();
    let mut h_printed: Vec<Vec<(String, Poly)>> = Vec::new();
    for block in blocks(appendix) {
        let err = |message: String| ReadError {
            line: block.line,
            message,
        };
        let stripped = block.text.replace("\\begin{aligned}", "");
        let text = stripped.trim();
        // `m_{11} = …` and `g_{21} = …` entries.
        if let Some((lhs, rhs)) = text.split_once('=') {
            let lhs = lhs.trim();
            let entry = ["m_{", "g_{"]
                .iter()
                .find(|p| lhs.starts_with(**p) && lhs.ends_with('}') && lhs.len() == 6);
            if let Some(prefix) = entry {
                let digits: Vec<usize> = lhs[3..5]
                    .chars()
                    .filter_map(|c| c.to_digit(10))
                    .map(|d| d as usize)
                    .collect();
                if digits.len() != 2 || digits.contains(&0) {
                    return Err(err(format!("cannot read the entry name `{lhs}`")));
                }
                let value = reader
                    .read(rhs)
                    .map_err(|m| err(format!("in `{lhs}`: {m}")))?;
                entries.push((
                    prefix.as_bytes()[0] as char,
                    digits[0],
                    digits[1],
                    collapse(rhs.trim()),
                    value,
                ));
                continue;
            }
        }
        // The C block: `\begin{pmatrix} H \end{pmatrix} \begin{pmatrix} w² \end{pmatrix}` with no `=`.
        if text.starts_with("\\begin{pmatrix}") {
            let ms = matrices(text);
            if ms.len() == 2 {
                for row in &ms[0] {
                    let mut cells = Vec::new();
                    for cell in row {
                        cells.push((
                            collapse(cell),
                            reader
                                .read(cell)
                                .map_err(|m| err(format!("in the C matrix: {m}")))?,
                        ));
                    }
                    h_printed.push(cells);
                }
                for (k, row) in ms[1].iter().enumerate() {
                    let printed = reader
                        .read(&row[0])
                        .map_err(|m| err(format!("in the velocity vector: {m}")))?;
                    let expected = model
                        .velocity_basis
                        .get(k)
                        .map(|w| w.mul(w))
                        .transpose()
                        .map_err(|e| err(op(e)))?;
                    velocity_vector_matches.push(expected.is_some_and(|w2| w2 == printed));
                }
            }
        }
    }

    let printer_symbols = reader.symbols().clone();
    let printer = Notation::new(&printer_symbols);
    let row = |name: String,
               printed: String,
               value: &Poly,
               derived: Option<&Poly>|
     -> Result<Row, ReadError> {
        let zero = Poly::zero();
        let d = derived.unwrap_or(&zero);
        let difference = value.sub(d).map_err(|e| ReadError {
            line: 0,
            message: op(e),
        })?;
        let undeclared = value
            .symbols()
            .into_iter()
            .filter(|&x| printer_symbols.get(x).kind == SymbolKind::Free)
            .map(|x| printer.render(x))
            .collect();
        Ok(Row {
            name,
            undeclared,
            verdict: if derived.is_some() && difference.is_zero() {
                Verdict::Matches
            } else {
                Verdict::Differs
            },
            printed,
            derived: derived.map_or_else(|| "(no such entry)".to_string(), |p| printer.poly(p)),
            difference: printer.poly(&difference),
        })
    };

    let derivation = |e| ReadError {
        line: 0,
        message: op(e),
    };
    let mass = dynamics.mass_matrix().map_err(derivation)?;
    let centrifugal = dynamics.centrifugal().map_err(derivation)?;
    let mut rows = Vec::new();
    for (_, i, j, printed, value) in entries.iter().filter(|e| e.0 == 'm') {
        let derived = mass.get(i - 1).and_then(|r| r.get(j - 1));
        rows.push(row(
            format!("m_{{{i}{j}}}"),
            printed.clone(),
            value,
            derived,
        )?);
    }
    for (r, cells) in h_printed.iter().enumerate() {
        for (c, (printed, value)) in cells.iter().enumerate() {
            let derived = centrifugal.get(r).and_then(|row| row.get(c));
            rows.push(row(
                format!("C_{{{}{}}}", r + 1, c + 1),
                printed.clone(),
                value,
                derived,
            )?);
        }
    }
    // The printed G may be joints × inputs or inputs × joints; compare both ways and
    // keep the orientation in which more entries match.
    let g: Vec<&(char, usize, usize, String, Poly)> =
        entries.iter().filter(|e| e.0 == 'g').collect();
    let count = |transposed: bool| {
        g.iter()
            .filter(|(_, i, j, _, v)| {
                let (r, c) = if transposed { (j, i) } else { (i, j) };
                dynamics
                    .input_matrix
                    .get(r - 1)
                    .and_then(|row| row.get(c - 1))
                    == Some(v)
            })
            .count()
    };
    let g_matches = (count(true), count(false));
    let g_transposed = g_matches.0 > g_matches.1;
    for (_, i, j, printed, value) in g {
        let (r, c) = if g_transposed { (*j, *i) } else { (*i, *j) };
        let derived = dynamics
            .input_matrix
            .get(r - 1)
            .and_then(|row| row.get(c - 1));
        rows.push(row(
            format!("g_{{{i}{j}}}"),
            printed.clone(),
            value,
            derived,
        )?);
    }
    Ok(Comparison {
        rows,
        g_transposed,
        g_matches,
        velocity_vector_matches,
    })
}

/// Renders the comparison as the Markdown report committed to `generated/`.
pub fn render(
    comparison: &Comparison,
    dynamics: &Dynamics,
    header: &str,
    appendix_path: &str,
) -> String {
    let model = &dynamics.model;
    let mut out = String::new();
    out.push_str(header);
    let differing = comparison.differing();
    let total = comparison.rows.len();
    writeln!(
        out,
        "# {}: the published appendix checked against the derivation\n",
        model.title
    )
    .unwrap();
    writeln!(
        out,
        "Every printed entry of `M`, of the matrix of the `C` term and of `G` in `{appendix_path}` was read from its \
         LaTeX into lagrangen's normal form and compared with the entry derived from `{}`.\n",
        model.source.path
    )
    .unwrap();
    writeln!(
        out,
        "**{} of {total} printed entries match; {} differ**{}\n",
        total - differing.len(),
        differing.len(),
        if differing.is_empty() {
            ".".to_string()
        } else {
            format!(
                ": {}.",
                differing
                    .iter()
                    .map(|d| format!("${d}$"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        }
    )
    .unwrap();
    let (t, p) = comparison.g_matches;
    let n = comparison
        .rows
        .iter()
        .filter(|r| r.name.starts_with("g_"))
        .count();
    if comparison.g_transposed {
        writeln!(
            out,
            "Orientation of `G`: the printed `G` is inputs × joints (its row r is input r of $a = ({})$, its column c \
             is joint c), the transpose of the derived `G`, which is joints × inputs so that tau = M q̈ + C + G a. Printed \
             $g_{{rc}}$ was therefore compared with derived G[c][r]: {t} of {n} match that way, {p} of {n} as printed.\n",
            { let n = Notation::new(&model.symbols); model.inputs.iter().map(|&a| n.render(a)).collect::<Vec<_>>().join(", ") }
        )
        .unwrap();
    } else {
        writeln!(out, "Orientation of `G`: printed $g_{{rc}}$ was compared with derived G[r][c] (joints × inputs): {p} match that way, {t} transposed.\n").unwrap();
    }
    let v = &comparison.velocity_vector_matches;
    writeln!(
        out,
        "The printed C matrix multiplies the vector of squared velocities; {} of its {} entries equal the square of the \
         model's velocity basis entry, so `C_{{rc}}` was compared with derived H[r][c].\n",
        v.iter().filter(|&&b| b).count(),
        v.len()
    )
    .unwrap();
    out.push_str("| entry | result | printed − derived |\n| --- | --- | --- |\n");
    for r in &comparison.rows {
        let verdict = if r.verdict == Verdict::Matches {
            "matches"
        } else {
            "**differs**"
        };
        let diff = if r.verdict == Verdict::Matches {
            String::new()
        } else {
            format!("${}$", r.difference)
        };
        writeln!(out, "| ${}$ | {verdict} | {diff} |", r.name).unwrap();
    }
    if !differing.is_empty() {
        out.push_str("\n## The differing entries\n");
        for r in comparison
            .rows
            .iter()
            .filter(|r| r.verdict == Verdict::Differs)
        {
            writeln!(
                out,
                "\n${}$\n\n- printed: ${}$\n- derived: ${}$\n- printed − derived: ${}$",
                r.name, r.printed, r.derived, r.difference
            )
            .unwrap();
            if !r.undeclared.is_empty() {
                let names: Vec<String> = r.undeclared.iter().map(|n| format!("${n}$")).collect();
                writeln!(
                    out,
                    "- the printed entry uses {}, which the model does not declare",
                    names.join(", ")
                )
                .unwrap();
            }
        }
    }
    out
}
