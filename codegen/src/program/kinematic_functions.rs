//! The programs of `points`, `point_jacobians`, `point_bias` and `energy`, from
//! the normal forms in [`super::kinematics`].

use super::arena::Program;
use super::builder::{Builder, Entries, State};

impl<'a> Builder<'a> {
    /// Every point's position, `NP × 2`.
    pub(crate) fn points(&mut self) -> Program {
        let k = self.kinematics;
        let entries: Entries<'a> = k
            .positions
            .iter()
            .flatten()
            .map(|p| vec![(p, State::One)])
            .collect();
        self.function(vec![Self::plain("pos", (k.positions.len(), 2), entries)])
    }

    /// `J = ∂p/∂(q, r)`, `2 NP × (NQ + NR)`.
    pub(crate) fn point_jacobians(&mut self) -> Program {
        let k = self.kinematics;
        let cols = k.jacobians.first().map_or(0, Vec::len);
        let entries = Self::matrix(&k.jacobians);
        self.function(vec![Self::plain("J", (k.jacobians.len(), cols), entries)])
    }

    /// `J̇ (q̇, ṙ)`, `NP × 2`.
    pub(crate) fn point_bias(&mut self) -> Program {
        let k = self.kinematics;
        let entries: Entries<'a> = k.bias.iter().map(|p| vec![(p, State::One)]).collect();
        self.function(vec![Self::plain("b", (k.positions.len(), 2), entries)])
    }

    /// `T` and `V`.
    pub(crate) fn energy(&mut self) -> Program {
        let k = self.kinematics;
        let t: Entries<'a> = vec![vec![(&k.kinetic, State::One)]];
        let v: Entries<'a> = vec![k.potential.iter().map(|(c, p)| (p, State::A(*c))).collect()];
        self.function(vec![
            Self::plain("T", (1, 1), t),
            Self::plain("V", (1, 1), v),
        ])
    }
}
