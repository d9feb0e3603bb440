//! The expression grammar's trees in the normal form: names resolved in the
//! model's symbol table, `+ - * / ^` as polynomial arithmetic, `sin`/`cos` of
//! integer combinations of coordinates; what the form cannot hold (`sqrt(l)`,
//! `m / l`, `sin(th/2)`) is an error at the offending sub-expression.

use crate::algebra::normal::{Func, MAX_ANGLE_COEFFICIENT, OpError, Poly, as_angle};
use crate::algebra::symbols::Symbols;
use crate::front::parse::{BinOp, Expr, ExprKind};
use std::ops::Range;

/// Why a parsed expression has no normal form.
#[derive(Clone, PartialEq, Eq, Debug)]
pub enum ConvertErrorKind {
    /// The name is not a symbol of the model.
    UnknownSymbol(String),
    /// The normal form cannot hold this (with the reason).
    Unsupported(String),
    /// A coefficient overflowed.
    Overflow,
    /// The result has too many terms.
    TooLarge,
}

/// A failed conversion, with the span of the offending sub-expression.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct ConvertError {
    /// What went wrong.
    pub kind: ConvertErrorKind,
    /// Byte range in the expression string.
    pub span: Range<usize>,
}

/// The largest exponent `x ^ n` accepted; larger ones are almost surely a mistake
/// and could blow up the term count.
pub const MAX_EXPONENT: u32 = 32;

/// Converts a parsed expression, resolving names in `symbols`; only coordinates
/// may appear inside `sin` and `cos`, as integer combinations.
pub fn from_expr(expr: &Expr, symbols: &Symbols) -> Result<Poly, ConvertError> {
    let err = |kind| ConvertError {
        kind,
        span: expr.span.clone(),
    };
    let op = |r: Result<Poly, OpError>| {
        r.map_err(|e| {
            err(match e {
                OpError::TooLarge => ConvertErrorKind::TooLarge,
                _ => ConvertErrorKind::Overflow,
            })
        })
    };
    match &expr.kind {
        ExprKind::Number(r) => Ok(Poly::constant(*r)),
        ExprKind::Symbol(name) => match symbols.lookup(name) {
            Some(s) => Ok(Poly::symbol(s)),
            None => Err(err(ConvertErrorKind::UnknownSymbol(name.clone()))),
        },
        ExprKind::Neg(x) => op(from_expr(x, symbols)?.neg()),
        ExprKind::Binary(bin, a, b) => {
            let a = from_expr(a, symbols)?;
            let bp = from_expr(b, symbols)?;
            match bin {
                BinOp::Add => op(a.add(&bp)),
                BinOp::Sub => op(a.sub(&bp)),
                BinOp::Mul => op(a.mul(&bp)),
                BinOp::Div => match bp.as_constant() {
                    Some(c) if c.is_zero() => Err(ConvertError {
                        kind: ConvertErrorKind::Unsupported("division by zero".into()),
                        span: b.span.clone(),
                    }),
                    Some(c) => op(a.scale(c.recip().map_err(|_| err(ConvertErrorKind::Overflow))?)),
                    None => Err(ConvertError {
                        kind: ConvertErrorKind::Unsupported(
                            "division by a non-constant expression: only numbers may divide".into(),
                        ),
                        span: b.span.clone(),
                    }),
                },
            }
        }
        ExprKind::Pow(base, exp) => {
            let unsupported = |why: &str| ConvertError {
                kind: ConvertErrorKind::Unsupported(why.to_string()),
                span: exp.span.clone(),
            };
            let e = from_expr(exp, symbols)?
                .as_constant()
                .filter(|c| c.is_integer())
                .ok_or_else(|| unsupported("an exponent must be an integer number"))?;
            let b = from_expr(base, symbols)?;
            let n = u32::try_from(e.numer().unsigned_abs())
                .ok()
                .filter(|&n| n <= MAX_EXPONENT)
                .ok_or_else(|| unsupported(&format!("an exponent larger than {MAX_EXPONENT}")))?;
            if e.is_negative() {
                match b.as_constant() {
                    Some(c) if !c.is_zero() => {
                        let inv = c.recip().map_err(|_| err(ConvertErrorKind::Overflow))?;
                        op(Poly::constant(inv).pow(n))
                    }
                    Some(_) => Err(unsupported("a negative power of zero (division by zero)")),
                    None => Err(unsupported(
                        "a negative exponent of a non-constant expression",
                    )),
                }
            } else {
                op(b.pow(n))
            }
        }
        ExprKind::Call(name, name_span, arg) => {
            let func = match name.as_str() {
                "sin" => Func::Sin,
                "cos" => Func::Cos,
                _ => {
                    return Err(ConvertError {
                        kind: ConvertErrorKind::Unsupported(format!(
                            "the function `{name}` is not supported (only `sin` and `cos` are)"
                        )),
                        span: name_span.clone(),
                    });
                }
            };
            let inner = from_expr(arg, symbols)?;
            let angle = as_angle(&inner, symbols).ok_or_else(|| ConvertError {
                kind: ConvertErrorKind::Unsupported(format!(
                    "the argument of `{name}` must be an integer combination of coordinates, with coefficients up to {MAX_ANGLE_COEFFICIENT}"
                )),
                span: arg.span.clone(),
            })?;
            Ok(Poly::trig(func, angle))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algebra::normal::OpError;
    use crate::algebra::symbols::{Role, SymbolKind};
    use crate::front::parse::parse_expr;

    fn table() -> Symbols {
        let mut s = Symbols::new();
        for p in ["m", "l", "k"] {
            s.add(p, SymbolKind::Parameter);
        }
        for q in ["a", "b", "c"] {
            s.add_coordinate(q, Role::Generalized).unwrap();
        }
        s
    }

    fn nf(text: &str) -> Poly {
        from_expr(&parse_expr(text).unwrap(), &table()).unwrap()
    }

    /// Both sides must have the same normal form.
    fn check_equal(lhs: &str, rhs: &str) {
        assert_eq!(nf(lhs), nf(rhs), "{lhs}  vs  {rhs}");
    }

    #[test]
    fn identities_hold_by_construction() {
        check_equal("sin(a)^2 + cos(a)^2", "1");
        check_equal("sin(-a)", "-sin(a)");
        check_equal("cos(-a + b)", "cos(a - b)");
        check_equal("2*sin(a)*cos(a)", "sin(2*a)");
        check_equal("cos(a)*cos(b) - sin(a)*sin(b)", "cos(a + b)");
        check_equal("sin(a + b)", "sin(a)*cos(b) + cos(a)*sin(b)");
        check_equal("(m + l)^2 - m^2 - 2*m*l", "l^2");
        check_equal("m*a - a*m", "0");
    }

    #[test]
    fn derivatives() {
        let s = table();
        let a = s.lookup("a").unwrap();
        assert_eq!(
            nf("m*sin(2*a - b)").diff(a).unwrap(),
            nf("2*m*cos(2*a - b)")
        );
        assert_eq!(
            nf("cos(a + b)*l^3").diff(s.lookup("l").unwrap()).unwrap(),
            nf("3*l^2*cos(a + b)")
        );
        assert_eq!(
            nf("l*sin(a + b)").time_derivative(&s).unwrap(),
            nf("l*cos(a + b)*(a_dot + b_dot)")
        );
        assert_eq!(
            nf("m*a_dot^2").time_derivative(&s).unwrap(),
            nf("2*m*a_dot*a_ddot")
        );
        assert_eq!(
            nf("a_ddot").time_derivative(&s),
            Err(OpError::NoRate(s.lookup("a_ddot").unwrap()))
        );
    }

    fn check_unsupported(text: &str, span: Range<usize>) {
        let e = from_expr(&parse_expr(text).unwrap(), &table()).unwrap_err();
        assert!(
            matches!(e.kind, ConvertErrorKind::Unsupported(_)),
            "{text}: {e:?}"
        );
        assert_eq!(e.span, span, "{text}");
    }

    #[test]
    fn what_the_form_cannot_hold_is_an_error() {
        check_unsupported("sqrt(a)", 0..4);
        check_unsupported("m / l", 4..5);
        check_unsupported("sin(a/2)", 4..7);
        check_unsupported("sin(m)", 4..5);
        check_unsupported("cos(a + 1)", 4..9);
        check_unsupported("a^l", 2..3);
        check_unsupported("a^-1", 2..4);
        check_unsupported("m / (l - l)", 4..11);
        let zero = from_expr(&parse_expr("0^-1").unwrap(), &table()).unwrap_err();
        assert!(
            matches!(&zero.kind, ConvertErrorKind::Unsupported(w) if w.contains("division by zero")),
            "{zero:?}"
        );
        assert_eq!(nf("2^-2"), nf("1/4"));
    }

    #[test]
    fn unknown_symbols_and_overflow() {
        let e = from_expr(&parse_expr("m + zz").unwrap(), &table()).unwrap_err();
        assert_eq!(
            (e.kind, e.span),
            (ConvertErrorKind::UnknownSymbol("zz".into()), 4..6)
        );
        let big = format!("{}*{}*{}", "1".repeat(30), "1".repeat(30), "1".repeat(30));
        let e = from_expr(&parse_expr(&big).unwrap(), &table()).unwrap_err();
        assert_eq!(e.kind, ConvertErrorKind::Overflow);
    }

    #[test]
    fn evaluates_numerically() {
        let s = table();
        let mut v = vec![0.0; s.len()];
        v[s.lookup("m").unwrap().index()] = 2.0;
        v[s.lookup("a").unwrap().index()] = 0.3;
        v[s.lookup("b").unwrap().index()] = -1.1;
        let want = 2.0 * (0.3f64).sin() * (-1.1f64).cos();
        assert!((nf("m*sin(a)*cos(b)").eval(&v) - want).abs() < 1e-15);
    }
}
