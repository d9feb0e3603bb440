//! The algebra every later stage computes in: exact rationals, the symbols of a
//! model, the trigonometric-polynomial normal form (products of sines and cosines
//! turned into sums, so equal expressions have equal forms), differentiation in
//! that form, and small exact linear algebra. It depends on no other stage.

pub mod calculus;
pub mod linear;
pub mod normal;
pub mod rational;
pub mod rotation;
pub mod short;
pub mod symbols;
