//! The environment: the air the airship moves in (docs/model.md sections 11 and 11.1).
//!
//! * [`Environment`] (this file): the seam every environment model implements;
//! * [`still_air`]: [`StillAir`], the paper's: no wind;
//! * [`air_relative`]: the wind field as an [`Environment`]: the air-relative plant;
//! * [`plant_rhs`]: the plant's derivative at a given input in any environment (the model as
//!   a function, for trim and linearisation);
//! * the wind field itself: [`wind_field`] (the configuration, validation, and the cheap
//!   per-stage evaluation; `w(t, zeta) = w_mean + w_shear (h - h_ref) + w_turb(t)`),
//!   [`sinusoids`] (turbulence as explicit sums of sinusoids, exact evaluation), [`dryden`]
//!   (the seeded Dryden realisation, MIL-F-8785C spectra), [`turbulence_stepper`] (the
//!   fixed-step phasor evaluator for the RK4 stage times), [`rng`] (SplitMix64, the
//!   platform-independent seeded generator) and [`gust`] (`G_w = [-(m r_G) x a_w; 0]`).
//!
//! Still air leaves the plant of docs/model.md section 3 as it is: the integrated body
//! velocity is the airspeed vector and the ground-relative one alike. With wind (docs/model.md
//! section 11) the plant integrates the air-relative velocity `y_r`; the controller sees the
//! ground-relative `y = [omega; v_r + R_g^T w]`, aerodynamics and `B` see `y_r`, and the
//! plant's equation gains the wind's terms. Frames and units: NED (x north, y east, z down),
//! m/s and m/s^2, altitude `h = -zeta_D` in m, time in s.
//!
//! An environment splits its work in two: the part that depends on time only is evaluated once
//! per stage time by the step loop (like the reference: [`Environment::Stage`], advanced step by
//! step with [`Environment::advance`], so that a turbulence realisation can rotate phasors
//! instead of calling sin/cos), and the part that depends on the state is evaluated in the
//! right-hand side ([`Environment::ground_velocity`], [`Environment::plant_ydot`]).
//!
//! Adding an environment model: a new file here with a type implementing [`Environment`], its
//! export below, and one line in the registry (`rust/simulator/registry.rs`).

pub mod air_relative;
pub mod dryden;
pub mod gust;
pub mod plant_rhs;
pub mod rng;
pub mod sinusoids;
pub mod still_air;
pub mod turbulence_stepper;
pub mod wind_field;

pub use dryden::{DrydenConfig, HULL_LENGTH_M};
pub use gust::{gust_moment, gust_moment_body};
pub use sinusoids::{Sinusoid, SinusoidSet, TurbSample, MAX_SINUSOIDS};
pub use still_air::StillAir;
pub use turbulence_stepper::{TurbulenceStepper, DEFAULT_RESYNC_EVERY};
pub use wind_field::{Turbulence, Wind, WindConfig};

#[cfg(test)]
mod dryden_hull_tests;
#[cfg(test)]
mod dryden_tests;
#[cfg(test)]
mod wind_tests;

use std::fmt::Debug;

use crate::dynamics::rows::Rows;
use crate::dynamics::Plant;
use crate::error::SimError;
use crate::kinematics::Kinematics;
use crate::simd::Lane4;
use crate::{Vec3, Vec6};

/// An environment model (see the module documentation).
pub trait Environment: Debug + Clone + Send + Sync {
    /// What the step loop evaluates once per stage time.
    type Stage: Copy + Debug + Send + Sync;
    /// Per-run state of the fixed-step evaluation.
    type Stepper;
    /// What [`Environment::ground_velocity`] passes on to [`Environment::plant_ydot`].
    type Local: Copy;

    /// The stage at any time (exact; for the start of a run, records and variable steps).
    fn stage_at(&self, t_s: f64) -> Self::Stage;

    /// The fixed-step evaluator of a run with step `dt_s` starting at t = 0.
    fn stepper(&self, dt_s: f64) -> Result<Self::Stepper, SimError>;

    /// The stages at `t_k + dt/2` and `t_k + dt` of step `k` (called for k = 0, 1, 2, ...).
    fn advance(&self, st: &mut Self::Stepper, k: usize) -> (Self::Stage, Self::Stage);

    /// The stepper after `k` steps of `dt_s` from t = 0 ([`Environment::stepper`], then
    /// [`Environment::advance`] for steps `0..k`) and the stage at `t_k` the last step gave
    /// (none for k = 0): the same bits. This default takes the `k` steps; an environment
    /// may seek in a time that does not grow with `k` (a snapshot's restore).
    fn seek(&self, dt_s: f64, k: usize) -> Result<(Self::Stepper, Option<Self::Stage>), SimError> {
        let mut st = self.stepper(dt_s)?;
        let mut last = None;
        for j in 0..k {
            last = Some(self.advance(&mut st, j).1);
        }
        Ok((st, last))
    }

    /// The ground-relative body velocity at plant state `x`, air-relative body velocity
    /// `y_air` and kinematics `kin` (of `x` and `y_air`'s `omega`).
    fn ground_velocity(
        &self,
        stage: &Self::Stage,
        x: &Vec6,
        y_air: &Vec6,
        kin: &Kinematics,
    ) -> (Vec6, Self::Local);

    /// The wind at stage `stage` and plant state `x` (NED, m/s; for the record).
    fn wind_m_s(&self, _stage: &Self::Stage, _x: &Vec6) -> Vec3 {
        Vec3::zeros()
    }

    /// The time derivative of the wind's time-dependent part at stage `stage` (NED, m/s^2;
    /// for the diagnosis of a failed run, `crate::simulator::checks`).
    fn wind_rate_m_s2(&self, _stage: &Self::Stage) -> Vec3 {
        Vec3::zeros()
    }

    /// `d y_air / dt` for the body wrench `wrench` (N3 + B u at the air data of `y_air`);
    /// `t_rows` is `T(gamma, y)` at the ground-relative `y` (the controller's), `xdot` the
    /// kinematics `R y`.
    #[allow(clippy::too_many_arguments)]
    fn plant_ydot<V: Lane4>(
        &self,
        plant: &Plant,
        local: &Self::Local,
        kin: &Kinematics,
        t_rows: &Rows<V>,
        y_air: &Vec6,
        xdot: &Vec6,
        wrench: &Vec6,
    ) -> Vec6;
}
