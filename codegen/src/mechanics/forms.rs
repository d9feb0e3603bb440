//! The equations of motion in the other coordinates the programs are built in,
//! exact in the normal form: the velocity basis' form `tau = B_qᵀ (M̃ α + G̃ a +
//! H̃ w²)`, which the functions use instead of `M`, `G`, `H` when it is cheaper (a
//! chain), and the forms the forward dynamics can be solved in, the model's
//! coordinates or the velocity basis, with the maps between them. The
//! linearisation differentiates their entries' splits, not the entries.

use super::dynamics::Dynamics;
use crate::algebra::linear::invert;
use crate::algebra::normal::{OpError, Poly};
use crate::algebra::rational::Rational;
use crate::algebra::symbols::{SymbolKind, Symbols};

/// The equations in the velocity basis `w = B_q q̇ + B_r ṙ`, when `B_q` is square and
/// invertible: with `ẇ = α`, `tau = B_qᵀ Q` where `Q = M̃ α + G̃ a + H̃ w²`. For a chain
/// whose basis is the absolute angular velocities, `M̃` couples each pair of links
/// by one cosine and `H̃` by one sine, so this form needs far fewer operations.
pub(crate) struct BasisForm {
    /// `B_q`, `nq × nq`.
    pub(crate) bq: Vec<Vec<Rational>>,
    /// `B_r`, `nq × nr`.
    pub(crate) br: Vec<Vec<Rational>>,
    /// For each prescribed coordinate, the input index of its acceleration.
    pub(crate) prescribed_input: Vec<Option<usize>>,
    /// `M̃ = B_q⁻ᵀ M B_q⁻¹`.
    pub(crate) mass: Vec<Vec<Poly>>,
    /// `G̃ = B_q⁻ᵀ (G − M B_q⁻¹ B_r S)`.
    pub(crate) input: Vec<Vec<Poly>>,
    /// `H̃ = B_q⁻ᵀ H`.
    pub(crate) centrifugal: Vec<Vec<Poly>>,
}

impl BasisForm {
    /// `None` when the basis is not square or not invertible over `q`, a
    /// prescribed acceleration the basis needs is not an input, or an exact
    /// coefficient would overflow; the functions then use the plain form.
    pub(crate) fn new(d: &Dynamics) -> Option<BasisForm> {
        let m = &d.model;
        let (nq, nr) = (m.generalized.len(), m.prescribed.len());
        let (bq, br) = super::basis::basis_matrices(m)?;
        let prescribed_input: Vec<Option<usize>> = m
            .prescribed
            .iter()
            .map(|&r| {
                m.inputs
                    .iter()
                    .position(|&a| a == m.symbols.acceleration(r))
            })
            .collect();
        for j in 0..nr {
            if (0..nq).any(|k| !br[k][j].is_zero()) && prescribed_input[j].is_none() {
                return None;
            }
        }
        // Derived in the basis already: the transformed matrices come with the
        // dynamics (and `B_q` is known to be invertible).
        if let Some([mass, input, centrifugal]) = &d.basis {
            return Some(BasisForm {
                mass: mass.clone(),
                input: input.clone(),
                centrifugal: centrifugal.clone(),
                bq,
                br,
                prescribed_input,
            });
        }
        let binv = invert(&bq)?;
        let lin = |rows: &[Vec<Poly>],
                   coef: &dyn Fn(usize, usize) -> Rational,
                   i: usize,
                   j: usize,
                   n: usize| {
            (0..n).try_fold(Poly::zero(), |acc, l| {
                let c = coef(i, l);
                if c.is_zero() {
                    Ok(acc)
                } else {
                    acc.add(&rows[l][j].scale(c)?)
                }
            })
        };
        let transpose_inv = |x: &[Vec<Poly>]| -> Option<Vec<Vec<Poly>>> {
            let cols = x.first().map_or(0, Vec::len);
            (0..nq)
                .map(|i| {
                    (0..cols)
                        .map(|j| lin(x, &|i, l| binv[l][i], i, j, nq).ok())
                        .collect()
                })
                .collect()
        };
        // Derived in the model's coordinates here, so M and H are there.
        let (mass, centrifugal) = (d.mass_matrix().ok()?, d.centrifugal().ok()?);
        // X = M B_q⁻¹.
        let x: Vec<Vec<Poly>> = (0..nq)
            .map(|i| {
                (0..nq)
                    .map(|j| {
                        (0..nq).try_fold(Poly::zero(), |acc, l| {
                            if binv[l][j].is_zero() {
                                Ok(acc)
                            } else {
                                acc.add(&mass[i][l].scale(binv[l][j])?)
                            }
                        })
                    })
                    .collect::<Result<Vec<_>, _>>()
                    .ok()
            })
            .collect::<Option<_>>()?;
        let mut geff = d.input_matrix.clone();
        for (j, input) in prescribed_input.iter().enumerate() {
            let Some(col) = *input else { continue };
            for i in 0..nq {
                for l in 0..nq {
                    if !br[l][j].is_zero() {
                        geff[i][col] = geff[i][col].sub(&x[i][l].scale(br[l][j]).ok()?).ok()?;
                    }
                }
            }
        }
        Some(BasisForm {
            mass: transpose_inv(&x)?,
            input: transpose_inv(&geff)?,
            centrifugal: transpose_inv(centrifugal)?,
            bq,
            br,
            prescribed_input,
        })
    }

    /// `value_i = Σ_k B_q[k][i] · entry_k`: `tau = B_qᵀ Q`.
    pub(crate) fn transpose_combination(&self) -> Vec<Vec<(Rational, usize)>> {
        let n = self.bq.len();
        (0..n)
            .map(|i| {
                (0..n)
                    .filter(|&k| !self.bq[k][i].is_zero())
                    .map(|k| (self.bq[k][i], k))
                    .collect()
            })
            .collect()
    }
}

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
