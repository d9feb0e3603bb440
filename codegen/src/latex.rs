//! The appendix's notation: symbols as LaTeX (`m_3`, `x_{2c}`, `\dot{\theta}_1`),
//! sines and cosines of angle sums abbreviated (`s_{23}`, `c_{0123}`), and a
//! printer for normal-form polynomials in it. The reader in [`crate::appendix`]
//! uses the same [`LatexName`]s, so printing and reading are inverses.

use crate::normal::{Angle, Func, Key, Poly};
use crate::rational::Rational;
use crate::symbols::{SymId, SymbolKind, Symbols};
use std::fmt::Write;

/// A symbol as the appendix writes it: a base letter, a subscript and dots.
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub struct LatexName {
    /// `0`, `1` or `2` dots over the base (velocity, acceleration).
    pub dots: u8,
    /// The base, as LaTeX (`m`, `\theta`).
    pub base: String,
    /// The subscript text (`3`, `2c`), empty for none.
    pub sub: String,
}

const GREEK: &[(&str, &str)] = &[
    ("th", "\\theta"),
    ("theta", "\\theta"),
    ("phi", "\\phi"),
    ("psi", "\\psi"),
    ("alpha", "\\alpha"),
    ("beta", "\\beta"),
    ("gamma", "\\gamma"),
    ("delta", "\\delta"),
    ("tau", "\\tau"),
    ("omega", "\\omega"),
];

impl LatexName {
    /// The LaTeX name of a plain symbol name: `x1c → x_{1c}`, `th0 → \theta_0`,
    /// `l_thigh → l_{thigh}`.
    pub fn of_name(name: &str) -> LatexName {
        let (base, sub) = match name.split_once('_') {
            Some((b, s)) => (b, s),
            None => {
                let cut = name
                    .find(|c: char| !c.is_ascii_alphabetic())
                    .unwrap_or(name.len());
                name.split_at(cut)
            }
        };
        let greek = GREEK
            .iter()
            .find(|(n, _)| *n == base)
            .map(|(_, g)| g.to_string());
        // Two letters and no subscript read as a letter with a subscript: `mc → m_c`.
        let (base, sub) = match (greek, base.chars().count(), sub.is_empty()) {
            (Some(g), _, _) => (g, sub.to_string()),
            (None, 1, _) => (base.to_string(), sub.to_string()),
            (None, 2, true) if base.is_ascii() => (base[..1].to_string(), base[1..].to_string()),
            (None, _, _) => (format!("\\mathrm{{{base}}}"), sub.to_string()),
        };
        LatexName { dots: 0, base, sub }
    }

    /// The LaTeX name of a symbol of a table (derivatives get dots).
    pub fn of(symbols: &Symbols, id: SymId) -> LatexName {
        match symbols.get(id).kind {
            SymbolKind::Velocity(q) => LatexName {
                dots: 1,
                ..LatexName::of_name(symbols.name(q))
            },
            SymbolKind::Acceleration(q) => LatexName {
                dots: 2,
                ..LatexName::of_name(symbols.name(q))
            },
            _ => LatexName::of_name(symbols.name(id)),
        }
    }

    /// Renders it: `\dot{\theta}_1`, `x_{2c}`.
    pub fn render(&self) -> String {
        let mut out = match self.dots {
            0 => self.base.clone(),
            1 => format!("\\dot{{{}}}", self.base),
            _ => format!("\\ddot{{{}}}", self.base),
        };
        match self.sub.chars().count() {
            0 => {}
            1 => write!(out, "_{}", self.sub).unwrap(),
            _ => write!(out, "_{{{}}}", self.sub).unwrap(),
        }
        out
    }
}

/// Prints normal-form polynomials in the appendix's notation.
pub struct Printer<'a> {
    symbols: &'a Symbols,
}

impl<'a> Printer<'a> {
    /// A printer for a symbol table.
    pub fn new(symbols: &'a Symbols) -> Printer<'a> {
        Printer { symbols }
    }

    /// `s_{23}` / `c_{0123}` when the angle is a plain sum of coordinates with
    /// one-character subscripts, else `\sin(\theta_1 - 2\theta_2)`.
    pub fn trig(&self, func: Func, angle: &Angle) -> String {
        let names: Vec<LatexName> = angle
            .0
            .iter()
            .map(|&(s, _)| LatexName::of(self.symbols, s))
            .collect();
        let plain_sum = angle.0.iter().all(|&(_, n)| n == 1)
            && names.iter().all(|n| n.sub.chars().count() == 1);
        let letter = if func == Func::Sin { "s" } else { "c" };
        if plain_sum {
            let subs: String = names.iter().map(|n| n.sub.as_str()).collect();
            return if subs.chars().count() == 1 {
                format!("{letter}_{subs}")
            } else {
                format!("{letter}_{{{subs}}}")
            };
        }
        let mut arg = String::new();
        for (i, (&(_, n), name)) in angle.0.iter().zip(&names).enumerate() {
            let sign = if n < 0 {
                "-"
            } else if i > 0 {
                "+"
            } else {
                ""
            };
            let sep = if i > 0 { " " } else { "" };
            let mag = n.unsigned_abs();
            let coef = if mag == 1 {
                String::new()
            } else {
                mag.to_string()
            };
            if i > 0 {
                write!(arg, "{sep}{sign} {coef}{}", name.render()).unwrap();
            } else {
                write!(arg, "{sign}{coef}{}", name.render()).unwrap();
            }
        }
        let f = if func == Func::Sin { "\\sin" } else { "\\cos" };
        format!("{f}({arg})")
    }

    /// One term without its sign: `2 m_3 l_1 l_3 c_{23}`, `\frac{1}{2} I_1`.
    fn term(&self, key: &Key, magnitude: Rational) -> String {
        let mut factors: Vec<String> = Vec::new();
        let has_symbols = !key.mono.0.is_empty() || key.func != Func::One;
        if magnitude != Rational::ONE || !has_symbols {
            factors.push(if magnitude.is_integer() {
                magnitude.numer().to_string()
            } else {
                format!("\\frac{{{}}}{{{}}}", magnitude.numer(), magnitude.denom())
            });
        }
        for &(s, e) in &key.mono.0 {
            let name = LatexName::of(self.symbols, s).render();
            factors.push(if e == 1 { name } else { format!("{name}^{e}") });
        }
        if key.func != Func::One {
            factors.push(self.trig(key.func, &key.angle));
        }
        factors.join(" ")
    }

    /// The whole polynomial, terms grouped by their trigonometric factor
    /// (constants first), `0` when empty.
    pub fn poly(&self, p: &Poly) -> String {
        let mut terms: Vec<(&Key, Rational)> = p.terms().collect();
        terms.sort_by(|(a, _), (b, _)| {
            (a.func != Func::One, &a.angle, a.func, &a.mono).cmp(&(
                b.func != Func::One,
                &b.angle,
                b.func,
                &b.mono,
            ))
        });
        if terms.is_empty() {
            return "0".to_string();
        }
        let mut out = String::new();
        for (i, (k, c)) in terms.into_iter().enumerate() {
            let magnitude = if c.is_negative() {
                c.checked_neg().expect("negating a reduced i128 numerator")
            } else {
                c
            };
            let body = self.term(k, magnitude);
            match (i, c.is_negative()) {
                (0, false) => out.push_str(&body),
                (0, true) => write!(out, "-{body}").unwrap(),
                (_, false) => write!(out, " + {body}").unwrap(),
                (_, true) => write!(out, " - {body}").unwrap(),
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_follow_the_appendix() {
        let cases = [
            ("m3", "m_3"),
            ("x1c", "x_{1c}"),
            ("I2", "I_2"),
            ("th0", "\\theta_0"),
            ("l_thigh", "l_{thigh}"),
            ("g", "g"),
            ("mass", "\\mathrm{mass}"),
            ("mc", "m_c"),
            ("Ip", "I_p"),
        ];
        for (name, latex) in cases {
            assert_eq!(LatexName::of_name(name).render(), latex, "{name}");
        }
    }
}
