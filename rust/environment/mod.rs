//! The environment: wind with shear and turbulence, and the gust moment of the air-relative
//! plant (docs/model.md sections 11 and 11.1).
//!
//! Frames and units: NED (x north, y east, z down), m/s and m/s^2, altitude `h = -zeta_D` in
//! m, time in s. The wind is `w(t, zeta) = w_mean + w_shear (h - h_ref) + w_turb(t)`.
//!
//! * [`wind`]: the configuration, validation, and the cheap per-stage evaluation;
//! * [`sinusoids`]: turbulence as explicit sums of sinusoids (exact evaluation);
//! * [`dryden`]: the seeded Dryden realisation (MIL-F-8785C spectra);
//! * [`stepper`]: the fixed-step phasor evaluator for the RK4 stage times;
//! * [`rng`]: SplitMix64, the platform-independent seeded generator;
//! * [`gust`]: `G_w = [-(m r_G) x a_w; 0]`.

pub mod dryden;
pub mod gust;
pub mod rng;
pub mod sinusoids;
pub mod stepper;
pub mod wind;

pub use dryden::DrydenConfig;
pub use gust::{gust_moment, gust_moment_body};
pub use sinusoids::{Sinusoid, SinusoidSet, TurbSample, MAX_SINUSOIDS};
pub use stepper::{TurbulenceStepper, DEFAULT_RESYNC_EVERY};
pub use wind::{Turbulence, Wind, WindConfig};

#[cfg(test)]
mod tests;
