//! Splitting an expression by the sine and cosine of one coordinate:
//! `p = p₀ + cos(s)·p_c + sin(s)·p_s` with `p₀`, `p_c`, `p_s` free of `s`. A
//! point that a coordinate turns about a pivot has this form, which is how a
//! loop's dyad is recognised (`crate::front` reads the pivot and the arm off it).

use super::normal::{Func, Key, OpError, Poly};
use super::rational::Rational;
use super::symbols::SymId;

/// `p = free + cos(s)·cos + sin(s)·sin`, each part free of `s`.
#[derive(Clone, Debug, PartialEq)]
pub struct Split {
    /// The part without `s`.
    pub free: Poly,
    /// What multiplies `cos(s)`.
    pub cos: Poly,
    /// What multiplies `sin(s)`.
    pub sin: Poly,
}

/// Why an expression has no such split.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum SplitError {
    /// `s` appears outside `sin` and `cos` (a length that changes with it).
    Polynomial,
    /// `s` appears in an angle with a coefficient other than ±1 (`sin(2 s)`).
    Multiple,
    /// A coefficient overflowed.
    Op(OpError),
}

impl From<OpError> for SplitError {
    fn from(e: OpError) -> SplitError {
        SplitError::Op(e)
    }
}

impl Poly {
    /// Splits `self` by `cos(s)` and `sin(s)`, by the addition formulas
    /// `cos(n s + x) = cos s cos x − n sin s sin x` and
    /// `sin(n s + x) = n sin s cos x + cos s sin x` for `n = ±1`.
    pub fn split_by_angle(&self, s: SymId) -> Result<Split, SplitError> {
        let (mut free, mut cos, mut sin) = (Vec::new(), Vec::new(), Vec::new());
        for (key, c) in self.terms() {
            if key.mono.degree(s) > 0 {
                return Err(SplitError::Polynomial);
            }
            let n = key.angle.coefficient(s);
            if n == 0 {
                free.push(Poly::from_terms([(key.clone(), c)])?);
                continue;
            }
            if n.abs() != 1 {
                return Err(SplitError::Multiple);
            }
            let rest = key.angle.combine(&super::normal::Angle::of(s), -n)?;
            let factor = Poly::from_terms([(
                Key {
                    mono: key.mono.clone(),
                    func: Func::One,
                    angle: Default::default(),
                },
                c,
            )])?;
            let cos_rest = factor.mul(&Poly::trig(Func::Cos, rest.clone()))?;
            let sin_rest = factor.mul(&Poly::trig(Func::Sin, rest))?;
            let sign = Rational::int(i128::from(n));
            match key.func {
                Func::Cos => {
                    cos.push(cos_rest);
                    sin.push(sin_rest.scale(sign.checked_neg().map_err(OpError::from)?)?);
                }
                Func::Sin => {
                    cos.push(sin_rest);
                    sin.push(cos_rest.scale(sign)?);
                }
                Func::One => unreachable!("a term without sin or cos has an empty angle"),
            }
        }
        Ok(Split {
            free: Poly::sum(free)?,
            cos: Poly::sum(cos)?,
            sin: Poly::sum(sin)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algebra::normal::Angle;
    use crate::algebra::symbols::{Role, SymbolKind, Symbols};

    /// `x + l cos(a + s) + 3 sin(s − a)` splits as the addition formulas say, and
    /// the parts put back together are the expression.
    #[test]
    fn the_parts_rebuild_the_expression() {
        let mut symbols = Symbols::new();
        let l = symbols.add("l", SymbolKind::Parameter).unwrap();
        let a = symbols.add_coordinate("a", Role::Generalized).unwrap();
        let s = symbols.add_coordinate("s", Role::Generalized).unwrap();
        let x = symbols.add_coordinate("x", Role::Generalized).unwrap();
        let angle = |pairs: &[(SymId, i64)]| {
            let mut out = Angle::default();
            for &(q, n) in pairs {
                out = out.combine(&Angle::of(q), n).unwrap();
            }
            out
        };
        let p = Poly::symbol(x)
            .add(
                &Poly::symbol(l)
                    .mul(&Poly::trig(Func::Cos, angle(&[(a, 1), (s, 1)])))
                    .unwrap(),
            )
            .unwrap()
            .add(
                &Poly::trig(Func::Sin, angle(&[(s, 1), (a, -1)]))
                    .scale(Rational::int(3))
                    .unwrap(),
            )
            .unwrap();
        let split = p.split_by_angle(s).unwrap();
        assert_eq!(split.free, Poly::symbol(x));
        // cos(a + s) = cos s cos a − sin s sin a; sin(s − a) = sin s cos a − cos s sin a.
        let (ca, sa) = (
            Poly::trig(Func::Cos, Angle::of(a)),
            Poly::trig(Func::Sin, Angle::of(a)),
        );
        let three = Rational::int(3);
        let lp = Poly::symbol(l);
        assert_eq!(
            split.cos,
            lp.mul(&ca).unwrap().sub(&sa.scale(three).unwrap()).unwrap()
        );
        assert_eq!(
            split.sin,
            ca.scale(three).unwrap().sub(&lp.mul(&sa).unwrap()).unwrap()
        );
        let rebuilt = split
            .free
            .add(&split.cos.mul(&Poly::trig(Func::Cos, Angle::of(s))).unwrap())
            .unwrap()
            .add(&split.sin.mul(&Poly::trig(Func::Sin, Angle::of(s))).unwrap())
            .unwrap();
        assert_eq!(rebuilt, p);
    }

    #[test]
    fn lengths_and_multiples_of_the_angle_are_refused() {
        let mut symbols = Symbols::new();
        let s = symbols.add_coordinate("s", Role::Generalized).unwrap();
        let twice = Angle::default().combine(&Angle::of(s), 2).unwrap();
        assert_eq!(
            Poly::symbol(s).split_by_angle(s),
            Err(SplitError::Polynomial)
        );
        assert_eq!(
            Poly::trig(Func::Sin, twice).split_by_angle(s),
            Err(SplitError::Multiple)
        );
    }
}
