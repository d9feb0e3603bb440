//! The expression grammar of model files, parsed into a small tree with spans.
//!
//! ```text
//! expr   := term (('+' | '-') term)*
//! term   := unary (('*' | '/') unary)*
//! unary  := '-' unary | power
//! power  := atom ('^' unary)?          (right-associative, binds tighter than unary minus)
//! atom   := number | name | name '(' expr ')' | '(' expr ')'
//! number := digits ('.' digits)? (('e' | 'E') ('+' | '-')? digits)?
//! ```
//! Numbers are read exactly (`0.25` is `1/4`). Whether a name is a symbol or a
//! function is decided here (`sin`, `cos` are functions); whether the normal form
//! can hold the result is decided in [`crate::algebra::normal`] (through [`super::convert`]).

use crate::algebra::rational::Rational;
use std::ops::Range;

/// Expression trees deeper than this are rejected, so hostile input cannot
/// overflow the stack of anything that walks them. Each level of parentheses,
/// unary minus or power counts, and so does each further term of a sum or
/// product: `a + b + c` is a left-leaning tree two levels deep.
pub const MAX_DEPTH: usize = 256;
/// Expression strings longer than this are rejected.
pub const MAX_LEN: usize = 4096;

/// A parsed expression; spans are byte ranges into the expression string.
#[derive(Clone, PartialEq, Debug)]
pub struct Expr {
    /// What the node is.
    pub kind: ExprKind,
    /// Its byte range in the expression string.
    pub span: Range<usize>,
}

/// The node types of [`Expr`].
#[derive(Clone, PartialEq, Debug)]
pub enum ExprKind {
    /// An exact number.
    Number(Rational),
    /// A symbol by name.
    Symbol(String),
    /// `-x`.
    Neg(Box<Expr>),
    /// `a + b`, `a - b`, `a * b`, `a / b`.
    Binary(BinOp, Box<Expr>, Box<Expr>),
    /// `a ^ b`.
    Pow(Box<Expr>, Box<Expr>),
    /// `f(x)` for any name `f`; the normal form accepts `sin` and `cos`.
    Call(String, Range<usize>, Box<Expr>),
}

/// A binary operator.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
}

/// What went wrong in an expression string.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum SyntaxErrorKind {
    /// It does not follow the grammar.
    Grammar,
    /// A size limit (length, nesting depth) was exceeded.
    Limit,
    /// A number does not fit in an exact 128-bit rational.
    Overflow,
}

/// A syntax error in an expression string.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct SyntaxError {
    /// Lowercase, no trailing period.
    pub message: String,
    /// Byte range in the expression string.
    pub span: Range<usize>,
    /// What kind of problem it is.
    pub kind: SyntaxErrorKind,
}

/// Parses one expression string.
pub fn parse_expr(text: &str) -> Result<Expr, SyntaxError> {
    if text.len() > MAX_LEN {
        return Err(SyntaxError {
            message: format!(
                "expression is {} bytes long; the limit is {MAX_LEN}",
                text.len()
            ),
            span: 0..0,
            kind: SyntaxErrorKind::Limit,
        });
    }
    let mut p = Parser {
        text,
        pos: 0,
        depth: 0,
    };
    p.skip_ws();
    if p.pos == text.len() {
        return Err(p.error("empty expression", 0..0));
    }
    let e = p.expr()?;
    p.skip_ws();
    if p.pos < text.len() {
        let c = p.peek_char().unwrap_or(' ');
        return Err(p.error(
            &format!("unexpected `{c}` after a complete expression"),
            p.pos..p.pos + c.len_utf8(),
        ));
    }
    Ok(e)
}

struct Parser<'a> {
    text: &'a str,
    pos: usize,
    depth: usize,
}

impl Parser<'_> {
    fn error(&self, message: &str, span: Range<usize>) -> SyntaxError {
        SyntaxError {
            message: message.to_string(),
            span,
            kind: SyntaxErrorKind::Grammar,
        }
    }

    fn peek_char(&self) -> Option<char> {
        self.text[self.pos..].chars().next()
    }

    fn skip_ws(&mut self) {
        while let Some(c) = self.peek_char() {
            if !c.is_whitespace() {
                break;
            }
            self.pos += c.len_utf8();
        }
    }

    fn eat(&mut self, c: char) -> bool {
        self.skip_ws();
        if self.peek_char() == Some(c) {
            self.pos += c.len_utf8();
            true
        } else {
            false
        }
    }

    fn enter(&mut self) -> Result<(), SyntaxError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(SyntaxError {
                message: format!("expression nests deeper than {MAX_DEPTH} levels"),
                span: self.pos..self.pos + 1,
                kind: SyntaxErrorKind::Limit,
            });
        }
        Ok(())
    }

    fn expr(&mut self) -> Result<Expr, SyntaxError> {
        self.enter()?;
        let depth = self.depth;
        let mut lhs = self.term()?;
        loop {
            let op = if self.eat('+') {
                BinOp::Add
            } else if self.eat('-') {
                BinOp::Sub
            } else {
                break;
            };
            self.enter()?;
            let rhs = self.term()?;
            let span = lhs.span.start..rhs.span.end;
            lhs = Expr {
                kind: ExprKind::Binary(op, Box::new(lhs), Box::new(rhs)),
                span,
            };
        }
        self.depth = depth - 1;
        Ok(lhs)
    }

    fn term(&mut self) -> Result<Expr, SyntaxError> {
        let depth = self.depth;
        let mut lhs = self.unary()?;
        loop {
            let op = if self.eat('*') {
                BinOp::Mul
            } else if self.eat('/') {
                BinOp::Div
            } else {
                break;
            };
            self.enter()?;
            let rhs = self.unary()?;
            let span = lhs.span.start..rhs.span.end;
            lhs = Expr {
                kind: ExprKind::Binary(op, Box::new(lhs), Box::new(rhs)),
                span,
            };
        }
        self.depth = depth;
        Ok(lhs)
    }

    fn unary(&mut self) -> Result<Expr, SyntaxError> {
        self.skip_ws();
        let start = self.pos;
        if self.eat('-') {
            self.enter()?;
            let inner = self.unary()?;
            self.depth -= 1;
            let span = start..inner.span.end;
            return Ok(Expr {
                kind: ExprKind::Neg(Box::new(inner)),
                span,
            });
        }
        self.power()
    }

    fn power(&mut self) -> Result<Expr, SyntaxError> {
        let base = self.atom()?;
        if self.eat('^') {
            self.enter()?;
            let exp = self.unary()?;
            self.depth -= 1;
            let span = base.span.start..exp.span.end;
            return Ok(Expr {
                kind: ExprKind::Pow(Box::new(base), Box::new(exp)),
                span,
            });
        }
        Ok(base)
    }

    fn atom(&mut self) -> Result<Expr, SyntaxError> {
        self.skip_ws();
        let start = self.pos;
        match self.peek_char() {
            None => Err(self.error(
                "expected a number, a name or `(` but the expression ended",
                start..start,
            )),
            Some('(') => {
                self.pos += 1;
                let inner = self.expr()?;
                if !self.eat(')') {
                    return Err(self.error("unclosed `(`", start..start + 1));
                }
                Ok(Expr {
                    kind: inner.kind,
                    span: start..self.pos,
                })
            }
            Some(c) if c.is_ascii_digit() || c == '.' => self.number(),
            Some(c) if c.is_alphabetic() || c == '_' => {
                while let Some(c) = self.peek_char() {
                    if !(c.is_alphanumeric() || c == '_') {
                        break;
                    }
                    self.pos += c.len_utf8();
                }
                let name = self.text[start..self.pos].to_string();
                let name_span = start..self.pos;
                if self.eat('(') {
                    let arg = self.expr()?;
                    if !self.eat(')') {
                        return Err(self.error(&format!("unclosed `(` after `{name}`"), name_span));
                    }
                    return Ok(Expr {
                        kind: ExprKind::Call(name, name_span, Box::new(arg)),
                        span: start..self.pos,
                    });
                }
                Ok(Expr {
                    kind: ExprKind::Symbol(name),
                    span: name_span,
                })
            }
            Some(c) => Err(self.error(&format!("unexpected `{c}`"), start..start + c.len_utf8())),
        }
    }

    fn number(&mut self) -> Result<Expr, SyntaxError> {
        let start = self.pos;
        let bytes = self.text.as_bytes();
        let digits = |p: &mut usize| {
            let s = *p;
            while *p < bytes.len() && bytes[*p].is_ascii_digit() {
                *p += 1;
            }
            *p - s
        };
        let mut p = self.pos;
        let int_digits = digits(&mut p);
        let mut frac_digits = 0;
        if p < bytes.len() && bytes[p] == b'.' {
            p += 1;
            frac_digits = digits(&mut p);
        }
        if int_digits + frac_digits == 0 {
            return Err(self.error("a number needs at least one digit", start..p));
        }
        let mantissa_end = p;
        let mut exponent: i64 = 0;
        if p < bytes.len() && (bytes[p] == b'e' || bytes[p] == b'E') {
            let mut q = p + 1;
            let negative = q < bytes.len() && bytes[q] == b'-';
            if q < bytes.len() && (bytes[q] == b'-' || bytes[q] == b'+') {
                q += 1;
            }
            let exp_start = q;
            if digits(&mut q) == 0 {
                return Err(self.error("missing digits after the exponent", start..q));
            }
            let value: i64 = self.text[exp_start..q].parse().unwrap_or(i64::MAX);
            exponent = if negative { -value } else { value };
            p = q;
        }
        self.pos = p;
        let span = start..p;
        let overflow = || SyntaxError {
            message: format!(
                "the number `{}` does not fit in an exact 128-bit rational",
                &self.text[span.clone()]
            ),
            span: span.clone(),
            kind: SyntaxErrorKind::Overflow,
        };
        let mantissa: String = self.text[start..mantissa_end]
            .chars()
            .filter(|c| *c != '.')
            .collect();
        if mantissa.len() > 38 {
            return Err(overflow());
        }
        let mantissa: i128 = mantissa.parse().map_err(|_| overflow())?;
        // Saturating: a huge exponent is an overflow below, not a wrapped sum.
        let scale = exponent.saturating_sub(frac_digits as i64);
        if scale.unsigned_abs() > 38 {
            return Err(overflow());
        }
        let ten = Rational::int(10)
            .pow(scale.unsigned_abs() as u32)
            .map_err(|_| overflow())?;
        let m = Rational::int(mantissa);
        let value = if scale >= 0 {
            m.checked_mul(ten)
        } else {
            m.checked_mul(ten.recip().map_err(|_| overflow())?)
        };
        Ok(Expr {
            kind: ExprKind::Number(value.map_err(|_| overflow())?),
            span,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Prints the tree as an s-expression, so cases read as one line each.
    fn sexpr(e: &Expr) -> String {
        match &e.kind {
            ExprKind::Number(r) => r.to_string(),
            ExprKind::Symbol(s) => s.clone(),
            ExprKind::Neg(x) => format!("(- {})", sexpr(x)),
            ExprKind::Binary(op, a, b) => {
                let o = match op {
                    BinOp::Add => "+",
                    BinOp::Sub => "-",
                    BinOp::Mul => "*",
                    BinOp::Div => "/",
                };
                format!("({o} {} {})", sexpr(a), sexpr(b))
            }
            ExprKind::Pow(a, b) => format!("(^ {} {})", sexpr(a), sexpr(b)),
            ExprKind::Call(f, _, x) => format!("({f} {})", sexpr(x)),
        }
    }

    fn check(input: &str, expect: &str) {
        assert_eq!(sexpr(&parse_expr(input).unwrap()), expect, "input: {input}");
    }

    fn check_err(input: &str, message: &str, span: Range<usize>) {
        let e = parse_expr(input).unwrap_err();
        assert_eq!(
            (e.message.as_str(), e.span),
            (message, span),
            "input: {input}"
        );
    }

    #[test]
    fn precedence_and_associativity() {
        check("a + b * c", "(+ a (* b c))");
        check("a - b - c", "(- (- a b) c)");
        check("-x^2", "(- (^ x 2))");
        check("x^2^3", "(^ x (^ 2 3))");
        check("a / b * c", "(* (/ a b) c)");
        check("-(a + b)", "(- (+ a b))");
        check("2*sin(th0 + th1)", "(* 2 (sin (+ th0 th1)))");
    }

    #[test]
    fn numbers_are_exact() {
        check("0.25", "1/4");
        check("1.5e3", "1500");
        check("2E-2", "1/50");
        check(".5", "1/2");
    }

    #[test]
    fn syntax_errors_point_at_the_problem() {
        check_err("", "empty expression", 0..0);
        check_err(
            "a +",
            "expected a number, a name or `(` but the expression ended",
            3..3,
        );
        check_err("(a + b", "unclosed `(`", 0..1);
        check_err("a b", "unexpected `b` after a complete expression", 2..3);
        check_err("a $ b", "unexpected `$` after a complete expression", 2..3);
        check_err("1e", "missing digits after the exponent", 0..2);
        check_err(
            "m1 * 1e99",
            "the number `1e99` does not fit in an exact 128-bit rational",
            5..9,
        );
    }

    #[test]
    fn hostile_nesting_is_a_clean_error() {
        let deep = format!("{}x{}", "(".repeat(1000), ")".repeat(1000));
        assert_eq!(
            parse_expr(&deep).unwrap_err().message,
            "expression nests deeper than 256 levels"
        );
        let minus = format!("{}x", "-".repeat(1000));
        assert_eq!(
            parse_expr(&minus).unwrap_err().message,
            "expression nests deeper than 256 levels"
        );
        // A long flat sum or product is as deep a tree as the nesting.
        for op in ["+", "*"] {
            let chain = format!("x{}", format!("{op}x").repeat(1000));
            assert_eq!(
                parse_expr(&chain).unwrap_err().message,
                "expression nests deeper than 256 levels"
            );
            let fine = format!("x{}", format!("{op}x").repeat(200));
            assert!(parse_expr(&fine).is_ok());
        }
        for huge in ["0.12e-99999999999999999999", "12e99999999999999999999"] {
            assert_eq!(
                parse_expr(huge).unwrap_err().kind,
                SyntaxErrorKind::Overflow,
                "{huge}"
            );
        }
        let power = format!("x{}", "^x".repeat(1000));
        assert_eq!(
            parse_expr(&power).unwrap_err().message,
            "expression nests deeper than 256 levels"
        );
        let digits = "9".repeat(2000);
        assert!(
            parse_expr(&digits)
                .unwrap_err()
                .message
                .contains("does not fit")
        );
        let long = "x+".repeat(3000) + "x";
        assert_eq!(
            parse_expr(&long).unwrap_err().message,
            "expression is 6001 bytes long; the limit is 4096"
        );
    }
}
