//! The trigonometric-polynomial normal form.
//!
//! Every quantity of planar rigid-body mechanics is a sum of terms
//! `rational × monomial(symbols) × f(Σ nᵢ·qᵢ)` with `f ∈ {1, sin, cos}` and integer
//! `nᵢ` over coordinates. Products of trigonometric factors are turned into sums,
//! angles get a canonical sign (first coefficient positive, `sin(−x) = −sin x`), and
//! like terms are merged, so two equal expressions have equal normal forms and
//! `sin² + cos² = 1` holds by construction. Differentiation stays in the form
//! (`super::calculus`).

use crate::algebra::rational::{Overflow, Rational};
use crate::algebra::short::Short;
use crate::algebra::symbols::{SymId, Symbols};

/// Polynomials with more terms than this are rejected as a [`OpError::TooLarge`],
/// so a hostile model cannot exhaust memory.
pub const MAX_TERMS: usize = 200_000;

/// A product of symbols with positive integer exponents, sorted by symbol.
#[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Debug, Default)]
pub struct Monomial(pub Short<(SymId, u32), 4>);

/// An integer combination of coordinates, sorted by symbol, no zero coefficients.
/// Canonical angles have a positive first coefficient.
#[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Debug, Default)]
pub struct Angle(pub Short<(SymId, i64), 4>);

/// The trigonometric factor of a term.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub enum Func {
    /// No trigonometric factor (the angle is empty).
    One,
    /// `cos(angle)`.
    Cos,
    /// `sin(angle)`.
    Sin,
}

/// The non-coefficient part of a term: the key under which like terms merge.
#[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct Key {
    /// The symbols.
    pub mono: Monomial,
    /// `1`, `sin` or `cos`.
    pub func: Func,
    /// The angle of `func` (empty for [`Func::One`]).
    pub angle: Angle,
}

/// An expression in normal form: a sum of `coefficient × key` with no zero coefficients.
#[derive(Clone, PartialEq, Eq, Hash, Debug, Default)]
pub struct Poly {
    /// Sorted by key, no two equal keys, no zero coefficients (read by
    /// `calculus` too, whose derivatives walk the terms).
    pub(super) terms: Vec<(Key, Rational)>,
}

/// Why an operation on the normal form failed.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum OpError {
    /// A coefficient overflowed.
    Overflow,
    /// The result would have more than [`MAX_TERMS`] terms.
    TooLarge,
    /// A time derivative needs the derivative of this symbol, which the model lacks.
    NoRate(SymId),
}

impl From<Overflow> for OpError {
    fn from(_: Overflow) -> OpError {
        OpError::Overflow
    }
}

impl Monomial {
    /// The empty product.
    pub fn one() -> Monomial {
        Monomial(Short::new())
    }

    pub(super) fn mul(&self, other: &Monomial) -> Result<Monomial, OpError> {
        let (a, b) = (&self.0, &other.0);
        // Built in place: most monomials fit the inline storage, and this is
        // the innermost loop of every product.
        let mut out = Short::new();
        let (mut i, mut j) = (0, 0);
        while i < a.len() && j < b.len() {
            match a[i].0.cmp(&b[j].0) {
                std::cmp::Ordering::Less => {
                    out.push(a[i]);
                    i += 1;
                }
                std::cmp::Ordering::Greater => {
                    out.push(b[j]);
                    j += 1;
                }
                std::cmp::Ordering::Equal => {
                    out.push((a[i].0, a[i].1.checked_add(b[j].1).ok_or(OpError::Overflow)?));
                    i += 1;
                    j += 1;
                }
            }
        }
        for &x in a[i..].iter().chain(&b[j..]) {
            out.push(x);
        }
        Ok(Monomial(out))
    }

    /// The exponent of a symbol (0 if absent).
    pub fn degree(&self, s: SymId) -> u32 {
        self.0.iter().find(|(x, _)| *x == s).map_or(0, |&(_, e)| e)
    }
}

impl Angle {
    /// The angle of one symbol.
    pub fn of(s: SymId) -> Angle {
        Angle(vec![(s, 1)].into())
    }

    /// Whether this is the zero angle.
    pub fn is_zero(&self) -> bool {
        self.0.is_empty()
    }

    /// The coefficient of a symbol.
    pub fn coefficient(&self, s: SymId) -> i64 {
        self.0.iter().find(|(x, _)| *x == s).map_or(0, |&(_, n)| n)
    }

    /// `self + sign·other`, merging the two sorted coefficient lists.
    pub(crate) fn combine(&self, other: &Angle, sign: i64) -> Result<Angle, OpError> {
        let (a, b) = (&self.0, &other.0);
        let mut out = Short::new();
        let (mut i, mut j) = (0, 0);
        let scaled = |n: i64| n.checked_mul(sign).ok_or(OpError::Overflow);
        while i < a.len() || j < b.len() {
            let take_a = j == b.len() || (i < a.len() && a[i].0 < b[j].0);
            let take_b = i == a.len() || (j < b.len() && b[j].0 < a[i].0);
            if take_a {
                out.push(a[i]);
                i += 1;
            } else if take_b {
                out.push((b[j].0, scaled(b[j].1)?));
                j += 1;
            } else {
                let n = a[i]
                    .1
                    .checked_add(scaled(b[j].1)?)
                    .ok_or(OpError::Overflow)?;
                if n != 0 {
                    out.push((a[i].0, n));
                }
                i += 1;
                j += 1;
            }
        }
        Ok(Angle(out))
    }

    /// `(sign, canonical angle)` with `self = sign · canonical`.
    fn canonical(self) -> (i64, Angle) {
        match self.0.first() {
            Some(&(_, n)) if n < 0 => (-1, Angle(self.0.iter().map(|&(s, n)| (s, -n)).collect())),
            _ => (1, self),
        }
    }
}

/// `f(angle)` as `(coefficient, func, canonical angle)`, or `None` when it is zero.
fn trig(func: Func, angle: Angle) -> Option<(Rational, Func, Angle)> {
    let (sign, angle) = angle.canonical();
    match func {
        _ if angle.is_zero() => match func {
            Func::Sin => None,
            Func::Cos | Func::One => Some((Rational::ONE, Func::One, angle)),
        },
        Func::One => Some((Rational::ONE, Func::One, Angle::default())),
        Func::Cos => Some((Rational::ONE, Func::Cos, angle)),
        Func::Sin => Some((Rational::int(sign as i128), Func::Sin, angle)),
    }
}

/// `c · func(angle)`.
type TrigTerm = (Rational, Func, Angle);

/// The product of two trigonometric factors as a sum of at most two factors
/// (`None` marks an absent one; no allocation, as this runs per term pair).
fn trig_mul(f: Func, a: &Angle, g: Func, b: &Angle) -> Result<[Option<TrigTerm>; 2], OpError> {
    let parts = match (f, g) {
        (Func::One, _) => return Ok([trig(g, b.clone()), None]),
        (_, Func::One) => return Ok([trig(f, a.clone()), None]),
        _ => {
            let half = Rational::new(1, 2)?;
            let neg_half = half.checked_neg()?;
            let (diff, sum) = (a.combine(b, -1)?, a.combine(b, 1)?);
            match (f, g) {
                // cos a cos b = ½cos(a−b) + ½cos(a+b)
                (Func::Cos, Func::Cos) => [(half, Func::Cos, diff), (half, Func::Cos, sum)],
                // sin a sin b = ½cos(a−b) − ½cos(a+b)
                (Func::Sin, Func::Sin) => [(half, Func::Cos, diff), (neg_half, Func::Cos, sum)],
                // sin a cos b = ½sin(a+b) + ½sin(a−b)
                (Func::Sin, Func::Cos) => [(half, Func::Sin, sum), (half, Func::Sin, diff)],
                // cos a sin b = ½sin(a+b) − ½sin(a−b)
                _ => [(half, Func::Sin, sum), (neg_half, Func::Sin, diff)],
            }
        }
    };
    let [x, y] = parts.map(|(c, func, angle)| {
        trig(func, angle).map(|(s, func, angle)| Ok::<_, OpError>((c.checked_mul(s)?, func, angle)))
    });
    Ok([x.transpose()?, y.transpose()?])
}

impl Poly {
    /// Zero.
    pub fn zero() -> Poly {
        Poly::default()
    }

    /// A rational constant.
    pub fn constant(c: Rational) -> Poly {
        let mut p = Poly::zero();
        p.insert(
            Key {
                mono: Monomial::one(),
                func: Func::One,
                angle: Angle::default(),
            },
            c,
        );
        p
    }

    /// A symbol.
    pub fn symbol(s: SymId) -> Poly {
        let mut p = Poly::zero();
        p.insert(
            Key {
                mono: Monomial(vec![(s, 1)].into()),
                func: Func::One,
                angle: Angle::default(),
            },
            Rational::ONE,
        );
        p
    }

    /// `sin(angle)`, `cos(angle)` (or `1`).
    pub fn trig(func: Func, angle: Angle) -> Poly {
        let mut p = Poly::zero();
        if let Some((c, func, angle)) = trig(func, angle) {
            p.insert(
                Key {
                    mono: Monomial::one(),
                    func,
                    angle,
                },
                c,
            );
        }
        p
    }

    fn insert(&mut self, key: Key, c: Rational) {
        if !c.is_zero() {
            self.terms.push((key, c));
        }
    }

    /// Sorts terms by key, merges like terms and drops zeros: the normal form.
    pub(super) fn normalize(mut terms: Vec<(Key, Rational)>) -> Result<Poly, OpError> {
        terms.sort_unstable_by(|a, b| a.0.cmp(&b.0));
        // Merged in place: `terms[..kept]` is the result so far.
        let mut kept = 0;
        for i in 0..terms.len() {
            if kept > 0 && terms[kept - 1].0 == terms[i].0 {
                let c = terms[i].1;
                terms[kept - 1].1 = terms[kept - 1].1.checked_add(c)?;
                continue;
            }
            if kept > 0 && terms[kept - 1].1.is_zero() {
                kept -= 1;
            }
            // Terms are large; most are already in place.
            if kept != i {
                terms.swap(kept, i);
            }
            kept += 1;
        }
        if kept > 0 && terms[kept - 1].1.is_zero() {
            kept -= 1;
        }
        terms.truncate(kept);
        if terms.len() > MAX_TERMS {
            return Err(OpError::TooLarge);
        }
        // Merging often leaves a fraction of the buffer (a derivative's parts
        // cancel); a polynomial kept for the whole build should not hold it.
        if terms.capacity() > 2 * terms.len() + 4 {
            terms.shrink_to_fit();
        }
        Ok(Poly { terms })
    }

    /// The terms in key order.
    pub fn terms(&self) -> impl Iterator<Item = (&Key, Rational)> {
        self.terms.iter().map(|(k, c)| (k, *c))
    }

    /// The number of terms.
    pub fn term_count(&self) -> usize {
        self.terms.len()
    }

    /// Whether this is zero.
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// The value if this is a constant.
    pub fn as_constant(&self) -> Option<Rational> {
        match self.terms.as_slice() {
            [] => Some(Rational::ZERO),
            [(k, c)] => (k.mono.0.is_empty() && k.func == Func::One).then_some(*c),
            _ => None,
        }
    }

    /// `self + c·other` by merging the two sorted term lists.
    fn merge(&self, other: &Poly, c: Rational) -> Result<Poly, OpError> {
        let (a, b) = (&self.terms, &other.terms);
        let mut out = Vec::with_capacity(a.len() + b.len());
        let (mut i, mut j) = (0, 0);
        while i < a.len() && j < b.len() {
            match a[i].0.cmp(&b[j].0) {
                std::cmp::Ordering::Less => {
                    out.push(a[i].clone());
                    i += 1;
                }
                std::cmp::Ordering::Greater => {
                    out.push((b[j].0.clone(), b[j].1.checked_mul(c)?));
                    j += 1;
                }
                std::cmp::Ordering::Equal => {
                    let sum = a[i].1.checked_add(b[j].1.checked_mul(c)?)?;
                    if !sum.is_zero() {
                        out.push((a[i].0.clone(), sum));
                    }
                    i += 1;
                    j += 1;
                }
            }
        }
        out.extend_from_slice(&a[i..]);
        for (k, v) in &b[j..] {
            out.push((k.clone(), v.checked_mul(c)?));
        }
        if out.len() > MAX_TERMS {
            return Err(OpError::TooLarge);
        }
        Ok(Poly { terms: out })
    }

    /// `self + other`.
    pub fn add(&self, other: &Poly) -> Result<Poly, OpError> {
        self.merge(other, Rational::ONE)
    }

    /// `self - other`.
    pub fn sub(&self, other: &Poly) -> Result<Poly, OpError> {
        self.merge(other, Rational::int(-1))
    }

    /// `-self`.
    pub fn neg(&self) -> Result<Poly, OpError> {
        self.scale(Rational::int(-1))
    }

    /// `c · self`.
    pub fn scale(&self, c: Rational) -> Result<Poly, OpError> {
        if c.is_zero() {
            return Ok(Poly::zero());
        }
        let terms = self
            .terms
            .iter()
            .map(|(k, v)| Ok((k.clone(), v.checked_mul(c)?)))
            .collect::<Result<_, OpError>>()?;
        Ok(Poly { terms })
    }

    /// `self · other`, with products of sines and cosines turned into sums.
    pub fn mul(&self, other: &Poly) -> Result<Poly, OpError> {
        if self.terms.len().saturating_mul(other.terms.len()) > 2 * MAX_TERMS {
            return Err(OpError::TooLarge);
        }
        let mut out = Vec::with_capacity(2 * self.terms.len() * other.terms.len());
        for (ka, ca) in &self.terms {
            for (kb, cb) in &other.terms {
                let mono = ka.mono.mul(&kb.mono)?;
                let c = ca.checked_mul(*cb)?;
                for (f, func, angle) in trig_mul(ka.func, &ka.angle, kb.func, &kb.angle)?
                    .into_iter()
                    .flatten()
                {
                    out.push((
                        Key {
                            mono: mono.clone(),
                            func,
                            angle,
                        },
                        c.checked_mul(f)?,
                    ));
                }
            }
        }
        Poly::normalize(out)
    }

    /// `self ^ exp`.
    pub fn pow(&self, exp: u32) -> Result<Poly, OpError> {
        let mut out = Poly::constant(Rational::ONE);
        for _ in 0..exp {
            out = out.mul(self)?;
        }
        Ok(out)
    }

    /// Maps every angle through `f` (a linear change of coordinates), keeping the
    /// normal form canonical; `Ok(None)` when `f` declines an angle.
    pub fn map_angles(&self, f: &dyn Fn(&Angle) -> Option<Angle>) -> Result<Option<Poly>, OpError> {
        let mut out = Vec::with_capacity(self.terms.len());
        for (k, c) in &self.terms {
            if k.func == Func::One {
                out.push((k.clone(), *c));
                continue;
            }
            let Some(angle) = f(&k.angle) else {
                return Ok(None);
            };
            if let Some((sign, func, angle)) = trig(k.func, angle) {
                out.push((
                    Key {
                        mono: k.mono.clone(),
                        func,
                        angle,
                    },
                    c.checked_mul(sign)?,
                ));
            }
        }
        Poly::normalize(out).map(Some)
    }

    /// Replaces symbols in monomials by polynomials (angles are left alone).
    pub fn substitute(
        &self,
        map: &std::collections::HashMap<SymId, Poly>,
    ) -> Result<Poly, OpError> {
        let mut parts = Vec::with_capacity(self.terms.len());
        for (k, c) in &self.terms {
            let (mapped, kept): (Vec<_>, Vec<_>) =
                k.mono.0.iter().partition(|(s, _)| map.contains_key(s));
            let mut term = Poly {
                terms: vec![(
                    Key {
                        mono: Monomial(kept.into()),
                        func: k.func,
                        angle: k.angle.clone(),
                    },
                    *c,
                )],
            };
            for (s, e) in mapped {
                term = term.mul(&map[&s].pow(e)?)?;
            }
            parts.push(term);
        }
        Poly::sum(parts)
    }

    /// The sum of many polynomials at once (one sort instead of a merge per term).
    pub fn sum(parts: impl IntoIterator<Item = Poly>) -> Result<Poly, OpError> {
        let mut terms = Vec::new();
        for p in parts {
            terms.extend(p.terms);
            if terms.len() > 8 * MAX_TERMS {
                return Err(OpError::TooLarge);
            }
        }
        Poly::normalize(terms)
    }

    /// Every symbol that occurs, in monomials or in angles, in id order.
    pub fn symbols(&self) -> Vec<SymId> {
        let mut seen: Vec<SymId> = Vec::new();
        for (k, _) in &self.terms {
            seen.extend(k.mono.0.iter().map(|&(s, _)| s));
            seen.extend(k.angle.0.iter().map(|&(s, _)| s));
        }
        seen.sort_unstable();
        seen.dedup();
        seen
    }

    /// Whether `s` occurs anywhere.
    pub fn contains(&self, s: SymId) -> bool {
        self.terms
            .iter()
            .any(|(k, _)| k.mono.degree(s) > 0 || k.angle.coefficient(s) != 0)
    }

    /// The value at a point: `values[id]` is the value of symbol `id`.
    pub fn eval(&self, values: &[f64]) -> f64 {
        self.terms
            .iter()
            .map(|(k, c)| {
                let mono: f64 = k
                    .mono
                    .0
                    .iter()
                    .map(|&(s, e)| values[s.index()].powi(e as i32))
                    .product();
                let angle: f64 = k
                    .angle
                    .0
                    .iter()
                    .map(|&(s, n)| n as f64 * values[s.index()])
                    .sum();
                let f = match k.func {
                    Func::One => 1.0,
                    Func::Sin => angle.sin(),
                    Func::Cos => angle.cos(),
                };
                c.to_f64() * mono * f
            })
            .sum()
    }

    /// A linear combination of symbols in model-file syntax (`th0_dot + 2*th1_dot`),
    /// as velocity basis entries are written.
    pub fn linear_text(&self, symbols: &Symbols) -> String {
        let mut out = String::new();
        for (i, (k, c)) in self.terms().enumerate() {
            let name = k.mono.0.first().map_or("1", |&(s, _)| symbols.name(s));
            let mag = c
                .checked_abs()
                .expect("a reduced coefficient has a magnitude");
            out.push_str(match (i, c.is_negative()) {
                (0, false) => "",
                (0, true) => "-",
                (_, false) => " + ",
                (_, true) => " - ",
            });
            if mag != Rational::ONE {
                out.push_str(&format!("{mag}*"));
            }
            out.push_str(name);
        }
        out
    }

    /// Builds a polynomial from terms (used by readers of other notations).
    pub fn from_terms(terms: impl IntoIterator<Item = (Key, Rational)>) -> Result<Poly, OpError> {
        Poly::normalize(terms.into_iter().filter(|(_, c)| !c.is_zero()).collect())
    }
}

/// The largest coefficient of a coordinate inside `sin`/`cos` in a model
/// (`sin(3*th1)` is fine; `sin(1e9*th1)` is almost surely a mistake).
pub const MAX_ANGLE_COEFFICIENT: u128 = 1000;

/// Reads a polynomial as an integer combination of coordinates (each coefficient
/// at most [`MAX_ANGLE_COEFFICIENT`] in size), if it is one.
pub fn as_angle(p: &Poly, symbols: &Symbols) -> Option<Angle> {
    let mut out = Vec::new();
    for (k, c) in p.terms() {
        match (k.func, k.mono.0.as_slice()) {
            (Func::One, &[(s, 1)])
                if c.is_integer()
                    && symbols.is_coordinate(s)
                    && c.numer().unsigned_abs() <= MAX_ANGLE_COEFFICIENT =>
            {
                out.push((s, i64::try_from(c.numer()).ok()?));
            }
            _ => return None,
        }
    }
    // Terms are ordered by monomial, and single-symbol monomials by symbol id.
    Some(Angle(out.into()))
}
