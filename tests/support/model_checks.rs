//! What the tests say about every model file, whoever wrote it: it derives; its
//! normal form and its straight-line programs agree with the independent oracle
//! (`oracle.rs`); `M` is the velocity Hessian of `T`; both derivation routes give
//! the same normal form; its equations print as LaTeX and read back exactly; and
//! its committed C header compiles warning-free as C99 and C++17 and computes
//! what the oracle does. `tests/every_model.rs` runs these on `model/` and on a
//! copy of the workspace with a user's edits and models.

// Each test binary that includes this module uses a different part of it.
#![allow(dead_code)]

#[path = "kinematic_checks.rs"]
mod kinematic_checks;
#[path = "newton_euler.rs"]
mod newton_euler;
#[path = "oracle.rs"]
pub mod oracle;

use lagrangen::Arg;
use lagrangen::{Generated, Role, SymbolKind};
use newton_euler::SplitMix64;
use oracle::{Oracle, State};
use std::path::Path;
use std::process::{Command, Stdio};

/// Random states per model.
pub const STATES: usize = 20;

/// Agreement with the oracle in `f64`: relative, with an absolute floor of 1.
const TOL: f64 = 1e-9;

/// Agreement of the `_f32` C functions with the oracle.
const TOL_F32: f64 = 1e-3;

/// Seeded uniform numbers in `[−s, s]`, for inputs a test draws itself.
pub fn oracle_rng(seed: u64) -> impl FnMut(f64) -> f64 {
    let mut rng = SplitMix64::new(seed);
    move |s| rng.uniform(-s, s)
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0)
}

/// A model file of a workspace, derived.
pub struct Subject {
    /// Relative to the workspace root.
    pub rel: String,
    pub text: String,
    pub generated: Generated,
    pub oracle: Oracle,
}

impl Subject {
    /// Reads and derives `root/rel`; panics with the diagnostics if it does not derive.
    pub fn load(root: &Path, rel: &str) -> Subject {
        let text = std::fs::read_to_string(root.join(rel))
            .unwrap_or_else(|e| panic!("{rel}: cannot read: {e}"));
        Subject::from_text(rel, text)
    }

    /// Derives a model's text, named `rel` in messages.
    pub fn from_text(rel: &str, text: String) -> Subject {
        let generated = lagrangen::generate(rel, text.as_bytes())
            .unwrap_or_else(|e| panic!("{rel} must derive:\n{e}"));
        let oracle = Oracle::new(&text);
        Subject {
            rel: rel.to_string(),
            text,
            generated,
            oracle,
        }
    }

    /// Seeded random states: parameters scaled from the model's values, coordinates,
    /// velocities, accelerations and inputs uniform.
    pub fn states(&self, seed: u64) -> Vec<State> {
        let m = &self.generated.dynamics.model;
        let mut rng = SplitMix64::new(seed);
        (0..STATES)
            .map(|_| {
                let mut v = |n: usize, s: f64| (0..n).map(|_| rng.uniform(-s, s)).collect();
                let (q, qd, qdd): (Vec<f64>, Vec<f64>, Vec<f64>) = (
                    v(m.generalized.len(), 3.0),
                    v(m.generalized.len(), 2.0),
                    v(m.generalized.len(), 5.0),
                );
                let (r, rd, a) = (
                    v(m.prescribed.len(), 3.0),
                    v(m.prescribed.len(), 2.0),
                    v(m.inputs.len(), 10.0),
                );
                let params = self
                    .oracle
                    .values()
                    .iter()
                    .map(|x| x * rng.uniform(0.5, 1.5))
                    .collect();
                State {
                    params,
                    q,
                    qd,
                    qdd,
                    r,
                    rd,
                    a,
                }
            })
            .collect()
    }

    /// The value of every symbol of the model at a state, by symbol id.
    fn values(&self, s: &State) -> Vec<f64> {
        let m = &self.generated.dynamics.model;
        let sym = &m.symbols;
        let pos = |list: &[lagrangen::SymId], x| list.iter().position(|&y| y == x);
        let input = |x| pos(&m.inputs, x).map_or(0.0, |i| s.a[i]);
        let mut values: Vec<f64> = sym
            .iter()
            .map(|(id, symbol)| match symbol.kind {
                SymbolKind::Parameter => {
                    s.params[m.parameters.iter().position(|p| p.symbol == id).unwrap()]
                }
                SymbolKind::Coordinate(Role::Generalized) => s.q[pos(&m.generalized, id).unwrap()],
                SymbolKind::Coordinate(Role::Prescribed) => s.r[pos(&m.prescribed, id).unwrap()],
                SymbolKind::Velocity(c) => match pos(&m.generalized, c) {
                    Some(i) => s.qd[i],
                    None => s.rd[pos(&m.prescribed, c).unwrap()],
                },
                SymbolKind::Acceleration(c) => match pos(&m.generalized, c) {
                    Some(i) => s.qdd[i],
                    None => input(id),
                },
                SymbolKind::Field => input(id),
                SymbolKind::Free | SymbolKind::InverseMass => 0.0,
            })
            .collect();
        // 1 / Σ m, from the masses at these parameters.
        let total: f64 = m.bodies.iter().map(|b| b.mass.eval(&values)).sum();
        values[m.inverse_mass.index()] = 1.0 / total;
        values
    }

    /// The normal form's `tau`, and the `inverse_dynamics` and `dynamics` programs
    /// (through `coeffs`), against the oracle's `tau`, `M`, `C` and `G`.
    pub fn check_against_the_oracle(&self) {
        let (rel, g) = (&self.rel, &self.generated);
        let d = &g.dynamics;
        let (nq, na) = (d.nq(), d.model.inputs.len());
        let tau_nf = d.tau().unwrap();
        let (mm, cc, gg) = (
            &d.mass_matrix().unwrap(),
            d.coriolis().unwrap(),
            &d.input_matrix,
        );
        for (n, s) in self.states(7).iter().enumerate() {
            let want = self.oracle.tau(s);
            let (om, oc, og) = self.oracle.parts(s);
            let values = self.values(s);
            let k = &g.programs.coeffs.eval(|_, i| s.params[i])[0];
            let input = |arg: Arg, i: usize| match arg {
                Arg::Param => s.params[i],
                Arg::Coeff => k[i],
                Arg::Q => s.q[i],
                Arg::Qd => s.qd[i],
                Arg::Qdd => s.qdd[i],
                Arg::R => s.r[i],
                Arg::Rd => s.rd[i],
                Arg::A => s.a[i],
                Arg::U | Arg::Solved => unreachable!("not an argument of these functions"),
            };
            let tau = &g.programs.program("inverse_dynamics").unwrap().eval(input)[0];
            let mcg = g.programs.program("dynamics").unwrap().eval(input);
            for i in 0..nq {
                let checks = [
                    ("tau (normal form)", tau_nf[i].eval(&values), want[i]),
                    ("tau (inverse_dynamics)", tau[i], want[i]),
                    ("C (normal form)", cc[i].eval(&values), oc[i]),
                    ("C (dynamics)", mcg[1][i], oc[i]),
                ];
                for (what, got, want) in checks {
                    assert!(
                        close(got, want, TOL),
                        "{rel}, state {n}: {what}[{i}] = {got:e}, the oracle gives {want:e}"
                    );
                }
                for j in 0..nq {
                    for (what, got) in [
                        ("M (normal form)", mm[i][j].eval(&values)),
                        ("M (dynamics)", mcg[0][i * nq + j]),
                    ] {
                        let want = om[i * nq + j];
                        assert!(
                            close(got, want, TOL),
                            "{rel}, state {n}: {what}[{i}][{j}] = {got:e}, the oracle gives {want:e}"
                        );
                    }
                }
                for j in 0..na {
                    for (what, got) in [
                        ("G (normal form)", gg[i][j].eval(&values)),
                        ("G (dynamics)", mcg[2][i * na + j]),
                    ] {
                        let want = og[i * na + j];
                        assert!(
                            close(got, want, TOL),
                            "{rel}, state {n}: {what}[{i}][{j}] = {got:e}, the oracle gives {want:e}"
                        );
                    }
                }
            }
        }
    }

    /// Random actuator inputs, one per `u`.
    fn inputs_u(&self, seed: u64) -> Vec<Vec<f64>> {
        let mut rng = SplitMix64::new(seed);
        let nu = self.oracle.nu();
        (0..STATES)
            .map(|_| (0..nu).map(|_| rng.uniform(-5.0, 5.0)).collect())
            .collect()
    }

    /// Runs a hot function's program at a state, `k` from `coeffs`.
    fn run(&self, name: &str, s: &State, u: &[f64], qdd: &[f64]) -> Vec<Vec<f64>> {
        let g = &self.generated;
        let k = &g.programs.coeffs.eval(|_, i| s.params[i])[0];
        let input = |arg: Arg, i: usize| match arg {
            Arg::Param => s.params[i],
            Arg::Coeff => k[i],
            Arg::Q => s.q[i],
            Arg::Qd => s.qd[i],
            Arg::Qdd => qdd[i],
            Arg::R => s.r[i],
            Arg::Rd => s.rd[i],
            Arg::A => s.a[i],
            Arg::U => u[i],
            Arg::Solved => unreachable!("never an argument"),
        };
        g.programs
            .program(name)
            .unwrap_or_else(|| panic!("no function `{name}`"))
            .eval(input)
    }

    /// `inverse_dynamics(forward_dynamics(u)) = B u`, and for a model without actuators
    /// `forward_dynamics(inverse_dynamics(q̈)) = q̈`; `forward_dynamics` against the
    /// oracle's own solve; `actuation` against the oracle's `B`.
    pub fn check_forward_dynamics(&self) {
        let rel = &self.rel;
        let (nq, nu) = (self.generated.dynamics.nq(), self.generated.dynamics.nu());
        for (n, (s, u)) in self.states(21).iter().zip(self.inputs_u(22)).enumerate() {
            let qdd = self.run("forward_dynamics", s, &u, &s.qdd)[0].clone();
            let tau = &self.run("inverse_dynamics", s, &u, &qdd)[0];
            let b = &self.run("actuation", s, &u, &s.qdd)[0];
            let want_b = self.oracle.actuation(s);
            for (i, (&got, &want)) in b.iter().zip(&want_b).enumerate() {
                assert!(
                    close(got, want, TOL),
                    "{rel}, state {n}: B[{i}] = {got:e}, the oracle gives {want:e}"
                );
            }
            // Relative to the size of the terms that sum to B u (the backward error
            // of the solve), which is what an ill-conditioned M leaves to rounding.
            let (m, c, g) = self.oracle.parts(s);
            let na = s.a.len();
            for i in 0..nq {
                let bu: f64 = (0..nu).map(|j| b[i * nu + j] * u[j]).sum();
                let terms: f64 = (0..nq).map(|j| (m[i * nq + j] * qdd[j]).abs()).sum::<f64>()
                    + c[i].abs()
                    + (0..na).map(|j| (g[i * na + j] * s.a[j]).abs()).sum::<f64>();
                assert!(
                    (tau[i] - bu).abs() <= 1e-12 * terms.max(bu.abs()).max(1.0),
                    "{rel}, state {n}: inverse_dynamics(forward_dynamics(u))[{i}] = {:e}, B u = {bu:e}, terms of size {terms:e}",
                    tau[i]
                );
            }
            let want = self.oracle.forward_dynamics(s, &u);
            // Both solves have a forward error of the condition number of M times
            // their backward error (1e-14 at most): the tolerance grows with it
            // where M is worse conditioned than 100.
            let eig = nalgebra::DMatrix::from_row_slice(nq, nq, &m).symmetric_eigenvalues();
            let kappa = eig.amax() / eig.min();
            let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
            let scale = norm(&want).max(1.0);
            for i in 0..nq {
                assert!(
                    (qdd[i] - want[i]).abs() <= TOL.max(1e-14 * kappa) * scale,
                    "{rel}, state {n}: forward_dynamics[{i}] = {:e}, the oracle gives {:e} (cond M = {kappa:e})",
                    qdd[i],
                    want[i]
                );
            }
            if self.generated.dynamics.model.actuators.is_empty() {
                let tau = self.run("inverse_dynamics", s, &u, &s.qdd)[0].clone();
                let back = &self.run("forward_dynamics", s, &tau, &s.qdd)[0];
                let tol = 1e-12_f64.max(1e-14 * kappa);
                let error: Vec<f64> = back.iter().zip(&s.qdd).map(|(a, b)| a - b).collect();
                assert!(
                    norm(&error) <= tol * norm(&s.qdd).max(1.0),
                    "{rel}, state {n}: forward_dynamics(inverse_dynamics(qdd)) = {back:?}, qdd = {:?} (cond M = {kappa:e})",
                    s.qdd
                );
            }
        }
    }

    /// `A` and `Bx` of `linearize` against central differences of `forward_dynamics`
    /// and of the oracle's forward dynamics, relative 1e-6; its `q̈` is
    /// `forward_dynamics`'. At eight states where `M` is conditioned better than
    /// 1e6: next to a singular configuration the derivatives grow like the
    /// condition number and differences lose the digits the check needs.
    pub fn check_linearization(&self) {
        self.check_linearization_against(true);
    }

    /// [`Subject::check_linearization`], with or without the oracle's route: a
    /// long chain's oracle (partial-pivoting elimination of its numeric M) loses
    /// the digits its differences need, where `forward_dynamics` (itself checked
    /// against the oracle's values) does not.
    pub fn check_linearization_against(&self, oracle_too: bool) {
        let rel = &self.rel;
        let (nq, nu) = (self.generated.dynamics.nq(), self.generated.dynamics.nu());
        let nx = 2 * nq;
        let conditioned = |s: &State| {
            let m = nalgebra::DMatrix::from_row_slice(nq, nq, &self.oracle.parts(s).0);
            let eig = m.symmetric_eigenvalues();
            eig.amax() < 1e6 * eig.min()
        };
        let states: Vec<(usize, (State, Vec<f64>))> = self
            .states(31)
            .into_iter()
            .zip(self.inputs_u(32))
            .enumerate()
            .filter(|(_, (s, _))| conditioned(s))
            .take(8)
            .collect();
        assert!(
            states.len() >= 4,
            "{rel}: M is ill-conditioned at most random states"
        );
        for (n, (s, u)) in &states {
            let (n, s, u) = (*n, s, u.clone());
            let out = self.run("linearize", s, &u, &s.qdd);
            let (qdd, a, bx) = (&out[0], &out[1], &out[2]);
            let fd = &self.run("forward_dynamics", s, &u, &s.qdd)[0];
            for i in 0..nq {
                assert!(
                    close(qdd[i], fd[i], 1e-12),
                    "{rel}, state {n}: linearize's qdd[{i}]"
                );
            }
            // f(x, u) = (q̇, q̈) by both routes, and its central differences.
            let program = |x: &[f64], u: &[f64]| -> Vec<f64> {
                let st = State {
                    q: x[..nq].to_vec(),
                    qd: x[nq..].to_vec(),
                    ..s.clone()
                };
                let q = self.run("forward_dynamics", &st, u, &s.qdd)[0].clone();
                st.qd.iter().copied().chain(q).collect()
            };
            let oracle = |x: &[f64], u: &[f64]| -> Vec<f64> {
                let st = State {
                    q: x[..nq].to_vec(),
                    qd: x[nq..].to_vec(),
                    ..s.clone()
                };
                let q = self.oracle.forward_dynamics(&st, u);
                st.qd.iter().copied().chain(q).collect()
            };
            let x0: Vec<f64> = s.q.iter().chain(&s.qd).copied().collect();
            for (route, f) in [
                (
                    "forward_dynamics",
                    &program as &dyn Fn(&[f64], &[f64]) -> Vec<f64>,
                ),
                ("the oracle", &oracle),
            ]
            .into_iter()
            .take(if oracle_too { 2 } else { 1 })
            {
                // Central differences at h = 1e-4 and h/2, Richardson-extrapolated:
                // an error of O(h⁴) from truncation and of eps·|f|/h from rounding,
                // both far below the tolerance even where q̈ curves sharply.
                let derivative = |x: &[f64], u: &[f64], j: usize, in_u: bool| -> Vec<f64> {
                    let at = |h: f64| -> Vec<f64> {
                        let (mut xp, mut xm, mut up, mut um) =
                            (x.to_vec(), x.to_vec(), u.to_vec(), u.to_vec());
                        if in_u {
                            up[j] += h;
                            um[j] -= h;
                        } else {
                            xp[j] += h;
                            xm[j] -= h;
                        }
                        let (fp, fm) = (f(&xp, &up), f(&xm, &um));
                        fp.iter()
                            .zip(&fm)
                            .map(|(p, m)| (p - m) / (2.0 * h))
                            .collect()
                    };
                    let h = 1e-4 * if in_u { u[j] } else { x[j] }.abs().max(1.0);
                    let (d1, d2) = (at(h), at(h / 2.0));
                    d1.iter()
                        .zip(&d2)
                        .map(|(a, b)| (4.0 * b - a) / 3.0)
                        .collect()
                };
                for j in 0..nx {
                    let column = derivative(&x0, &u, j, false);
                    for i in 0..nx {
                        let want = column[i];
                        let got = a[i * nx + j];
                        assert!(
                            (got - want).abs() <= 1e-6 * got.abs().max(want.abs()).max(1.0),
                            "{rel}, state {n}: A[{i}][{j}] = {got:e}, central differences of {route} give {want:e}"
                        );
                    }
                }
                for j in 0..nu {
                    let column = derivative(&x0, &u, j, true);
                    for i in 0..nx {
                        let want = column[i];
                        let got = bx[i * nu + j];
                        assert!(
                            (got - want).abs() <= 1e-6 * got.abs().max(want.abs()).max(1.0),
                            "{rel}, state {n}: Bx[{i}][{j}] = {got:e}, central differences of {route} give {want:e}"
                        );
                    }
                }
            }
        }
    }

    /// `M` is the Hessian of the reported kinetic energy in the velocities.
    pub fn check_mass_matrix_is_the_hessian_of_t(&self) {
        let d = &self.generated.dynamics;
        let (kinetic, _) = d.energies().unwrap();
        let s = &d.model.symbols;
        for (i, &qi) in d.model.generalized.iter().enumerate() {
            let row = kinetic.diff(s.velocity(qi)).unwrap();
            for (j, &qj) in d.model.generalized.iter().enumerate() {
                let want = row.diff(s.velocity(qj)).unwrap();
                assert_eq!(
                    d.mass_matrix().unwrap()[i][j],
                    want,
                    "{}: M[{i}][{j}]",
                    self.rel
                );
            }
        }
    }

    /// The route `derive` takes (in the velocity basis when it can) gives exactly
    /// the normal form of the derivation in the model's own coordinates.
    pub fn check_both_routes_agree(&self) {
        let load = || lagrangen::load(&self.rel, self.text.as_bytes()).unwrap();
        let fast = lagrangen::derive(load()).unwrap();
        let reference = lagrangen::internal::mechanics::derive_in_model_coordinates(load())
            .unwrap_or_else(|e| panic!("{}: the reference route fails:\n{e}", self.rel));
        let rel = &self.rel;
        assert_eq!(
            fast.mass_matrix().unwrap(),
            reference.mass_matrix().unwrap(),
            "{rel}: M"
        );
        assert_eq!(fast.input_matrix, reference.input_matrix, "{rel}: G");
        assert_eq!(
            fast.centrifugal().unwrap(),
            reference.centrifugal().unwrap(),
            "{rel}: H"
        );
    }

    /// Every printed entry reads back to the same normal form, so what the
    /// Markdown shows is exactly what was derived.
    pub fn check_latex_round_trips(&self) {
        let d = &self.generated.dynamics;
        let (tau, coriolis) = (d.tau().unwrap(), d.coriolis().unwrap());
        let notation = lagrangen::internal::emit::latex::Notation::new(&d.model.symbols);
        let mut reader = lagrangen::internal::paper::reader::Reader::new(&d.model.symbols);
        let all = d
            .mass_matrix()
            .unwrap()
            .iter()
            .chain(d.centrifugal().unwrap())
            .chain(&d.input_matrix)
            .flatten()
            .chain(&tau)
            .chain(&coriolis)
            .chain(&d.model.velocity_basis);
        for p in all {
            let text = notation.poly(p);
            let read = reader
                .read(&text)
                .unwrap_or_else(|e| panic!("{}: cannot read back `{text}`: {e}", self.rel));
            assert_eq!(&read, p, "{}: `{text}` reads back differently", self.rel);
        }
        assert_eq!(
            reader.symbols().len(),
            d.model.symbols.len(),
            "{}: reading back needed no free symbols",
            self.rel
        );
    }

    /// The committed header `root/generated/include/<name>.h`: see [`Subject::check_header_in`].
    pub fn check_header(&self, root: &Path, scratch: &Path) -> bool {
        self.check_header_in(&root.join("generated/include"), scratch)
    }

    /// Every variant of the header (library and inline trigonometry, with and
    /// without the `double` set) compiled with [`STRICT`] warnings as C99, C11 and
    /// C++17; returns `false` (after a note) when there is no C compiler and `CI` is
    /// not set. Compiles run two at a time.
    pub fn check_header_variants(&self, scratch: &Path) -> bool {
        let m = &self.generated.dynamics.model;
        let name = &m.name;
        let mut jobs = Vec::new();
        for trig in [lagrangen::TrigMode::Libm, lagrangen::TrigMode::Inline] {
            for f32_only in [false, true] {
                let g = self.generated.clone().with_options(lagrangen::EmitOptions {
                    trig: Some(trig),
                    float_only: f32_only,
                    ..lagrangen::EmitOptions::default()
                });
                let dir = scratch.join(format!("{name}-{trig:?}-{f32_only}"));
                let _ = std::fs::remove_dir_all(&dir);
                std::fs::create_dir_all(&dir).unwrap();
                std::fs::write(dir.join(format!("{name}.h")), g.c_header()).unwrap();
                let src = dir.join("include.c");
                std::fs::write(&src, format!("#include \"{name}.h\"\n")).unwrap();
                for (compiler, std) in [
                    ("cc", "-std=c99"),
                    ("cc", "-std=c11"),
                    ("c++", "-std=c++17"),
                ] {
                    let lang = if compiler == "cc" { "c" } else { "c++" };
                    let mut cmd = Command::new(compiler);
                    cmd.args([std, "-fsyntax-only", "-x", lang])
                        .args(STRICT)
                        .arg("-I")
                        .arg(&dir)
                        .arg(&src);
                    jobs.push((
                        format!("{trig:?} trigonometry, f32 only: {f32_only}, {compiler} {std}"),
                        cmd,
                    ));
                }
            }
        }
        let mut failures = Vec::new();
        let mut missing = None;
        for pair in jobs.chunks_mut(2) {
            let children: Vec<_> = pair
                .iter_mut()
                .map(|(what, cmd)| (what.clone(), cmd.stderr(Stdio::piped()).spawn()))
                .collect();
            for (what, child) in children {
                match child {
                    Err(e) => missing = Some(e),
                    Ok(c) => {
                        let out = c.wait_with_output().unwrap();
                        if !out.status.success() {
                            failures
                                .push(format!("{what}:\n{}", String::from_utf8_lossy(&out.stderr)));
                        }
                    }
                }
            }
        }
        if let Some(e) = missing {
            assert!(
                std::env::var_os("CI").is_none(),
                "a C compiler is missing: {e} (CI is set, so it must be installed)"
            );
            eprintln!(
                "note: a C compiler cannot run ({e}); the header variants of {} are not compiled",
                self.rel
            );
            return false;
        }
        assert!(
            failures.is_empty(),
            "{}: the header does not compile cleanly:\n{}",
            self.rel,
            failures.join("\n")
        );
        true
    }

    /// The header `<name>.h` in `include`, compiled with strict warnings as C99 and as
    /// C++17, every function called, and run against the oracle in `double` and
    /// `float`. Returns `false` (after a note) when there is no C compiler and `CI`
    /// is not set.
    pub fn check_header_in(&self, include: &Path, scratch: &Path) -> bool {
        let m = &self.generated.dynamics.model;
        let name = &m.name;
        assert!(
            include.join(format!("{name}.h")).exists(),
            "{}: {}/{name}.h is missing",
            self.rel,
            include.display()
        );
        let dir = scratch.join(name);
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let src = dir.join("harness.c");
        std::fs::write(&src, harness(&self.generated)).unwrap();
        let mut built = Vec::new();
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
                    "{}: generated/include/{name}.h does not compile cleanly as {lang} ({std}):\n{}",
                    self.rel,
                    String::from_utf8_lossy(&o.stderr)
                ),
            }
            built.push(exe);
        }
        let states = self.states(11);
        let inputs_u = self.inputs_u(12);
        let mut input = format!("{}\n", states.len());
        for (s, u) in states.iter().zip(&inputs_u) {
            for x in s
                .params
                .iter()
                .chain(&s.q)
                .chain(&s.qd)
                .chain(&s.qdd)
                .chain(&s.r)
                .chain(&s.rd)
                .chain(&s.a)
                .chain(u)
            {
                input.push_str(&format!("{x:e}\n"));
            }
        }
        for exe in built {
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
            let (nq, na) = (m.generalized.len(), m.inputs.len());
            let (nu, nx) = (self.generated.dynamics.nu(), 2 * nq);
            let old = 2 * nq + 2 * (nq * nq + nq + nq * na);
            let forward = 2 * (nq * nu + nq + nq + nx * nx + nx * nu) + nq;
            let kinematic = self.kinematic_output_len();
            let per_state = old + forward + 2 * kinematic;
            assert_eq!(numbers.len(), states.len() * per_state, "{}", self.rel);
            for (n, ((s, u), got)) in states
                .iter()
                .zip(&inputs_u)
                .zip(numbers.chunks(per_state))
                .enumerate()
            {
                self.check_forward_outputs(n, s, u, &got[old..old + forward], &exe);
                self.check_kinematic_outputs(n, s, &got[old + forward..], &exe);
                let tau = self.oracle.tau(s);
                let (om, oc, og) = self.oracle.parts(s);
                let want: Vec<(&str, f64, f64)> = tau
                    .iter()
                    .map(|&x| ("tau", x, TOL))
                    .chain(tau.iter().map(|&x| ("tau_f32", x, TOL_F32)))
                    .chain(om.iter().map(|&x| ("M of dynamics", x, TOL)))
                    .chain(oc.iter().map(|&x| ("C of dynamics", x, TOL)))
                    .chain(og.iter().map(|&x| ("G of dynamics", x, TOL)))
                    .chain(om.iter().map(|&x| ("mass_matrix", x, TOL)))
                    .chain(oc.iter().map(|&x| ("coriolis", x, TOL)))
                    .chain(og.iter().map(|&x| ("gravity", x, TOL)))
                    .collect();
                for (j, ((what, want, tol), got)) in want.iter().zip(got).enumerate() {
                    assert!(
                        close(*got, *want, *tol),
                        "{}, state {n}: the C header's {what} (value {j}) is {got:e}, the oracle gives {want:e} ({})",
                        self.rel,
                        exe.display()
                    );
                }
            }
        }
        true
    }
}

impl Subject {
    /// The forward-dynamics part of a C harness's output for one state (see
    /// [`harness`]): `B` against the oracle's, `q̈` against the oracle's solve,
    /// the `float` round trip `inverse_dynamics(forward_dynamics(u)) = B u` to 1e-4
    /// of the size of its terms, `linearize` against the library's own program
    /// (itself checked against differences in [`Subject::check_linearization`]),
    /// and the `float` linearisation against the `double` one.
    fn check_forward_outputs(&self, n: usize, s: &State, u: &[f64], got: &[f64], exe: &Path) {
        let rel = &self.rel;
        let d = &self.generated.dynamics;
        let (nq, nu, na) = (d.nq(), d.nu(), s.a.len());
        let nx = 2 * nq;
        let mut rest = got;
        let mut take = |len: usize| {
            let (head, tail) = rest.split_at(len);
            rest = tail;
            head.to_vec()
        };
        let (b, b32, fd, fd32, back32) =
            (take(nq * nu), take(nq * nu), take(nq), take(nq), take(nq));
        let (lin, a, bx) = (take(nq), take(nx * nx), take(nx * nu));
        let (lin32, a32, bx32) = (take(nq), take(nx * nx), take(nx * nu));
        let at = |what: &str| {
            format!(
                "{rel}, state {n}: the C header's {what} ({})",
                exe.display()
            )
        };
        let want_b = self.oracle.actuation(s);
        for i in 0..nq * nu {
            assert!(
                close(b[i], want_b[i], TOL),
                "{}: B[{i}] = {:e}, the oracle gives {:e}",
                at("actuation"),
                b[i],
                want_b[i]
            );
            assert!(
                close(b32[i], want_b[i], TOL_F32),
                "{}: B[{i}] = {:e}, the oracle gives {:e}",
                at("actuation_f32"),
                b32[i],
                want_b[i]
            );
        }
        let (m, c, g) = self.oracle.parts(s);
        let eig = nalgebra::DMatrix::from_row_slice(nq, nq, &m).symmetric_eigenvalues();
        let kappa = eig.amax() / eig.min();
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let want = self.oracle.forward_dynamics(s, u);
        let error =
            |x: &[f64], y: &[f64]| norm(&x.iter().zip(y).map(|(a, b)| a - b).collect::<Vec<_>>());
        assert!(
            error(&fd, &want) <= TOL.max(1e-14 * kappa) * norm(&want).max(1.0),
            "{}: {fd:?}, the oracle gives {want:?}",
            at("forward_dynamics")
        );
        assert!(
            error(&fd32, &want) <= TOL_F32.max(1e-6 * kappa) * norm(&want).max(1.0),
            "{}: {fd32:?}, the oracle gives {want:?}",
            at("forward_dynamics_f32")
        );
        for i in 0..nq {
            let bu: f64 = (0..nu).map(|j| want_b[i * nu + j] * u[j]).sum();
            let terms: f64 = (0..nq)
                .map(|j| (m[i * nq + j] * fd32[j]).abs())
                .sum::<f64>()
                + c[i].abs()
                + (0..na).map(|j| (g[i * na + j] * s.a[j]).abs()).sum::<f64>();
            assert!(
                (back32[i] - bu).abs() <= 1e-4 * terms.max(bu.abs()).max(1.0),
                "{}: inverse_dynamics_f32(forward_dynamics_f32(u))[{i}] = {:e}, B u = {bu:e}",
                at("float round trip"),
                back32[i]
            );
        }
        let program = self.run("linearize", s, u, &s.qdd);
        for (what, got, want) in [
            ("q̈", &lin, &program[0]),
            ("A", &a, &program[1]),
            ("Bx", &bx, &program[2]),
        ] {
            let scale = norm(want).max(1.0);
            assert!(
                error(got, want) <= TOL * scale,
                "{}: {what} = {got:?}, the program gives {want:?}",
                at("linearize")
            );
        }
        for (what, got, want) in [("q̈", &lin32, &lin), ("A", &a32, &a), ("Bx", &bx32, &bx)] {
            let scale = norm(want).max(1.0);
            assert!(
                error(got, want) <= TOL_F32.max(1e-6 * kappa) * scale,
                "{}: {what} = {got:?}, in double {want:?}",
                at("linearize_f32")
            );
        }
    }
}

/// The warning flags of every compile of a header.
pub const STRICT: &[&str] = &[
    "-Wall",
    "-Wextra",
    "-Wpedantic",
    "-Wshadow",
    "-Wconversion",
    "-Wdouble-promotion",
    "-Werror",
];

/// A C program for a model's header that reads states from stdin (parameters, `q`,
/// `qd`, `qdd`, `r`, `rd`, `a` per state, after their count) and prints, per
/// state, `tau`, `tau` in `float`, `M`, `C`, `G` of `dynamics`, then of
/// `mass_matrix`, `coriolis`, `gravity`; then, with the actuator inputs `u` read
/// after `a`, `B` (`double`, `float`), `forward_dynamics` (`double`, `float`),
/// `inverse_dynamics_f32` of the `float` forward dynamics, and `linearize`'s `q̈`,
/// `A`, `Bx` in `double` and in `float`; then `points`, `point_jacobians`,
/// `point_bias`, `energy` (`T`, `V`), `regressor`, `base_regressor` and
/// `base_parameters`, in `double` and then in `float`. Every `float` function is called, so
/// every body is compiled.
fn harness(g: &Generated) -> String {
    let m = &g.dynamics.model;
    let p = &m.name;
    let mut set = String::new();
    let mut set32 = String::new();
    for (i, par) in m.parameters.iter().enumerate() {
        set.push_str(&format!("        p.{} = x[{i}];\n", par.name));
        set32.push_str(&format!("        p32.{} = (float)x[{i}];\n", par.name));
    }
    let np = m.parameters.len().max(1);
    format!(
        r#"#include <stdio.h>
#include "{p}.h"

#define HARNESS_NQ {p}_NQ
#define HARNESS_NR ({p}_NR + 1)
#define HARNESS_NA ({p}_NA + 1)
#define HARNESS_NU {p}_NU
#define HARNESS_NX (2 * {p}_NQ)
#define HARNESS_NJ (2 * {p}_NP * ({p}_NQ + {p}_NR))

static int read_numbers(double *v, int n) {{
    int i;
    for (i = 0; i < n; i++) {{
        if (scanf("%lf", &v[i]) != 1) return 0;
    }}
    return 1;
}}

static void to_float(const double *v, float *out, int n) {{
    int i;
    for (i = 0; i < n; i++) out[i] = (float)v[i];
}}

int main(void) {{
    int n, s, i;
    if (scanf("%d", &n) != 1) return 1;
    for (s = 0; s < n; s++) {{
        double x[{np}], q[HARNESS_NQ], qd[HARNESS_NQ], qdd[HARNESS_NQ], r[HARNESS_NR], rd[HARNESS_NR], a[HARNESS_NA];
        double tau[HARNESS_NQ], M[HARNESS_NQ * HARNESS_NQ], C[HARNESS_NQ], G[HARNESS_NQ * HARNESS_NA], M1[HARNESS_NQ * HARNESS_NQ], C1[HARNESS_NQ], G1[HARNESS_NQ * HARNESS_NA];
        float q32[HARNESS_NQ], qd32[HARNESS_NQ], qdd32[HARNESS_NQ], r32[HARNESS_NR], rd32[HARNESS_NR], a32[HARNESS_NA], tau32[HARNESS_NQ];
        float M32[HARNESS_NQ * HARNESS_NQ], C32[HARNESS_NQ], G32[HARNESS_NQ * HARNESS_NA];
        double u[HARNESS_NU], B[HARNESS_NQ * HARNESS_NU], fd[HARNESS_NQ], lin[HARNESS_NQ], A[HARNESS_NX * HARNESS_NX], Bx[HARNESS_NX * HARNESS_NU];
        float u32[HARNESS_NU], B32[HARNESS_NQ * HARNESS_NU], fd32[HARNESS_NQ], back32[HARNESS_NQ], lin32[HARNESS_NQ], A32[HARNESS_NX * HARNESS_NX], Bx32[HARNESS_NX * HARNESS_NU];
        double pos[2 * {p}_NP], J[HARNESS_NJ], bias[2 * {p}_NP], T, V, Y[HARNESS_NQ * {p}_NK], Yb[HARNESS_NQ * {p}_NB], beta[{p}_NB];
        float pos32[2 * {p}_NP], J32[HARNESS_NJ], bias32[2 * {p}_NP], T32, V32, Y32[HARNESS_NQ * {p}_NK], Yb32[HARNESS_NQ * {p}_NB], beta32[{p}_NB];
        {p}_params_t p = {p}_default_params();
        {p}_params_f32_t p32 = {p}_default_params_f32();
        {p}_coeffs_t k;
        {p}_coeffs_f32_t k32;
        if (!read_numbers(x, {nparams}) || !read_numbers(q, HARNESS_NQ) || !read_numbers(qd, HARNESS_NQ) || !read_numbers(qdd, HARNESS_NQ) ||
            !read_numbers(r, {p}_NR) || !read_numbers(rd, {p}_NR) || !read_numbers(a, {p}_NA) || !read_numbers(u, HARNESS_NU)) return 1;
{set}{set32}        {p}_coeffs(&p, &k);
        {p}_coeffs_f32(&p32, &k32);
        to_float(q, q32, HARNESS_NQ);
        to_float(qd, qd32, HARNESS_NQ);
        to_float(qdd, qdd32, HARNESS_NQ);
        to_float(r, r32, {p}_NR);
        to_float(rd, rd32, {p}_NR);
        to_float(a, a32, {p}_NA);
        to_float(u, u32, HARNESS_NU);
        {p}_inverse_dynamics(&k, q, qd, qdd, r, rd, a, tau);
        {p}_inverse_dynamics_f32(&k32, q32, qd32, qdd32, r32, rd32, a32, tau32);
        {p}_dynamics(&k, q, qd, r, rd, M, C, G);
        {p}_mass_matrix(&k, q, r, M1);
        {p}_coriolis(&k, q, qd, r, rd, C1);
        {p}_gravity(&k, q, r, G1);
        {p}_dynamics_f32(&k32, q32, qd32, r32, rd32, M32, C32, G32);
        {p}_mass_matrix_f32(&k32, q32, r32, M32);
        {p}_coriolis_f32(&k32, q32, qd32, r32, rd32, C32);
        {p}_gravity_f32(&k32, q32, r32, G32);
        for (i = 0; i < HARNESS_NQ; i++) printf("%.17g\n", tau[i]);
        for (i = 0; i < HARNESS_NQ; i++) printf("%.9g\n", (double)tau32[i]);
        for (i = 0; i < HARNESS_NQ * HARNESS_NQ; i++) printf("%.17g\n", M[i]);
        for (i = 0; i < HARNESS_NQ; i++) printf("%.17g\n", C[i]);
        for (i = 0; i < HARNESS_NQ * {p}_NA; i++) printf("%.17g\n", G[i]);
        for (i = 0; i < HARNESS_NQ * HARNESS_NQ; i++) printf("%.17g\n", M1[i]);
        for (i = 0; i < HARNESS_NQ; i++) printf("%.17g\n", C1[i]);
        for (i = 0; i < HARNESS_NQ * {p}_NA; i++) printf("%.17g\n", G1[i]);
        {p}_actuation(&k, q, r, B);
        {p}_actuation_f32(&k32, q32, r32, B32);
        {p}_forward_dynamics(&k, q, qd, u, r, rd, a, fd);
        {p}_forward_dynamics_f32(&k32, q32, qd32, u32, r32, rd32, a32, fd32);
        {p}_inverse_dynamics_f32(&k32, q32, qd32, fd32, r32, rd32, a32, back32);
        {p}_linearize(&k, q, qd, u, r, rd, a, lin, A, Bx);
        {p}_linearize_f32(&k32, q32, qd32, u32, r32, rd32, a32, lin32, A32, Bx32);
        for (i = 0; i < HARNESS_NQ * HARNESS_NU; i++) printf("%.17g\n", B[i]);
        for (i = 0; i < HARNESS_NQ * HARNESS_NU; i++) printf("%.9g\n", (double)B32[i]);
        for (i = 0; i < HARNESS_NQ; i++) printf("%.17g\n", fd[i]);
        for (i = 0; i < HARNESS_NQ; i++) printf("%.9g\n", (double)fd32[i]);
        for (i = 0; i < HARNESS_NQ; i++) printf("%.9g\n", (double)back32[i]);
        for (i = 0; i < HARNESS_NQ; i++) printf("%.17g\n", lin[i]);
        for (i = 0; i < HARNESS_NX * HARNESS_NX; i++) printf("%.17g\n", A[i]);
        for (i = 0; i < HARNESS_NX * HARNESS_NU; i++) printf("%.17g\n", Bx[i]);
        for (i = 0; i < HARNESS_NQ; i++) printf("%.9g\n", (double)lin32[i]);
        for (i = 0; i < HARNESS_NX * HARNESS_NX; i++) printf("%.9g\n", (double)A32[i]);
        for (i = 0; i < HARNESS_NX * HARNESS_NU; i++) printf("%.9g\n", (double)Bx32[i]);
        {p}_points(&k, q, r, pos);
        {p}_point_jacobians(&k, q, r, J);
        {p}_point_bias(&k, q, qd, r, rd, bias);
        {p}_energy(&k, q, qd, r, rd, a, &T, &V);
        {p}_regressor(q, qd, qdd, r, rd, a, Y);
        {p}_base_regressor(q, qd, qdd, r, rd, a, Yb);
        {p}_base_parameters(&k, beta);
        {p}_points_f32(&k32, q32, r32, pos32);
        {p}_point_jacobians_f32(&k32, q32, r32, J32);
        {p}_point_bias_f32(&k32, q32, qd32, r32, rd32, bias32);
        {p}_energy_f32(&k32, q32, qd32, r32, rd32, a32, &T32, &V32);
        {p}_regressor_f32(q32, qd32, qdd32, r32, rd32, a32, Y32);
        {p}_base_regressor_f32(q32, qd32, qdd32, r32, rd32, a32, Yb32);
        {p}_base_parameters_f32(&k32, beta32);
        for (i = 0; i < 2 * {p}_NP; i++) printf("%.17g\n", pos[i]);
        for (i = 0; i < HARNESS_NJ; i++) printf("%.17g\n", J[i]);
        for (i = 0; i < 2 * {p}_NP; i++) printf("%.17g\n", bias[i]);
        printf("%.17g\n%.17g\n", T, V);
        for (i = 0; i < HARNESS_NQ * {p}_NK; i++) printf("%.17g\n", Y[i]);
        for (i = 0; i < HARNESS_NQ * {p}_NB; i++) printf("%.17g\n", Yb[i]);
        for (i = 0; i < {p}_NB; i++) printf("%.17g\n", beta[i]);
        for (i = 0; i < 2 * {p}_NP; i++) printf("%.9g\n", (double)pos32[i]);
        for (i = 0; i < HARNESS_NJ; i++) printf("%.9g\n", (double)J32[i]);
        for (i = 0; i < 2 * {p}_NP; i++) printf("%.9g\n", (double)bias32[i]);
        printf("%.9g\n%.9g\n", (double)T32, (double)V32);
        for (i = 0; i < HARNESS_NQ * {p}_NK; i++) printf("%.9g\n", (double)Y32[i]);
        for (i = 0; i < HARNESS_NQ * {p}_NB; i++) printf("%.9g\n", (double)Yb32[i]);
        for (i = 0; i < {p}_NB; i++) printf("%.9g\n", (double)beta32[i]);
    }}
    return 0;
}}
"#,
        nparams = m.parameters.len(),
    )
}

/// The model files of a workspace (`model/*.toml`), relative to its root.
/// The model files of `root/model/` without loops: what [`Subject`]'s checks
/// apply to (a loop model's are in `loop_checks.rs`).
pub fn serial_model_files(root: &Path) -> Vec<String> {
    model_files(root)
        .into_iter()
        .filter(|rel| !has_loops(root, rel))
        .collect()
}

/// The model files of `root/model/` with loops.
pub fn loop_model_files(root: &Path) -> Vec<String> {
    model_files(root)
        .into_iter()
        .filter(|rel| has_loops(root, rel))
        .collect()
}

/// Whether a model file declares `[[loop]]` tables.
fn has_loops(root: &Path, rel: &str) -> bool {
    let text = std::fs::read_to_string(root.join(rel)).unwrap();
    let doc: toml::Table = text.parse().unwrap_or_else(|e| panic!("{rel}: {e}"));
    doc.contains_key("loop")
}

pub fn model_files(root: &Path) -> Vec<String> {
    lagrangen::internal::files::project::model_files(root)
        .unwrap()
        .iter()
        .map(|p| format!("model/{}", p.file_name().unwrap().to_string_lossy()))
        .collect()
}
