//! Airship 6-DOF dynamics (docs/model.md section 3): `M ydot = N1 + N2 + N3 + B u` with
//! `N1 + N2 = T(gamma, y) theta` (Coriolis/centripetal plus gravity-buoyancy couple),
//! aerodynamics `N3` and the input matrix `B`; the plant that integrates them.
//!
//! Body frame at the centre of volume (x forward, y right, z down); `y = [p, q, r, u, v, w]`
//! (rad/s, m/s); generalized forces ordered `[L, M, N, X, Y, Z]` (N m, N).
//!
//! The hot loop uses the row forms of [`rows`] and the shared [`PlantTerms`]; the dense forms
//! ([`coriolis_gravity`], [`l_mat`]) are their test oracles. Nothing here depends on a
//! controller.

pub mod aero;
pub mod coriolis;
pub mod input;
pub mod mass;
pub mod plant;
pub mod reg;
pub mod rows;
pub mod terms;

pub use aero::{aero_forces, AirData};
pub use coriolis::coriolis_gravity;
pub use input::{actuators, input_matrix};
pub use mass::{l_mat, mass_matrix};
pub use plant::Plant;
pub use reg::{Reg, REG_LEN};
pub use terms::PlantTerms;
