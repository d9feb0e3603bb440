//! An independent numeric oracle for models with closed kinematic loops
//! (`[coordinates] dependent`, `[[loop]]`, `[[leg]]`), built on the open-tree
//! oracle of `oracle.rs` and sharing nothing with lagrangen.
//!
//! The model's open tree (every coordinate free: `q_all = (q, q_dep)`) is the
//! [`Oracle`] of the same file with `generalized = independent ++ dependent`, and
//! each loop's two points appended to its points. The loops are then solved
//! numerically, never in closed form, so that this oracle cannot share the
//! library's circle intersection:
//!
//! - the closure `q_dep(q, r)` by Newton's method on `a(q_all) − b(q_all) = 0`,
//!   continued from the `[picture]` pose (where `near` picks the assembly mode:
//!   Newton starts from `near` there) along the straight line to `(q, r)`;
//! - `S = ∂q_all/∂(q, r)` by the implicit function theorem, `J_dep S_dep = −J_ind`,
//!   with `J` the loop points' Jacobians;
//! - `q̈_all = S (q̈, r̈) + s_bias`, from `J q̈_all + J̇ q̇_all = 0`, with `J̇ q̇_all`
//!   the loop points' acceleration bias;
//! - the reduced dynamics by Kane's method along the independent speeds:
//!   `tau = S_qᵀ tau_tree(q_all, q̇_all, q̈_all)`, and every kinematic function
//!   of the tree composed with `S`.
//!
//! Include it with `#[path = "support/closure_oracle.rs"] mod closure_oracle;`;
//! it brings its own copy of the tree oracle as `closure_oracle::oracle`.

// Each test binary that includes this module uses a different part of it.
#![allow(dead_code)]

#[path = "oracle.rs"]
pub mod oracle;

use nalgebra::{DMatrix, DVector};
pub use oracle::{Oracle, State};
use std::f64::consts::PI;
use std::fmt::Write as _;

/// Straight-line steps from the picture pose to the target.
const CONTINUATION_STEPS: usize = 32;
/// Newton stops when every loop equation is below this (metres).
const NEWTON_TOLERANCE: f64 = 1e-13;
const NEWTON_ITERATIONS: usize = 50;

/// `x` wrapped into `(−π, π]`.
pub fn wrap(x: f64) -> f64 {
    let y = x.rem_euclid(2.0 * PI);
    if y > PI { y - 2.0 * PI } else { y }
}

/// A `[[leg]]`: the rows of its two points (`com` is row 0).
#[derive(Clone, Debug)]
pub struct LegDef {
    pub name: String,
    pub from: usize,
    pub to: usize,
}

/// The closure solved at one configuration `(q, r)`.
#[derive(Clone, Debug)]
pub struct Closed {
    pub params: Vec<f64>,
    pub q: Vec<f64>,
    pub r: Vec<f64>,
    /// The dependent coordinates, in `[coordinates] dependent` order, in `(−π, π]`.
    pub dep: Vec<f64>,
    /// `(q, dep)`: the open tree's generalized coordinates.
    pub q_all: Vec<f64>,
    /// `S = ∂q_all/∂(q, r)`, `n_all × (nq + nr)`, row-major.
    pub s: Vec<f64>,
    /// `∂(a − b)/∂q_dep` of the loops (`nd × nd`), for the acceleration bias.
    j_dep: DMatrix<f64>,
}

/// A model with loops, read independently of lagrangen.
pub struct ClosureOracle {
    /// The open tree: `generalized` is `independent ++ dependent`, and its points
    /// are the declared ones followed by each loop's `a` and `b`.
    pub tree: Oracle,
    pub independent: Vec<String>,
    pub dependent: Vec<String>,
    pub loop_names: Vec<String>,
    pub leg_defs: Vec<LegDef>,
    /// `com` and the declared points, in the order of every point function.
    pub point_names: Vec<String>,
    /// `near`, per dependent coordinate.
    pub near: Vec<f64>,
    /// The `[picture]` pose of `q` and `r` (0 where it says nothing).
    pub picture_q: Vec<f64>,
    pub picture_r: Vec<f64>,
    /// Whether the model declares actuators (without, `B = I`).
    actuated: bool,
}

fn strings(v: Option<&toml::Value>) -> Vec<String> {
    v.and_then(|v| v.as_array())
        .map(|a| {
            a.iter()
                .map(|x| x.as_str().expect("closure oracle: a string").to_string())
                .collect()
        })
        .unwrap_or_default()
}

fn number(v: &toml::Value) -> f64 {
    v.as_float()
        .or(v.as_integer().map(|i| i as f64))
        .expect("closure oracle: a number")
}

/// `a · b` for row-major `a` (`n × k`) and a vector `b` of length `k`.
fn mat_vec(a: &[f64], k: usize, b: &[f64]) -> Vec<f64> {
    a.chunks(k)
        .map(|row| row.iter().zip(b).map(|(x, y)| x * y).sum())
        .collect()
}

impl ClosureOracle {
    /// Reads a model file's text (a valid model: a test oracle panics on anything else).
    pub fn new(text: &str) -> ClosureOracle {
        let doc: toml::Table = text.parse().expect("closure oracle: TOML");
        let coordinates = &doc["coordinates"];
        let independent = strings(coordinates.get("generalized"));
        let dependent = strings(coordinates.get("dependent"));
        let prescribed = strings(coordinates.get("prescribed"));
        let loops: Vec<&toml::Value> = doc
            .get("loop")
            .and_then(|l| l.as_array())
            .into_iter()
            .flatten()
            .collect();
        assert_eq!(
            2 * loops.len(),
            dependent.len(),
            "closure oracle: each loop fixes two dependent coordinates"
        );
        // The loop ends become points of the tree, after the declared ones, so
        // the tree oracle gives their positions, Jacobians and bias.
        let mut extra = String::new();
        let mut near_of: Vec<(String, f64)> = Vec::new();
        let mut loop_names = Vec::new();
        for (k, l) in loops.iter().enumerate() {
            loop_names.push(l["name"].as_str().expect("a loop's name").to_string());
            for side in ["a", "b"] {
                let end = &l[side];
                let offset = strings(end.get("offset"));
                writeln!(
                    extra,
                    "\n[[point]]\nname = \"loop {k} {side}\"\nbody = {:?}\noffset = [{:?}, {:?}]",
                    end["body"].as_str().expect("a loop end's body"),
                    offset[0],
                    offset[1]
                )
                .unwrap();
            }
            for (name, v) in l["near"].as_table().expect("a loop's near") {
                near_of.push((name.clone(), number(v)));
            }
        }
        let mut tree = Oracle::new(&format!("{text}\n{extra}"));
        tree.generalized = independent.iter().chain(&dependent).cloned().collect();
        let near = dependent
            .iter()
            .map(|d| {
                near_of
                    .iter()
                    .find(|(n, _)| n == d)
                    .unwrap_or_else(|| panic!("closure oracle: `near` gives no `{d}`"))
                    .1
            })
            .collect();
        let pose = doc
            .get("picture")
            .and_then(|p| p.get("pose"))
            .and_then(|p| p.as_table());
        let posed = |names: &[String]| -> Vec<f64> {
            names
                .iter()
                .map(|n| pose.and_then(|p| p.get(n)).map_or(0.0, number))
                .collect()
        };
        let mut point_names = vec!["com".to_string()];
        for p in doc
            .get("point")
            .and_then(|p| p.as_array())
            .into_iter()
            .flatten()
        {
            point_names.push(p["name"].as_str().expect("a point's name").to_string());
        }
        let row = |name: &str| -> usize {
            point_names
                .iter()
                .position(|p| p.eq_ignore_ascii_case(name))
                .unwrap_or_else(|| panic!("closure oracle: no point `{name}`"))
        };
        let leg_defs = doc
            .get("leg")
            .and_then(|l| l.as_array())
            .into_iter()
            .flatten()
            .map(|l| LegDef {
                name: l["name"].as_str().unwrap().to_string(),
                from: row(l["from"].as_str().unwrap()),
                to: row(l["to"].as_str().unwrap()),
            })
            .collect();
        ClosureOracle {
            picture_q: posed(&independent),
            picture_r: posed(&prescribed),
            actuated: doc.get("actuator").is_some(),
            tree,
            independent,
            dependent,
            loop_names,
            leg_defs,
            point_names,
            near,
        }
    }

    pub fn nq(&self) -> usize {
        self.independent.len()
    }
    pub fn nd(&self) -> usize {
        self.dependent.len()
    }
    pub fn nr(&self) -> usize {
        self.tree.prescribed.len()
    }
    fn n_all(&self) -> usize {
        self.nq() + self.nd()
    }
    /// The number of points, `com` included (the loop ends are not counted).
    pub fn np(&self) -> usize {
        self.point_names.len()
    }
    /// The model file's parameter values.
    pub fn values(&self) -> Vec<f64> {
        self.tree.values()
    }
    /// A parameter's value by name.
    pub fn value(&self, name: &str) -> f64 {
        self.tree
            .parameters
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("closure oracle: no parameter `{name}`"))
            .1
    }

    /// A resting tree state at `(q_all, r)`.
    fn tree_at(&self, params: &[f64], q_all: &[f64], r: &[f64]) -> State {
        State {
            params: params.to_vec(),
            q: q_all.to_vec(),
            qd: vec![0.0; q_all.len()],
            qdd: vec![0.0; q_all.len()],
            r: r.to_vec(),
            rd: vec![0.0; r.len()],
            a: vec![0.0; self.tree.inputs.len()],
        }
    }

    fn q_all(q: &[f64], dep: &[f64]) -> Vec<f64> {
        q.iter().chain(dep).copied().collect()
    }

    /// The loop equations `a − b` (two per loop) at `(q, dep, r)`.
    pub fn loop_residual(&self, params: &[f64], q: &[f64], r: &[f64], dep: &[f64]) -> Vec<f64> {
        let p = self
            .tree
            .point_positions(&self.tree_at(params, &Self::q_all(q, dep), r));
        let np = self.np();
        (0..self.loop_names.len())
            .flat_map(|k| {
                let (a, b) = (np + 2 * k, np + 2 * k + 1);
                [p[2 * a] - p[2 * b], p[2 * a + 1] - p[2 * b + 1]]
            })
            .collect()
    }

    /// `∂(a − b)/∂(q_all, r)`, `nd × (n_all + nr)`.
    fn loop_jacobian(&self, params: &[f64], q_all: &[f64], r: &[f64]) -> DMatrix<f64> {
        let j = self.tree.point_jacobians(&self.tree_at(params, q_all, r));
        let n = self.n_all() + self.nr();
        let np = self.np();
        DMatrix::from_fn(self.nd(), n, |row, col| {
            let (k, c) = (row / 2, row % 2);
            let (a, b) = (np + 2 * k, np + 2 * k + 1);
            j[(2 * a + c) * n + col] - j[(2 * b + c) * n + col]
        })
    }

    /// Newton's method on the loop equations from `guess`, damped by halving
    /// while the residual grows; `Err` with the last residual if it fails.
    pub fn newton(
        &self,
        params: &[f64],
        q: &[f64],
        r: &[f64],
        guess: &[f64],
    ) -> Result<Vec<f64>, f64> {
        let (nq, nd) = (self.nq(), self.nd());
        let norm = |g: &[f64]| g.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let mut dep = guess.to_vec();
        let mut g = self.loop_residual(params, q, r, &dep);
        for _ in 0..NEWTON_ITERATIONS {
            let size = norm(&g);
            if size < NEWTON_TOLERANCE {
                return Ok(dep);
            }
            let j = self.loop_jacobian(params, &Self::q_all(q, &dep), r);
            let j_dep = j.columns(nq, nd).into_owned();
            let Some(step) = j_dep.lu().solve(&-DVector::from_vec(g.clone())) else {
                return Err(size);
            };
            let mut alpha = 1.0;
            loop {
                let trial: Vec<f64> = dep.iter().zip(&step).map(|(d, s)| d + alpha * s).collect();
                let gt = self.loop_residual(params, q, r, &trial);
                if norm(&gt) < size || alpha < 1e-4 {
                    (dep, g) = (trial, gt);
                    break;
                }
                alpha /= 2.0;
            }
        }
        Err(norm(&g))
    }

    fn newton_or_panic(
        &self,
        params: &[f64],
        q: &[f64],
        r: &[f64],
        guess: &[f64],
        what: &str,
    ) -> Vec<f64> {
        self.newton(params, q, r, guess).unwrap_or_else(|residual| {
            panic!(
                "closure oracle: Newton did not converge {what} (q = {q:?}, r = {r:?}, from {guess:?}): residual {residual:e}"
            )
        })
    }

    /// The dependent coordinates at `(q, r)` in the assembly mode `near` picks at
    /// the picture pose, by continuation along the straight line from there.
    pub fn closure(&self, params: &[f64], q: &[f64], r: &[f64]) -> Vec<f64> {
        self.closure_near(params, q, r, &self.near)
    }

    /// [`ClosureOracle::closure`] with another `near` (to reach the other mode).
    pub fn closure_near(&self, params: &[f64], q: &[f64], r: &[f64], near: &[f64]) -> Vec<f64> {
        let (q0, r0) = (&self.picture_q, &self.picture_r);
        let mut dep = self.newton_or_panic(params, q0, r0, near, "at the picture pose");
        let lerp = |a: &[f64], b: &[f64], t: f64| -> Vec<f64> {
            a.iter().zip(b).map(|(a, b)| a + t * (b - a)).collect()
        };
        for k in 1..=CONTINUATION_STEPS {
            let t = k as f64 / CONTINUATION_STEPS as f64;
            let (qk, rk) = (lerp(q0, q, t), lerp(r0, r, t));
            dep = self.newton_or_panic(params, &qk, &rk, &dep, "along the continuation");
        }
        dep.into_iter().map(wrap).collect()
    }

    /// The closure by continuation, with `S`.
    pub fn close(&self, params: &[f64], q: &[f64], r: &[f64]) -> Closed {
        let dep = self.closure(params, q, r);
        self.closed(params, q, r, dep)
    }

    /// The closure by Newton's method from `guess` (to follow a trajectory whose
    /// previous closure is `guess`), with `S`.
    pub fn close_from(&self, params: &[f64], q: &[f64], r: &[f64], guess: &[f64]) -> Closed {
        let dep = self.newton_or_panic(params, q, r, guess, "from the guess");
        self.closed(params, q, r, dep.into_iter().map(wrap).collect())
    }

    /// `S` at a solved closure: `[I 0]` on the rows of `q`, `−J_dep⁻¹ [J_q J_r]` on
    /// the rows of `q_dep`.
    fn closed(&self, params: &[f64], q: &[f64], r: &[f64], dep: Vec<f64>) -> Closed {
        let (nq, nd, nr, n_all) = (self.nq(), self.nd(), self.nr(), self.n_all());
        let q_all = Self::q_all(q, &dep);
        let j = self.loop_jacobian(params, &q_all, r);
        let j_dep = j.columns(nq, nd).into_owned();
        let j_other = DMatrix::from_fn(nd, nq + nr, |i, c| {
            j[(i, if c < nq { c } else { n_all + c - nq })]
        });
        let scale = j_dep.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let det = j_dep.determinant();
        assert!(
            det.abs() > 1e-9 * scale.powi(nd as i32),
            "closure oracle: the loop is singular at q = {q:?} (det J_dep = {det:e})"
        );
        let s_dep = -j_dep.clone().lu().solve(&j_other).unwrap();
        let mut s = vec![0.0; n_all * (nq + nr)];
        for i in 0..nq {
            s[i * (nq + nr) + i] = 1.0;
        }
        for i in 0..nd {
            for c in 0..nq + nr {
                s[(nq + i) * (nq + nr) + c] = s_dep[(i, c)];
            }
        }
        Closed {
            params: params.to_vec(),
            q: q.to_vec(),
            r: r.to_vec(),
            dep,
            q_all,
            s,
            j_dep,
        }
    }

    /// `S = ∂q_all/∂(q, r)` (`n_all × (nq + nr)`, row-major).
    pub fn s_matrix(&self, params: &[f64], q: &[f64], r: &[f64]) -> Vec<f64> {
        self.close(params, q, r).s
    }

    fn closed_for(&self, s: &State) -> Closed {
        self.close(&s.params, &s.q, &s.r)
    }

    /// The open tree's state of a reduced state: `q̇_all = S (q̇, ṙ)` and
    /// `q̈_all = S (q̈, r̈) + s_bias`, where `J_dep s_bias_dep = −(ä − b̈)|_{q̈_all = 0, r̈ = 0}`.
    pub fn tree_state(&self, s: &State) -> State {
        self.tree_state_at(&self.closed_for(s), s)
    }

    pub fn tree_state_at(&self, c: &Closed, s: &State) -> State {
        let (nq, nd, nr) = (self.nq(), self.nd(), self.nr());
        let speeds: Vec<f64> = s.qd.iter().chain(&s.rd).copied().collect();
        let qd_all = mat_vec(&c.s, nq + nr, &speeds);
        let moving = State {
            qd: qd_all.clone(),
            rd: s.rd.clone(),
            ..self.tree_at(&c.params, &c.q_all, &c.r)
        };
        let bias = self.tree.point_bias(&moving);
        let np = self.np();
        let loop_bias = DVector::from_fn(nd, |row, _| {
            let (k, xy) = (row / 2, row % 2);
            bias[2 * (np + 2 * k) + xy] - bias[2 * (np + 2 * k + 1) + xy]
        });
        let s_bias = -c.j_dep.clone().lu().solve(&loop_bias).unwrap();
        // r̈ comes in through the inputs, as in the tree oracle.
        let rdd = self.tree.prescribed.iter().map(|r| {
            self.tree
                .inputs
                .iter()
                .position(|n| *n == format!("{r}_ddot"))
                .map_or(0.0, |i| s.a[i])
        });
        let accelerations: Vec<f64> = s.qdd.iter().copied().chain(rdd).collect();
        let mut qdd_all = mat_vec(&c.s, nq + nr, &accelerations);
        for i in 0..nd {
            qdd_all[nq + i] += s_bias[i];
        }
        State {
            params: c.params.clone(),
            q: c.q_all.clone(),
            qd: qd_all,
            qdd: qdd_all,
            r: c.r.clone(),
            rd: s.rd.clone(),
            a: s.a.clone(),
        }
    }

    /// `tau` of a reduced state: `S_qᵀ tau_tree`, the generalized forces along the
    /// independent coordinates.
    pub fn tau(&self, s: &State) -> Vec<f64> {
        self.tau_at(&self.closed_for(s), s)
    }

    pub fn tau_at(&self, c: &Closed, s: &State) -> Vec<f64> {
        let (nq, nr) = (self.nq(), self.nr());
        let tree_tau = self.tree.tau(&self.tree_state_at(c, s));
        (0..nq)
            .map(|i| {
                tree_tau
                    .iter()
                    .enumerate()
                    .map(|(k, t)| c.s[k * (nq + nr) + i] * t)
                    .sum()
            })
            .collect()
    }

    /// `M` (row-major), `C`, `G` (row-major, `nq × na`) of a reduced state, from
    /// `tau` at unit accelerations and inputs (it is affine in both).
    pub fn parts(&self, s: &State) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        self.parts_at(&self.closed_for(s), s)
    }

    pub fn parts_at(&self, c: &Closed, s: &State) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let (nq, na) = (self.nq(), s.a.len());
        let zero = State {
            qdd: vec![0.0; nq],
            a: vec![0.0; na],
            ..s.clone()
        };
        let cc = self.tau_at(c, &zero);
        let rest = State {
            qd: vec![0.0; nq],
            rd: vec![0.0; s.rd.len()],
            ..zero.clone()
        };
        let base = self.tau_at(c, &rest);
        let column = |change: &dyn Fn(&mut State)| -> Vec<f64> {
            let mut x = rest.clone();
            change(&mut x);
            self.tau_at(c, &x)
                .iter()
                .zip(&base)
                .map(|(a, b)| a - b)
                .collect()
        };
        let mut m = vec![0.0; nq * nq];
        for j in 0..nq {
            let col = column(&|x| x.qdd[j] = 1.0);
            for i in 0..nq {
                m[i * nq + j] = col[i];
            }
        }
        let mut g = vec![0.0; nq * na];
        for j in 0..na {
            let col = column(&|x| x.a[j] = 1.0);
            for i in 0..nq {
                g[i * na + j] = col[i];
            }
        }
        (m, cc, g)
    }

    /// The reduced mass matrix (row-major).
    pub fn mass_matrix(&self, s: &State) -> Vec<f64> {
        self.parts(s).0
    }

    /// `B` (`nq × nu`, row-major): `S_qᵀ B_tree`, the identity without actuators.
    pub fn actuation_at(&self, c: &Closed) -> Vec<f64> {
        let (nq, nr) = (self.nq(), self.nr());
        if !self.actuated {
            return (0..nq * nq)
                .map(|k| if k / nq == k % nq { 1.0 } else { 0.0 })
                .collect();
        }
        let nu = self.tree.nu();
        let b_tree = self
            .tree
            .actuation(&self.tree_at(&c.params, &c.q_all, &c.r));
        let mut b = vec![0.0; nq * nu];
        for i in 0..nq {
            for j in 0..nu {
                b[i * nu + j] = (0..self.n_all())
                    .map(|k| c.s[k * (nq + nr) + i] * b_tree[k * nu + j])
                    .sum();
            }
        }
        b
    }

    /// `q̈` with `M q̈ = B u − tau(q̈ = 0)` (the velocity terms and the field at
    /// the state's `a` included), by an LU solve of the oracle's own `M`.
    pub fn forward_dynamics_at(&self, c: &Closed, s: &State, u: &[f64]) -> Vec<f64> {
        let nq = self.nq();
        let free = State {
            qdd: vec![0.0; nq],
            ..s.clone()
        };
        let tau0 = self.tau_at(c, &free);
        let rest = State {
            qd: vec![0.0; nq],
            rd: vec![0.0; s.rd.len()],
            a: vec![0.0; s.a.len()],
            ..free.clone()
        };
        let base = self.tau_at(c, &rest);
        let mut m = DMatrix::zeros(nq, nq);
        for j in 0..nq {
            let mut x = rest.clone();
            x.qdd[j] = 1.0;
            for (i, t) in self.tau_at(c, &x).iter().enumerate() {
                m[(i, j)] = t - base[i];
            }
        }
        let b = self.actuation_at(c);
        let bu = mat_vec(&b, u.len(), u);
        let rhs = DVector::from_fn(nq, |i, _| bu.get(i).copied().unwrap_or(0.0) - tau0[i]);
        m.lu()
            .solve(&rhs)
            .expect("closure oracle: M is singular")
            .iter()
            .copied()
            .collect()
    }

    /// `(T, V)` of a reduced state: the open tree's at `(q_all, q̇_all)`.
    pub fn energy(&self, s: &State) -> (f64, f64) {
        self.energy_at(&self.closed_for(s), s)
    }

    pub fn energy_at(&self, c: &Closed, s: &State) -> (f64, f64) {
        self.tree.energy(&self.tree_state_at(c, s))
    }

    /// Every point's position (`com` first, `NP × 2`, row-major) at a closure.
    pub fn point_positions_at(&self, c: &Closed) -> Vec<f64> {
        let mut p = self
            .tree
            .point_positions(&self.tree_at(&c.params, &c.q_all, &c.r));
        p.truncate(2 * self.np());
        p
    }

    pub fn point_positions(&self, s: &State) -> Vec<f64> {
        self.point_positions_at(&self.closed_for(s))
    }

    /// `∂p/∂(q, r)` (`2 NP × (NQ + NR)`, row-major, the columns of `q` first):
    /// the tree's `J_q_all S + [0 J_r]`.
    pub fn point_jacobians_at(&self, c: &Closed) -> Vec<f64> {
        let (nq, nr, n_all) = (self.nq(), self.nr(), self.n_all());
        let j = self
            .tree
            .point_jacobians(&self.tree_at(&c.params, &c.q_all, &c.r));
        let (n_tree, n) = (n_all + nr, nq + nr);
        let mut out = vec![0.0; 2 * self.np() * n];
        for row in 0..2 * self.np() {
            for col in 0..n {
                let through_s: f64 = (0..n_all)
                    .map(|k| j[row * n_tree + k] * c.s[k * n + col])
                    .sum();
                let direct = if col >= nq {
                    j[row * n_tree + n_all + col - nq]
                } else {
                    0.0
                };
                out[row * n + col] = through_s + direct;
            }
        }
        out
    }

    pub fn point_jacobians(&self, s: &State) -> Vec<f64> {
        self.point_jacobians_at(&self.closed_for(s))
    }

    /// Each point's acceleration when `q̈ = 0` and `r̈ = 0` (`NP × 2`): the tree's
    /// bias plus `J_q_all` times the dependent coordinates' acceleration then.
    pub fn point_bias(&self, s: &State) -> Vec<f64> {
        let c = self.closed_for(s);
        let still = State {
            qdd: vec![0.0; self.nq()],
            a: vec![0.0; s.a.len()],
            ..s.clone()
        };
        let ts = self.tree_state_at(&c, &still);
        let bias = self.tree.point_bias(&ts);
        let j = self.tree.point_jacobians(&ts);
        let n_tree = self.n_all() + self.nr();
        (0..2 * self.np())
            .map(|row| {
                bias[row]
                    + (0..self.n_all())
                        .map(|k| j[row * n_tree + k] * ts.qdd[k])
                        .sum::<f64>()
            })
            .collect()
    }

    /// `(L, phi)` of each `[[leg]]` at a closure: the distance from `from` to
    /// `to`, and the angle of `to − from` from the upward vertical,
    /// counter-clockwise, in `(−π, π]`.
    pub fn legs_at(&self, c: &Closed) -> Vec<[f64; 2]> {
        let p = self.point_positions_at(c);
        self.leg_defs
            .iter()
            .map(|l| {
                let v = [
                    p[2 * l.to] - p[2 * l.from],
                    p[2 * l.to + 1] - p[2 * l.from + 1],
                ];
                // (−sin φ, cos φ) = v / L.
                [v[0].hypot(v[1]), wrap((-v[0]).atan2(v[1]))]
            })
            .collect()
    }

    pub fn legs(&self, params: &[f64], q: &[f64], r: &[f64]) -> Vec<[f64; 2]> {
        self.legs_at(&self.close(params, q, r))
    }

    /// `∂(L, phi)/∂q` of every leg (`2 NL × NQ`, row-major, `L` then `phi`), by
    /// central differences (step 1e-6), each side's closure by Newton from the
    /// middle's.
    pub fn leg_jacobians(&self, params: &[f64], q: &[f64], r: &[f64]) -> Vec<f64> {
        let (nq, nl) = (self.nq(), self.leg_defs.len());
        let h = 1e-6;
        let middle = self.closure(params, q, r);
        let mut out = vec![0.0; 2 * nl * nq];
        for i in 0..nq {
            let side = |sign: f64| {
                let mut qs = q.to_vec();
                qs[i] += sign * h;
                self.legs_at(&self.close_from(params, &qs, r, &middle))
            };
            let (plus, minus) = (side(1.0), side(-1.0));
            for l in 0..nl {
                out[2 * l * nq + i] = (plus[l][0] - minus[l][0]) / (2.0 * h);
                out[(2 * l + 1) * nq + i] = wrap(plus[l][1] - minus[l][1]) / (2.0 * h);
            }
        }
        out
    }

    /// [`ClosureOracle::leg_jacobians`] exactly, from the points' Jacobians:
    /// `dL = v·dv / L`, `dphi = (v_x dv_y − v_y dv_x) / L²`.
    pub fn leg_jacobians_exact(&self, params: &[f64], q: &[f64], r: &[f64]) -> Vec<f64> {
        let c = self.close(params, q, r);
        let (nq, n) = (self.nq(), self.nq() + self.nr());
        let p = self.point_positions_at(&c);
        let j = self.point_jacobians_at(&c);
        let mut out = Vec::new();
        for l in &self.leg_defs {
            let v = [
                p[2 * l.to] - p[2 * l.from],
                p[2 * l.to + 1] - p[2 * l.from + 1],
            ];
            let dv = |xy: usize, col: usize| {
                j[(2 * l.to + xy) * n + col] - j[(2 * l.from + xy) * n + col]
            };
            let l2 = v[0] * v[0] + v[1] * v[1];
            out.extend((0..nq).map(|i| (v[0] * dv(0, i) + v[1] * dv(1, i)) / l2.sqrt()));
            out.extend((0..nq).map(|i| (v[0] * dv(1, i) - v[1] * dv(0, i)) / l2));
        }
        out
    }
}
