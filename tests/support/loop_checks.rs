//! Checks that hold for every model with closed loops, whoever wrote it:
//! the functions agree with each other (`tau = M q̈ + C + G a`,
//! `inverse_dynamics(forward_dynamics(u)) = B u`), `A` and `Bx` are central
//! differences of the forward dynamics, `M` is the velocity Hessian of `T`,
//! Jacobians and biases are differences of the points and the legs, the
//! regressors give `tau` at the file's geometry with a base of full rank,
//! the unactuated robot conserves energy, and the C header computes what the
//! programs do in `double` and `float`. States are drawn near the picture's
//! pose, where the loops close. `tests/loops.rs` runs them on the fixtures
//! (with the closure oracle besides), `tests/every_model.rs` on `model/`.

// Each test binary that includes this module uses a different part of it.
#![allow(dead_code)]

use lagrangen::{Arg, Generated};
use std::path::Path;
use std::process::{Command, Stdio};

/// A loop model, derived, with its coefficients at the file's values.
pub struct Subject {
    pub rel: String,
    pub g: Generated,
    /// The coefficients at the model file's values.
    pub k: Vec<f64>,
    /// The picture's pose of the independent coordinates.
    pub pose: Vec<f64>,
}

/// A state: `q`, `qd`, `qdd`, `u`, `a`.
#[derive(Clone, Debug)]
pub struct State {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    pub u: Vec<f64>,
    pub a: Vec<f64>,
}

impl Subject {
    /// Reads and derives `root/rel`.
    pub fn load(root: &Path, rel: &str) -> Subject {
        let text = std::fs::read_to_string(root.join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"));
        Subject::from_text(rel, &text)
    }

    /// Every check that needs no compiler.
    pub fn check_all(&self) {
        self.check_consistency();
        self.check_linearization();
        self.check_hessian();
        self.check_kinematics();
        self.check_regressors();
        self.check_energy_conservation();
        self.check_potential();
        self.check_base_rank();
    }

    pub fn from_text(rel: &str, text: &str) -> Subject {
        let g = lagrangen::generate(rel, text.as_bytes())
            .unwrap_or_else(|e| panic!("{rel} must derive:\n{e}"));
        let m = &g.dynamics.model;
        let params = m.parameter_values();
        let k = g.programs.coeffs.eval(|_, i| params[i]).remove(0);
        let mut pose = vec![0.0; m.independent().len()];
        for &(s, v) in &m.picture_pose {
            if let Some(i) = m.independent().iter().position(|&q| q == s) {
                pose[i] = v;
            }
        }
        Subject {
            rel: rel.to_string(),
            g,
            k,
            pose,
        }
    }

    pub fn nq(&self) -> usize {
        self.g.dynamics.model.independent().len()
    }

    pub fn nu(&self) -> usize {
        self.g.dynamics.nu()
    }

    /// Seeded states near the picture's pose, where the loops close.
    pub fn states(&self, seed: u64, n: usize) -> Vec<State> {
        let mut rng = SplitMix64::new(seed);
        let (nq, nu, na) = (self.nq(), self.nu(), self.g.dynamics.model.inputs.len());
        (0..n)
            .map(|_| {
                let mut v =
                    |n: usize, s: f64| -> Vec<f64> { (0..n).map(|_| rng.uniform(-s, s)).collect() };
                let offset = v(nq, 0.25);
                State {
                    q: self.pose.iter().zip(offset).map(|(p, o)| p + o).collect(),
                    qd: v(nq, 2.0),
                    qdd: v(nq, 5.0),
                    u: v(nu, 1.0),
                    a: v(na, 10.0),
                }
            })
            .collect()
    }

    /// Runs function `name` at a state; one vector per output.
    pub fn run(&self, name: &str, s: &State) -> Vec<Vec<f64>> {
        let p = self
            .g
            .programs
            .program(name)
            .unwrap_or_else(|| panic!("{}: no `{name}`", self.rel));
        p.eval(|arg, i| match arg {
            Arg::Coeff => self.k[i],
            Arg::Q => s.q[i],
            Arg::Qd => s.qd[i],
            Arg::Qdd => s.qdd[i],
            Arg::U => s.u[i],
            Arg::A => s.a[i],
            Arg::R | Arg::Rd => panic!("the loop models have no prescribed coordinates"),
            Arg::Param | Arg::Solved => unreachable!(),
        })
    }
}

#[track_caller]
pub fn assert_close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0),
        "{what}: {a:e} vs {b:e} (difference {:e})",
        (a - b).abs()
    );
}

impl Subject {
    /// `tau = M q̈ + C + G a` with the functions of `dynamics`, and
    /// `inverse_dynamics(forward_dynamics(u)) = B u`.
    pub fn check_consistency(&self) {
        let s = self;
        // The closure's angles are in (−π, π].
        for st in s.states(9, 10) {
            for x in s.run("closure", &st).remove(0) {
                let pi = std::f64::consts::PI;
                assert!(
                    x > -pi && x <= pi,
                    "{}: closure gives {x}, outside (-pi, pi]",
                    s.rel
                );
            }
        }
        let (nq, nu) = (s.nq(), s.nu());
        for st in s.states(1, 10) {
            let tau = s.run("inverse_dynamics", &st).remove(0);
            let [m, c, g] = <[Vec<f64>; 3]>::try_from(s.run("dynamics", &st)).unwrap();
            let na = st.a.len();
            for i in 0..nq {
                let sum: f64 = (0..nq).map(|j| m[i * nq + j] * st.qdd[j]).sum::<f64>()
                    + c[i]
                    + (0..na).map(|j| g[i * na + j] * st.a[j]).sum::<f64>();
                assert_close(tau[i], sum, 1e-10, &format!("{}: tau[{i}]", s.rel));
            }
            let qdd = s.run("forward_dynamics", &st).remove(0);
            let back = s
                .run("inverse_dynamics", &State { qdd, ..st.clone() })
                .remove(0);
            let b = s.run("actuation", &st).remove(0);
            for i in 0..nq {
                let bu: f64 = (0..nu).map(|j| b[i * nu + j] * st.u[j]).sum();
                assert_close(
                    back[i],
                    bu,
                    1e-9,
                    &format!("{}: inverse(forward(u))[{i}] = (B u)[{i}]", s.rel),
                );
            }
        }
    }

    /// `G a = ∂V/∂q`: the field's generalized force is the gradient of the
    /// potential (central differences of `energy`'s `V`).
    pub fn check_potential(&self) {
        let s = self;
        let nq = s.nq();
        let h = 1e-6;
        for st in s.states(8, 5) {
            let g = s.run("gravity", &st).remove(0);
            let na = st.a.len();
            for i in 0..nq {
                let v = |t: f64| {
                    let mut x = st.clone();
                    x.q[i] += t;
                    s.run("energy", &x)[1][0]
                };
                let ga: f64 = (0..na).map(|j| g[i * na + j] * st.a[j]).sum();
                assert_close(
                    ga,
                    (v(h) - v(-h)) / (2.0 * h),
                    1e-6,
                    &format!("{}: (G a)[{i}] = dV/dq[{i}]", s.rel),
                );
            }
        }
    }

    /// `A` and `Bx` of `linearize` against central differences of `forward_dynamics`.
    pub fn check_linearization(&self) {
        let s = self;
        let (nq, nu) = (s.nq(), s.nu());
        let nx = 2 * nq;
        for st in s.states(2, 5) {
            let out = s.run("linearize", &st);
            let qdd = s.run("forward_dynamics", &st).remove(0);
            for i in 0..nq {
                assert_close(
                    out[0][i],
                    qdd[i],
                    1e-12,
                    &format!("{}: linearize's qdd[{i}]", s.rel),
                );
            }
            let h = 1e-6;
            for col in 0..nx + nu {
                let shifted = |sign: f64| {
                    let mut x = st.clone();
                    match col {
                        c if c < nq => x.q[c] += sign * h,
                        c if c < nx => x.qd[c - nq] += sign * h,
                        c => x.u[c - nx] += sign * h,
                    }
                    s.run("forward_dynamics", &x).remove(0)
                };
                let (plus, minus) = (shifted(1.0), shifted(-1.0));
                for i in 0..nq {
                    let fd = (plus[i] - minus[i]) / (2.0 * h);
                    let exact = if col < nx {
                        out[1][(nq + i) * nx + col]
                    } else {
                        out[2][(nq + i) * nu + col - nx]
                    };
                    assert_close(
                        exact,
                        fd,
                        1e-5,
                        &format!("{}: d qdd[{i}] / d x[{col}]", s.rel),
                    );
                }
            }
            // The upper half of A is [0 I].
            for i in 0..nq {
                for j in 0..nx {
                    assert_eq!(out[1][i * nx + j], if j == nq + i { 1.0 } else { 0.0 });
                }
            }
        }
    }

    /// `M` is the velocity Hessian of `T`: `T(q̇) = ½ q̇ᵀ M q̇`, so
    /// `T(q̇ + e_i + e_j) − T(q̇ + e_i) − T(q̇ + e_j) + T(q̇) = M_ij` exactly for a quadratic.
    pub fn check_hessian(&self) {
        let s = self;
        let nq = s.nq();
        for st in s.states(3, 5) {
            let m = s.run("mass_matrix", &st).remove(0);
            let t = |qd: Vec<f64>| s.run("energy", &State { qd, ..st.clone() })[0][0];
            let zero = vec![0.0; nq];
            for i in 0..nq {
                for j in 0..nq {
                    let mut ei = zero.clone();
                    ei[i] += 1.0;
                    let mut ej = zero.clone();
                    ej[j] += 1.0;
                    let mut eij = ei.clone();
                    eij[j] += 1.0;
                    let h = t(eij) - t(ei) - t(ej) + t(zero.clone());
                    assert_close(m[i * nq + j], h, 1e-10, &format!("{}: M[{i}][{j}]", s.rel));
                }
            }
        }
    }

    /// The points' Jacobians and biases as central differences of the points
    /// (`ṗ = J q̇`, `b = J̇ q̇`), and the legs' Jacobian as differences of the legs.
    pub fn check_kinematics(&self) {
        let s = self;
        let nq = s.nq();
        let h = 1e-6;
        for st in s.states(4, 5) {
            let along = |name: &str, dir: &[f64], t: f64| {
                let q = st.q.iter().zip(dir).map(|(q, d)| q + t * d).collect();
                s.run(name, &State { q, ..st.clone() }).remove(0)
            };
            let j = s.run("point_jacobians", &st).remove(0);
            let rows = j.len() / nq;
            let (plus, minus) = (along("points", &st.qd, h), along("points", &st.qd, -h));
            for r in 0..rows {
                let jqd: f64 = (0..nq).map(|c| j[r * nq + c] * st.qd[c]).sum();
                assert_close(
                    jqd,
                    (plus[r] - minus[r]) / (2.0 * h),
                    1e-6,
                    &format!("{}: J qd, row {r}", s.rel),
                );
            }
            let b = s.run("point_bias", &st).remove(0);
            let (jp, jm) = (
                along("point_jacobians", &st.qd, h),
                along("point_jacobians", &st.qd, -h),
            );
            for r in 0..rows {
                let d: f64 = (0..nq)
                    .map(|c| (jp[r * nq + c] - jm[r * nq + c]) / (2.0 * h) * st.qd[c])
                    .sum();
                assert_close(b[r], d, 1e-6, &format!("{}: Jdot qd, row {r}", s.rel));
            }
            let jl = s.run("leg_jacobian", &st).remove(0);
            for c in 0..nq {
                let mut e = vec![0.0; nq];
                e[c] = 1.0;
                let (p, m) = (along("leg", &e, h), along("leg", &e, -h));
                for r in 0..p.len() {
                    assert_close(
                        jl[r * nq + c],
                        (p[r] - m[r]) / (2.0 * h),
                        1e-6,
                        &format!("{}: d leg[{r}] / dq[{c}]", s.rel),
                    );
                }
            }
        }
    }

    /// `tau = Y k` and `tau = Yb beta` at the model file's values.
    pub fn check_regressors(&self) {
        let s = self;
        let nq = s.nq();
        let beta = s.run("base_parameters", &s.states(0, 1)[0]).remove(0);
        for st in s.states(5, 5) {
            let tau = s.run("inverse_dynamics", &st).remove(0);
            let y = s.run("regressor", &st).remove(0);
            let yb = s.run("base_regressor", &st).remove(0);
            let (nk, nb) = (s.k.len(), beta.len());
            for i in 0..nq {
                let yk: f64 = (0..nk).map(|j| y[i * nk + j] * s.k[j]).sum();
                assert_close(yk, tau[i], 1e-9, &format!("{}: (Y k)[{i}]", s.rel));
                let ybb: f64 = (0..nb).map(|j| yb[i * nb + j] * beta[j]).sum();
                assert_close(ybb, tau[i], 1e-9, &format!("{}: (Yb beta)[{i}]", s.rel));
            }
        }
    }

    /// The unactuated robot without a field keeps its kinetic energy `T` (RK4
    /// at 4 kHz, for 0.2 s from a slow start near the pose: under gravity a
    /// leg of a model one did not write may fall into a singular pose within
    /// that time). `G` against `V` is [`Subject::check_potential`].
    pub fn check_energy_conservation(&self) {
        let s = self;
        let nq = s.nq();
        let mut st = s.states(6, 1).remove(0);
        st.u.iter_mut().for_each(|u| *u = 0.0);
        st.qd.iter_mut().for_each(|v| *v *= 0.3);
        st.a.iter_mut().for_each(|a| *a = 0.0);
        let energy = |x: &State| {
            let e = s.run("energy", x);
            e[0][0] + e[1][0]
        };
        let f = |x: &State| -> (Vec<f64>, Vec<f64>) {
            (x.qd.clone(), s.run("forward_dynamics", x).remove(0))
        };
        let e0 = energy(&st);
        let dt = 2.5e-4;
        for _ in 0..800 {
            let step = |x: &State, (dq, dv): &(Vec<f64>, Vec<f64>), h: f64| State {
                q: (0..nq).map(|i| x.q[i] + h * dq[i]).collect(),
                qd: (0..nq).map(|i| x.qd[i] + h * dv[i]).collect(),
                ..x.clone()
            };
            let k1 = f(&st);
            let k2 = f(&step(&st, &k1, dt / 2.0));
            let k3 = f(&step(&st, &k2, dt / 2.0));
            let k4 = f(&step(&st, &k3, dt));
            for i in 0..nq {
                st.q[i] += dt / 6.0 * (k1.0[i] + 2.0 * k2.0[i] + 2.0 * k3.0[i] + k4.0[i]);
                st.qd[i] += dt / 6.0 * (k1.1[i] + 2.0 * k2.1[i] + 2.0 * k3.1[i] + k4.1[i]);
            }
        }
        let e1 = energy(&st);
        assert_close(e1, e0, 1e-8, &format!("{}: T after 0.2 s", s.rel));
    }

    /// The base is minimal and complete at the file's geometry: over random states
    /// the stacked `Yb` has full column rank `NB`, and the stacked `Y` has rank `NB`
    /// too (every combination of `k` that `tau` sees is among them).
    pub fn check_base_rank(&self) {
        let s = self;
        let nq = s.nq();
        let states = s.states(7, 40);
        let stack = |name: &str| {
            let rows: Vec<Vec<f64>> = states.iter().map(|st| s.run(name, st).remove(0)).collect();
            let cols = rows[0].len() / nq;
            nalgebra::DMatrix::from_fn(states.len() * nq, cols, |r, c| {
                rows[r / nq][(r % nq) * cols + c]
            })
        };
        let rank = |m: nalgebra::DMatrix<f64>| {
            let sv = m.singular_values();
            let top = sv.max();
            sv.iter().filter(|&&x| x > 1e-9 * top).count()
        };
        let yb = stack("base_regressor");
        let nb = yb.ncols();
        assert_eq!(rank(yb), nb, "{}: Yb has full column rank", s.rel);
        assert_eq!(rank(stack("regressor")), nb, "{}: Y has rank NB", s.rel);
    }
}

/// SplitMix64 (Vigna), for seeded states: a copy of `newton_euler.rs`'s, so that
/// a test binary may include this module beside `model_checks.rs`.
struct SplitMix64(u64);

impl SplitMix64 {
    fn new(seed: u64) -> SplitMix64 {
        SplitMix64(seed)
    }

    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        lo + (hi - lo) * ((z >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// Warnings that fail the C compile, as for every model (`model_checks::STRICT`).
const STRICT: &[&str] = &[
    "-Wall",
    "-Wextra",
    "-Wpedantic",
    "-Wshadow",
    "-Wconversion",
    "-Wdouble-promotion",
    "-Werror",
];

impl Subject {
    /// The header `<name>.h` in `include` compiled with strict warnings as C99
    /// and C++17, every emitted function called in `double` and `float` at
    /// states near the pose, and its outputs compared with the programs' (which
    /// the other checks test): to 1e-9 in `double`, to 1e-3 of their size in
    /// `float`. `false` (after a note) when there is no C compiler and `CI` is
    /// not set.
    pub fn check_header(&self, include: &Path, scratch: &Path) -> bool {
        let g = &self.g;
        let (d, p) = (&g.dynamics, &g.programs);
        let name = &d.model.name;
        let dir = scratch.join(format!("loops-{name}"));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let src = dir.join("harness.c");
        std::fs::write(&src, self.harness()).unwrap();
        let states = self.states(21, 4);
        let mut input = String::new();
        for st in &states {
            for x in
                st.q.iter()
                    .chain(&st.qd)
                    .chain(&st.qdd)
                    .chain(&st.u)
                    .chain(&st.a)
            {
                input.push_str(&format!("{x:e}\n"));
            }
        }
        for (compiler, std, lang) in [("cc", "-std=c99", "c"), ("c++", "-std=c++17", "c++")] {
            let exe = dir.join(format!("harness-{lang}"));
            let out = Command::new(compiler)
                .args([std, "-x", lang])
                .args(STRICT)
                .arg("-I")
                .arg(include)
                .arg(&src)
                .args(["-x", "none", "-o"])
                .arg(&exe)
                .arg("-lm")
                .output();
            match out {
                Err(e) if std::env::var_os("CI").is_none() => {
                    eprintln!(
                        "note: {compiler} cannot run ({e}); the header of {} is not compiled",
                        self.rel
                    );
                    return false;
                }
                Err(e) => panic!("{compiler}: {e} (CI is set, so it must be installed)"),
                Ok(o) => assert!(
                    o.status.success(),
                    "{}: {name}.h does not compile cleanly as {lang} ({std}):\n{}",
                    self.rel,
                    String::from_utf8_lossy(&o.stderr)
                ),
            }
            let mut child = Command::new(&exe)
                .stdin(Stdio::piped())
                .stdout(Stdio::piped())
                .spawn()
                .unwrap();
            use std::io::Write;
            child
                .stdin
                .take()
                .unwrap()
                .write_all(input.as_bytes())
                .unwrap();
            let out = child.wait_with_output().unwrap();
            assert!(out.status.success(), "{}: the harness failed", self.rel);
            let numbers: Vec<f64> = String::from_utf8(out.stdout)
                .unwrap()
                .split_whitespace()
                .map(|x| x.parse().unwrap())
                .collect();
            let mut at = numbers.iter();
            for (n, st) in states.iter().enumerate() {
                for f in &p.functions {
                    let want: Vec<f64> = self.run(f.spec.name, st).into_iter().flatten().collect();
                    for (precision, tol) in [("double", 1e-9), ("float", 1e-3)] {
                        let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
                        for (j, w) in want.iter().enumerate() {
                            let got = *at.next().expect("the harness printed every output");
                            assert!(
                                (got - w).abs()
                                    <= tol
                                        * if precision == "float" {
                                            scale
                                        } else {
                                            w.abs().max(1.0)
                                        },
                                "{}, state {n}: {name}_{} in {precision} ({lang}), value {j}: {got:e}, the program gives {w:e}",
                                self.rel,
                                f.spec.name
                            );
                        }
                    }
                }
            }
            assert!(
                at.next().is_none(),
                "{}: the harness printed more than the outputs",
                self.rel
            );
        }
        true
    }

    /// A C program that reads states (q, qd, qdd, u, a per state) from stdin and
    /// prints every output of every function, `double` then `float`.
    fn harness(&self) -> String {
        use lagrangen::internal::emit::{arg_len, shape_len};
        let (d, p) = (&self.g.dynamics, &self.g.programs);
        let name = &d.model.name;
        let len = |a: Arg| arg_len(d, p, a).max(1);
        let mut c = format!("#include \"{name}.h\"\n#include <stdio.h>\n\nint main(void) {{\n");
        c.push_str(&format!(
            "    {name}_params_t p = {name}_default_params();\n    {name}_coeffs_t k;\n    {name}_params_f32_t pf = {name}_default_params_f32();\n    {name}_coeffs_f32_t kf;\n    {name}_coeffs(&p, &k);\n    {name}_coeffs_f32(&pf, &kf);\n"
        ));
        let arrays = [
            (Arg::Q, "q"),
            (Arg::Qd, "qd"),
            (Arg::Qdd, "qdd"),
            (Arg::U, "u"),
            (Arg::A, "a"),
        ];
        for (a, v) in arrays {
            c.push_str(&format!(
                "    double {v}[{}];\n    float {v}_f[{}];\n",
                len(a),
                len(a)
            ));
        }
        c.push_str("    double r[1] = {0}, rd[1] = {0};\n    float r_f[1] = {0}, rd_f[1] = {0};\n");
        c.push_str("    while (1) {\n        int i;\n");
        for (a, v) in arrays {
            let n = arg_len(d, p, a);
            c.push_str(&format!(
                "        for (i = 0; i < {n}; i++) {{ if (scanf(\"%lf\", &{v}[i]) != 1) return 0; {v}_f[i] = (float){v}[i]; }}\n"
            ));
        }
        for f in &p.functions {
            for (suffix, ty, fmt, k, sfx) in [
                ("", "double", "%.17e", "&k", ""),
                ("_f32", "float", "%.9e", "&kf", "_f"),
            ] {
                c.push_str("        {\n");
                let mut args: Vec<String> = Vec::new();
                if f.spec.takes_coeffs {
                    args.push(k.to_string());
                }
                for &a in f.spec.inputs {
                    let v = arrays
                        .iter()
                        .find(|(x, _)| *x == a)
                        .map(|(_, v)| *v)
                        .unwrap_or_else(|| match a {
                            Arg::R => "r",
                            Arg::Rd => "rd",
                            _ => unreachable!("every input array is declared"),
                        });
                    args.push(format!("{v}{sfx}"));
                }
                for o in f.spec.outputs {
                    let n = shape_len(d, p, o.shape).max(1);
                    c.push_str(&format!("            {ty} out_{}[{n}];\n", o.name));
                    args.push(format!("out_{}", o.name));
                }
                c.push_str(&format!(
                    "            {name}_{}{suffix}({});\n",
                    f.spec.name,
                    args.join(", ")
                ));
                for o in f.spec.outputs {
                    let n = shape_len(d, p, o.shape);
                    let cast = if ty == "float" { "(double)" } else { "" };
                    c.push_str(&format!(
                        "            for (i = 0; i < {n}; i++) printf(\"{fmt}\\n\", {cast}out_{}[i]);\n",
                        o.name
                    ));
                }
                c.push_str("        }\n");
            }
        }
        c.push_str("    }\n}\n");
        c
    }
}
