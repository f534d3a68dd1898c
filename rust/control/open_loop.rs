//! The open loop: the input vector held at a constant value `u_trim` (zero: the passive
//! airship). No states. Used for the Galilean-invariance test of the wind model
//! (docs/model.md section 11) and to study the uncontrolled airship.

use crate::control::controller::{Command, ControlOutputs, Controller};
use crate::control::TrackingContext;
use crate::simd::Lane4;
use crate::{Vec6, Vec8};

/// Constant input vector `u` (docs/model.md section 3.6: `[F_1 cos mu_1, F_2 cos mu_2,
/// F_1 sin mu_1, F_2 sin mu_2, delta_R, delta_E]`, N and rad).
#[derive(Debug, Clone)]
pub struct OpenLoop {
    pub u_trim: Vec6,
    /// Reported as the estimate (there is none): the scenario's `thetahat(0)`.
    pub theta_nom: Vec8,
}

impl Controller for OpenLoop {
    const N: usize = 0;

    fn initial_state(&self, _ctx: &TrackingContext, _s: &mut [f64]) {}

    #[inline(always)]
    fn evaluate<V: Lane4>(
        &self,
        _ctx: &TrackingContext<V>,
        _s: &[f64],
        _ds: &mut [f64],
    ) -> Command {
        Command::Actuator(self.u_trim)
    }

    fn outputs(&self, _ctx: &TrackingContext, _s: &[f64]) -> ControlOutputs {
        ControlOutputs {
            command: Command::Actuator(self.u_trim),
            tau: self.u_trim,
            theta_est: self.theta_nom,
        }
    }

    fn state_label(&self, i: usize) -> String {
        format!("open_loop[{i}]")
    }
}
