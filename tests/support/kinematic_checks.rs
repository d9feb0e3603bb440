//! What the tests say about the points, the energy and the regressor of every
//! model: each emitted program against the independent oracle (`oracle.rs`, which
//! reads the model file itself and differentiates by truncated Taylor series),
//! against finite differences of the emitted functions themselves, against the
//! power balance, and the regressor against `inverse_dynamics`.

use super::oracle::State;
use super::{Subject, TOL, TOL_F32, close};
use std::path::Path;

/// The kinematic and regressor functions a C harness prints, in its order.
const KINEMATIC: [&str; 7] = [
    "points",
    "point_jacobians",
    "point_bias",
    "energy",
    "regressor",
    "base_regressor",
    "base_parameters",
];

/// Central differences of `f` at `x` along `direction`, steps `h` and `h/2`,
/// Richardson-extrapolated: first and second derivatives, O(h⁴) truncation.
fn derivatives(f: &dyn Fn(f64) -> Vec<f64>, h: f64) -> (Vec<f64>, Vec<f64>) {
    let at = |h: f64| {
        let (p, z, m) = (f(h), f(0.0), f(-h));
        let first: Vec<f64> = p.iter().zip(&m).map(|(a, b)| (a - b) / (2.0 * h)).collect();
        let second: Vec<f64> = (0..p.len())
            .map(|i| (p[i] - 2.0 * z[i] + m[i]) / (h * h))
            .collect();
        (first, second)
    };
    let ((f1, s1), (f2, s2)) = (at(h), at(h / 2.0));
    let richardson =
        |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| (4.0 * b - a) / 3.0).collect();
    (richardson(&f1, &f2), richardson(&s1, &s2))
}

impl Subject {
    fn nr(&self) -> usize {
        self.generated.dynamics.model.prescribed.len()
    }

    /// The points program at `(q, r)` moved by `t · (dq, dr)`.
    fn points_along(&self, s: &State, dq: &[f64], dr: &[f64], t: f64) -> Vec<f64> {
        let moved = State {
            q: s.q.iter().zip(dq).map(|(x, d)| x + t * d).collect(),
            r: s.r.iter().zip(dr).map(|(x, d)| x + t * d).collect(),
            ..s.clone()
        };
        self.run("points", &moved, &[], &s.qdd)[0].clone()
    }

    /// `points`, `point_jacobians` and `point_bias` against the oracle's points
    /// (the centre of mass weighted by its own bodies' masses, an attached point
    /// at `origin + R(θ) offset` of its own frames); `J` against central
    /// differences of `points` and `J̇ v` against second differences of
    /// `points` along `x + v t`.
    pub fn check_points(&self) {
        let rel = &self.rel;
        let (nq, nr) = (self.generated.dynamics.nq(), self.nr());
        let n = nq + nr;
        let np = self.oracle.np();
        assert_eq!(
            self.generated.programs.points.len(),
            np,
            "{rel}: com and every declared point"
        );
        for (k, s) in self.states(41).iter().enumerate() {
            let pos = &self.run("points", s, &[], &s.qdd)[0];
            let jac = &self.run("point_jacobians", s, &[], &s.qdd)[0];
            let bias = &self.run("point_bias", s, &[], &s.qdd)[0];
            let name = |row: usize| {
                format!(
                    "{} {}",
                    self.generated.programs.points[row / 2],
                    ["x", "y"][row % 2]
                )
            };
            let want = self.oracle.point_positions(s);
            assert_eq!(pos.len(), 2 * np, "{rel}: NP × 2");
            for (i, (&got, &want)) in pos.iter().zip(&want).enumerate() {
                assert!(
                    close(got, want, TOL),
                    "{rel}, state {k}: position of {} = {got:e}, the oracle gives {want:e}",
                    name(i)
                );
            }
            let want = self.oracle.point_jacobians(s);
            assert_eq!(jac.len(), 2 * np * n, "{rel}: NP × 2 × (NQ + NR)");
            for col in 0..n {
                let (dq, dr): (Vec<f64>, Vec<f64>) = (
                    (0..nq).map(|i| f64::from(u8::from(i == col))).collect(),
                    (0..nr)
                        .map(|i| f64::from(u8::from(nq + i == col)))
                        .collect(),
                );
                let (differences, _) = derivatives(&|t| self.points_along(s, &dq, &dr, t), 1e-3);
                for row in 0..2 * np {
                    let got = jac[row * n + col];
                    for (route, w, tol) in [
                        ("the oracle", want[row * n + col], TOL),
                        ("central differences of points", differences[row], 1e-8),
                    ] {
                        assert!(
                            close(got, w, tol),
                            "{rel}, state {k}: J[{}][{col}] = {got:e}, {route} gives {w:e}",
                            name(row)
                        );
                    }
                }
            }
            let want = self.oracle.point_bias(s);
            let (_, second) = derivatives(&|t| self.points_along(s, &s.qd, &s.rd, t), 1e-3);
            for row in 0..2 * np {
                for (route, w, tol) in [
                    ("the oracle", want[row], TOL),
                    (
                        "second differences of points along x + v t",
                        second[row],
                        1e-6,
                    ),
                ] {
                    assert!(
                        close(bias[row], w, tol),
                        "{rel}, state {k}: bias of {} = {:e}, {route} gives {w:e}",
                        name(row),
                        bias[row]
                    );
                }
            }
        }
    }

    /// `energy` against the oracle's `T` and `V`; `M` (the `mass_matrix`
    /// program) equals the velocity Hessian of the emitted `T` (second
    /// differences with unit steps, exact for a quadratic up to rounding); and the
    /// power balance `d/dt (T + V) = q̇ᵀ tau + ṙᵀ tau_r` along
    /// `x(t) = x + v t + ½ v̇ t²` in a constant field, with `tau` from the emitted
    /// `inverse_dynamics` and `tau_r` (what drives the prescribed motion) from
    /// the oracle.
    pub fn check_energy(&self) {
        let rel = &self.rel;
        let m = &self.generated.dynamics.model;
        let nq = m.generalized.len();
        let rdd: Vec<usize> = m
            .prescribed
            .iter()
            .map(|&r| {
                let acc = m.symbols.acceleration(r);
                m.inputs
                    .iter()
                    .position(|&a| a == acc)
                    .unwrap_or(usize::MAX)
            })
            .collect();
        let energy = |s: &State| {
            let e = self.run("energy", s, &[], &s.qdd);
            (e[0][0], e[1][0])
        };
        for (k, s) in self.states(43).iter().enumerate() {
            let (t, v) = energy(s);
            let (want_t, want_v) = self.oracle.energy(s);
            assert!(
                close(t, want_t, TOL),
                "{rel}, state {k}: T = {t:e}, the oracle gives {want_t:e}"
            );
            assert!(
                close(v, want_v, TOL),
                "{rel}, state {k}: V = {v:e}, the oracle gives {want_v:e}"
            );

            let mass = &self.run("mass_matrix", s, &[], &s.qdd)[0];
            let scale = mass.iter().fold(1.0_f64, |a, x| a.max(x.abs()));
            for i in 0..nq {
                for j in 0..nq {
                    let kinetic = |di: f64, dj: f64| {
                        let mut x = s.clone();
                        x.qd[i] += di;
                        x.qd[j] += dj;
                        energy(&x).0
                    };
                    let hessian = (kinetic(1.0, 1.0) - kinetic(1.0, -1.0) - kinetic(-1.0, 1.0)
                        + kinetic(-1.0, -1.0))
                        / 4.0;
                    assert!(
                        (hessian - mass[i * nq + j]).abs() <= 1e-10 * scale,
                        "{rel}, state {k}: ∂²T/∂q̇{i}∂q̇{j} = {hessian:e}, M[{i}][{j}] = {:e}",
                        mass[i * nq + j]
                    );
                }
            }

            let r_acc: Vec<f64> = rdd
                .iter()
                .map(|&i| if i == usize::MAX { 0.0 } else { s.a[i] })
                .collect();
            let along = |t: f64| {
                let x = State {
                    q: (0..nq)
                        .map(|i| s.q[i] + s.qd[i] * t + 0.5 * s.qdd[i] * t * t)
                        .collect(),
                    qd: (0..nq).map(|i| s.qd[i] + s.qdd[i] * t).collect(),
                    r: (0..s.r.len())
                        .map(|i| s.r[i] + s.rd[i] * t + 0.5 * r_acc[i] * t * t)
                        .collect(),
                    rd: (0..s.r.len()).map(|i| s.rd[i] + r_acc[i] * t).collect(),
                    ..s.clone()
                };
                let (t, v) = energy(&x);
                vec![t + v]
            };
            let (rate, _) = derivatives(&along, 1e-3);
            let tau = &self.run("inverse_dynamics", s, &[], &s.qdd)[0];
            let tau_r = self.oracle.prescribed_forces(s);
            let terms: Vec<f64> = (0..nq)
                .map(|i| s.qd[i] * tau[i])
                .chain((0..s.r.len()).map(|i| s.rd[i] * tau_r[i]))
                .collect();
            let power: f64 = terms.iter().sum();
            let size = terms.iter().map(|x| x.abs()).sum::<f64>().max(1.0);
            assert!(
                (rate[0] - power).abs() <= 1e-7 * size,
                "{rel}, state {k}: d/dt (T + V) = {:e}, q̇ᵀ tau + ṙᵀ tau_r = {power:e}",
                rate[0]
            );
        }
    }

    /// `Y k = tau` (the `regressor` program times `coeffs`, against
    /// `inverse_dynamics`) to 1e-12 of the size of the terms; `Y_b β = tau`
    /// likewise; the numerical rank of `Y` stacked over random states (columns
    /// scaled to unit norm) is `NB`, and `Y_b` stacked has full column rank: the
    /// base parameters are identifiable and every other `k` is not on its own.
    pub fn check_regressor(&self) {
        let rel = &self.rel;
        let g = &self.generated;
        let nq = g.dynamics.nq();
        let nk = g.programs.coefficients.len();
        let mut stacked_y = Vec::new();
        let mut stacked_yb = Vec::new();
        let mut nb = None;
        // At least twice as many equations as unknowns, and three sets of states.
        let sets = (2 * nk).div_ceil(nq * super::STATES).max(3) as u64;
        let states: Vec<State> = (0..sets).flat_map(|seed| self.states(45 + seed)).collect();
        for (n, s) in states.iter().enumerate() {
            let k = &g.programs.coeffs.eval(|_, i| s.params[i])[0];
            let y = &self.run("regressor", s, &[], &s.qdd)[0];
            let yb = &self.run("base_regressor", s, &[], &s.qdd)[0];
            let beta = &self.run("base_parameters", s, &[], &s.qdd)[0];
            let tau = &self.run("inverse_dynamics", s, &[], &s.qdd)[0];
            assert_eq!(y.len(), nq * nk, "{rel}: Y is NQ × NK");
            let b = beta.len();
            assert_eq!(yb.len(), nq * b, "{rel}: Yb is NQ × NB");
            nb = Some(b);
            for i in 0..nq {
                let terms: f64 = (0..nk).map(|j| (y[i * nk + j] * k[j]).abs()).sum();
                let yk: f64 = (0..nk).map(|j| y[i * nk + j] * k[j]).sum();
                let ybb: f64 = (0..b).map(|j| yb[i * b + j] * beta[j]).sum();
                for (what, got) in [("Y k", yk), ("Yb beta", ybb)] {
                    assert!(
                        (got - tau[i]).abs() <= 1e-12 * terms.max(tau[i].abs()).max(1.0),
                        "{rel}, state {n}: ({what})[{i}] = {got:e}, inverse_dynamics gives {:e}",
                        tau[i]
                    );
                }
            }
            stacked_y.extend_from_slice(y);
            stacked_yb.extend_from_slice(yb);
        }
        let nb = nb.unwrap();
        let rows = states.len() * nq;
        assert!(rows > nk, "{rel}: enough equations for a rank");
        let rank = |data: &[f64], cols: usize| {
            let mut a = nalgebra::DMatrix::from_row_slice(rows, cols, data);
            for mut c in a.column_iter_mut() {
                let size = c.norm();
                if size > 0.0 {
                    c /= size;
                }
            }
            let sv = a.singular_values();
            let top = sv.max();
            sv.iter().filter(|&&x| x > 1e-9 * top).count()
        };
        assert_eq!(
            rank(&stacked_y, nk),
            nb,
            "{rel}: the rank of Y over {} random states is not NB = {nb}",
            states.len()
        );
        assert_eq!(
            rank(&stacked_yb, nb),
            nb,
            "{rel}: Yb over random states has dependent columns"
        );
        let header = g.c_header();
        let name = &g.dynamics.model.name;
        assert!(
            header.contains(&format!("#define {name}_NB {nb}\n")),
            "{rel}: the header states NB = {nb}"
        );
    }

    /// The outputs of the seven [`KINEMATIC`] functions at a state, flattened.
    fn kinematic_programs(&self, s: &State) -> Vec<Vec<f64>> {
        KINEMATIC
            .iter()
            .map(|name| self.run(name, s, &[], &s.qdd).concat())
            .collect()
    }

    /// How many numbers one precision of the harness prints for [`KINEMATIC`].
    pub(super) fn kinematic_output_len(&self) -> usize {
        let s = &self.states(1)[0];
        self.kinematic_programs(s).iter().map(Vec::len).sum()
    }

    /// The C header's [`KINEMATIC`] outputs of one state (`double`, then `float`)
    /// against the programs, which the checks above test against the oracle, the
    /// differences and `inverse_dynamics`: `double` to [`TOL`], `float` to
    /// [`TOL_F32`] of each output's norm.
    pub(super) fn check_kinematic_outputs(&self, n: usize, s: &State, got: &[f64], exe: &Path) {
        let want = self.kinematic_programs(s);
        let total: usize = want.iter().map(Vec::len).sum();
        assert_eq!(got.len(), 2 * total, "{}: harness output", self.rel);
        let (double, single) = got.split_at(total);
        for (precision, values, tol) in [("", double, TOL), ("_f32", single, TOL_F32)] {
            let mut rest = values;
            for (name, want) in KINEMATIC.iter().zip(&want) {
                let (head, tail) = rest.split_at(want.len());
                rest = tail;
                let scale = want.iter().map(|x| x * x).sum::<f64>().sqrt().max(1.0);
                for (i, (&g, &w)) in head.iter().zip(want).enumerate() {
                    assert!(
                        (g - w).abs() <= tol * scale,
                        "{}, state {n}: the C header's {name}{precision}, value {i}: {g:e}, the program gives {w:e} ({})",
                        self.rel,
                        exe.display()
                    );
                }
            }
        }
    }
}
