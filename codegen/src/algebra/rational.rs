//! Exact rational numbers on `i128`, with every operation checked.
//!
//! The normal form never rounds: a coefficient is a reduced fraction, and an
//! operation whose result does not fit is an [`Overflow`] error rather than a
//! wrap or a float.

use std::fmt;

/// A rational number `num / den` in lowest terms with `den > 0`.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Rational {
    num: i128,
    den: i128,
}

/// A rational operation whose exact result does not fit in 128 bits.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Overflow;

impl fmt::Display for Overflow {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("rational overflow: a coefficient does not fit in 128 bits")
    }
}

impl std::error::Error for Overflow {}

/// The greatest common divisor of the magnitudes; saturates at `i128::MAX` for
/// the one case (`gcd(MIN, MIN)`) whose answer does not fit.
fn gcd(a: i128, b: i128) -> i128 {
    let (mut x, mut y) = (a.unsigned_abs(), b.unsigned_abs());
    while y != 0 {
        (x, y) = (y, x % y);
    }
    i128::try_from(x).unwrap_or(i128::MAX)
}

impl Rational {
    /// Zero.
    pub const ZERO: Rational = Rational { num: 0, den: 1 };
    /// One.
    pub const ONE: Rational = Rational { num: 1, den: 1 };

    /// The integer `n`.
    pub const fn int(n: i128) -> Rational {
        Rational { num: n, den: 1 }
    }

    /// `num / den`, reduced; an error when `den == 0` or the reduction overflows.
    pub fn new(num: i128, den: i128) -> Result<Rational, Overflow> {
        if den == 0 {
            return Err(Overflow);
        }
        let g = gcd(num, den);
        let g = if g == 0 { 1 } else { g };
        let (mut n, mut d) = (num / g, den / g);
        if d < 0 {
            n = n.checked_neg().ok_or(Overflow)?;
            d = d.checked_neg().ok_or(Overflow)?;
        }
        // `i128::MIN` has no negation; excluding it makes `checked_neg` and
        // `checked_abs` of every constructed rational succeed.
        if n == i128::MIN {
            return Err(Overflow);
        }
        Ok(Rational { num: n, den: d })
    }

    /// The integer `n`, an error for `i128::MIN` (see [`Rational::new`]).
    fn integer(n: i128) -> Result<Rational, Overflow> {
        if n == i128::MIN {
            Err(Overflow)
        } else {
            Ok(Rational { num: n, den: 1 })
        }
    }

    /// The numerator (carries the sign).
    pub fn numer(self) -> i128 {
        self.num
    }

    /// The denominator (always positive).
    pub fn denom(self) -> i128 {
        self.den
    }

    /// Whether this is zero.
    pub fn is_zero(self) -> bool {
        self.num == 0
    }

    /// Whether this is an integer.
    pub fn is_integer(self) -> bool {
        self.den == 1
    }

    /// Whether this is negative.
    pub fn is_negative(self) -> bool {
        self.num < 0
    }

    /// `-self`.
    pub fn checked_neg(self) -> Result<Rational, Overflow> {
        Ok(Rational {
            num: self.num.checked_neg().ok_or(Overflow)?,
            den: self.den,
        })
    }

    /// `|self|`.
    pub fn checked_abs(self) -> Result<Rational, Overflow> {
        if self.num < 0 {
            self.checked_neg()
        } else {
            Ok(self)
        }
    }

    /// `self + other`.
    pub fn checked_add(self, other: Rational) -> Result<Rational, Overflow> {
        // Integers are the common case; they need no gcd (i128 division is slow).
        if self.den == 1 && other.den == 1 {
            return Rational::integer(self.num.checked_add(other.num).ok_or(Overflow)?);
        }
        if self.den == other.den {
            return Rational::new(self.num.checked_add(other.num).ok_or(Overflow)?, self.den);
        }
        let g = gcd(self.den, other.den);
        let lhs = self.num.checked_mul(other.den / g).ok_or(Overflow)?;
        let rhs = other.num.checked_mul(self.den / g).ok_or(Overflow)?;
        let den = (self.den / g).checked_mul(other.den).ok_or(Overflow)?;
        Rational::new(lhs.checked_add(rhs).ok_or(Overflow)?, den)
    }

    /// `self - other`.
    pub fn checked_sub(self, other: Rational) -> Result<Rational, Overflow> {
        self.checked_add(other.checked_neg()?)
    }

    /// `self * other`, cross-reducing first so that small results never overflow.
    pub fn checked_mul(self, other: Rational) -> Result<Rational, Overflow> {
        if self.den == 1 && other.den == 1 {
            return Rational::integer(self.num.checked_mul(other.num).ok_or(Overflow)?);
        }
        let g1 = gcd(self.num, other.den).max(1);
        let g2 = gcd(other.num, self.den).max(1);
        let num = (self.num / g1)
            .checked_mul(other.num / g2)
            .ok_or(Overflow)?;
        let den = (self.den / g2)
            .checked_mul(other.den / g1)
            .ok_or(Overflow)?;
        Rational::new(num, den)
    }

    /// `1 / self`; an error for zero.
    pub fn recip(self) -> Result<Rational, Overflow> {
        Rational::new(self.den, self.num)
    }

    /// `self ^ exp` for a non-negative integer exponent.
    pub fn pow(self, exp: u32) -> Result<Rational, Overflow> {
        let mut out = Rational::ONE;
        for _ in 0..exp {
            out = out.checked_mul(self)?;
        }
        Ok(out)
    }

    /// The nearest `f64`.
    pub fn to_f64(self) -> f64 {
        self.num as f64 / self.den as f64
    }
}

impl fmt::Display for Rational {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.den == 1 {
            write!(f, "{}", self.num)
        } else {
            write!(f, "{}/{}", self.num, self.den)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(n: i128, d: i128) -> Rational {
        Rational::new(n, d).unwrap()
    }

    #[test]
    fn reduces_and_normalises_sign() {
        assert_eq!(r(2, -4), r(-1, 2));
        assert_eq!(r(-2, -4).to_string(), "1/2");
        assert_eq!(r(0, -7), Rational::ZERO);
    }

    #[test]
    fn arithmetic_is_exact() {
        assert_eq!(r(1, 2).checked_add(r(1, 3)).unwrap(), r(5, 6));
        assert_eq!(r(1, 6).checked_sub(r(1, 6)).unwrap(), Rational::ZERO);
        assert_eq!(r(2, 3).checked_mul(r(9, 4)).unwrap(), r(3, 2));
        assert_eq!(r(-3, 4).recip().unwrap(), r(-4, 3));
        assert_eq!(r(-2, 3).pow(3).unwrap(), r(-8, 27));
    }

    #[test]
    fn overflow_is_an_error() {
        let big = Rational::int(i128::MAX / 2 + 1);
        assert_eq!(big.checked_add(big), Err(Overflow));
        assert_eq!(big.checked_mul(Rational::int(3)), Err(Overflow));
        assert_eq!(Rational::int(i128::MIN).checked_neg(), Err(Overflow));
        assert_eq!(
            Rational::ONE.checked_sub(Rational::ONE).unwrap().recip(),
            Err(Overflow)
        );
    }
}
