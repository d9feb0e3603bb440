//! Reads LaTeX in the appendix's notation into the normal form: symbols as
//! [`Notation`] prints them (`m_3`, `x_{2c}`, `\dot{\theta}_0`, `\mathrm{lc}_1`,
//! `\mathtt{th}`), the `s_{23}` / `c_{0123}` shorthand where the notation uses it,
//! `\sin(…)`, `\frac{a}{b}`, juxtaposition as multiplication, `+ -`, parentheses,
//! integer powers and `aligned` markup. A name the notation lacks (a typo such as
//! `x_{3c}`) becomes a free symbol, so a comparison can report it.

use crate::algebra::normal::{Func, OpError, Poly};
use crate::algebra::rational::Rational;
use crate::algebra::symbols::{SymId, SymbolKind, Symbols};
use crate::emit::latex::{LatexName, Notation};
use std::collections::HashMap;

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

pub(crate) fn op(e: OpError) -> String {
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
                let angle = crate::algebra::normal::as_angle(&arg, &self.reader.symbols).ok_or(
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
