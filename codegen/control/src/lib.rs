//! LQR design and simulation on the modules lagrangen generates: a Riccati
//! solver ([`riccati`]), balanced equilibria of underactuated robots
//! ([`balance`]), fixed-step simulation ([`simulate`]), polynomial gain fits
//! ([`fit`]) and SVG line charts ([`svg`]), put together for the wheel-legged
//! robot in [`wheel_legged`] (`cargo xtask lqr`).

pub mod balance;
pub mod files;
pub mod fit;
pub mod riccati;
pub mod robot;
pub mod simulate;
pub mod svg;
pub mod wheel_legged;

pub use nalgebra;
pub use robot::Robot;
