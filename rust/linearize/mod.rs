//! Linearisation of the plant: exact Jacobians by forward-mode dual numbers (docs/model.md
//! section 17).
//!
//! * [`scalar`]: the [`Scalar`] trait the generic plant is written against (`f64`, [`Dual`],
//!   [`Complex`]);
//! * [`dual`]: [`Dual`], a value with a fixed number of exact first partial derivatives;
//! * [`complex`]: [`Complex`], for complex-step derivatives (the tests' oracle);
//! * [`generic_plant`]: [`GenericPlant`], the plant's right-hand side of docs/model.md sections
//!   2, 3 and 11 (kinematics, `T(gamma, y) theta`, `N3`, `B(Q) u`, `M^-1`, the wind's ground
//!   velocity with shear, its turbulence and gust moment at a given time) generic over the
//!   scalar;
//! * [`jacobian`]: [`plant_jacobian`], `f`, `A = df/dx` (12 x 12) and `B = df/du` (12 x 6) in
//!   one dual evaluation.
//!
//! **Two code paths.** The generic plant is a separate implementation from the hot loop's
//! f64/lane code ([`crate::environment::plant_rhs`] and the closed loop), which is unchanged.
//! The test `f64_instantiation_equals_plant_rhs` (`rust/linearize/tests.rs`) shows that its
//! f64 instantiation equals `plant_rhs` to 1e-14 relative at random states, in still air and
//! in wind with shear and turbulence; the Jacobians are tested against central finite
//! differences of `plant_rhs` itself (1e-6 relative) and against complex-step derivatives of
//! the generic code (1e-12 relative).

pub mod complex;
pub mod dual;
pub mod generic_plant;
pub mod jacobian;
pub mod scalar;

#[cfg(test)]
mod tests;

pub use complex::Complex;
pub use dual::Dual;
pub use generic_plant::{rhs_f64, GenericPlant, WindAt};
pub use jacobian::{plant_jacobian, plant_jacobian_in, Mat12, Mat12x6, PlantJacobian, Vec12};
pub use scalar::Scalar;
