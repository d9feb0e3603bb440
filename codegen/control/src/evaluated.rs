//! A model's functions evaluated from lagrangen's straight-line programs at run
//! time, as a [`Robot`]: the design needs no compiled module of the model, so it
//! runs inside `cargo xtask regenerate` on the model just derived (a compiled
//! module would be the one committed before, one regeneration behind), and on
//! any model a user hands it.

use crate::robot::Robot;
use lagrangen::{Arg, Generated, Program};
use nalgebra::{DMatrix, DVector};

/// Why a model cannot be evaluated as a robot.
#[derive(Clone, Debug, PartialEq)]
pub enum EvaluationError {
    /// The field vector `a` has another length than the model's inputs.
    FieldLength { expected: usize, given: usize },
    /// The parameter values have another length than the model's parameters.
    ParameterCount { expected: usize, given: usize },
    /// A parameter the caller names is not one of the model's.
    UnknownParameter(String),
}

impl std::fmt::Display for EvaluationError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EvaluationError::FieldLength { expected, given } => write!(
                f,
                "the field vector a has {given} values; the model has {expected} inputs"
            ),
            EvaluationError::ParameterCount { expected, given } => write!(
                f,
                "{given} parameter values for a model of {expected} parameters"
            ),
            EvaluationError::UnknownParameter(name) => {
                write!(f, "the model has no parameter `{name}`")
            }
        }
    }
}

impl std::error::Error for EvaluationError {}

/// A model's programs with its lumped coefficients and field vector fixed.
/// Prescribed coordinates, if the model has any, are held at zero.
#[derive(Clone, Debug)]
pub struct ModelRobot {
    forward_dynamics: Program,
    linearize: Program,
    actuation: Program,
    gravity: Program,
    names: Vec<String>,
    params: Vec<f64>,
    k: Vec<f64>,
    a: Vec<f64>,
    nq: usize,
    nu: usize,
}

impl ModelRobot {
    /// The robot at the model file's parameter values in the field `a` (for a
    /// planar robot in gravity, `a = (0, 9.81)`).
    pub fn new(g: &Generated, a: &[f64]) -> Result<ModelRobot, EvaluationError> {
        ModelRobot::with_params(g, &g.dynamics.model.parameter_values(), a)
    }

    /// The robot at given parameter values, in the model's parameter order.
    pub fn with_params(
        g: &Generated,
        params: &[f64],
        a: &[f64],
    ) -> Result<ModelRobot, EvaluationError> {
        let m = &g.dynamics.model;
        if params.len() != m.parameters.len() {
            return Err(EvaluationError::ParameterCount {
                expected: m.parameters.len(),
                given: params.len(),
            });
        }
        if a.len() != m.inputs.len() {
            return Err(EvaluationError::FieldLength {
                expected: m.inputs.len(),
                given: a.len(),
            });
        }
        let k = g
            .programs
            .coeffs
            .eval(|arg, i| match arg {
                Arg::Param => params[i],
                _ => unreachable!("coeffs reads only the parameters"),
            })
            .concat();
        let program = |name: &str| {
            g.programs
                .program(name)
                .unwrap_or_else(|| panic!("every model has `{name}`"))
                .clone()
        };
        Ok(ModelRobot {
            forward_dynamics: program("forward_dynamics"),
            linearize: program("linearize"),
            actuation: program("actuation"),
            gravity: program("gravity"),
            names: m.parameters.iter().map(|p| p.name.clone()).collect(),
            params: params.to_vec(),
            k,
            a: a.to_vec(),
            nq: m.generalized.len(),
            nu: g.dynamics.nu(),
        })
    }

    /// A parameter's value by its name in the model file.
    pub fn param(&self, name: &str) -> Result<f64, EvaluationError> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.params[i])
            .ok_or_else(|| EvaluationError::UnknownParameter(name.to_string()))
    }

    /// Runs one program with `q`, `q̇`, `u` given and `r = ṙ = 0`.
    fn run(
        &self,
        p: &Program,
        q: &DVector<f64>,
        qd: Option<&DVector<f64>>,
        u: Option<&DVector<f64>>,
    ) -> Vec<Vec<f64>> {
        p.eval(|arg, i| match arg {
            Arg::Coeff => self.k[i],
            Arg::Q => q[i],
            Arg::Qd => qd.map_or(0.0, |v| v[i]),
            Arg::U => u.map_or(0.0, |v| v[i]),
            Arg::A => self.a[i],
            Arg::R | Arg::Rd => 0.0,
            Arg::Param | Arg::Qdd | Arg::Solved => {
                unreachable!("no emitted function of this set reads {arg:?}")
            }
        })
    }

    /// An output of a program run, as the row-major matrix the program defines.
    fn matrix(p: &Program, values: &[Vec<f64>], name: &str) -> DMatrix<f64> {
        let (i, o) = p
            .outputs
            .iter()
            .enumerate()
            .find(|(_, o)| o.name == name)
            .unwrap_or_else(|| panic!("the program has an output `{name}`"));
        DMatrix::from_row_slice(o.shape.0, o.shape.1, &values[i])
    }
}

impl Robot for ModelRobot {
    fn nq(&self) -> usize {
        self.nq
    }

    fn nu(&self) -> usize {
        self.nu
    }

    fn forward_dynamics(
        &self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        u: &DVector<f64>,
    ) -> DVector<f64> {
        let p = &self.forward_dynamics;
        let out = self.run(p, q, Some(qd), Some(u));
        DVector::from_column_slice(Self::matrix(p, &out, "qdd").as_slice())
    }

    fn linearize(
        &self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        u: &DVector<f64>,
    ) -> (DMatrix<f64>, DMatrix<f64>) {
        let p = &self.linearize;
        let out = self.run(p, q, Some(qd), Some(u));
        (Self::matrix(p, &out, "A"), Self::matrix(p, &out, "Bx"))
    }

    fn actuation(&self, q: &DVector<f64>) -> DMatrix<f64> {
        let p = &self.actuation;
        Self::matrix(p, &self.run(p, q, None, None), "B")
    }

    fn field_force(&self, q: &DVector<f64>) -> DVector<f64> {
        let p = &self.gravity;
        let g = Self::matrix(p, &self.run(p, q, None, None), "G");
        g * DVector::from_column_slice(&self.a)
    }
}
