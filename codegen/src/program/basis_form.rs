//! The equations in the velocity basis, `tau = B_qᵀ (M̃ α + G̃ a + H̃ w²)`, which
//! the builder uses instead of `M`, `G`, `H` when it is cheaper (a chain).

use crate::algebra::linear::invert;
use crate::algebra::normal::Poly;
use crate::algebra::rational::Rational;
use crate::mechanics::Dynamics;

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
        let (bq, br) = crate::mechanics::basis::basis_matrices(m)?;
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
