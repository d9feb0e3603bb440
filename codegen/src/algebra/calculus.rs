//! Differentiation in the normal form: partial derivatives, derivatives along a
//! linear change of coordinates, and the total time derivative, each term's
//! monomial and angle differentiated so the result is in normal form again.

use crate::algebra::normal::{Func, Key, Monomial, OpError, Poly};
use crate::algebra::rational::{Overflow, Rational};
use crate::algebra::symbols::{Rate, SymId, Symbols};

/// The monomial with one power of `s` removed; `None` if `s` is absent
/// (`#[inline]`: once a method beside `Monomial::mul`, it was inlined into
/// every derivative; called, it cost the derivation of a 10-link chain about 1%).
#[inline]
fn without_one(m: &Monomial, s: SymId) -> Option<(u32, Monomial)> {
    let pos = m.0.iter().position(|(x, _)| *x == s)?;
    let e = m.0[pos].1;
    let out =
        m.0.iter()
            .enumerate()
            .filter_map(|(i, &(x, n))| match i == pos {
                true if n == 1 => None,
                true => Some((x, n - 1)),
                false => Some((x, n)),
            });
    Some((e, Monomial(out.collect())))
}

impl Poly {
    /// The terms of `∂self/∂s` times `factor`, unsorted.
    fn diff_terms(
        &self,
        s: SymId,
        factor: Option<SymId>,
        out: &mut Vec<(Key, Rational)>,
    ) -> Result<(), OpError> {
        let factor = factor.map(|f| Monomial(std::iter::once((f, 1)).collect()));
        let times = |mono: Monomial| -> Result<Monomial, OpError> {
            match &factor {
                Some(f) => mono.mul(f),
                None => Ok(mono),
            }
        };
        for (k, c) in &self.terms {
            if let Some((e, mono)) = without_one(&k.mono, s) {
                out.push((
                    Key {
                        mono: times(mono)?,
                        func: k.func,
                        angle: k.angle.clone(),
                    },
                    c.checked_mul(Rational::int(e.into()))?,
                ));
            }
            let n = k.angle.coefficient(s);
            if n != 0 {
                // d sin(θ)/ds = n cos θ, d cos(θ)/ds = −n sin θ; the angle stays canonical.
                let (func, f) = match k.func {
                    Func::Sin => (Func::Cos, Rational::int(n.into())),
                    Func::Cos => (
                        Func::Sin,
                        Rational::int(i128::from(n).checked_neg().ok_or(Overflow)?),
                    ),
                    Func::One => unreachable!("a term without trigonometry has an empty angle"),
                };
                out.push((
                    Key {
                        mono: times(k.mono.clone())?,
                        func,
                        angle: k.angle.clone(),
                    },
                    c.checked_mul(f)?,
                ));
            }
        }
        Ok(())
    }

    /// `∂self/∂φ_i = Σ_j w[j][i] ∂self/∂x_j` for every `i` (a linear change of
    /// the coordinates `x`), term by term: each term is differentiated once per
    /// coordinate it reads, and its parts go to the `i` that weigh that coordinate.
    pub fn directional_diffs(
        &self,
        x: &[SymId],
        w: &[Vec<Rational>],
    ) -> Result<Vec<Poly>, OpError> {
        let n = w.first().map_or(0, Vec::len);
        let mut out: Vec<Vec<(Key, Rational)>> = vec![Vec::new(); n];
        let mut parts = Vec::new();
        for (j, &s) in x.iter().enumerate() {
            if w[j].iter().all(|c| c.is_zero()) {
                continue;
            }
            let reads = |k: &Key| k.angle.coefficient(s) != 0 || k.mono.degree(s) > 0;
            if !self.terms.iter().any(|(k, _)| reads(k)) {
                continue;
            }
            parts.clear();
            self.diff_terms(s, None, &mut parts)?;
            for (i, &c) in w[j].iter().enumerate() {
                if c.is_zero() {
                    continue;
                }
                for (key, d) in &parts {
                    out[i].push((key.clone(), d.checked_mul(c)?));
                }
            }
        }
        out.into_iter().map(Poly::normalize).collect()
    }

    /// `∂self/∂s`, through monomials and through the angles of `sin`/`cos`.
    pub fn diff(&self, s: SymId) -> Result<Poly, OpError> {
        let mut out = Vec::with_capacity(self.terms.len());
        self.diff_terms(s, None, &mut out)?;
        Poly::normalize(out)
    }

    /// The total time derivative: the chain rule through every symbol, with each
    /// symbol's derivative taken from the table (`th1 → th1_dot → th1_ddot`).
    pub fn time_derivative(&self, symbols: &Symbols) -> Result<Poly, OpError> {
        let mut out = Vec::new();
        for s in self.symbols() {
            match symbols.rate(s) {
                Rate::Zero => {}
                Rate::Symbol(ds) => self.diff_terms(s, Some(ds), &mut out)?,
                Rate::Unknown => return Err(OpError::NoRate(s)),
            }
        }
        Poly::normalize(out)
    }
}
