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
//!
//! Use in a fixed-step RK4 loop (no allocation per step):
//!
//! ```
//! # use stratotrack::environment::*;
//! # use stratotrack::Vec3;
//! let wind = Wind::new(&WindConfig {
//!     mean_m_s: Vec3::new(5.0, 0.0, 0.0),
//!     turbulence: Turbulence::Dryden(DrydenConfig::stratosphere(12.0)),
//!     ..WindConfig::default()
//! })
//! .unwrap();
//! let dt = 0.01;
//! let mut turb = wind.stepper(0.0, 0.5 * dt).unwrap().expect("has turbulence");
//! for _step in 0..10 {
//!     let at_t = turb.current(); // the stage at t (stage 1)
//!     let (at_half, at_full) = turb.advance2(); // t + h/2 (stages 2, 3) and t + h (stage 4)
//!     // In each stage's right-hand side, with the stage's zeta and zetadot:
//!     let (zeta, zetadot) = (Vec3::new(0.0, 0.0, -20_000.0), Vec3::new(10.0, 0.0, 0.0));
//!     let w = wind.velocity(&at_half, &zeta);
//!     let wdot = wind.rate(&at_half, &zetadot);
//!     # let _ = (at_t, at_full, w, wdot);
//! }
//! ```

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
mod dryden_tests;
#[cfg(test)]
mod tests;
