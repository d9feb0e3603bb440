//! The appendix's notation: symbols as LaTeX (`m_3`, `x_{2c}`, `\dot{\theta}_1`),
//! sines and cosines of sums of coordinates abbreviated (`s_{23}`, `c_{0123}`), and
//! a printer for normal-form polynomials in it. The reader in [`crate::paper::reader`]
//! uses the same [`Notation`], so printing and reading are inverses.
//!
//! A [`Notation`] is made for one symbol table and is unambiguous there: each
//! symbol gets the appendix-style name when no other symbol of the table would
//! print the same (`lc1` is `\mathrm{lc}_1`, `x1c` is `x_{1c}`), and its name
//! verbatim in typewriter type otherwise (`th` beside `theta` are `\mathtt{th}` and
//! `\mathtt{theta}`, `x1c` beside `x_1c` are `\mathtt{x1c}` and `\mathtt{x\_1c}`).
//! The same fallback keeps the document's own letters (`M`, `C`, `G`, `H`, `w`,
//! `q`, `r`, `a`, `T`, `V`, `\tau`) for the document. The trigonometric shorthand
//! is used only when it cannot be read as a symbol or as another angle.

use crate::algebra::normal::{Angle, Func, Key, Poly};
use crate::algebra::rational::Rational;
use crate::algebra::symbols::{SymId, SymbolKind, Symbols};
use std::collections::{BTreeSet, HashMap};
use std::fmt::Write;

/// A symbol as the appendix writes it: a base, a subscript and dots.
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub struct LatexName {
    /// `0`, `1` or `2` dots over the base (velocity, acceleration).
    pub dots: u8,
    /// The base, as LaTeX (`m`, `\theta`, `\mathrm{lc}`, `\mathtt{x\_1c}`).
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

/// Letters the generated documents use for their own quantities; a symbol that
/// would print as one of them is written verbatim instead.
const DOCUMENT_LETTERS: &[&str] = &["M", "C", "G", "H", "w", "q", "r", "a", "T", "V", "\\tau"];

impl LatexName {
    /// The appendix-style name of a plain symbol name: `x1c → x_{1c}`, `th0 →
    /// \theta_0`, `l_thigh → l_{thigh}`, `mc → m_c`, `lc1 → \mathrm{lc}_1`. Not
    /// injective (`mc` and `m_c` print alike): [`Notation`] resolves clashes.
    pub fn of_name(name: &str) -> LatexName {
        if name.matches('_').count() > 1 || name.starts_with('_') || name.ends_with('_') {
            return LatexName::verbatim(name);
        }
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
            (None, 2, true) => (base[..1].to_string(), base[1..].to_string()),
            (None, _, _) => (format!("\\mathrm{{{base}}}"), sub.to_string()),
        };
        LatexName { dots: 0, base, sub }
    }

    /// The name exactly as written, in typewriter type (`\mathtt{x\_1c}`).
    pub fn verbatim(name: &str) -> LatexName {
        LatexName {
            dots: 0,
            base: format!("\\mathtt{{{}}}", name.replace('_', "\\_")),
            sub: String::new(),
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

    fn is_shorthand_letter(&self) -> bool {
        self.dots == 0 && (self.base == "s" || self.base == "c") && !self.sub.is_empty()
    }
}

/// The unambiguous notation of one symbol table: every symbol's [`LatexName`],
/// and which coordinates the `s_{…}`/`c_{…}` shorthand may name.
#[derive(Clone, Debug)]
pub struct Notation {
    symbols: Symbols,
    names: Vec<LatexName>,
    /// The coordinate each one-character subscript names in the shorthand.
    by_sub: HashMap<char, SymId>,
    /// Whether the shorthand is used at all (no symbol prints as `s_x` or `c_x`).
    shorthand: bool,
}

impl Notation {
    /// The notation of a table (see the module documentation for the rules).
    pub fn new(symbols: &Symbols) -> Notation {
        // Plain symbols first; derivatives take their coordinate's name with dots.
        let plain: Vec<LatexName> = symbols
            .iter()
            .map(|(_, s)| LatexName::of_name(&s.name))
            .collect();
        let mut count: HashMap<&LatexName, usize> = HashMap::new();
        for (name, (_, s)) in plain.iter().zip(symbols.iter()) {
            if !matches!(
                s.kind,
                SymbolKind::Velocity(_) | SymbolKind::Acceleration(_)
            ) {
                *count.entry(name).or_default() += 1;
            }
        }
        let unique: Vec<bool> = plain
            .iter()
            .map(|n| {
                count.get(n).is_some_and(|&c| c == 1)
                    && !DOCUMENT_LETTERS.contains(&n.render().as_str())
            })
            .collect();
        let base_name = |id: SymId| {
            if unique[id.index()] {
                plain[id.index()].clone()
            } else {
                LatexName::verbatim(symbols.name(id))
            }
        };
        let names: Vec<LatexName> = symbols
            .iter()
            .map(|(id, s)| match s.kind {
                SymbolKind::Velocity(q) => LatexName {
                    dots: 1,
                    ..base_name(q)
                },
                SymbolKind::Acceleration(q) => LatexName {
                    dots: 2,
                    ..base_name(q)
                },
                _ => base_name(id),
            })
            .collect();
        let shorthand = !names.iter().any(LatexName::is_shorthand_letter);
        // A coordinate is named by its one-character subscript when no other coordinate shares it.
        let mut subs: HashMap<char, Vec<SymId>> = HashMap::new();
        for (id, s) in symbols.iter() {
            let sub = &names[id.index()].sub;
            if let (SymbolKind::Coordinate(_), [c]) =
                (s.kind, sub.chars().collect::<Vec<_>>().as_slice())
            {
                subs.entry(*c).or_default().push(id);
            }
        }
        let by_sub = subs
            .into_iter()
            .filter(|(_, ids)| ids.len() == 1)
            .map(|(c, ids)| (c, ids[0]))
            .collect();
        Notation {
            symbols: symbols.clone(),
            names,
            by_sub,
            shorthand,
        }
    }

    /// The symbol table.
    pub fn symbols(&self) -> &Symbols {
        &self.symbols
    }

    /// A symbol's name.
    pub fn name(&self, id: SymId) -> &LatexName {
        &self.names[id.index()]
    }

    /// A symbol's name, rendered.
    pub fn render(&self, id: SymId) -> String {
        self.names[id.index()].render()
    }

    /// The symbol a name stands for.
    pub fn lookup(&self, name: &LatexName) -> Option<SymId> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| SymId(i as u32))
    }

    /// The angle that a shorthand's subscript names (`23` → `θ2 + θ3`), if the
    /// shorthand is in use and every character names a coordinate.
    pub fn shorthand_angle(&self, sub: &str) -> Option<Angle> {
        if !self.shorthand || sub.is_empty() {
            return None;
        }
        let mut angle: Vec<(SymId, i64)> = Vec::new();
        for c in sub.chars() {
            let id = *self.by_sub.get(&c)?;
            match angle.iter_mut().find(|(s, _)| *s == id) {
                Some(e) => e.1 += 1,
                None => angle.push((id, 1)),
            }
        }
        angle.sort_unstable();
        Some(Angle(angle.into()))
    }

    /// The shorthand of an angle (`c_{23}` without the letter: `_{23}`), when it has one.
    fn shorthand_sub(&self, angle: &Angle) -> Option<String> {
        if !self.shorthand || angle.is_zero() {
            return None;
        }
        let mut subs = String::new();
        for &(s, n) in &angle.0 {
            let sub = &self.names[s.index()].sub;
            if n != 1
                || self.by_sub.get(&sub.chars().next()?) != Some(&s)
                || sub.chars().count() != 1
            {
                return None;
            }
            subs.push_str(sub);
        }
        Some(if subs.chars().count() == 1 {
            format!("_{subs}")
        } else {
            format!("_{{{subs}}}")
        })
    }

    /// `\sin(\theta_1 - 2 \theta_2)`: the function written out.
    pub fn trig_in_full(&self, func: Func, angle: &Angle) -> String {
        let mut arg = String::new();
        for (i, &(s, n)) in angle.0.iter().enumerate() {
            let sign = match (i, n < 0) {
                (0, false) => "",
                (0, true) => "-",
                (_, false) => " + ",
                (_, true) => " - ",
            };
            let mag = n.unsigned_abs();
            let coef = if mag == 1 {
                String::new()
            } else {
                format!("{mag} ")
            };
            write!(arg, "{sign}{coef}{}", self.render(s)).unwrap();
        }
        let f = if func == Func::Sin { "\\sin" } else { "\\cos" };
        format!("{f}({arg})")
    }

    /// `s_{23}` / `c_{0123}` when the angle has a shorthand, else the function in full.
    pub fn trig(&self, func: Func, angle: &Angle) -> String {
        match self.shorthand_sub(angle) {
            Some(sub) => format!("{}{sub}", if func == Func::Sin { "s" } else { "c" }),
            None => self.trig_in_full(func, angle),
        }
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
            let name = self.render(s);
            factors.push(match e {
                1 => name,
                2..=9 => format!("{name}^{e}"),
                _ => format!("{name}^{{{e}}}"),
            });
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

    /// The shorthands the given polynomials print, each with its meaning
    /// (`("c_{23}", "\cos(\theta_2 + \theta_3)")`), in a stable order.
    pub fn shorthands<'p>(
        &self,
        polys: impl IntoIterator<Item = &'p Poly>,
    ) -> Vec<(String, String)> {
        let mut used: BTreeSet<(Angle, Func)> = BTreeSet::new();
        for p in polys {
            for (k, _) in p.terms() {
                if k.func != Func::One && self.shorthand_sub(&k.angle).is_some() {
                    used.insert((k.angle.clone(), k.func));
                }
            }
        }
        let mut out: Vec<(usize, String, String)> = used
            .into_iter()
            .map(|(angle, func)| {
                (
                    angle.0.len(),
                    self.trig(func, &angle),
                    self.trig_in_full(func, &angle),
                )
            })
            .collect();
        // Angles of fewer coordinates first, then as printed (cosines before sines).
        out.sort_by(|a, b| (a.0, &a.1).cmp(&(b.0, &b.1)));
        out.into_iter().map(|(_, s, f)| (s, f)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algebra::symbols::Role;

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
            ("lc1", "\\mathrm{lc}_1"),
            ("a_b_c", "\\mathtt{a\\_b\\_c}"),
        ];
        for (name, latex) in cases {
            assert_eq!(LatexName::of_name(name).render(), latex, "{name}");
        }
    }

    /// Names that would print alike, or as the documents' own letters, are
    /// written verbatim; the rest keep the appendix's style.
    #[test]
    fn clashing_names_are_written_verbatim() {
        let mut s = Symbols::new();
        for p in ["mc", "m_c", "x1c", "M", "l2"] {
            s.add(p, SymbolKind::Parameter);
        }
        for q in ["th", "theta", "q1"] {
            s.add_coordinate(q, Role::Generalized).unwrap();
        }
        let n = Notation::new(&s);
        let show = |name: &str| n.render(s.lookup(name).unwrap());
        assert_eq!(show("mc"), "\\mathtt{mc}");
        assert_eq!(show("m_c"), "\\mathtt{m\\_c}");
        assert_eq!(show("x1c"), "x_{1c}");
        assert_eq!(show("M"), "\\mathtt{M}");
        assert_eq!(show("l2"), "l_2");
        assert_eq!(show("th"), "\\mathtt{th}");
        assert_eq!(show("theta_dot"), "\\dot{\\mathtt{theta}}");
        assert_eq!(show("q1"), "q_1");
    }

    /// A parameter printing as `c_2` turns the shorthand off; two coordinates with
    /// the same subscript are never abbreviated.
    #[test]
    fn the_shorthand_never_clashes() {
        let mut s = Symbols::new();
        s.add("c2", SymbolKind::Parameter);
        let a = s.add_coordinate("th2", Role::Generalized).unwrap();
        let n = Notation::new(&s);
        assert_eq!(n.trig(Func::Cos, &Angle::of(a)), "\\cos(\\theta_2)");

        let mut s = Symbols::new();
        let a = s.add_coordinate("th1", Role::Generalized).unwrap();
        let b = s.add_coordinate("phi1", Role::Generalized).unwrap();
        let c = s.add_coordinate("th2", Role::Generalized).unwrap();
        let n = Notation::new(&s);
        assert_eq!(n.trig(Func::Sin, &Angle::of(c)), "s_2");
        assert_eq!(n.trig(Func::Sin, &Angle::of(a)), "\\sin(\\theta_1)");
        assert_eq!(n.trig(Func::Cos, &Angle::of(b)), "\\cos(\\phi_1)");
    }
}
