//! Reads published equations written in the appendix's LaTeX notation and compares
//! them, entry by entry, with a derivation.
//!
//! The reader understands exactly the notation [`crate::latex`] prints: symbols such
//! as `m_3`, `x_{2c}`, `\dot{\theta}_0`, abbreviations `s_{23}` / `c_{0123}` for the
//! sine and cosine of a sum of coordinates, juxtaposition as multiplication, `+ -`,
//! parentheses, integer powers, and `aligned` / `pmatrix` environments. Symbols the
//! model does not declare (a typo such as `x_{3c}`) are read as free symbols, so the
//! comparison reports them instead of failing.

use crate::lagrange::Dynamics;
use crate::latex::{LatexName, Notation};
use crate::normal::{Func, OpError, Poly};
use crate::rational::Rational;
use crate::symbols::{SymId, SymbolKind, Symbols};
use std::collections::HashMap;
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

/// Reads LaTeX expressions of the appendix's notation into the normal form.
pub struct Reader {
    notation: Notation,
    /// The model's symbols and any free symbols read so far.
    symbols: Symbols,
    free: HashMap<LatexName, SymId>,
}

impl Reader {
    /// A reader for the symbols of a model, in their [`Notation`]; names the
    /// notation does not have become free symbols.
    pub fn new(symbols: &Symbols) -> Reader {
        Reader {
            notation: Notation::new(symbols),
            symbols: symbols.clone(),
            free: HashMap::new(),
        }
    }

    /// The symbol table, including any free symbols read so far.
    pub fn symbols(&self) -> &Symbols {
        &self.symbols
    }

    /// Reads one expression.
    pub fn read(&mut self, latex: &str) -> Result<Poly, String> {
        let cleaned = latex
            .replace("\\begin{aligned}", " ")
            .replace("\\end{aligned}", " ")
            .replace("\\\\", " ")
            .replace('&', " ")
            .replace("\\left", "")
            .replace("\\right", "");
        let mut p = LatexParser {
            text: cleaned.as_bytes(),
            pos: 0,
            reader: self,
        };
        let out = p.sum()?;
        p.skip_ws();
        if p.pos < p.text.len() {
            return Err(format!(
                "unexpected `{}`",
                String::from_utf8_lossy(&p.text[p.pos..])
                    .chars()
                    .take(12)
                    .collect::<String>()
            ));
        }
        Ok(out)
    }

    fn resolve(&mut self, name: LatexName) -> Result<Poly, String> {
        if let Some(id) = self.notation.lookup(&name) {
            return Ok(Poly::symbol(id));
        }
        // `s_{23}` is sin(θ2 + θ3) when the notation abbreviates those coordinates so.
        if name.dots == 0
            && (name.base == "s" || name.base == "c")
            && let Some(angle) = self.notation.shorthand_angle(&name.sub)
        {
            let func = if name.base == "s" {
                Func::Sin
            } else {
                Func::Cos
            };
            return Ok(Poly::trig(func, angle));
        }
        if let Some(&id) = self.free.get(&name) {
            return Ok(Poly::symbol(id));
        }
        // A name the model does not have (a typo such as `x_{3c}`), as plain text.
        let base = name
            .base
            .trim_start_matches("\\mathrm{")
            .trim_start_matches("\\mathtt{")
            .trim_start_matches('\\')
            .trim_end_matches('}')
            .replace("\\_", "_");
        let mut plain = format!("{base}{}", name.sub);
        if name.dots > 0 {
            plain.push_str(if name.dots == 1 { "_dot" } else { "_ddot" });
        }
        while self.symbols.lookup(&plain).is_some() {
            plain.push('\'');
        }
        let id = self
            .symbols
            .add(&plain, SymbolKind::Free)
            .expect("checked the name is free");
        self.free.insert(name, id);
        Ok(Poly::symbol(id))
    }
}

struct LatexParser<'a> {
    text: &'a [u8],
    pos: usize,
    reader: &'a mut Reader,
}

fn op(e: OpError) -> String {
    format!("arithmetic failed: {e:?}")
}

impl LatexParser<'_> {
    fn skip_ws(&mut self) {
        while self.pos < self.text.len() && self.text[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.skip_ws();
        self.text.get(self.pos).copied()
    }

    fn starts_with(&mut self, s: &str) -> bool {
        self.skip_ws();
        self.text[self.pos..].starts_with(s.as_bytes())
    }

    fn sum(&mut self) -> Result<Poly, String> {
        let mut total = Poly::zero();
        let mut first = true;
        loop {
            let sign = match self.peek() {
                Some(b'+') => {
                    self.pos += 1;
                    1
                }
                Some(b'-') => {
                    self.pos += 1;
                    -1
                }
                _ if first => 1,
                _ => break,
            };
            first = false;
            let term = self.product()?;
            total = if sign > 0 {
                total.add(&term)
            } else {
                total.sub(&term)
            }
            .map_err(op)?;
        }
        Ok(total)
    }

    fn product(&mut self) -> Result<Poly, String> {
        let mut out = Poly::constant(Rational::ONE);
        let mut any = false;
        loop {
            if self.starts_with("\\cdot") {
                self.pos += "\\cdot".len();
                continue;
            }
            match self.peek() {
                None | Some(b'+' | b'-' | b')' | b'}') => break,
                _ => {}
            }
            let f = self.power()?;
            out = out.mul(&f).map_err(op)?;
            any = true;
        }
        if !any {
            return Err("expected a term".into());
        }
        Ok(out)
    }

    fn power(&mut self) -> Result<Poly, String> {
        let base = self.atom()?;
        if self.peek() == Some(b'^') {
            self.pos += 1;
            let exp = self.group_or_char()?;
            let n: u32 = exp
                .trim()
                .parse()
                .map_err(|_| format!("the exponent `{exp}` is not a small integer"))?;
            return base.pow(n).map_err(op);
        }
        Ok(base)
    }

    /// `{…}` or a single character, as text.
    fn group_or_char(&mut self) -> Result<String, String> {
        match self.peek() {
            Some(b'{') => {
                let start = self.pos + 1;
                let end = self.text[start..]
                    .iter()
                    .position(|&c| c == b'}')
                    .ok_or("unclosed `{`")?
                    + start;
                self.pos = end + 1;
                Ok(String::from_utf8_lossy(&self.text[start..end]).into_owned())
            }
            Some(c) => {
                self.pos += 1;
                Ok((c as char).to_string())
            }
            None => Err("expected a subscript or exponent".into()),
        }
    }

    fn atom(&mut self) -> Result<Poly, String> {
        match self.peek() {
            Some(b'(') => {
                self.pos += 1;
                let inner = self.sum()?;
                if self.peek() != Some(b')') {
                    return Err("unclosed `(`".into());
                }
                self.pos += 1;
                Ok(inner)
            }
            Some(c) if c.is_ascii_digit() => {
                let start = self.pos;
                while self.pos < self.text.len() && self.text[self.pos].is_ascii_digit() {
                    self.pos += 1;
                }
                let n: i128 = std::str::from_utf8(&self.text[start..self.pos])
                    .expect("digits")
                    .parse()
                    .map_err(|_| "number too large")?;
                Ok(Poly::constant(Rational::int(n)))
            }
            // What the printer writes besides the appendix's own notation.
            Some(b'\\') if self.starts_with("\\frac{") => {
                self.pos += "\\frac".len();
                let number = |text: String| -> Result<i128, String> {
                    text.trim()
                        .parse()
                        .map_err(|_| format!("`\\frac` of `{text}`: only numbers are read"))
                };
                let numer = number(self.group_or_char()?)?;
                let denom = number(self.group_or_char()?)?;
                let c =
                    Rational::new(numer, denom).map_err(|_| "`\\frac` with a zero denominator")?;
                Ok(Poly::constant(c))
            }
            Some(b'\\') if self.starts_with("\\sin(") || self.starts_with("\\cos(") => {
                let func = if self.starts_with("\\sin(") {
                    Func::Sin
                } else {
                    Func::Cos
                };
                self.pos += "\\sin".len();
                let arg = self.atom()?;
                let angle = crate::normal::as_angle(&arg, &self.reader.symbols).ok_or(
                    "the argument of `\\sin`/`\\cos` is not an integer combination of coordinates",
                )?;
                Ok(Poly::trig(func, angle))
            }
            Some(b'\\') if self.starts_with("\\ddot{") || self.starts_with("\\dot{") => {
                let dots = if self.starts_with("\\ddot{") { 2 } else { 1 };
                self.pos += if dots == 2 { "\\ddot{" } else { "\\dot{" }.len();
                let base = self.base()?;
                if self.peek() != Some(b'}') {
                    return Err("unclosed `\\dot{`".into());
                }
                self.pos += 1;
                self.name(dots, base)
            }
            Some(c) if c == b'\\' || c.is_ascii_alphabetic() => {
                let base = self.base()?;
                self.name(0, base)
            }
            Some(c) => Err(format!("unexpected `{}`", c as char)),
            None => Err("the expression ended early".into()),
        }
    }

    /// The base of a name: a letter, `\theta`, or `\mathrm{…}` / `\mathtt{…}` with
    /// its argument.
    fn base(&mut self) -> Result<String, String> {
        self.skip_ws();
        let start = self.pos;
        if self.text.get(self.pos) != Some(&b'\\') {
            self.pos += 1;
            return Ok(String::from_utf8_lossy(&self.text[start..self.pos]).into_owned());
        }
        self.pos += 1;
        while self.pos < self.text.len() && self.text[self.pos].is_ascii_alphabetic() {
            self.pos += 1;
        }
        let command = String::from_utf8_lossy(&self.text[start..self.pos]).into_owned();
        if command == "\\mathrm" || command == "\\mathtt" {
            if self.text.get(self.pos) != Some(&b'{') {
                return Err(format!("`{command}` without an argument"));
            }
            let close = self.text[self.pos..]
                .iter()
                .position(|&c| c == b'}')
                .ok_or_else(|| format!("unclosed `{command}{{`"))?;
            self.pos += close + 1;
            return Ok(String::from_utf8_lossy(&self.text[start..self.pos]).into_owned());
        }
        Ok(command)
    }

    fn name(&mut self, dots: u8, base: String) -> Result<Poly, String> {
        let sub = if self.text.get(self.pos) == Some(&b'_') {
            self.pos += 1;
            self.group_or_char()?
        } else {
            String::new()
        };
        self.reader.resolve(LatexName { dots, base, sub })
    }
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

    let mut rows = Vec::new();
    for (_, i, j, printed, value) in entries.iter().filter(|e| e.0 == 'm') {
        let derived = dynamics.mass_matrix.get(i - 1).and_then(|r| r.get(j - 1));
        rows.push(row(
            format!("m_{{{i}{j}}}"),
            printed.clone(),
            value,
            derived,
        )?);
    }
    for (r, cells) in h_printed.iter().enumerate() {
        for (c, (printed, value)) in cells.iter().enumerate() {
            let derived = dynamics.centrifugal.get(r).and_then(|row| row.get(c));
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
