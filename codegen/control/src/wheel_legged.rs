//! The balance controller of the wheel-legged robot of `model/wheel_legged.toml`,
//! end to end: for knee angles from folded to stretched, the balanced
//! equilibrium (body upright, the whole robot's centre of mass over the wheel's
//! contact point), the exact linearisation there, the LQR gain, a polynomial fit
//! of every gain over the leg length (what firmware interpolates), and the
//! nonlinear robot's recovery from a push. [`outputs`] is what `cargo xtask
//! regenerate` writes to `generated/control/`, from the model it has just derived.

use crate::balance::{BalanceError, Equilibrium, balance_on, gain_at};
use crate::evaluated::ModelRobot;
use crate::fit::{Polynomial, polyfit};
use crate::robot::Robot;
use crate::simulate::{Trajectory, rk4};
use crate::svg::{Chart, Series, render};
use lagrangen::internal::files::project::{Extra, Output};
use lagrangen::{Diagnostic, Error, ErrorKind, Generated, Provenance};
use nalgebra::{DMatrix, DVector};
use std::fmt::Write;

/// The model this design is for: `model/<MODEL>.toml`.
pub const MODEL: &str = "wheel_legged";

/// The state's names, `x = (q, q̇)`, in the model's order.
pub const STATE: [&str; 8] = [
    "phi_w",
    "th1",
    "th2",
    "th3",
    "phi_w_dot",
    "th1_dot",
    "th2_dot",
    "th3_dot",
];
/// The actuators, in the model's order.
pub const INPUTS: [&str; 3] = ["wheel_motor", "knee", "hip"];

/// The robot at the model file's values, in gravity (`a = (0, 9.81)`).
pub fn robot(g: &Generated) -> Result<ModelRobot, BalanceError> {
    ModelRobot::new(g, &[0.0, 9.81]).map_err(BalanceError::Model)
}

/// The distance from the axle to the hip at a knee angle.
pub fn leg_length(robot: &ModelRobot, knee: f64) -> Result<f64, BalanceError> {
    let (l1, l2) = (parameter(robot, "l1")?, parameter(robot, "l2")?);
    Ok((l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * knee.cos()).sqrt())
}

fn parameter(robot: &ModelRobot, name: &str) -> Result<f64, BalanceError> {
    robot.param(name).map_err(BalanceError::Model)
}

/// What the design is asked for.
#[derive(Clone, Debug)]
pub struct Settings {
    /// The knee angles of the schedule, from folded to stretched.
    pub knees: Vec<f64>,
    /// The state weight `Q` (8 × 8) and the input weight `R` (3 × 3).
    pub q_weight: DMatrix<f64>,
    pub r_weight: DMatrix<f64>,
    /// The degree of the gains' polynomials in the leg length.
    pub fit_degree: usize,
    /// The push: an initial body pitch away from upright, in degrees.
    pub push_degrees: f64,
    /// How long the push response is simulated, and the RK4 step.
    pub duration: f64,
    pub step: f64,
}

impl Default for Settings {
    /// Twelve knee angles from 2.6 rad (folded) to 0.3 rad (stretched); Bryson's
    /// rule for the weights: 1 / (the largest acceptable value)², with 1 rad of
    /// wheel angle (5 cm), 0.1 rad of each joint, 10 rad/s of wheel speed,
    /// 1 rad/s of each joint rate and 2 N·m of each motor; cubic fits; 10°.
    fn default() -> Settings {
        let largest_state = [1.0, 0.1, 0.1, 0.1, 10.0, 1.0, 1.0, 1.0];
        let largest_input = [2.0, 2.0, 2.0];
        Settings {
            knees: (0..12)
                .map(|i| 2.6 - (2.6 - 0.3) * i as f64 / 11.0)
                .collect(),
            q_weight: DMatrix::from_diagonal(&DVector::from_iterator(
                8,
                largest_state.iter().map(|x: &f64| 1.0 / (x * x)),
            )),
            r_weight: DMatrix::from_diagonal(&DVector::from_iterator(
                3,
                largest_input.iter().map(|x: &f64| 1.0 / (x * x)),
            )),
            fit_degree: 3,
            push_degrees: 10.0,
            duration: 4.0,
            step: 1e-3,
        }
    }
}

/// One point of the schedule.
#[derive(Clone, Debug)]
pub struct Scheduled {
    pub knee: f64,
    pub leg_length: f64,
    pub equilibrium: Equilibrium,
    /// `K`, 3 × 8: `u = u_eq − K (x − x_eq)`.
    pub gain: DMatrix<f64>,
}

/// The whole design.
pub struct Design {
    pub settings: Settings,
    /// The model the design was made from, named in every file it writes.
    pub provenance: Provenance,
    /// The wheel's radius `R` in metres, for the wheel's travel.
    pub wheel_radius: f64,
    pub points: Vec<Scheduled>,
    /// For each gain `K[i][j]`, row-major, its polynomial in the leg length.
    pub fits: Vec<Polynomial>,
    /// The largest difference between a gain and its polynomial at the schedule's
    /// points, relative to that gain's largest magnitude.
    pub fit_error: f64,
    /// The push response at each point, from the pitch `push_degrees` away.
    pub pushes: Vec<Trajectory>,
}

/// The equilibrium at a knee angle: `phi_w = 0`, the shank at `th1`, the body
/// upright (`th1 + th2 + th3 = 0`), `th1` found so that the robot balances.
pub fn equilibrium_at(robot: &dyn Robot, knee: f64) -> Result<Equilibrium, BalanceError> {
    let shape = move |th1: f64| DVector::from_column_slice(&[0.0, th1, knee, -th1 - knee]);
    balance_on(robot, &shape, -1.5, 1.5).map(|(_, eq)| eq)
}

/// The feedback `u = u_eq − K (x − x_eq)` about an equilibrium.
pub fn feedback(
    eq: &Equilibrium,
    gain: &DMatrix<f64>,
) -> impl Fn(&DVector<f64>, &DVector<f64>) -> DVector<f64> {
    let (q_eq, u_eq, k) = (eq.q.clone(), eq.u.clone(), gain.clone());
    move |q: &DVector<f64>, qd: &DVector<f64>| {
        let mut dx = DVector::zeros(q.len() + qd.len());
        dx.rows_mut(0, q.len()).copy_from(&(q - &q_eq));
        dx.rows_mut(q.len(), qd.len()).copy_from(qd);
        &u_eq - &k * dx
    }
}

/// The nonlinear robot under `u = u_eq − K (x − x_eq)` from the body pitched
/// `degrees` away from upright, at rest.
pub fn push_response(
    robot: &dyn Robot,
    eq: &Equilibrium,
    gain: &DMatrix<f64>,
    degrees: f64,
    duration: f64,
    step: f64,
) -> Trajectory {
    let mut q = eq.q.clone();
    q[3] += degrees.to_radians();
    let control = feedback(eq, gain);
    let fd =
        |q: &DVector<f64>, qd: &DVector<f64>, u: &DVector<f64>| robot.forward_dynamics(q, qd, u);
    rk4(&fd, &control, q, DVector::zeros(4), step, duration, 10)
}

/// The body's pitch, `th1 + th2 + th3`.
pub fn pitch(q: &DVector<f64>) -> f64 {
    q[1] + q[2] + q[3]
}

/// Whether `g` is the model this design is for.
pub fn applies(g: &Generated) -> bool {
    g.dynamics.model.name == MODEL
}

/// The files the design of `g` gives for `generated/control/`, as a diagnostic
/// naming the model file when the design fails.
pub fn outputs(g: &Generated) -> Result<Vec<Output>, Error> {
    let d = design(g, Settings::default()).map_err(|e| {
        Error::from(Diagnostic::new(
            ErrorKind::Model,
            format!("{}: the balance design: {e}", g.provenance().model_path),
        ))
    })?;
    Ok(d.files()
        .into_iter()
        .map(|(name, contents)| Output {
            path: format!("generated/control/{name}"),
            contents,
        })
        .collect())
}

/// The design as a stage of `cargo xtask regenerate`.
pub const STAGE: Extra<'static> = Extra {
    stage: "control design",
    applies: &applies,
    render: &outputs,
};

/// Runs the design on the model file's values.
pub fn design(g: &Generated, settings: Settings) -> Result<Design, BalanceError> {
    design_with(&robot(g)?, g.provenance(), settings)
}

/// Runs the design on a robot (the model at any parameter values).
pub fn design_with(
    robot: &ModelRobot,
    provenance: Provenance,
    settings: Settings,
) -> Result<Design, BalanceError> {
    let mut points = Vec::new();
    for &knee in &settings.knees {
        let equilibrium = equilibrium_at(robot, knee)?;
        let gain = gain_at(robot, &equilibrium, &settings.q_weight, &settings.r_weight)?;
        points.push(Scheduled {
            knee,
            leg_length: leg_length(robot, knee)?,
            equilibrium,
            gain,
        });
    }
    let lengths: Vec<f64> = points.iter().map(|s| s.leg_length).collect();
    let mut fits = Vec::new();
    let mut fit_error: f64 = 0.0;
    for i in 0..3 {
        for j in 0..8 {
            let values: Vec<f64> = points.iter().map(|s| s.gain[(i, j)]).collect();
            let c =
                polyfit(&lengths, &values, settings.fit_degree).ok_or(BalanceError::Schedule(
                    "the schedule has fewer distinct leg lengths than the fit has coefficients",
                ))?;
            let scale = values
                .iter()
                .fold(0.0_f64, |m, v| m.max(v.abs()))
                .max(1e-300);
            for (&l, &v) in lengths.iter().zip(&values) {
                fit_error = fit_error.max((c.eval(l) - v).abs() / scale);
            }
            fits.push(c);
        }
    }
    let pushes = points
        .iter()
        .map(|s| {
            push_response(
                robot,
                &s.equilibrium,
                &s.gain,
                settings.push_degrees,
                settings.duration,
                settings.step,
            )
        })
        .collect();
    Ok(Design {
        settings,
        provenance,
        wheel_radius: parameter(robot, "R")?,
        points,
        fits,
        fit_error,
        pushes,
    })
}

/// Seven significant digits, in a form C, Rust and Python all read: more than a
/// gain needs, few enough that the last bit of a sine on another machine does
/// not change the committed text.
fn sig(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    format!("{x:.6e}")
}

/// Four decimals, without a negative zero.
fn fixed(x: f64) -> String {
    let s = format!("{x:.4}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

impl Design {
    /// The gains at a leg length from the fitted polynomials, 3 × 8.
    pub fn fitted_gain(&self, leg_length: f64) -> DMatrix<f64> {
        DMatrix::from_fn(3, 8, |i, j| self.fits[i * 8 + j].eval(leg_length))
    }

    /// The files of the design, relative to `generated/control/`.
    pub fn files(&self) -> Vec<(&'static str, String)> {
        vec![
            ("wheel_legged_lqr.md", self.markdown()),
            ("wheel_legged_lqr.h", self.c_header()),
            ("wheel_legged_gains.svg", self.gains_svg()),
            ("wheel_legged_push.svg", self.push_svg()),
        ]
    }

    fn markdown(&self) -> String {
        let s = &self.settings;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "{}# Wheel-legged robot: LQR balance gains over the leg length\n\n\
             For each knee angle, the balanced equilibrium (body upright, `th1 + th2 + th3 = 0`, the whole\n\
             robot's centre of mass over the wheel's contact point, `phi_w = 0`), the exact linearisation\n\
             `linearize` there, and the gain `K` of the continuous-time LQR problem with\n\
             `Q = diag({})` and `R = diag({})`. The controller is `u = u_eq − K (x − x_eq)` with\n\
             `x = (q, q̇)`, `q = (phi_w, th1, th2, th3)`, `u = (wheel_motor, knee, hip)` in N·m.\n",
            self.provenance.markdown(),
            (0..8)
                .map(|i| sig(s.q_weight[(i, i)]))
                .collect::<Vec<_>>()
                .join(", "),
            (0..3)
                .map(|i| sig(s.r_weight[(i, i)]))
                .collect::<Vec<_>>()
                .join(", "),
        );
        let _ = writeln!(
            out,
            "## Equilibria\n\n| knee [rad] | leg length [m] | th1 [rad] | u_eq wheel_motor | u_eq knee | u_eq hip |\n| ---: | ---: | ---: | ---: | ---: | ---: |"
        );
        for p in &self.points {
            let e = &p.equilibrium;
            let _ = writeln!(
                out,
                "| {:.4} | {:.4} | {} | {} | {} | {} |",
                p.knee,
                p.leg_length,
                sig(e.q[1]),
                sig(e.u[0]),
                sig(e.u[1]),
                sig(e.u[2])
            );
        }
        for (i, input) in INPUTS.iter().enumerate() {
            let _ = writeln!(out, "\n## Gains of `{input}` (row {i} of K)\n");
            let _ = writeln!(out, "| leg length [m] | {} |", STATE.join(" | "));
            let _ = writeln!(out, "| ---: |{}", " ---: |".repeat(8));
            for p in &self.points {
                let row: Vec<String> = (0..8).map(|j| sig(p.gain[(i, j)])).collect();
                let _ = writeln!(out, "| {:.4} | {} |", p.leg_length, row.join(" | "));
            }
        }
        let _ = writeln!(
            out,
            "\n## Polynomial fit\n\nEach gain `K[i][j](L) = c0 + c1 s + … + c{d} s^{d}` in `s = (L − {}) / {}`: the leg length `L`\n\
             in metres, scaled to [−1, 1] over the schedule. Least squares through its {} points; the\n\
             largest difference from a scheduled gain is {:.2} % of that gain's largest magnitude.\n\
             `wheel_legged_lqr.h` evaluates them.\n",
            sig(self.fits[0].center),
            sig(self.fits[0].scale),
            self.points.len(),
            100.0 * self.fit_error,
            d = s.fit_degree,
        );
        let header: Vec<String> = (0..=s.fit_degree).map(|k| format!("c{k}")).collect();
        let _ = writeln!(
            out,
            "| gain | {} |\n| --- |{}",
            header.join(" | "),
            " ---: |".repeat(s.fit_degree + 1)
        );
        for (n, c) in self.fits.iter().enumerate() {
            let cs: Vec<String> = c.c.iter().map(|&x| sig(x)).collect();
            let _ = writeln!(
                out,
                "| K[{}][{}] {} ← {} | {} |",
                n / 8,
                n % 8,
                INPUTS[n / 8],
                STATE[n % 8],
                cs.join(" | ")
            );
        }
        let _ = writeln!(
            out,
            "\n## The push\n\nThe nonlinear robot (`forward_dynamics`, RK4 at {} ms for {} s) under the scheduled gain, from\n\
             rest with the body pitched {}° from upright:\n\n| leg length [m] | largest pitch after 1 s [°] | pitch at {} s [°] | largest wheel travel [m] |\n| ---: | ---: | ---: | ---: |",
            s.step * 1e3,
            s.duration,
            s.push_degrees,
            s.duration,
        );
        for (p, tr) in self.points.iter().zip(&self.pushes) {
            let pitch_deg: Vec<f64> = tr.q.iter().map(|q| pitch(q).to_degrees()).collect();
            let after =
                tr.t.iter()
                    .zip(&pitch_deg)
                    .filter(|(t, _)| **t >= 1.0)
                    .fold(0.0_f64, |m, (_, p)| m.max(p.abs()));
            let travel =
                tr.q.iter()
                    .fold(0.0_f64, |m, q| m.max((q[0] * self.wheel_radius).abs()));
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} |",
                fixed(p.leg_length),
                fixed(after),
                fixed(pitch_deg.last().copied().unwrap_or(0.0)),
                fixed(travel)
            );
        }
        out.push_str("\n![The gains over the leg length](wheel_legged_gains.svg)\n\n![The pitch after a push](wheel_legged_push.svg)\n");
        out
    }

    fn c_header(&self) -> String {
        let d = self.settings.fit_degree;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "/* {}\n * {}\n \
             * The LQR balance gains of the wheel-legged robot as cubic polynomials in the leg\n \
             * length L [m] (the distance from the axle to the hip), fitted over {:.4} m to {:.4} m;\n \
             * see wheel_legged_lqr.md. K is row-major 3 x 8: u = u_eq - K (x - x_eq), with\n \
             * x = (phi_w, th1, th2, th3, their rates) and u = (wheel_motor, knee, hip). Each gain\n \
             * is c0 + c1 s + ... in s = (L - WHEEL_LEGGED_LQR_L_CENTER) / WHEEL_LEGGED_LQR_L_SCALE.\n \
             * Operations per call: {} add, {} mul, 1 div. */\n\
             #ifndef WHEEL_LEGGED_LQR_H\n#define WHEEL_LEGGED_LQR_H\n\n\
             #define WHEEL_LEGGED_LQR_DEGREE {d}\n\
             #define WHEEL_LEGGED_LQR_L_CENTER {}\n\
             #define WHEEL_LEGGED_LQR_L_SCALE {}\n",
            self.provenance.lines()[0],
            self.provenance.lines()[1],
            self.points
                .iter()
                .map(|p| p.leg_length)
                .fold(f64::INFINITY, f64::min),
            self.points.iter().map(|p| p.leg_length).fold(0.0, f64::max),
            24 * d + 1,
            24 * d,
            sig(self.fits[0].center),
            sig(self.fits[0].scale),
        );
        for (ty, suffix, lit) in [("double", "", ""), ("float", "_f32", "f")] {
            let _ = writeln!(
                out,
                "\nstatic inline void wheel_legged_lqr_gains{suffix}({ty} L, {ty} K[24]) {{"
            );
            let _ = writeln!(out, "    static const {ty} c[24][{}] = {{", d + 1);
            for c in &self.fits {
                let cs: Vec<String> = c.c.iter().map(|&x| format!("{}{lit}", sig(x))).collect();
                let _ = writeln!(out, "        {{{}}},", cs.join(", "));
            }
            let _ = writeln!(
                out,
                "    }};\n    const {ty} s = (L - ({ty})WHEEL_LEGGED_LQR_L_CENTER) / ({ty})WHEEL_LEGGED_LQR_L_SCALE;"
            );
            // Unrolled, like every emitted function: no loop, no branch.
            for n in 0..24 {
                let mut horner = format!("c[{n}][{d}]");
                for k in (0..d).rev() {
                    horner = format!("{horner} * s + c[{n}][{k}]");
                    if k > 0 {
                        horner = format!("({horner})");
                    }
                }
                let _ = writeln!(out, "    K[{n}] = {horner};");
            }
            out.push_str("}\n");
        }
        out.push_str("\n#endif /* WHEEL_LEGGED_LQR_H */\n");
        out
    }

    fn gains_svg(&self) -> String {
        let charts: Vec<Chart> = INPUTS
            .iter()
            .enumerate()
            .map(|(i, input)| Chart {
                title: format!("K of {input}"),
                x_label: "leg length [m]".into(),
                y_label: "gain [N·m per rad or rad/s]".into(),
                series: STATE
                    .iter()
                    .enumerate()
                    .map(|(j, name)| Series {
                        label: (*name).into(),
                        points: self
                            .points
                            .iter()
                            .map(|p| (p.leg_length, p.gain[(i, j)]))
                            .collect(),
                    })
                    .collect(),
            })
            .collect();
        render(&charts, 3, &self.provenance)
    }

    fn push_svg(&self) -> String {
        let every = (self.points.len() / 4).max(1);
        let chosen: Vec<usize> = (0..self.points.len()).step_by(every).collect();
        let series = |value: &dyn Fn(&DVector<f64>) -> f64| -> Vec<Series> {
            chosen
                .iter()
                .map(|&n| Series {
                    label: format!("L = {:.3} m", self.points[n].leg_length),
                    points: self.pushes[n]
                        .t
                        .iter()
                        .zip(&self.pushes[n].q)
                        .map(|(&t, q)| (t, value(q)))
                        .collect(),
                })
                .collect()
        };
        let r = self.wheel_radius;
        render(
            &[
                Chart {
                    title: format!("Body pitch after a {}° push", self.settings.push_degrees),
                    x_label: "time [s]".into(),
                    y_label: "pitch [°]".into(),
                    series: series(&|q| pitch(q).to_degrees()),
                },
                Chart {
                    title: "Wheel travel".into(),
                    x_label: "time [s]".into(),
                    y_label: "x [m]".into(),
                    series: series(&|q| -r * q[0]),
                },
            ],
            2,
            &self.provenance,
        )
    }
}
