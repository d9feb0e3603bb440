//! The program stage: `Dynamics` → straight-line programs, one per emitted function.
//!
//! Like egg's `RecExpr`, a program is an arena of nodes in topological order,
//! hash-consed so that every common subexpression exists once. On top of that:
//!
//! - parameter-only factors are hoisted into lumped coefficients `k` (computed once
//!   by `coeffs(params)`), so the hot functions do no parameter arithmetic and
//!   `tau` is linear in `k`;
//! - each entry is factored as `Σ_k k · Σ_T T · Σ_z ±z` (coefficient, then
//!   trigonometric factor, then state variable `q̈`, `a` or `w²`);
//! - `sin`/`cos` are computed once per needed angle, and angles that are sums or
//!   differences of cheaper ones come from addition formulas;
//! - only what the outputs use is emitted, and every operation is counted.

mod arena;
mod basis_form;
mod builder;
mod coefficients;
mod functions;
mod trig_plan;

pub use arena::{Arg, Id, Node, OpCount, Output, Program};

use crate::algebra::normal::Poly;
use crate::mechanics::Dynamics;
use basis_form::BasisForm;
use builder::Builder;

/// The programs of one model: the coefficient function and the five hot functions.
#[derive(Clone, Debug)]
pub struct Programs {
    /// `coeffs(params) -> k`.
    pub coeffs: Program,
    /// `mass_matrix`.
    pub mass_matrix: Program,
    /// `coriolis`.
    pub coriolis: Program,
    /// `gravity`.
    pub gravity: Program,
    /// `dynamics` (M, C, G).
    pub dynamics: Program,
    /// `inverse_dynamics` (tau).
    pub inverse_dynamics: Program,
    /// The lumped coefficients as parameter polynomials.
    pub coefficients: Vec<Poly>,
}

impl Programs {
    /// The nodes of all six programs together (emitters size their output by it).
    pub fn node_count(&self) -> usize {
        [
            &self.coeffs,
            &self.mass_matrix,
            &self.coriolis,
            &self.gravity,
            &self.dynamics,
            &self.inverse_dynamics,
        ]
        .iter()
        .map(|prog| prog.nodes().len())
        .sum()
    }
}

/// Builds every program of a model.
pub fn build(d: &Dynamics) -> Programs {
    let basis = BasisForm::new(d);
    let mut b = Builder::new(d, basis.as_ref());
    // inverse_dynamics and dynamics first: they define the coefficients in the
    // order of M, G, H entries, which reads well in the header.
    let dynamics = b.dynamics();
    let inverse_dynamics = b.inverse_dynamics();
    // Built alone, M and C cost what they cost inside `dynamics` (the same counts
    // for every model in `model/` and the chains up to N = 10 when this changed),
    // so they are cut out of it rather than built again.
    // G is not: alone it projects the field by rotations, which is cheaper than
    // reusing the sines and cosines `dynamics` computes for M.
    let mass_matrix = dynamics.restrict(&["M"]);
    let coriolis = dynamics.restrict(&["C"]);
    let gravity = b.gravity();
    let coeffs = b.coeffs();
    Programs {
        coeffs,
        mass_matrix,
        coriolis,
        gravity,
        dynamics,
        inverse_dynamics,
        coefficients: b.coefficients.polys,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `restrict` keeps exactly what its outputs need and computes the same values.
    #[test]
    fn restrict_keeps_only_the_needed_nodes_and_the_values() {
        let text = crate::front::catalog::planar_chain(3).expect("a chain");
        let g = crate::generate("chain.toml", text.as_bytes()).expect("derives");
        let full = &g.programs.dynamics;
        // Inputs from a fixed pseudo-random sequence, the same for both programs.
        let input = |a: Arg, i: usize| ((a as usize * 7 + i * 13) % 17) as f64 / 5.0 - 1.5;
        let all = full.eval(input);
        for (k, name) in ["M", "C", "G"].into_iter().enumerate() {
            let part = full.restrict(&[name]);
            assert_eq!(part.outputs.len(), 1);
            assert_eq!(part.outputs[0].name, name);
            assert!(part.live().iter().all(|&l| l), "{name} has dead nodes");
            assert!(part.nodes().len() < full.nodes().len());
            assert_eq!(part.eval(input)[0], all[k], "{name}");
        }
    }
}
