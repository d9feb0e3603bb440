//! The closed-form five-bar leg as balance-robot firmware computes it, so that a
//! test can hold the library's `P_leg` against the formulas that run on the robot.
//!
//! # The firmware's frame
//!
//! The rear hip motor `A` is the origin and the front one `E` is at `(l5, 0)`;
//! `x` points forwards and `y` points DOWN (towards the ground), and every angle
//! is `atan2(y, x)` in that frame, from the `+x` axis towards `+y`. The rear thigh
//! `AB` (length `l1`) is at `phi1`, the front thigh `ED` (`l4`) at `phi4`, the rear
//! shank `BC` (`l2`) at `phi2`, the front shank `DC` (`l3`) at `phi3`, `C` the
//! axle. The leg reaches from the hips' midpoint `(l5/2, 0)` to `C`: `L0` long, at
//! `phi0`, so a leg straight down is `phi0 = π/2`. Typical values: `phi1 ≈ 2.9`
//! (rear thigh backwards and a little down), `phi4 ≈ 0.2`.
//!
//! # This project's frame
//!
//! The hip midpoint is the origin, `x` forwards, `y` UP, and an angle `θ` is the
//! direction `(−sin θ, cos θ)`: from the upward vertical, counter-clockwise. So
//! `x = x_fw − l5/2`, `y = −y_fw`, and a direction at firmware angle `ψ` is at
//! `θ = −ψ − π/2` here (both ways: `ψ = −θ − π/2`), modulo 2π. The project's leg
//! (`[[leg]] from = "foot" to = "hip"`) points from `C` up to the hip, at `phi`
//! with `phi = π/2 − phi0` (the firmware's leg points the other way and is seen
//! in a mirrored frame, which together give this simple form).

// Each test binary that includes this module uses a different part of it.
#![allow(dead_code)]

use std::f64::consts::PI;

/// `x` wrapped into `(−π, π]`.
fn wrap(x: f64) -> f64 {
    let y = x.rem_euclid(2.0 * PI);
    if y > PI { y - 2.0 * PI } else { y }
}

/// The firmware's solution of the five-bar, all in its frame.
#[derive(Clone, Copy, Debug)]
pub struct FiveBar {
    pub phi2: f64,
    pub phi3: f64,
    /// The axle.
    pub c: [f64; 2],
    pub l0: f64,
    pub phi0: f64,
}

/// The classic forward kinematics: `C` from the circle through `B` and `D` by
/// the half-angle form of `A0 cos phi2 + B0 sin phi2 = C0`, the `+` root (the
/// axle below the knees' line, the mode the robot runs in).
pub fn five_bar(l1: f64, l2: f64, l3: f64, l4: f64, l5: f64, phi1: f64, phi4: f64) -> FiveBar {
    let (xb, yb) = (l1 * phi1.cos(), l1 * phi1.sin());
    let (xd, yd) = (l5 + l4 * phi4.cos(), l4 * phi4.sin());
    let lbd2 = (xd - xb).powi(2) + (yd - yb).powi(2);
    let a0 = 2.0 * l2 * (xd - xb);
    let b0 = 2.0 * l2 * (yd - yb);
    let c0 = l2 * l2 + lbd2 - l3 * l3;
    let phi2 = 2.0 * (b0 + (a0 * a0 + b0 * b0 - c0 * c0).sqrt()).atan2(a0 + c0);
    let (xc, yc) = (xb + l2 * phi2.cos(), yb + l2 * phi2.sin());
    let phi3 = (yc - yd).atan2(xc - xd);
    FiveBar {
        phi2,
        phi3,
        c: [xc, yc],
        l0: (xc - l5 / 2.0).hypot(yc),
        phi0: yc.atan2(xc - l5 / 2.0),
    }
}

/// `(L0, phi0)`, both in the firmware's convention.
pub fn virtual_leg(
    l1: f64,
    l2: f64,
    l3: f64,
    l4: f64,
    l5: f64,
    phi1: f64,
    phi4: f64,
) -> (f64, f64) {
    let s = five_bar(l1, l2, l3, l4, l5, phi1, phi4);
    (s.l0, s.phi0)
}

/// A direction's firmware angle `ψ` from this project's `θ`, in `(−π, π]`.
pub fn angle_to_firmware(theta: f64) -> f64 {
    wrap(-theta - PI / 2.0)
}

/// A direction's angle `θ` here from its firmware angle `ψ`, in `(−π, π]`.
pub fn angle_from_firmware(psi: f64) -> f64 {
    wrap(-psi - PI / 2.0)
}

/// The project's leg angle (`foot → hip`, from the upward vertical) from the
/// firmware's `phi0` (`hip → axle`, in its frame), in `(−π, π]`.
pub fn leg_angle_from_firmware(phi0: f64) -> f64 {
    wrap(PI / 2.0 - phi0)
}

/// The firmware's `phi0` from the project's leg angle, in `(−π, π]`.
pub fn leg_angle_to_firmware(phi: f64) -> f64 {
    wrap(PI / 2.0 - phi)
}

/// A point of the firmware's frame in this project's (`(x − l5/2, −y)`).
pub fn point_from_firmware(l5: f64, p: [f64; 2]) -> [f64; 2] {
    [p[0] - l5 / 2.0, -p[1]]
}
