//! `inverse_dynamics` of a planar chain as an unrolled recursive Newton–Euler
//! pass, in the same arena as the closed form: O(N) operations where the closed
//! form has O(N²), so it wins for long chains.
//!
//! With `φ_k` link k's absolute angle, `e_k = (−sin φ_k, cos φ_k)` its axis and
//! `n_k = ∂e_k/∂φ_k`, the outward pass carries the joints' accelerations plus the
//! field, `Â_{k+1} = Â_k + l_k t_k` with `t_k = φ̈_k n_k − φ̇_k² e_k` and
//! `Â_1 = (a1, a2)` (the field is a uniform acceleration of the base frame); link
//! k's centre of mass has `Ĉ_k = Â_k + d_k t_k`. The inward pass sums the forces
//! `F_k = m_k Ĉ_k + F_{k+1}` and the moments about each joint,
//! `τ_k = I_k φ̈_k + d_k e_k × m_k Ĉ_k + l_k e_k × F_{k+1} + τ_{k+1}`, which is the
//! generalized force of joint k's coordinate; a coordinate in the base angle takes
//! its coefficient times `τ_1`. Zero and constant parameters fold away.

use super::arena::{Id, Output, Program, Signed};
use super::pass_values::{ChainPass, Val, add, mul, neg, node, sub};
use super::terms::is_parameter;
use crate::algebra::normal::Poly;
use crate::algebra::rational::Rational;
use crate::front::model::{Chain, Model};

/// `e × v = −sin φ · v_y − cos φ · v_x` (the planar cross product with the axis).
fn cross_axis(p: &mut Program, s: Val, c: Val, v: [Val; 2]) -> Val {
    let a = mul(p, s, v[1]);
    let b = mul(p, c, v[0]);
    neg(add(p, a, b))
}

/// Whether the model is one chain whose Newton–Euler pass this module can
/// build: constant base position, lengths and distances free of coordinates.
pub(crate) fn applies(m: &Model) -> bool {
    let Some(chain) = &m.chain else {
        return false;
    };
    let constant = |p: &Poly| p.symbols().iter().all(|&s| is_parameter(m, s));
    chain.base_position.iter().all(constant)
        && chain.links.iter().all(|l| {
            constant(&l.length) && constant(&l.com) && constant(&l.mass) && constant(&l.inertia)
        })
}

impl ChainPass<'_> {
    /// The unrolled recursive Newton–Euler `inverse_dynamics`; `None` unless
    /// the pass [`applies`].
    pub(crate) fn newton_euler_inverse_dynamics(&mut self) -> Option<Program> {
        let m = self.model;
        if !applies(m) {
            return None;
        }
        let chain: &Chain = m.chain.as_ref().expect("checked");
        let mut prog = Program::with_capacity(64 * chain.links.len() + 64);
        let base = self.chain_base(&mut prog, chain);
        let (mut angle_terms, mut omega, mut alpha) = (base.angle_terms, base.omega, base.alpha);
        // Â_1: the field.
        let mut joint_acc = base.field;
        struct Link {
            sin: Val,
            cos: Val,
            alpha: Val,
            com_force: [Val; 2],
            length: Val,
            com: Val,
            inertia: Val,
        }
        let mut links: Vec<Link> = Vec::new();
        for link in &chain.links {
            // φ_k = φ_{k−1} + joint_k, its rates likewise.
            let (sin, cos) = self.next_link_angle(&mut prog, &mut angle_terms, link.joint);
            let (w, a) = (
                self.velocity_of(&mut prog, link.joint),
                self.acceleration_of(&mut prog, link.joint),
            );
            omega = add(&mut prog, omega, w);
            alpha = add(&mut prog, alpha, a);
            let (length, com, mass, inertia) = (
                self.parameter_value(&mut prog, &link.length),
                self.parameter_value(&mut prog, &link.com),
                self.parameter_value(&mut prog, &link.mass),
                self.parameter_value(&mut prog, &link.inertia),
            );
            // t = φ̈ n − φ̇² e = (ω² sin φ − α cos φ, −(α sin φ + ω² cos φ)).
            let w2 = mul(&mut prog, omega, omega);
            let (w2s, ac) = (mul(&mut prog, w2, sin), mul(&mut prog, alpha, cos));
            let (as_, w2c) = (mul(&mut prog, alpha, sin), mul(&mut prog, w2, cos));
            let t = [sub(&mut prog, w2s, ac), neg(add(&mut prog, as_, w2c))];
            let at = |prog: &mut Program, d: Val, base: [Val; 2]| -> [Val; 2] {
                let (x, y) = (mul(prog, d, t[0]), mul(prog, d, t[1]));
                [add(prog, base[0], x), add(prog, base[1], y)]
            };
            let c = at(&mut prog, com, joint_acc);
            let com_force = [mul(&mut prog, mass, c[0]), mul(&mut prog, mass, c[1])];
            joint_acc = at(&mut prog, length, joint_acc);
            links.push(Link {
                sin,
                cos,
                alpha,
                com_force,
                length,
                com,
                inertia,
            });
        }
        // Inward: forces and moments.
        let mut force = [Val::Zero, Val::Zero];
        let mut moment = Val::Zero;
        let mut moments = vec![Val::Zero; links.len()];
        for (k, l) in links.iter().enumerate().rev() {
            let own = cross_axis(&mut prog, l.sin, l.cos, l.com_force);
            let own = mul(&mut prog, l.com, own);
            let distal = cross_axis(&mut prog, l.sin, l.cos, force);
            let distal = mul(&mut prog, l.length, distal);
            let spin = mul(&mut prog, l.inertia, l.alpha);
            let sum = add(&mut prog, own, distal);
            let sum = add(&mut prog, sum, spin);
            moment = add(&mut prog, sum, moment);
            moments[k] = moment;
            force = [
                add(&mut prog, l.com_force[0], force[0]),
                add(&mut prog, l.com_force[1], force[1]),
            ];
        }
        let values: Vec<Id> = m
            .generalized
            .iter()
            .map(|&q| {
                let mut v = Val::Zero;
                for (k, link) in chain.links.iter().enumerate() {
                    if link.joint == q {
                        v = add(&mut prog, v, moments[k]);
                    }
                }
                let c = chain.base_angle.coefficient(q);
                if c != 0 {
                    let k = Val::Of(Signed {
                        id: prog.constant(Rational::int(c.unsigned_abs().into())),
                        negative: c < 0,
                    });
                    let part = mul(&mut prog, k, moments[0]);
                    v = add(&mut prog, v, part);
                }
                node(&mut prog, v)
            })
            .collect();
        prog.outputs = vec![Output {
            name: "tau",
            shape: (values.len(), 1),
            values,
        }];
        Some(prog)
    }
}
