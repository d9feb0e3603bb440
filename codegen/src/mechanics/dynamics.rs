//! The derived equations of motion: `M`, `G`, `H` in normal form, with `C`, `tau`
//! and the energies computed from them on demand.

use super::basis::Joint;
use crate::algebra::normal::{OpError, Poly};
use crate::front::model::Model;

/// The derived equations of motion of a model, every entry in normal form.
#[derive(Clone, Debug)]
pub struct Dynamics {
    /// The model they were derived from.
    pub model: Model,
    /// `G = ∂tau/∂a`, `nq × na` (joints × inputs).
    pub input_matrix: Vec<Vec<Poly>>,
    /// How that basis came about.
    pub basis_choice: crate::mechanics::velocity_basis::BasisChoice,
    /// `B` with the generalized force `Q = B u`, `nq × nu`: the actuators'
    /// columns, or the identity when the model declares no actuator.
    pub actuation: Vec<Vec<Poly>>,
    /// When derived in the velocity basis: `M̃`, `G̃`, `H̃` there (angles in the
    /// model's coordinates), which the program stage uses directly.
    pub(crate) basis: Option<[Vec<Vec<Poly>>; 3]>,
    /// `M` and `H` in the model's coordinates: set when derived there; mapped
    /// back from `M̃`, `H̃` on first use when derived in the basis, where no
    /// emitted function of a long chain needs them (a 30-link chain's `M` has a
    /// million terms, `M̃` ten thousand).
    pub(crate) joint: std::sync::OnceLock<Result<Joint, OpError>>,
}

impl Dynamics {
    /// Number of generalized coordinates.
    pub fn nq(&self) -> usize {
        self.model.generalized.len()
    }

    /// Number of actuator inputs `u` (the number of coordinates without actuators).
    pub fn nu(&self) -> usize {
        self.actuation.first().map_or(0, Vec::len)
    }

    /// `M = ∂tau/∂q̈`, `nq × nq`. An error only when mapping it back from the
    /// velocity basis overflows or grows too large (a chain of many links).
    pub fn mass_matrix(&self) -> Result<&[Vec<Poly>], OpError> {
        self.joint().map(|j| &j.mass_matrix[..])
    }

    /// `H` with `C = H · w²`, `nq × nw`, in the basis `model.velocity_basis`;
    /// errors as [`Dynamics::mass_matrix`].
    pub fn centrifugal(&self) -> Result<&[Vec<Poly>], OpError> {
        self.joint().map(|j| &j.centrifugal[..])
    }

    fn joint(&self) -> Result<&Joint, OpError> {
        self.joint
            .get_or_init(|| {
                let [mass, _, centrifugal] = self
                    .basis
                    .as_ref()
                    .expect("M and H are set unless derived in the basis");
                super::basis::to_model_coordinates(&self.model, mass, centrifugal)
            })
            .as_ref()
            .map_err(|&e| e)
    }

    /// Whether the derivation ran in the velocity basis (see [`derive`]) rather
    /// than in the model's coordinates.
    pub fn derived_in_basis(&self) -> bool {
        self.basis.is_some()
    }

    /// The kinetic energy `T` and the potential energy `V` of the field, in the
    /// model's coordinates. Computed on demand: no emitted function needs them,
    /// and the velocity-basis route would otherwise have to map `T` back.
    pub fn energies(&self) -> Result<(Poly, Poly), OpError> {
        super::lagrange::energies(&self.model)
    }

    /// `C = H · w²` in the model's velocities, one entry per generalized coordinate
    /// (equal to `tau − M q̈ − G a` of the Euler–Lagrange equations: the derivation
    /// checks that exactly).
    pub fn coriolis(&self) -> Result<Vec<Poly>, OpError> {
        let squares: Vec<Poly> = self
            .model
            .velocity_basis
            .iter()
            .map(|w| w.mul(w))
            .collect::<Result<_, _>>()?;
        self.centrifugal()?
            .iter()
            .map(|row| {
                let parts = row
                    .iter()
                    .zip(&squares)
                    .map(|(h, w2)| h.mul(w2))
                    .collect::<Result<Vec<_>, _>>()?;
                Poly::sum(parts)
            })
            .collect()
    }

    /// `tau = M q̈ + C + G a`, one entry per generalized coordinate.
    pub fn tau(&self) -> Result<Vec<Poly>, OpError> {
        let s = &self.model.symbols;
        let qdd: Vec<Poly> = self
            .model
            .generalized
            .iter()
            .map(|&q| Poly::symbol(s.acceleration(q)))
            .collect();
        let a: Vec<Poly> = self.model.inputs.iter().map(|&x| Poly::symbol(x)).collect();
        let mass = self.mass_matrix()?;
        self.coriolis()?
            .into_iter()
            .enumerate()
            .map(|(i, c)| {
                let m = mass[i].iter().zip(&qdd).map(|(m, x)| m.mul(x));
                let g = self.input_matrix[i].iter().zip(&a).map(|(g, x)| g.mul(x));
                let parts = std::iter::once(Ok(c))
                    .chain(m)
                    .chain(g)
                    .collect::<Result<Vec<_>, _>>()?;
                Poly::sum(parts)
            })
            .collect()
    }
}
