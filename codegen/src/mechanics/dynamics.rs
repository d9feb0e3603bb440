//! The derived equations of motion: `M`, `G`, `H` in normal form, with `C`, `tau`
//! and the energies computed from them on demand.

use crate::algebra::normal::{OpError, Poly};
use crate::front::model::Model;

/// The derived equations of motion of a model, every entry in normal form.
#[derive(Clone, Debug)]
pub struct Dynamics {
    /// The model they were derived from.
    pub model: Model,
    /// `M = ∂tau/∂q̈`, `nq × nq`.
    pub mass_matrix: Vec<Vec<Poly>>,
    /// `G = ∂tau/∂a`, `nq × na` (joints × inputs).
    pub input_matrix: Vec<Vec<Poly>>,
    /// `H` with `C = H · w²`, `nq × nw`, in the basis `model.velocity_basis`.
    pub centrifugal: Vec<Vec<Poly>>,
    /// How that basis came about.
    pub basis_choice: crate::mechanics::velocity_basis::BasisChoice,
    /// `B` with the generalized force `Q = B u`, `nq × nu`: the actuators'
    /// columns, or the identity when the model declares no actuator.
    pub actuation: Vec<Vec<Poly>>,
    /// When derived in the velocity basis: `M̃`, `G̃`, `H̃` there (angles in the
    /// model's coordinates), which the program stage uses directly.
    pub(crate) basis: Option<[Vec<Vec<Poly>>; 3]>,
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
    pub fn coriolis(&self) -> Vec<Poly> {
        let squares: Vec<Poly> = self
            .model
            .velocity_basis
            .iter()
            .map(|w| w.mul(w).expect("squares of small combinations"))
            .collect();
        self.centrifugal
            .iter()
            .map(|row| {
                Poly::sum(
                    row.iter()
                        .zip(&squares)
                        .map(|(h, w2)| h.mul(w2).expect("derived entries multiply")),
                )
                .expect("derived entries add")
            })
            .collect()
    }

    /// `tau = M q̈ + C + G a`, one entry per generalized coordinate.
    pub fn tau(&self) -> Vec<Poly> {
        let s = &self.model.symbols;
        let qdd: Vec<Poly> = self
            .model
            .generalized
            .iter()
            .map(|&q| Poly::symbol(s.acceleration(q)))
            .collect();
        let a: Vec<Poly> = self.model.inputs.iter().map(|&x| Poly::symbol(x)).collect();
        self.coriolis()
            .into_iter()
            .enumerate()
            .map(|(i, c)| {
                let m = self.mass_matrix[i]
                    .iter()
                    .zip(&qdd)
                    .map(|(m, x)| m.mul(x).expect("one more symbol"));
                let g = self.input_matrix[i]
                    .iter()
                    .zip(&a)
                    .map(|(g, x)| g.mul(x).expect("one more symbol"));
                Poly::sum(std::iter::once(c).chain(m).chain(g)).expect("derived entries add")
            })
            .collect()
    }
}
