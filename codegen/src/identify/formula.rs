//! What each base parameter is: `β_b = Σ c_j k_j`, read exactly (in rationals)
//! from the `base_parameters` program, and the same sum written in the model's
//! parameters, with each lumped coefficient `k_j` replaced by its polynomial.

use crate::algebra::normal::{Func, Poly};
use crate::algebra::rational::Rational;
use crate::algebra::symbols::Symbols;
use crate::pipeline::Generated;
use crate::program::{Arg, Node, Program};
use std::collections::BTreeMap;

/// One base parameter as a combination of the lumped coefficients.
#[derive(Clone, Debug, PartialEq)]
pub struct BaseFormula {
    /// `β = Σ c_j k_j` as `(j, c_j)`, by increasing `j`.
    pub combination: Vec<(usize, Rational)>,
    /// The combination as text: `k[3]`, `k[0] + 2*k[5]`.
    pub in_k: String,
    /// The same in the model's parameters, in model-file syntax: `m3*l3^2 + I3`.
    pub in_parameters: String,
}

/// A node's value as an exact linear form in `k`: coefficients and a constant.
#[derive(Clone)]
struct Linear {
    k: BTreeMap<usize, Rational>,
    constant: Rational,
}

impl Linear {
    fn scaled(&self, c: Rational) -> Option<Linear> {
        Some(Linear {
            k: self
                .k
                .iter()
                .map(|(&j, &x)| Some((j, x.checked_mul(c).ok()?)))
                .collect::<Option<_>>()?,
            constant: self.constant.checked_mul(c).ok()?,
        })
    }

    fn plus(&self, other: &Linear, sign: Rational) -> Option<Linear> {
        let mut out = self.clone();
        for (&j, &x) in &other.k {
            let e = out.k.entry(j).or_insert(Rational::ZERO);
            *e = e.checked_add(x.checked_mul(sign).ok()?).ok()?;
        }
        out.k.retain(|_, x| !x.is_zero());
        out.constant = out
            .constant
            .checked_add(other.constant.checked_mul(sign).ok()?)
            .ok()?;
        Some(out)
    }
}

/// The outputs of a program that is linear in `k` (as `base_parameters` is), each
/// as `(j, c_j)`; `None` if it is not linear or has a constant term.
fn linear_outputs(p: &Program) -> Option<Vec<Vec<(usize, Rational)>>> {
    let mut v: Vec<Linear> = Vec::with_capacity(p.nodes().len());
    let one = Rational::ONE;
    let minus = one.checked_neg().ok()?;
    for node in p.nodes() {
        let x = |id: crate::program::Id| v.get(id.0 as usize).cloned();
        let value = match *node {
            Node::Input(Arg::Coeff, j) => Linear {
                k: [(j as usize, one)].into(),
                constant: Rational::ZERO,
            },
            Node::Const(c) => Linear {
                k: BTreeMap::new(),
                constant: p.constant_value(c),
            },
            Node::Add(a, b) => x(a)?.plus(&x(b)?, one)?,
            Node::Sub(a, b) => x(a)?.plus(&x(b)?, minus)?,
            Node::Neg(a) => x(a)?.scaled(minus)?,
            Node::Mul(a, b) => {
                let (a, b) = (x(a)?, x(b)?);
                match (a.k.is_empty(), b.k.is_empty()) {
                    (true, _) => b.scaled(a.constant)?,
                    (_, true) => a.scaled(b.constant)?,
                    _ => return None,
                }
            }
            _ => return None,
        };
        v.push(value);
    }
    let out = p.outputs.first()?;
    out.values
        .iter()
        .map(|id| {
            let l = v.get(id.0 as usize)?;
            l.constant
                .is_zero()
                .then(|| l.k.iter().map(|(&j, &c)| (j, c)).collect())
        })
        .collect()
}

/// `c*name` with the coefficient left out when it is 1, after a sign.
fn push_term(out: &mut String, first: bool, c: Rational, body: &str) {
    let negative = c.is_negative();
    out.push_str(match (first, negative) {
        (true, false) => "",
        (true, true) => "-",
        (false, false) => " + ",
        (false, true) => " - ",
    });
    let mag = c.checked_abs().unwrap_or(c);
    match (body.is_empty(), mag == Rational::ONE) {
        (true, _) => out.push_str(&mag.to_string()),
        (false, true) => out.push_str(body),
        (false, false) => out.push_str(&format!("{mag}*{body}")),
    }
}

/// A polynomial in the parameters in model-file syntax (`m1*x1c^2 + I1`).
pub(crate) fn poly_text(p: &Poly, s: &Symbols) -> String {
    let mut out = String::new();
    for (i, (key, c)) in p.terms().enumerate() {
        let mut factors: Vec<String> = key
            .mono
            .0
            .iter()
            .map(|&(x, e)| match e {
                1 => s.name(x).to_string(),
                _ => format!("{}^{e}", s.name(x)),
            })
            .collect();
        if key.func != Func::One {
            // Never in a coefficient (they depend on parameters only); written all the same.
            let angle: Vec<String> = key
                .angle
                .0
                .iter()
                .map(|&(x, n)| match n {
                    1 => s.name(x).to_string(),
                    _ => format!("{n}*{}", s.name(x)),
                })
                .collect();
            let f = if key.func == Func::Sin { "sin" } else { "cos" };
            factors.push(format!("{f}({})", angle.join(" + ")));
        }
        push_term(&mut out, i == 0, c, &factors.join("*"));
    }
    if out.is_empty() {
        out.push('0');
    }
    out
}

/// Every base parameter's formula, in the order of `base_parameters`' output.
pub fn base_formulas(g: &Generated) -> Vec<BaseFormula> {
    let nb = g.programs.base.len();
    let s = &g.dynamics.model.symbols;
    let combos = g
        .programs
        .program("base_parameters")
        .and_then(linear_outputs)
        .filter(|c| c.len() == nb)
        // Not expected: the base parameters are one k each where none is exact.
        .unwrap_or_else(|| {
            g.programs
                .base
                .iter()
                .map(|&j| vec![(j, Rational::ONE)])
                .collect()
        });
    combos
        .into_iter()
        .map(|combination| {
            let mut in_k = String::new();
            for (i, &(j, c)) in combination.iter().enumerate() {
                push_term(&mut in_k, i == 0, c, &format!("k[{j}]"));
            }
            let poly = Poly::sum(combination.iter().filter_map(|&(j, c)| {
                g.programs.coefficients.get(j).and_then(|p| p.scale(c).ok())
            }));
            let in_parameters = match poly {
                Ok(p) => poly_text(&p, s),
                Err(_) => in_k.clone(),
            };
            BaseFormula {
                combination,
                in_k,
                in_parameters,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A two-link chain's base parameters: each a polynomial in its parameters, whose
    /// value at the model's parameters is what `base_parameters(coeffs(p))` gives.
    #[test]
    fn formulas_agree_with_the_programs() {
        let text = crate::front::catalog::planar_chain(2).expect("a chain");
        let g = crate::generate("chain.toml", text.as_bytes()).expect("derives");
        let m = &g.dynamics.model;
        let params = m.parameter_values();
        let k = &g.programs.coeffs.eval(|_, i| params[i])[0];
        let beta = &g
            .programs
            .program("base_parameters")
            .unwrap()
            .eval(|_, i| k[i])[0];
        let formulas = base_formulas(&g);
        assert_eq!(formulas.len(), beta.len());
        let mut values = vec![0.0; m.symbols.len()];
        for p in &m.parameters {
            values[p.symbol.index()] = p.value;
        }
        for (f, &b) in formulas.iter().zip(beta) {
            let poly = Poly::sum(
                f.combination
                    .iter()
                    .map(|&(j, c)| g.programs.coefficients[j].scale(c).unwrap()),
            )
            .unwrap();
            assert!((poly.eval(&values) - b).abs() <= 1e-12 * b.abs().max(1.0));
            assert!(!f.in_parameters.is_empty() && f.in_k.starts_with("k["));
        }
    }

    #[test]
    fn terms_read_in_model_file_syntax() {
        let mut out = String::new();
        push_term(&mut out, true, Rational::int(-1), "m1");
        push_term(&mut out, false, Rational::new(3, 2).unwrap(), "l1^2");
        push_term(&mut out, false, Rational::int(-2), "");
        assert_eq!(out, "-m1 + 3/2*l1^2 - 2");
    }
}
