//! The programs of `points`, `point_jacobians`, `point_bias` and `energy`, from
//! the normal forms in [`crate::mechanics::kinematics`].

use super::arena::{Arg, Id, Node, Output, Program, Signed};
use super::builder::{Builder, Built};
use super::factor::Entries;
use super::terms::State;
use crate::algebra::normal::OpError;
use crate::algebra::rational::Rational;

impl<'a> Builder<'a> {
    /// Every point's position, `NP × 2`.
    pub(crate) fn points(&mut self) -> Result<Built, OpError> {
        let k = self.tables.kinematics;
        let entries: Entries<'a> = k
            .positions
            .iter()
            .flatten()
            .map(|p| vec![(p, State::One)])
            .collect();
        let pos = Self::plain("pos", (k.positions.len(), 2), entries);
        self.function(vec![pos]).map(Built::from)
    }

    /// `J = ∂p/∂(q, r)`, `2 NP × (NQ + NR)`.
    pub(crate) fn point_jacobians(&mut self) -> Result<Built, OpError> {
        let k = self.tables.kinematics;
        let cols = k.jacobians.first().map_or(0, Vec::len);
        let entries = Self::matrix(&k.jacobians);
        let j = Self::plain("J", (k.jacobians.len(), cols), entries);
        self.function(vec![j]).map(Built::from)
    }

    /// `J̇ (q̇, ṙ)`, `NP × 2`.
    pub(crate) fn point_bias(&mut self) -> Result<Built, OpError> {
        let k = self.tables.kinematics;
        let entries: Entries<'a> = k
            .bias
            .iter()
            .map(|parts| {
                parts
                    .iter()
                    .map(|(p, square)| (p, square.map_or(State::One, State::W2)))
                    .collect()
            })
            .collect();
        let b = Self::plain("b", (k.positions.len(), 2), entries);
        self.function(vec![b]).map(Built::from)
    }

    /// `T` and `V`: the bodies' velocities as entries of one program, then
    /// `T = ½ Σ (m (ṗx² + ṗy²) + I θ̇²)` on them, with `m` and `I` as lumped coefficients.
    pub(crate) fn energy(&mut self) -> Result<Built, OpError> {
        let k = self.tables.kinematics;
        let rates: Entries<'a> = k
            .rates
            .iter()
            .flat_map(|r| [&r.velocity[0], &r.velocity[1], &r.angular])
            .map(|p| vec![(p, State::One)])
            .collect();
        let v: Entries<'a> = vec![k.potential.iter().map(|(c, p)| (p, State::A(*c))).collect()];
        let n = rates.len();
        let mut prog = self.function_of_operands(vec![
            Self::plain("rates", (n, 1), rates),
            Self::plain("V", (1, 1), v),
        ])?;
        let values = prog.outputs[0].values.clone();
        let mut parts = Vec::new();
        for (r, v) in k.rates.iter().zip(values.chunks(3)) {
            for (factor, speeds) in [(&r.mass, &v[..2]), (&r.inertia, &v[2..])] {
                if factor.is_zero() || speeds.iter().all(|&x| is_zero(&prog, x)) {
                    continue;
                }
                // A square needs no sign: square the operand of a negation.
                let nonzero: Vec<Id> = speeds
                    .iter()
                    .copied()
                    .filter(|&x| !is_zero(&prog, x))
                    .map(|x| match prog.nodes()[x.0 as usize] {
                        Node::Neg(y) => y,
                        _ => x,
                    })
                    .collect();
                let squares: Vec<Signed> = nonzero
                    .into_iter()
                    .map(|x| Signed {
                        id: prog.add_node(Node::Mul(x, x)),
                        negative: false,
                    })
                    .collect();
                let sum = prog.sum(squares);
                let coefficient = match factor.as_constant() {
                    Some(c) => prog.constant(c),
                    None => {
                        let index = self.coefficients.lump(factor);
                        prog.input(Arg::Coeff, index)
                    }
                };
                parts.push(prog.mul(
                    Signed {
                        id: coefficient,
                        negative: false,
                    },
                    sum,
                ));
            }
        }
        let t = if parts.is_empty() {
            prog.constant(Rational::ZERO)
        } else {
            let sum = prog.sum(parts);
            let half = prog.constant(Rational::new(1, 2).expect("one half"));
            let t = prog.mul(
                Signed {
                    id: half,
                    negative: false,
                },
                sum,
            );
            prog.materialize(t)
        };
        let v = prog.outputs[1].clone();
        prog.outputs = vec![
            Output {
                name: "T",
                shape: (1, 1),
                values: vec![t],
            },
            Output {
                name: "V",
                shape: (1, 1),
                values: v.values,
            },
        ];
        Ok(prog.into())
    }
}

/// Whether a node is the constant 0.
fn is_zero(prog: &Program, x: Id) -> bool {
    prog.constant_at(x).is_some_and(|c| c.is_zero())
}
