//! Actuators with limits and lag (docs/model.md section 10).
//!
//! The controller computes a command `u_cmd`; the physical actuators are
//! `a = [F_1, F_2, mu_1, mu_2, delta_R, delta_E]` (thrusts in N, vectoring angles, rudder and
//! elevator in rad), related to the input vector by
//! `u(a) = [F_1 cos mu_1, F_2 cos mu_2, F_1 sin mu_1, F_2 sin mu_2, delta_R, delta_E]`,
//! `F_i = hypot(u_i, u_{i+2})`, `mu_i = atan2(u_{i+2}, u_i)`. Sign conventions are those of
//! the input matrix `B` (docs/model.md section 3.6): `mu_i = 0` thrusts along the propeller's
//! horizontal axis, `mu_i = pi/2` along +z body (down).
//!
//! * [`config`]: the configuration (each limit optional, per-channel lag and rate limit,
//!   `adapt_when_saturated`) and its validation;
//! * [`limits`]: angle wrapping and the vectoring arc's nearer-bound clamp;
//! * [`model`]: the validated model: `sat`, the lag derivatives, the applied input, flags;
//! * `fast`: the lag derivatives of every channel lagged over the whole circle on two-lane
//!   values (x86-64; the same bits as the general code).
//!
//! Component-wise clamping in physical space is the allocation under saturation (a choice,
//! see docs/realism.md).

pub mod config;
#[cfg(target_arch = "x86_64")]
mod fast;
pub mod limits;
pub mod model;

pub use config::{ActuatorConfig, AdaptWhenSaturated, ChannelDynamics, VectoringRange};
pub use model::{
    input_of, Actuators, Flags, CHANNEL_NAMES, ELEVATOR, F1, F2, F_EPS_FRACTION, F_EPS_UNLIMITED_N,
    MU1, MU2, RUDDER,
};

#[cfg(test)]
mod tests;
#[cfg(test)]
mod validation_tests;
