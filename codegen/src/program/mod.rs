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
//!
//! [`FUNCTIONS`] (`functions`) names each function's builder, a file named for
//! what it builds: `closed_form` (`M`, `C`, `G`, `B`, `tau`), `rnea` and `aba`
//! (the recursive Newton–Euler and articulated-body passes, on `pass_values`),
//! `forward_dynamics` with `ldlt` (the factorisation of `M`) and
//! `linearisation`, `kinematics` and `regressor`. They share `builder` (the
//! model's tables, its split `terms` and lumped `coefficients`), `factor` (one
//! program from a function's entries) and `choice` (one cost model, the cheapest
//! of several ways); `arena`, `folded` and `trig_plan` are the programs' nodes,
//! the solves' exact constants and the sines and cosines.

mod aba;
mod arena;
mod base_reduction;
mod builder;
mod choice;
mod closed_form;
mod closure;
mod coefficients;
mod compose;
mod factor;
mod folded;
mod forward_dynamics;
mod functions;
mod kinematics;
mod ldlt;
mod legs;
mod linearisation;
mod pass_values;
mod reduced;
mod regressor;
mod rnea;
mod terms;
mod trig_plan;

pub use arena::{Arg, Id, Node, OpCount, Output, Program};
pub use builder::ChainForm;
pub use functions::{Dim, FUNCTIONS, FunctionSpec, OutputSpec, Presence, Shape};

use crate::algebra::normal::{OpError, Poly};
use crate::mechanics::Dynamics;
use crate::mechanics::forms::{BasisForm, Forms};
use crate::mechanics::kinematics::Kinematics;
use builder::{Builder, Built, ModelTables};
use functions::{BuildFn, Recipe};

/// One emitted function's entry in [`FUNCTIONS`] and its program.
#[derive(Clone, Debug)]
pub struct Function {
    /// What the function is.
    pub spec: &'static FunctionSpec,
    /// Its straight-line program; the outputs are those of `spec`, in order.
    pub program: Program,
    /// How this model's program computes it, when there was a choice of forms.
    pub note: Option<String>,
}

/// The programs of one model: the coefficient function and every hot function.
#[derive(Clone, Debug)]
pub struct Programs {
    /// `coeffs(params) -> k`.
    pub coeffs: Program,
    /// The hot functions, in the order of [`FUNCTIONS`].
    pub functions: Vec<Function>,
    /// The lumped coefficients as parameter polynomials.
    pub coefficients: Vec<Poly>,
    /// The points' names, `com` first (the rows of `points`).
    pub points: Vec<String>,
    /// The base parameters: which lumped coefficients the regressor can tell apart.
    pub base: Vec<usize>,
    /// Each base parameter as a combination of `k`: `β_b = Σ c k_j` over `(j, c)`.
    pub base_parameters: Vec<Vec<(usize, crate::algebra::rational::Rational)>>,
}

impl Programs {
    /// The program of a hot function by name.
    pub fn program(&self, name: &str) -> Option<&Program> {
        self.functions
            .iter()
            .find(|f| f.spec.name == name)
            .map(|f| &f.program)
    }

    /// The nodes of every program together (emitters size their output by it).
    pub fn node_count(&self) -> usize {
        self.coeffs.nodes().len()
            + self
                .functions
                .iter()
                .map(|f| f.program.nodes().len())
                .sum::<usize>()
    }
}

/// Builds every program of a model, as [`FUNCTIONS`] says; an error only when an
/// exact derivative the linearisation needs overflows.
pub fn build(d: &Dynamics) -> Result<Programs, OpError> {
    build_with(d, ChainForm::Cheaper)
}

/// A chain's recursive passes alone, with the coefficient program they read.
#[derive(Clone, Debug)]
pub struct RecursivePasses {
    /// `coeffs(params) -> k` for these two programs' coefficients.
    pub coeffs: Program,
    /// The Newton–Euler `inverse_dynamics`.
    pub inverse_dynamics: Program,
    /// The articulated-body `forward_dynamics`.
    pub forward_dynamics: Program,
}

/// The unrolled Newton–Euler and articulated-body passes of a chain without the
/// closed forms of any function (`None` when the model is not a chain they apply
/// to): what checks them on chains too long to build everything quickly.
pub fn recursive_passes(d: &Dynamics) -> Option<RecursivePasses> {
    let forms = Forms {
        candidates: Vec::new(),
    };
    let kinematics = Kinematics {
        positions: Vec::new(),
        jacobians: Vec::new(),
        bias: Vec::new(),
        rates: Vec::new(),
        potential: Vec::new(),
    };
    let tables = ModelTables {
        d,
        basis: None,
        forms: &forms,
        kinematics: &kinematics,
    };
    let mut b = Builder::new(tables, ChainForm::Recursive);
    let inverse_dynamics = b.pass().newton_euler_inverse_dynamics()?;
    // The pass differentiates nothing, which is all that can fail.
    let forward_dynamics = b.articulated_forward_dynamics().ok()??;
    Some(RecursivePasses {
        coeffs: b.coefficients.program(&d.model),
        inverse_dynamics,
        forward_dynamics,
    })
}

/// [`build`] with the form of `inverse_dynamics` chosen (the tests compare both).
pub fn build_with(d: &Dynamics, chain_form: ChainForm) -> Result<Programs, OpError> {
    let basis = BasisForm::new(d);
    let forms = Forms::new(d, basis.as_ref())?;
    let kinematics = Kinematics::new(d)?;
    let tables = ModelTables {
        d,
        basis: basis.as_ref(),
        forms: &forms,
        kinematics: &kinematics,
    };
    let mut b = Builder::new(tables, chain_form);
    let mut programs: Vec<Option<Program>> = vec![None; FUNCTIONS.len()];
    let mut notes: Vec<Option<String>> = vec![None; FUNCTIONS.len()];
    let mut order: Vec<(u8, usize, BuildFn)> = FUNCTIONS
        .iter()
        .enumerate()
        .filter_map(|(i, f)| match f.recipe {
            Recipe::Build(rank, build) => Some((rank, i, build)),
            Recipe::Cut(_) | Recipe::Composed(_) => None,
        })
        .collect();
    order.sort_by_key(|&(rank, i, _)| (rank, i));
    // A loop model's open tree needs no forward dynamics, linearisation or
    // gravity of its own: the reduction solves and differentiates the reduced
    // equations (and these are the costliest programs to build).
    if !d.model.loops.is_empty() {
        const UNUSED: &[&str] = &["forward_dynamics", "linearize", "gravity"];
        order.retain(|&(_, i, _)| !UNUSED.contains(&FUNCTIONS[i].name));
    }
    for (_, i, build) in order {
        let Built { mut program, note } = build(&mut b)?;
        program.finish();
        programs[i] = Some(program);
        notes[i] = note;
    }
    for (i, f) in FUNCTIONS.iter().enumerate() {
        if let Recipe::Cut(from) = f.recipe
            && d.model.loops.is_empty()
        {
            let source = FUNCTIONS
                .iter()
                .position(|g| g.name == from)
                .and_then(|j| programs[j].as_ref())
                .expect("a cut names a function that is built");
            let names: Vec<&str> = f.outputs.iter().map(|o| o.name).collect();
            let mut cut = source.restrict(&names);
            cut.finish();
            programs[i] = Some(cut);
        }
    }
    let coeffs = b.coefficients.program(&d.model);
    let mut reduction = None;
    if !d.model.loops.is_empty() {
        let closed = close_loops(d, &coeffs, &programs);
        (programs, notes, reduction) = (closed.0, closed.1, Some(closed.2));
    }
    compose_legs(d, &mut programs);
    let functions = FUNCTIONS
        .iter()
        .zip(programs)
        .zip(notes)
        .filter(|((spec, _), _)| match spec.recipe {
            Recipe::Composed(Presence::Loops) => !d.model.loops.is_empty(),
            Recipe::Composed(Presence::Legs) => !d.model.legs.is_empty(),
            _ => true,
        })
        .map(|((spec, program), note)| {
            let program = program.expect("every function has a recipe");
            debug_assert!(
                spec.outputs
                    .iter()
                    .map(|o| o.name)
                    .eq(program.outputs.iter().map(|o| o.name)),
                "{}: the builder makes the outputs the table names",
                spec.name
            );
            Function {
                spec,
                program,
                note,
            }
        })
        .collect();
    let base = b
        .regression
        .expect("the regressor is built, and finds the base parameters")
        .base;
    let points = std::iter::once(crate::front::points::COM.to_string())
        .chain(d.model.points.iter().map(|p| p.name.clone()))
        .collect();
    let (columns, combination) = match reduction {
        None => (base.columns, base.combination),
        Some(r) => base_reduction::fold_base(&r, &base.columns, &base.combination),
    };
    Ok(Programs {
        coeffs,
        functions,
        coefficients: b.coefficients.polys,
        points,
        base: columns,
        base_parameters: combination,
    })
}

/// A loop model's functions, made of its open tree's (`programs`, built as
/// for any model on every coordinate): see [`reduced`].
fn close_loops(
    d: &Dynamics,
    coeffs: &Program,
    programs: &[Option<Program>],
) -> (
    Vec<Option<Program>>,
    Vec<Option<String>>,
    base_reduction::Reduction,
) {
    let params = d.model.parameter_values();
    let values = coeffs.eval(|_, i| params[i]);
    let fixed = reduced::coefficient_values(&values[0]);
    let tree = closure::Tree {
        model: &d.model,
        programs,
        coefficients: closure::Coefficients::Argument,
    };
    let at_file_geometry = closure::Tree {
        model: &d.model,
        programs,
        coefficients: closure::Coefficients::Values(&fixed),
    };
    let dynamics = tree.dynamics();
    let (forward, sizes) = tree.forward_dynamics();
    let nq = d.model.independent().len();
    let tree_yb = at_file_geometry.regressor("base_regressor", "Yb");
    let reduction = base_reduction::reduce(
        &tree_yb,
        nq,
        &base_reduction::sample_states(d, 4 * tree_yb.outputs[0].shape.1 + 8),
    );
    let (yb, beta) = base_reduction::reduced_base(
        &tree_yb,
        &tree.program("base_parameters").clone(),
        &reduction,
    );
    let mut out: Vec<Option<Program>> = Vec::with_capacity(FUNCTIONS.len());
    let mut notes = Vec::with_capacity(FUNCTIONS.len());
    for f in FUNCTIONS {
        let names: Vec<&str> = f.outputs.iter().map(|o| o.name).collect();
        let program = match f.name {
            "mass_matrix" | "coriolis" | "gravity" => Some(dynamics.restrict(&names)),
            "dynamics" => Some(dynamics.clone()),
            "inverse_dynamics" => Some(tree.inverse_dynamics()),
            "actuation" => Some(tree.actuation()),
            "forward_dynamics" => Some(forward.clone()),
            "linearize" => Some(tree.linearize(&sizes)),
            "points" => Some(tree.points()),
            "point_jacobians" => Some(tree.point_jacobians()),
            "point_bias" => Some(tree.point_bias()),
            "energy" => Some(tree.energy()),
            "regressor" => Some(at_file_geometry.regressor("regressor", "Y")),
            "base_regressor" => Some(yb.clone()),
            "base_parameters" => Some(beta.clone()),
            "closure" => Some(tree.closure()),
            // The same combinations of `k`, and the legs, made from the points below.
            _ => programs[out.len()].clone(),
        };
        let program = program.map(|mut p| {
            // Only what the outputs need, in order: the splices leave the rest.
            let names: Vec<&str> = p.outputs.iter().map(|o| o.name).collect();
            p = p.restrict(&names);
            p.finish();
            p
        });
        // How a loop model's functions are made is said once, in the header's
        // description, not on every function.
        notes.push(None);
        out.push(program);
    }
    (out, notes, reduction)
}

/// The legs' functions, from the model's (or the reduced) points.
fn compose_legs(d: &Dynamics, programs: &mut [Option<Program>]) {
    if d.model.legs.is_empty() {
        return;
    }
    let find = |name: &str| {
        FUNCTIONS
            .iter()
            .position(|f| f.name == name)
            .expect("a function")
    };
    let points = programs[find("points")].as_ref().expect("built");
    let jacobians = programs[find("point_jacobians")].as_ref().expect("built");
    let nq = d.model.independent().len();
    let mut leg = legs::lengths_and_angles(points, &d.model.legs);
    let mut jacobian = legs::jacobian(points, jacobians, &d.model.legs, nq);
    for p in [&mut leg, &mut jacobian] {
        let names: Vec<&str> = p.outputs.iter().map(|o| o.name).collect();
        *p = p.restrict(&names);
        p.finish();
    }
    programs[find("leg")] = Some(leg);
    programs[find("leg_jacobian")] = Some(jacobian);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `restrict` keeps exactly what its outputs need and computes the same values.
    #[test]
    fn restrict_keeps_only_the_needed_nodes_and_the_values() {
        let text = crate::front::catalog::planar_chain(3).expect("a chain");
        let g = crate::generate("chain.toml", text.as_bytes()).expect("derives");
        let full = g.programs.program("dynamics").unwrap();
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
