//! The controller seam: what every closed-loop controller provides to the simulator.
//!
//! A controller reads the tracking context of one right-hand-side evaluation
//! ([`TrackingContext`]: kinematics, `T(gamma, y)`, the errors `z1 = x - x_c`,
//! `z2 = R y - R_c y_c`, docs/model.md section 5) and its own states, writes their time
//! derivative and returns a [`Command`] for the actuation. Its states sit in the closed loop's
//! state vector right after the twelve plant states ([`crate::simulator::layout`]).
//!
//! Adding a controller: a new file in `control/` with a type implementing [`Controller`], its
//! export in `control/mod.rs`, a variant of [`crate::scenario::ControllerConfig`], and one line
//! in the registry (`rust/simulator/registry.rs`). Nothing in the step loop changes.

use std::fmt::Debug;

use crate::control::TrackingContext;
use crate::simd::Lane4;
use crate::{Vec6, Vec8};

/// What a controller asks of the actuation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    /// A body wrench `N3 + B u` (N m, N; body frame) to be realised with the controller's model
    /// of `N3` and `B`.
    Wrench(Vec6),
    /// The input vector `u` itself (docs/model.md section 3.6).
    Actuator(Vec6),
}

/// Signals of one controller evaluation that are recorded (not needed by the step loop).
#[derive(Debug, Clone, Copy)]
pub struct ControlOutputs {
    pub command: Command,
    /// The controller's own output: `tau` (generalized force in error coordinates, N m and N)
    /// for the adaptive controllers, `u_pid` for the PID baseline, `u` for the open loop.
    pub tau: Vec6,
    /// The parameter estimate the controller uses (`thetahat + kappa` for I&I, `thetahat`
    /// for certainty equivalence, the nominal `thetahat(0)` otherwise).
    pub theta_est: Vec8,
}

/// A controller closing the loop (see the module documentation).
pub trait Controller: Debug + Clone + Send + Sync {
    /// Number of states the controller integrates.
    const N: usize;
    /// Number of controller states in the documented layout ([`Controller::full_state`]).
    const FULL_N: usize = Self::N;

    /// Its states at t = 0 (`s` holds [`Controller::N`] numbers).
    fn initial_state(&self, ctx: &TrackingContext, s: &mut [f64]);

    /// The command at context `ctx` and states `s`; writes `ds = d s / dt`. Inlined into each
    /// instruction-set build's right-hand side (lanes `V`).
    fn evaluate<V: Lane4>(&self, ctx: &TrackingContext<V>, s: &[f64], ds: &mut [f64]) -> Command;

    /// The same evaluation with the signals that are recorded.
    fn outputs(&self, ctx: &TrackingContext, s: &[f64]) -> ControlOutputs;

    /// Hold the parameter estimate (zero its derivative in `ds`) while an actuator is at a
    /// limit (the option `adapt_when_saturated = "freeze"`); no-op without adaptation.
    fn freeze_adaptation(&self, _ds: &mut [f64]) {}

    /// Label of controller state `i`.
    fn state_label(&self, i: usize) -> String;

    /// The states in the documented layout ([`Controller::FULL_N`] numbers into `out`).
    fn full_state(&self, s: &[f64], out: &mut [f64]) {
        out.copy_from_slice(s);
    }

    /// Index in the documented layout of integrated state `i` (the identity unless the
    /// integrated layout leaves structural zeros out).
    fn full_index(&self, i: usize) -> usize {
        i
    }

    /// Natural magnitudes (SI) of the states in the documented layout ([`Controller::FULL_N`]
    /// numbers into `out`): the default absolute tolerances of an adaptive run are `rtol`
    /// times these. Default 1.
    fn state_scales(&self, out: &mut [f64]) {
        out.fill(1.0);
    }
}
