//! Reference trajectory and desired states (`docs/model.md` section 4).
//!
//! Frames and units: positions in the NED Earth frame (x north, y east, z down) in m, time in s;
//! desired attitudes are Z-Y-X Euler angles `gamma_c = [phi_c, theta_c, psi_c]` (rad) of the
//! desired body frame (x forward, y right, z down); desired body rates in rad/s, desired body
//! velocities in m/s. 6-vectors use the crate order (angular part first).
//!
//! * [`trajectory`]: the position trajectory `zeta_c(t)` and its 1st..4th derivatives
//!   ([`Helix`], [`Line`], or any [`Trajectory`]; `eval2` gives two times at once); [`fourier`]: a line plus sinusoids per axis.
//! * [`jet`]: a 2nd-order truncated Taylor jet used to differentiate `gamma_c(t)` exactly.
//! * [`desired`]: [`ReferenceGenerator`], producing [`Desired`] (`x_c`, `y_c`, `ydot_c`, `R_c`,
//!   `Rdot_c`) in Frenet or level attitude mode.

pub mod desired;
pub mod fourier;
pub mod jet;
pub mod trajectory;

pub use desired::{AttitudeMode, Desired, ReferenceGenerator, XRef};
pub use fourier::{Fourier, Term};
pub use trajectory::{Derivs, Helix, Line, Trajectory};
