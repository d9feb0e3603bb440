//! A robot as the design needs it: its forward dynamics, linearisation,
//! actuation and field force at given values, over `DVector`s, implemented for a
//! generated module by [`robot!`](crate::robot!).

use nalgebra::{DMatrix, DVector};

/// What the controller design reads from a model's generated module, with its
/// coefficients and field fixed.
pub trait Robot {
    /// The number of generalized coordinates.
    fn nq(&self) -> usize;
    /// The number of actuator inputs.
    fn nu(&self) -> usize;
    /// `q̈ = M⁻¹ (B u − C − G a)`.
    fn forward_dynamics(
        &self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        u: &DVector<f64>,
    ) -> DVector<f64>;
    /// `(A, Bx)` of `ẋ = f(x, u)`, `x = (q, q̇)`.
    fn linearize(
        &self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        u: &DVector<f64>,
    ) -> (DMatrix<f64>, DMatrix<f64>);
    /// `B(q)`, `nq × nu`.
    fn actuation(&self, q: &DVector<f64>) -> DMatrix<f64>;
    /// `G(q) a`: the generalized force the field exerts at rest.
    fn field_force(&self, q: &DVector<f64>) -> DVector<f64>;
}

/// Implements [`Robot`] for a generated module:
/// `robot!(pub struct WheelLegged for wheel_legged);` declares `WheelLegged { k, a }`
/// (the lumped coefficients and the field vector `a`). Prescribed coordinates,
/// if the model has any, are held at zero.
#[macro_export]
macro_rules! robot {
    ($(#[$attr:meta])* $vis:vis struct $name:ident for $m:ident) => {
        $(#[$attr])*
        $vis struct $name {
            /// The lumped coefficients, from `coeffs(&params)`.
            pub k: $m::Coeffs<f64>,
            /// The field and base-acceleration vector `a`.
            pub a: $crate::nalgebra::SVector<f64, { $m::NA }>,
        }

        impl $crate::Robot for $name {
            fn nq(&self) -> usize {
                $m::NQ
            }
            fn nu(&self) -> usize {
                $m::NU
            }
            fn forward_dynamics(
                &self,
                q: &$crate::nalgebra::DVector<f64>,
                qd: &$crate::nalgebra::DVector<f64>,
                u: &$crate::nalgebra::DVector<f64>,
            ) -> $crate::nalgebra::DVector<f64> {
                use $crate::nalgebra::{DVector, SVector};
                let none = SVector::<f64, { $m::NR }>::zeros();
                let qdd = $m::forward_dynamics(
                    &self.k,
                    &SVector::from_column_slice(q.as_slice()),
                    &SVector::from_column_slice(qd.as_slice()),
                    &SVector::from_column_slice(u.as_slice()),
                    &none,
                    &none,
                    &self.a,
                );
                DVector::from_column_slice(qdd.as_slice())
            }
            fn linearize(
                &self,
                q: &$crate::nalgebra::DVector<f64>,
                qd: &$crate::nalgebra::DVector<f64>,
                u: &$crate::nalgebra::DVector<f64>,
            ) -> ($crate::nalgebra::DMatrix<f64>, $crate::nalgebra::DMatrix<f64>) {
                use $crate::nalgebra::{DMatrix, SVector};
                let none = SVector::<f64, { $m::NR }>::zeros();
                let (_, a, bx) = $m::linearize(
                    &self.k,
                    &SVector::from_column_slice(q.as_slice()),
                    &SVector::from_column_slice(qd.as_slice()),
                    &SVector::from_column_slice(u.as_slice()),
                    &none,
                    &none,
                    &self.a,
                );
                (
                    DMatrix::from_column_slice($m::NX, $m::NX, a.as_slice()),
                    DMatrix::from_column_slice($m::NX, $m::NU, bx.as_slice()),
                )
            }
            fn actuation(&self, q: &$crate::nalgebra::DVector<f64>) -> $crate::nalgebra::DMatrix<f64> {
                use $crate::nalgebra::{DMatrix, SVector};
                let none = SVector::<f64, { $m::NR }>::zeros();
                let b = $m::actuation(&self.k, &SVector::from_column_slice(q.as_slice()), &none);
                DMatrix::from_column_slice($m::NQ, $m::NU, b.as_slice())
            }
            fn field_force(&self, q: &$crate::nalgebra::DVector<f64>) -> $crate::nalgebra::DVector<f64> {
                use $crate::nalgebra::{DVector, SVector};
                let none = SVector::<f64, { $m::NR }>::zeros();
                let g = $m::gravity(&self.k, &SVector::from_column_slice(q.as_slice()), &none);
                DVector::from_column_slice((g * self.a).as_slice())
            }
        }
    };
}
