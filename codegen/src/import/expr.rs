//! The expressions of the model file's grammar that the projection builds: link
//! angles (integer combinations of coordinates) and positions (sums of products of
//! parameters, coordinates, `cos(angle)` and `sin(angle)`), with the planar
//! rotations and frames that make them.
//!
//! They are kept as typed terms, unsimplified (the model's parser normalises them),
//! and turned into text in one place, [`signed_sum`], which decides the signs and
//! separators of both kinds. No term ever needs parentheses: every term is a
//! product of atoms (numbers, names and function calls), which binds tighter than
//! the `+` and `-` between terms.

use crate::front::writer::number;
use std::fmt;

/// An integer combination of coordinates, `Σ k q`, in order of first appearance.
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct Angle(Vec<(i64, String)>);

impl Angle {
    /// Whether no coordinate has a coefficient (the angle is 0).
    pub(super) fn is_zero(&self) -> bool {
        self.0.is_empty()
    }

    /// This angle plus `sign · q`; a coordinate whose coefficient becomes 0 is dropped.
    pub(super) fn plus(&self, sign: i64, q: &str) -> Angle {
        let mut out = self.0.clone();
        match out.iter_mut().find(|(_, n)| n == q) {
            Some(t) => t.0 += sign,
            None => out.push((sign, q.to_string())),
        }
        out.retain(|(c, _)| *c != 0);
        Angle(out)
    }
}

impl fmt::Display for Angle {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        signed_sum(
            f,
            self.0.iter().map(|(c, q)| {
                let size = c.unsigned_abs();
                let body = if size == 1 {
                    q.clone()
                } else {
                    format!("{size}*{q}")
                };
                (*c < 0, body)
            }),
        )
    }
}

/// One factor of a product.
#[derive(Clone, Debug)]
enum Factor {
    /// A parameter or a coordinate.
    Name(String),
    Cos(Angle),
    Sin(Angle),
}

impl fmt::Display for Factor {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Factor::Name(n) => f.write_str(n),
            Factor::Cos(a) => write!(f, "cos({a})"),
            Factor::Sin(a) => write!(f, "sin({a})"),
        }
    }
}

/// `c · Π factors`; no factors is the constant `c`.
#[derive(Clone, Debug)]
struct Term {
    coefficient: f64,
    factors: Vec<Factor>,
}

/// A sum of terms, `Σ c · Π factors`; no terms is 0.
#[derive(Clone, Debug, Default)]
pub(super) struct Expr(Vec<Term>);

impl Expr {
    /// The constant `c` (no term when it is 0).
    pub(super) fn constant(c: f64) -> Expr {
        Expr::term(c, Vec::new())
    }

    /// A parameter or coordinate, with coefficient 1.
    pub(super) fn name(name: &str) -> Expr {
        Expr::term(1.0, vec![Factor::Name(name.to_string())])
    }

    fn term(coefficient: f64, factors: Vec<Factor>) -> Expr {
        if coefficient == 0.0 {
            Expr::default()
        } else {
            Expr(vec![Term {
                coefficient,
                factors,
            }])
        }
    }

    /// Both sums' terms, this one's first.
    pub(super) fn add(mut self, other: Expr) -> Expr {
        self.0.extend(other.0);
        self
    }

    /// Every coefficient times `c` (no terms when `c` is 0).
    pub(super) fn scale(&self, c: f64) -> Expr {
        if c == 0.0 {
            return Expr::default();
        }
        Expr(
            self.0
                .iter()
                .map(|t| Term {
                    coefficient: t.coefficient * c,
                    factors: t.factors.clone(),
                })
                .collect(),
        )
    }

    /// Every term times the coordinate or parameter `name`, as its last factor.
    pub(super) fn times_name(&self, name: &str) -> Expr {
        self.times(Factor::Name(name.to_string()))
    }

    fn times(&self, factor: Factor) -> Expr {
        Expr(
            self.0
                .iter()
                .map(|t| {
                    let mut factors = t.factors.clone();
                    factors.push(factor.clone());
                    Term {
                        coefficient: t.coefficient,
                        factors,
                    }
                })
                .collect(),
        )
    }
}

impl fmt::Display for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        signed_sum(
            f,
            self.0.iter().map(|t| {
                let (negative, size) = if t.coefficient < 0.0 {
                    (true, -t.coefficient)
                } else {
                    (false, t.coefficient)
                };
                let product: Vec<String> = t.factors.iter().map(Factor::to_string).collect();
                let product = product.join("*");
                let body = match (size == 1.0, product.is_empty()) {
                    (_, true) => number(size),
                    (true, false) => product,
                    (false, false) => format!("{}*{product}", number(size)),
                };
                (negative, body)
            }),
        )
    }
}

/// Writes `t1 ± t2 ± …` from each term's sign and the text of its magnitude: a
/// leading `-` for a negative first term, ` + ` or ` - ` between terms, `0` for none.
fn signed_sum(
    f: &mut fmt::Formatter<'_>,
    terms: impl Iterator<Item = (bool, String)>,
) -> fmt::Result {
    let mut empty = true;
    for (i, (negative, body)) in terms.enumerate() {
        match (i, negative) {
            (0, true) => f.write_str("-")?,
            (0, false) => {}
            (_, true) => f.write_str(" - ")?,
            (_, false) => f.write_str(" + ")?,
        }
        f.write_str(&body)?;
        empty = false;
    }
    if empty { f.write_str("0") } else { Ok(()) }
}

/// A planar vector `(x, y)` of expressions.
pub(super) type Vector = [Expr; 2];

/// `a + b`, component by component.
pub(super) fn plus(a: &Vector, b: &Vector) -> Vector {
    [
        a[0].clone().add(b[0].clone()),
        a[1].clone().add(b[1].clone()),
    ]
}

/// The vector of named components (`None` is 0).
pub(super) fn named(components: &[Option<String>; 2]) -> Vector {
    components
        .clone()
        .map(|c| c.map_or_else(Expr::default, |p| Expr::name(&p)))
}

/// A link's frame in the plane: orientation `R(angle) R(beta)`, origin `origin`.
#[derive(Clone, Debug, Default)]
pub(super) struct Frame {
    pub(super) angle: Angle,
    pub(super) beta: f64,
    pub(super) origin: Vector,
}

impl Frame {
    /// The point at `v` in this frame, in the base frame: `origin + R(angle) R(beta) v`.
    pub(super) fn point(&self, v: &Vector) -> Vector {
        plus(&self.origin, &rotate(&self.angle, &rotate_by(self.beta, v)))
    }
}

/// `R(φ) v` with `φ` an angle of coordinates: `cos φ` and `sin φ` become factors.
pub(super) fn rotate(angle: &Angle, v: &Vector) -> Vector {
    if angle.is_zero() {
        return v.clone();
    }
    let (c, s) = (Factor::Cos(angle.clone()), Factor::Sin(angle.clone()));
    [
        v[0].times(c.clone()).add(v[1].times(s.clone()).scale(-1.0)),
        v[0].times(s).add(v[1].times(c)),
    ]
}

/// `R(β) v` with `β` a constant: `cos β` and `sin β` become coefficients.
pub(super) fn rotate_by(beta: f64, v: &Vector) -> Vector {
    if beta == 0.0 {
        return v.clone();
    }
    let (c, s) = (beta.cos(), beta.sin());
    [
        v[0].scale(c).add(v[1].scale(-s)),
        v[0].scale(s).add(v[1].scale(c)),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_write_signs_and_coefficients() {
        let a = Angle::default();
        assert_eq!(a.to_string(), "0");
        let a = a.plus(-1, "q1").plus(1, "q2").plus(-1, "q2").plus(-1, "q2");
        assert_eq!(a.to_string(), "-q1 - q2");
        assert_eq!(
            a.plus(-1, "q1").plus(1, "q3").to_string(),
            "-2*q1 - q2 + q3"
        );
        assert!(a.plus(1, "q1").plus(1, "q2").is_zero());
    }

    #[test]
    fn sums_write_unit_coefficients_constants_and_zero() {
        assert_eq!(Expr::default().to_string(), "0");
        assert_eq!(Expr::constant(0.0).to_string(), "0");
        assert_eq!(Expr::constant(-2.0).to_string(), "-2.0");
        let e = Expr::name("a")
            .scale(-1.0)
            .add(Expr::name("b").scale(0.5))
            .add(Expr::constant(3.0))
            .add(Expr::name("c"));
        assert_eq!(e.to_string(), "-a + 0.5*b + 3.0 + c");
        assert_eq!(e.scale(0.0).to_string(), "0");
        assert_eq!(Expr::constant(-0.25).times_name("q").to_string(), "-0.25*q");
    }

    #[test]
    fn rotations_make_the_factors_and_coefficients() {
        let v = [Expr::name("x"), Expr::name("y")];
        let q = Angle::default().plus(1, "q1").plus(1, "q2");
        let r = rotate(&q, &v);
        assert_eq!(r[0].to_string(), "x*cos(q1 + q2) - y*sin(q1 + q2)");
        assert_eq!(r[1].to_string(), "x*sin(q1 + q2) + y*cos(q1 + q2)");
        let r = rotate_by(std::f64::consts::PI, &[Expr::name("x"), Expr::default()]);
        assert_eq!(r[0].to_string(), "-x");
        assert_eq!(
            r[1].to_string(),
            format!("{}*x", number(std::f64::consts::PI.sin()))
        );
        assert_eq!(rotate(&Angle::default(), &v)[0].to_string(), "x");
        assert_eq!(plus(&v, &v)[1].to_string(), "y + y");
    }

    #[test]
    fn a_point_of_a_frame_is_turned_then_moved() {
        let frame = Frame {
            angle: Angle::default().plus(1, "q"),
            beta: 0.0,
            origin: named(&[None, Some("l".to_string())]),
        };
        let p = frame.point(&named(&[Some("d".to_string()), None]));
        assert_eq!(p[0].to_string(), "d*cos(q)");
        assert_eq!(p[1].to_string(), "l + d*sin(q)");
    }

    /// What the writer writes, the model grammar reads.
    #[test]
    fn the_text_parses_as_a_model_expression() {
        let q = Angle::default().plus(1, "q1").plus(-2, "q2");
        let v = rotate(
            &q,
            &rotate_by(0.4, &[Expr::name("a"), Expr::constant(-0.5)]),
        );
        for e in v {
            let text = e.to_string();
            crate::front::parse::parse_expr(&text)
                .unwrap_or_else(|err| panic!("`{text}` does not parse: {err:?}"));
        }
    }
}
