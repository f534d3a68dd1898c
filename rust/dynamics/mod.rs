//! Airship 6-DOF dynamics (spec section 3): `M ydot = N1 + N2 + N3 + B u` with
//! `N1 + N2 = T(gamma, y) theta` (Coriolis/centripetal plus gravity-buoyancy couple),
//! aerodynamics `N3` and the input matrix `B`.
//!
//! Body frame at the centre of volume (x forward, y right, z down); `y = [p, q, r, u, v, w]`
//! (rad/s, m/s); generalized forces ordered `[L, M, N, X, Y, Z]` (N m, N).

pub mod aero;
pub mod coriolis;
pub mod input;
pub mod mass;

pub use aero::{aero_forces, AirData};
pub use coriolis::coriolis_gravity;
pub use input::{actuators, input_matrix};
pub use mass::{l_mat, mass_matrix};
