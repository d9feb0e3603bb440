//! The forms the forward dynamics can be built in: the model's coordinates, or
//! a chain's velocity basis. The linearisation differentiates their entries'
//! splits (`Builder::split_along`), not the entries.

use super::basis_form::BasisForm;
use crate::algebra::linear::invert;
use crate::algebra::normal::{OpError, Poly};
use crate::algebra::rational::Rational;
use crate::algebra::symbols::{SymbolKind, Symbols};
use crate::mechanics::Dynamics;

/// The equations in one set of coordinates.
pub(crate) struct Form<'a> {
    /// `T`, with `α = T q̈ + B_r r̈` (`nq × nq`), and its inverse.
    pub(crate) t: Vec<Vec<Rational>>,
    pub(crate) tinv: Vec<Vec<Rational>>,
    /// `B_r` (`nq × nr`) and, for each prescribed coordinate, the input of its acceleration.
    pub(crate) br: Vec<Vec<Rational>>,
    pub(crate) prescribed_input: Vec<Option<usize>>,
    /// `M̄`, `Ḡ`, `H̄`.
    pub(crate) mass: &'a [Vec<Poly>],
    pub(crate) input: &'a [Vec<Poly>],
    pub(crate) centrifugal: &'a [Vec<Poly>],
    /// `C_w` (`nw × nq`): the coefficient of `q̇_j` in `w_k`.
    pub(crate) cw: Vec<Vec<Rational>>,
    /// `2 H̄`, for `∂h̄/∂w_k = 2 H̄_k w_k`.
    pub(crate) two_h: Vec<Vec<Poly>>,
}

/// The forms a model's forward dynamics is built in, each to be built and the
/// cheapest kept: the velocity basis' form alone when it has no more terms than
/// the model's coordinates' (on every chain and model here it has 1.5 to 8 times
/// fewer, and costs less), else both.
pub(crate) struct Forms<'a> {
    pub(crate) candidates: Vec<Form<'a>>,
}

/// The number of terms of `M̄`, `Ḡ`, `H̄`: what a build of the form reads.
fn terms(matrices: &[&[Vec<Poly>]]) -> usize {
    matrices
        .iter()
        .flat_map(|m| m.iter().flatten())
        .map(|p| p.terms().count())
        .sum()
}

fn identity(n: usize) -> Vec<Vec<Rational>> {
    (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    if i == j {
                        Rational::ONE
                    } else {
                        Rational::ZERO
                    }
                })
                .collect()
        })
        .collect()
}

impl<'a> Form<'a> {
    #[allow(clippy::too_many_arguments)]
    fn new(
        d: &'a Dynamics,
        t: Vec<Vec<Rational>>,
        br: Vec<Vec<Rational>>,
        prescribed_input: Vec<Option<usize>>,
        mass: &'a [Vec<Poly>],
        input: &'a [Vec<Poly>],
        centrifugal: &'a [Vec<Poly>],
    ) -> Result<Option<Form<'a>>, OpError> {
        let m = &d.model;
        let Some(tinv) = invert(&t) else {
            return Ok(None);
        };
        let q = &m.generalized;
        let cw = m
            .velocity_basis
            .iter()
            .map(|w| velocity_coefficients(w, &m.symbols, q))
            .collect();
        let two = Rational::int(2);
        let two_h = centrifugal
            .iter()
            .map(|row| row.iter().map(|p| p.scale(two)).collect())
            .collect::<Result<_, _>>()?;
        Ok(Some(Form {
            t,
            tinv,
            br,
            prescribed_input,
            mass,
            input,
            centrifugal,
            cw,
            two_h,
        }))
    }
}

/// The coefficient of each generalized velocity in a velocity combination.
fn velocity_coefficients(
    w: &Poly,
    s: &Symbols,
    q: &[crate::algebra::symbols::SymId],
) -> Vec<Rational> {
    let mut out = vec![Rational::ZERO; q.len()];
    for (k, c) in w.terms() {
        if let SymbolKind::Velocity(coordinate) = s.get(k.mono.0[0].0).kind
            && let Some(j) = q.iter().position(|&x| x == coordinate)
        {
            out[j] = c;
        }
    }
    out
}

impl<'a> Forms<'a> {
    /// The forms worth building.
    pub(crate) fn new(d: &'a Dynamics, basis: Option<&'a BasisForm>) -> Result<Forms<'a>, OpError> {
        let m = &d.model;
        let (nq, nr) = (m.generalized.len(), m.prescribed.len());
        let basis = match basis {
            Some(b) => Form::new(
                d,
                b.bq.clone(),
                b.br.clone(),
                b.prescribed_input.clone(),
                &b.mass,
                &b.input,
                &b.centrifugal,
            )?,
            None => None,
        };
        if let Some(b) = &basis {
            // Derived in the basis with more than four joints (a chain), M in the
            // model's coordinates is not even mapped back: its form has far more
            // terms (a million against ten thousand at 30 links).
            if d.derived_in_basis() && nq > 4 {
                return Ok(Forms {
                    candidates: basis.into_iter().collect(),
                });
            }
            let plain_terms = terms(&[d.mass_matrix()?, &d.input_matrix, d.centrifugal()?]);
            if terms(&[b.mass, b.input, b.centrifugal]) <= plain_terms {
                return Ok(Forms {
                    candidates: basis.into_iter().collect(),
                });
            }
        }
        let plain = Form::new(
            d,
            identity(nq),
            vec![vec![Rational::ZERO; nr]; nq],
            vec![None; nr],
            d.mass_matrix()?,
            &d.input_matrix,
            d.centrifugal()?,
        )?
        .expect("the identity is invertible");
        Ok(Forms {
            candidates: std::iter::once(plain).chain(basis).collect(),
        })
    }
}
