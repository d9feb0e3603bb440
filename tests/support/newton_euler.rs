//! Numeric Newton–Euler oracle for the integration tests: the inverse
//! dynamics of a planar serial chain of revolute links on a translating,
//! prescribed-angle base, computed directly from forces and torques on free
//! bodies in f64 and with no symbolic algebra, so the symbolic engine's
//! `tau = M(q) q̈ + C(q, q̇, ṙ) + G(q) a` can be checked against an
//! independent method. Include it with
//! `#[path = "support/newton_euler.rs"] mod newton_euler;`.
//!
//! Conventions: angles are measured from the upward vertical (+y),
//! counter-clockwise positive; link k has absolute angle
//! φk = th0 + th1 + … + thk and unit vector e_k = (−sin φk, cos φk); joint 1
//! is at the base point p0, joint k+1 at joint k + l_k e_k, and link k's
//! centre of mass at joint k + d_k e_k. The base point accelerates with
//! (ax, ay) in an inertial frame where gravity is g along −y. `tau[j]` is the
//! torque joint j applies on link j (counter-clockwise positive), i.e. the
//! generalized force conjugate to th_j.

// Each test binary that includes this module uses a different part of it.
#![allow(dead_code)]

use nalgebra::Vector2;

/// One rigid link of the chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link {
    /// Mass m_k.
    pub mass: f64,
    /// Moment of inertia I_k about the link's centre of mass.
    pub inertia: f64,
    /// Distance l_k from this link's joint to the next joint.
    pub length: f64,
    /// Distance d_k from this link's joint to its centre of mass.
    pub com: f64,
}

/// The prescribed motion of the base and the gravity field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseMotion {
    /// Base angle th0 (added to every link's absolute angle).
    pub th0: f64,
    /// Its rate.
    pub th0_dot: f64,
    /// Its acceleration.
    pub th0_ddot: f64,
    /// Inertial acceleration of the base point p0 along x.
    pub ax: f64,
    /// Inertial acceleration of the base point p0 along y.
    pub ay: f64,
    /// Magnitude of gravity, which points along −y.
    pub g: f64,
}

/// z component of the planar cross product a × b.
fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Joint torques `tau` (length N) that produce joint accelerations `qdd` at
/// positions `q` and velocities `qd`, for the chain `links` (all length N) on
/// the base `base`.
///
/// Forward pass: absolute angles, rates and accelerations of each link, and
/// the inertial accelerations of its joint and centre of mass. Backward pass:
/// for link k, with f_k the force and n_k the torque that link k−1 (or the
/// base) exerts on link k at joint k,
/// `m_k a_ck = f_k − f_{k+1} − m_k g ŷ` and
/// `I_k α_k = n_k − n_{k+1} + (p_k − c_k) × f_k − (p_{k+1} − c_k) × f_{k+1}`,
/// with f_{N+1} = 0, n_{N+1} = 0; the joint torque is tau_k = n_k.
pub fn inverse_dynamics(
    links: &[Link],
    base: &BaseMotion,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Vec<f64> {
    let n = links.len();
    assert_eq!(q.len(), n, "q has the wrong length");
    assert_eq!(qd.len(), n, "qd has the wrong length");
    assert_eq!(qdd.len(), n, "qdd has the wrong length");

    // Per link: joint position p_k, centre of mass c_k (both relative to p0;
    // only differences enter the moments), centre-of-mass acceleration a_ck
    // and angular acceleration α_k.
    let mut joint = Vec::with_capacity(n + 1);
    let mut centre = Vec::with_capacity(n);
    let mut centre_acc = Vec::with_capacity(n);
    let mut alpha = Vec::with_capacity(n);

    let mut phi = base.th0;
    let mut omega = base.th0_dot;
    let mut alp = base.th0_ddot;
    let mut p = Vector2::zeros();
    let mut p_acc = Vector2::new(base.ax, base.ay);
    joint.push(p);
    for (k, link) in links.iter().enumerate() {
        phi += q[k];
        omega += qd[k];
        alp += qdd[k];
        let (s, c) = phi.sin_cos();
        let e = Vector2::new(-s, c);
        // de/dt = ω ẑ × e, with ẑ × e = (−cos φ, −sin φ).
        let normal = Vector2::new(-c, -s);
        // d²e/dt² = α ẑ × e − ω² e.
        let e_ddot = normal * alp - e * (omega * omega);

        centre.push(p + e * link.com);
        centre_acc.push(p_acc + e_ddot * link.com);
        alpha.push(alp);

        p += e * link.length;
        p_acc += e_ddot * link.length;
        joint.push(p);
    }

    let gravity = Vector2::new(0.0, -base.g);
    let mut tau = vec![0.0; n];
    let mut f_next = Vector2::zeros();
    let mut n_next = 0.0;
    for k in (0..n).rev() {
        let link = &links[k];
        let f = (centre_acc[k] - gravity) * link.mass + f_next;
        let torque = link.inertia * alpha[k] + n_next - cross(joint[k] - centre[k], f)
            + cross(joint[k + 1] - centre[k], f_next);
        tau[k] = torque;
        f_next = f;
        n_next = torque;
    }
    tau
}

/// SplitMix64 pseudo-random generator (Steele, Lea & Flood 2014), for
/// deterministic, seeded test states without the `rand` crate.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator whose sequence is fixed by `seed`.
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A number in [lo, hi): the top 53 bits scaled to [0, 1), then mapped.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        lo + (hi - lo) * unit
    }
}
