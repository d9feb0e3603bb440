//! `forward_dynamics` of a planar chain as an unrolled articulated-body pass
//! (Featherstone's algorithm in the plane): O(N) operations and one division per
//! link, where the factorisation of `M` costs O(N³).
//!
//! Vectors are planar spatial vectors in the base frame's orientation, taken at
//! each link's joint: a motion `(α, A)` (angular and the joint point's classical
//! linear acceleration), a force `(n, f)` (moment about the joint and force). Moving
//! the point by `r` maps a motion as `A' = A + α × r` and a force as `n' = n − r × f`;
//! a symmetric inertia moves as `I' = Xᵀ I X`. A link with mass `m`, inertia `I`
//! about its centre of mass at `c = d e` from its joint has the inertia
//! `[[I + m d², −m c_y, m c_x], [−m c_y, m, 0], [m c_x, 0, m]]` and the bias force
//! `(0, −m ω² c)`; moving along a link adds `−ω² r` to the acceleration. The joint
//! is `S = (1, 0, 0)` at its point, so `U = I^A S` is the first column, `D` its
//! first entry, and the articulated inertia passed inward has a zero first row.
//! The field is the base's acceleration, and the base turns with its angle.

use super::arena::{Id, Node, Output, Program};
use super::pass_values::{ChainPass, Val, add, mul, neg, node, sub, val};
use crate::algebra::rational::Rational;
use crate::algebra::symbols::{Role, SymbolKind};
use crate::front::model::{ChainLink, Model};

/// `x × y = x_x y_y − x_y y_x`.
fn cross(p: &mut Program, x: [Val; 2], y: [Val; 2]) -> Val {
    let (a, b) = (mul(p, x[0], y[1]), mul(p, x[1], y[0]));
    sub(p, a, b)
}

/// `ω × r = ω (−r_y, r_x)`.
fn spin(p: &mut Program, w: Val, r: [Val; 2]) -> [Val; 2] {
    [neg(mul(p, w, r[1])), mul(p, w, r[0])]
}

/// A symmetric 3×3 inertia `[[a, b, c], [b, d, e], [c, e, g]]`.
#[derive(Clone, Copy)]
struct Inertia {
    a: Val,
    b: Val,
    c: Val,
    d: Val,
    e: Val,
    g: Val,
}

/// Whether the model is a chain whose articulated-body pass this module
/// builds: the Newton–Euler conditions, every generalized coordinate a chain
/// joint, and a base angle of prescribed coordinates only.
pub(crate) fn applies(m: &Model) -> bool {
    let Some(chain) = &m.chain else {
        return false;
    };
    super::rnea::applies(m)
        && m.generalized.len() == chain.links.len()
        && chain.links.iter().all(|l| m.generalized.contains(&l.joint))
        && chain.base_angle.0.iter().all(|&(x, _)| {
            matches!(
                m.symbols.get(x).kind,
                SymbolKind::Coordinate(Role::Prescribed)
            )
        })
}

impl ChainPass<'_> {
    /// The unrolled articulated-body `forward_dynamics`, continuing `prog`,
    /// whose first output is the applied generalized forces `B u`; `None` unless
    /// the pass [`applies`] and every link has an inertia about its joint.
    pub(crate) fn articulated_forward_dynamics(&mut self, mut prog: Program) -> Option<Program> {
        let m = self.model;
        if !applies(m) {
            return None;
        }
        let chain = m.chain.as_ref().expect("checked");
        let n = chain.links.len();
        let nq = m.generalized.len();
        let applied: Vec<Val> = prog.outputs[0]
            .values
            .iter()
            .map(|&id| match prog.constant_at(id) {
                Some(c) if c.is_zero() => Val::Zero,
                _ => val(id),
            })
            .collect();
        let index = |x| m.generalized.iter().position(|&g| g == x).expect("a joint");

        // The base: its angle's rates (prescribed), the field as its acceleration.
        let base = self.chain_base(&mut prog, chain);
        let (mut angle_terms, mut omega, alpha) = (base.angle_terms, base.omega, base.alpha);
        let base_acc = base.field;

        // Outward: angles, rates, the link vectors r = l e, the bias terms.
        struct Link {
            r: [Val; 2],
            kappa: [Val; 2],
            rigid: Inertia,
            bias: [Val; 2],
            applied: Val,
            joint: usize,
        }
        let mut links: Vec<Link> = Vec::with_capacity(n);
        for link in &chain.links {
            let j = index(link.joint);
            let (s, c) = self.next_link_angle(&mut prog, &mut angle_terms, link.joint);
            let w = self.velocity_of(&mut prog, link.joint);
            omega = add(&mut prog, omega, w);
            let w2 = mul(&mut prog, omega, omega);
            let length = self.parameter_value(&mut prog, &link.length);
            // e = (−sin φ, cos φ).
            let r = [neg(mul(&mut prog, length, s)), mul(&mut prog, length, c)];
            let kappa = [neg(mul(&mut prog, w2, r[0])), neg(mul(&mut prog, w2, r[1]))];
            let (rigid, md) = self.rigid_inertia(&mut prog, link, s, c);
            // −m ω² c = (m d ω²) (sin φ, −cos φ).
            let mdw2 = mul(&mut prog, md, w2);
            let bias = [mul(&mut prog, mdw2, s), neg(mul(&mut prog, mdw2, c))];
            links.push(Link {
                r,
                kappa,
                rigid,
                bias,
                applied: applied[j],
                joint: j,
            });
        }

        // Inward: articulated inertias and bias forces, U, D, u.
        struct Solve {
            u1: Val,
            u2: Val,
            inv: Val,
            torque: Val,
        }
        let mut solves: Vec<Option<Solve>> = (0..n).map(|_| None).collect();
        // What the child passes to its parent, at the child's joint: the lower
        // 2×2 block of I^a (its first row is zero) and the bias force p^a.
        let mut passed: Option<([Val; 3], [Val; 3])> = None;
        for k in (0..n).rev() {
            let l = &links[k];
            let mut inertia = l.rigid;
            let mut force = [Val::Zero, l.bias[0], l.bias[1]];
            if let Some((block, p)) = passed {
                inertia = with_child(&mut prog, inertia, block, l.r);
                // n' = n − r × f with r = −r_k: n + r_k × f.
                let moment = cross(&mut prog, l.r, [p[1], p[2]]);
                let n0 = add(&mut prog, p[0], moment);
                force = [
                    add(&mut prog, force[0], n0),
                    add(&mut prog, force[1], p[1]),
                    add(&mut prog, force[2], p[2]),
                ];
            }
            // U = (a, b, c), D = a, u = τ − p_0.
            let (inv, [w1, w2]) = pivot(&mut prog, &inertia)?;
            let torque = sub(&mut prog, l.applied, force[0]);
            if k > 0 {
                let block = passed_block(&mut prog, &inertia, [w1, w2]);
                // p^a = p^A + I^a κ + U u / D, whose first entry is τ; κ is the
                // term of link k's acceleration from moving along link k − 1.
                let kappa = links[k - 1].kappa;
                let (x1, y1) = (
                    mul(&mut prog, block[0], kappa[0]),
                    mul(&mut prog, block[1], kappa[1]),
                );
                let (x2, y2) = (
                    mul(&mut prog, block[1], kappa[0]),
                    mul(&mut prog, block[2], kappa[1]),
                );
                let (uw1, uw2) = (mul(&mut prog, torque, w1), mul(&mut prog, torque, w2));
                let f1 = add(&mut prog, force[1], x1);
                let f1 = add(&mut prog, f1, y1);
                let f1 = add(&mut prog, f1, uw1);
                let f2 = add(&mut prog, force[2], x2);
                let f2 = add(&mut prog, f2, y2);
                let f2 = add(&mut prog, f2, uw2);
                passed = Some((block, [l.applied, f1, f2]));
            }
            solves[k] = Some(Solve {
                u1: inertia.b,
                u2: inertia.c,
                inv,
                torque,
            });
        }

        // Outward: accelerations and q̈.
        let mut qdd = vec![Val::Zero; nq];
        let mut acc = (alpha, base_acc);
        for k in 0..n {
            let l = &links[k];
            if k > 0 {
                // Along link k−1: A' = A + α × r + κ.
                let prev = &links[k - 1];
                let t = spin(&mut prog, acc.0, prev.r);
                let x = add(&mut prog, acc.1[0], t[0]);
                let y = add(&mut prog, acc.1[1], t[1]);
                acc.1 = [
                    add(&mut prog, x, prev.kappa[0]),
                    add(&mut prog, y, prev.kappa[1]),
                ];
            }
            let s = solves[k].as_ref().expect("solved");
            // q̈ = (u − U1 A_x − U2 A_y) / D − α'.
            let (ux, uy) = (
                mul(&mut prog, s.u1, acc.1[0]),
                mul(&mut prog, s.u2, acc.1[1]),
            );
            let rest = sub(&mut prog, s.torque, ux);
            let rest = sub(&mut prog, rest, uy);
            let scaled = mul(&mut prog, rest, s.inv);
            let q = sub(&mut prog, scaled, acc.0);
            qdd[l.joint] = q;
            acc.0 = add(&mut prog, acc.0, q);
        }
        let values: Vec<Id> = qdd.into_iter().map(|v| node(&mut prog, v)).collect();
        prog.outputs = vec![Output {
            name: "qdd",
            shape: (values.len(), 1),
            values,
        }];
        Some(prog)
    }
}

impl ChainPass<'_> {
    /// A link's rigid inertia at its joint (see the module's documentation), and
    /// `m d` for its bias force.
    fn rigid_inertia(
        &mut self,
        prog: &mut Program,
        link: &ChainLink,
        s: Val,
        c: Val,
    ) -> (Inertia, Val) {
        let md = link.mass.mul(&link.com).expect("a parameter product");
        let rot = link
            .inertia
            .add(
                &link
                    .mass
                    .mul(&link.com.mul(&link.com).expect("square"))
                    .expect("product"),
            )
            .expect("a parameter sum");
        let (md, rot, mass) = (
            self.parameter_value(prog, &md),
            self.parameter_value(prog, &rot),
            self.parameter_value(prog, &link.mass),
        );
        // c = d e: −m c_y = −(m d) cos φ, m c_x = −(m d) sin φ.
        let (mdc, mds) = (mul(prog, md, c), mul(prog, md, s));
        let rigid = Inertia {
            a: rot,
            b: neg(mdc),
            c: neg(mds),
            d: mass,
            e: Val::Zero,
            g: mass,
        };
        (rigid, md)
    }
}

/// A link's inertia plus its child's articulated one, whose lower block
/// `[d, e, g]` (the first row is zero) is moved from the child's joint to this
/// link's, `r = −r_k`: `β0 = d r_y − e r_x`, `γ0 = e r_y − g r_x`, `a' = r_y β0 − r_x γ0`.
fn with_child(prog: &mut Program, inertia: Inertia, [d, e, g]: [Val; 3], r_k: [Val; 2]) -> Inertia {
    let r = [neg(r_k[0]), neg(r_k[1])];
    let (dry, erx) = (mul(prog, d, r[1]), mul(prog, e, r[0]));
    let beta = sub(prog, dry, erx);
    let (ery, grx) = (mul(prog, e, r[1]), mul(prog, g, r[0]));
    let gamma = sub(prog, ery, grx);
    let (x, y) = (mul(prog, r[1], beta), mul(prog, r[0], gamma));
    let a2 = sub(prog, x, y);
    Inertia {
        a: add(prog, inertia.a, a2),
        b: add(prog, inertia.b, beta),
        c: add(prog, inertia.c, gamma),
        d: add(prog, inertia.d, d),
        e: add(prog, inertia.e, e),
        g: add(prog, inertia.g, g),
    }
}

/// `1 / D` and `U / D` of a link's articulated inertia (`D = a`, `U = (b, c)`);
/// `None` for a link with no inertia about its joint (no pivot).
fn pivot(prog: &mut Program, inertia: &Inertia) -> Option<(Val, [Val; 2])> {
    let one = prog.constant(Rational::ONE);
    let Val::Of(dk) = inertia.a else {
        return None;
    };
    let dk = prog.materialize(dk);
    let inv = val(prog.add_node(Node::Div(one, dk)));
    Some((inv, [mul(prog, inertia.b, inv), mul(prog, inertia.c, inv)]))
}

/// The lower block of `I^a = I^A − U Uᵀ / D`, which a link passes to its parent
/// (its first row is zero), from `w = U / D`.
fn passed_block(prog: &mut Program, inertia: &Inertia, w: [Val; 2]) -> [Val; 3] {
    let (b1, c1, c2) = (
        mul(prog, inertia.b, w[0]),
        mul(prog, inertia.b, w[1]),
        mul(prog, inertia.c, w[1]),
    );
    [
        sub(prog, inertia.d, b1),
        sub(prog, inertia.e, c1),
        sub(prog, inertia.g, c2),
    ]
}

/// The half of the articulated-body pass that depends on the configuration
/// alone: each link's vector `r`, `U = (u1, u2)` below its first entry, `U / D`
/// and `1 / D`. With it, `M x = τ` is solved for any `τ` in O(N) (the bias-force
/// pass inward with no velocity and no field, the accelerations outward), which
/// is what the linearisation needs for each of its right-hand sides.
pub(crate) struct ArticulatedSolve {
    links: Vec<SolveLink>,
    nq: usize,
}

struct SolveLink {
    r: [Val; 2],
    u: [Val; 2],
    w: [Val; 2],
    inv: Val,
    joint: usize,
}

impl ChainPass<'_> {
    /// The articulated inertias of the chain in `prog` (sharing its sines,
    /// cosines and coefficients); `None` unless the pass [`applies`] and every
    /// link has an inertia about its joint.
    pub(crate) fn articulated_solve(&mut self, prog: &mut Program) -> Option<ArticulatedSolve> {
        let m = self.model;
        if !applies(m) {
            return None;
        }
        let chain = m.chain.as_ref().expect("checked");
        let index = |x| m.generalized.iter().position(|&g| g == x).expect("a joint");
        // The links' sines and cosines by rotating the previous link's by the
        // joint's: the program this goes into has the joints' own already (the
        // closed forms' addition formulas start from them), so this costs six
        // operations a link instead of a sine and a cosine.
        let base_terms = self.chain_base(prog, chain).angle_terms;
        let mut previous: Option<(Val, Val)> = (!base_terms.is_empty()).then(|| {
            let phi = prog.lincomb(base_terms);
            let phi = prog.materialize(phi);
            (
                val(prog.add_node(Node::Sin(phi))),
                val(prog.add_node(Node::Cos(phi))),
            )
        });
        let mut outward = Vec::with_capacity(chain.links.len());
        for link in &chain.links {
            let q = self.coordinate_of(prog, link.joint);
            let (sq, cq) = (
                val(prog.add_node(Node::Sin(q))),
                val(prog.add_node(Node::Cos(q))),
            );
            let (s, c) = match previous {
                None => (sq, cq),
                Some((sp, cp)) => {
                    let (a, b) = (mul(prog, sp, cq), mul(prog, cp, sq));
                    let (x, y) = (mul(prog, cp, cq), mul(prog, sp, sq));
                    (add(prog, a, b), sub(prog, x, y))
                }
            };
            previous = Some((s, c));
            let length = self.parameter_value(prog, &link.length);
            let r = [neg(mul(prog, length, s)), mul(prog, length, c)];
            let (rigid, _) = self.rigid_inertia(prog, link, s, c);
            outward.push((r, rigid, index(link.joint)));
        }
        let n = outward.len();
        let mut links: Vec<Option<SolveLink>> = (0..n).map(|_| None).collect();
        let mut passed: Option<[Val; 3]> = None;
        for k in (0..n).rev() {
            let (r_k, rigid, joint) = outward[k];
            let mut inertia = rigid;
            if let Some(block) = passed {
                inertia = with_child(prog, inertia, block, r_k);
            }
            let (inv, w) = pivot(prog, &inertia)?;
            if k > 0 {
                passed = Some(passed_block(prog, &inertia, w));
            }
            links[k] = Some(SolveLink {
                r: r_k,
                u: [inertia.b, inertia.c],
                w,
                inv,
                joint,
            });
        }
        Some(ArticulatedSolve {
            links: links.into_iter().map(|l| l.expect("every link")).collect(),
            nq: m.generalized.len(),
        })
    }
}

impl ArticulatedSolve {
    /// `x = M⁻¹ τ`, both in the model's generalized coordinates.
    pub(crate) fn solve(&self, prog: &mut Program, tau: &[Val]) -> Vec<Val> {
        let n = self.links.len();
        let mut torques = vec![Val::Zero; n];
        // The bias force the child passes to its parent: (τ_child, f).
        let mut passed: Option<[Val; 3]> = None;
        for k in (0..n).rev() {
            let l = &self.links[k];
            let applied = tau[l.joint];
            let mut force = [Val::Zero; 3];
            if let Some(p) = passed {
                let moment = cross(prog, l.r, [p[1], p[2]]);
                force = [add(prog, p[0], moment), p[1], p[2]];
            }
            let torque = sub(prog, applied, force[0]);
            if k > 0 {
                let (uw1, uw2) = (mul(prog, torque, l.w[0]), mul(prog, torque, l.w[1]));
                passed = Some([applied, add(prog, force[1], uw1), add(prog, force[2], uw2)]);
            }
            torques[k] = torque;
        }
        let mut x = vec![Val::Zero; self.nq];
        let mut acc = (Val::Zero, [Val::Zero; 2]);
        for (k, (l, &torque)) in self.links.iter().zip(&torques).enumerate() {
            if k > 0 {
                let t = spin(prog, acc.0, self.links[k - 1].r);
                acc.1 = [add(prog, acc.1[0], t[0]), add(prog, acc.1[1], t[1])];
            }
            let (ux, uy) = (mul(prog, l.u[0], acc.1[0]), mul(prog, l.u[1], acc.1[1]));
            let rest = sub(prog, torque, ux);
            let rest = sub(prog, rest, uy);
            let scaled = mul(prog, rest, l.inv);
            let q = sub(prog, scaled, acc.0);
            x[l.joint] = q;
            acc.0 = add(prog, acc.0, q);
        }
        x
    }
}
