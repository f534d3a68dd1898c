//! stratotrack: closed-loop simulation of stratospheric-airship trajectory tracking with the
//! immersion-and-invariance (non-certainty-equivalence) adaptive controller and a PID baseline.
//!
//! Conventions (`docs/model.md` section 1): Earth frame NED (x north, y east, z down), body frame
//! at the centre of volume (x forward, y right, z down), SI units, angles in radians.
//! `x = [phi, theta, psi, xN, yE, zD]`, `y = [p, q, r, u, v, w]`; every 6-vector and 6x6 matrix
//! uses this order (attitude / angular part first).
//!
//! The physics modules are free of pyo3; the Python binding lives in `python/` behind the
//! `python` feature.

pub mod actuation;
pub mod control;
pub mod dynamics;
pub mod environment;
pub mod error;
pub mod fastmath;
pub mod integrator;
pub mod kinematics;
pub mod linearize;
pub mod params;
pub mod reference;
pub mod scenario;
pub mod simd;
pub mod simulator;
#[cfg(test)]
mod test_util;

#[cfg(feature = "python")]
mod python;

pub use error::SimError;

/// Fixed-size aliases used throughout the crate.
pub type Vec3 = nalgebra::Vector3<f64>;
pub type Vec6 = nalgebra::Vector6<f64>;
pub type Vec8 = nalgebra::SVector<f64, 8>;
pub type Mat3 = nalgebra::Matrix3<f64>;
pub type Mat6 = nalgebra::Matrix6<f64>;
pub type Mat68 = nalgebra::SMatrix<f64, 6, 8>;
pub type Mat8 = nalgebra::SMatrix<f64, 8, 8>;
