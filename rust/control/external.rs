//! The external controller: the command comes from outside the loop (a Python controller, a
//! reinforcement-learning policy, a test) and is held between updates (zero-order hold).
//!
//! Its six states are the held command itself, with zero derivative, so RK4 and the adaptive
//! integrator keep them exactly between updates (`x + 0 h = x`); an update between two steps
//! overwrites them ([`crate::simulator::run_state`]). What the six numbers mean is the
//! configuration's [`ExternalOutput`]:
//! * `Tau`: a body wrench `N3 + B u` (N m, N; body frame, docs/model.md section 3.6), realised
//!   through the controller's model of `N3` and `B` exactly as the built-in laws' wrench
//!   commands are ([`Command::Wrench`]);
//! * `U`: the input vector `u = [F_1 cos mu_1, F_2 cos mu_2, F_1 sin mu_1, F_2 sin mu_2,
//!   delta_R, delta_E]` (N, rad; docs/model.md section 3.6);
//! * `Actuators`: the set-points `a = [F_1, F_2, mu_1, mu_2, delta_R, delta_E]` (N, rad),
//!   converted by `u(a)` ([`crate::actuation::input_of`]).

use crate::actuation::input_of;
use crate::control::controller::{Command, ControlOutputs, Controller};
use crate::control::TrackingContext;
use crate::error::SimError;
use crate::simd::Lane4;
use crate::{Vec6, Vec8};

/// What the six held numbers of an [`External`] controller are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExternalOutput {
    /// A body wrench `N3 + B u` (N m, N).
    Tau,
    /// The input vector `u` (N, rad).
    U,
    /// Actuator set-points `[F_1, F_2, mu_1, mu_2, delta_R, delta_E]` (N, rad).
    Actuators,
}

impl ExternalOutput {
    /// `"tau"`, `"u"` or `"actuators"`.
    pub fn parse(s: &str) -> Result<Self, SimError> {
        match s {
            "tau" => Ok(ExternalOutput::Tau),
            "u" => Ok(ExternalOutput::U),
            "actuators" => Ok(ExternalOutput::Actuators),
            _ => Err(SimError::config(
                "controller.output",
                s,
                "must be \"tau\", \"u\" or \"actuators\"",
            )),
        }
    }

    /// The configuration keyword.
    pub fn name(self) -> &'static str {
        match self {
            ExternalOutput::Tau => "tau",
            ExternalOutput::U => "u",
            ExternalOutput::Actuators => "actuators",
        }
    }
}

/// The held external command (see the module documentation).
#[derive(Debug, Clone)]
pub struct External {
    pub output: ExternalOutput,
    /// The command held before the first update.
    pub initial: Vec6,
    /// Reported as the estimate (there is none): the scenario's `thetahat(0)`.
    pub theta_nom: Vec8,
}

impl External {
    /// The command of the held numbers `s`.
    #[inline(always)]
    fn command(&self, s: &[f64]) -> Command {
        let v = Vec6::from_column_slice(&s[..6]);
        match self.output {
            ExternalOutput::Tau => Command::Wrench(v),
            ExternalOutput::U => Command::Actuator(v),
            ExternalOutput::Actuators => Command::Actuator(input_of(&v)),
        }
    }
}

impl Controller for External {
    const N: usize = 6;

    fn initial_state(&self, _ctx: &TrackingContext, s: &mut [f64]) {
        s.copy_from_slice(self.initial.as_slice());
    }

    #[inline(always)]
    fn evaluate<V: Lane4>(&self, _ctx: &TrackingContext<V>, s: &[f64], ds: &mut [f64]) -> Command {
        ds.fill(0.0);
        self.command(s)
    }

    fn outputs(&self, _ctx: &TrackingContext, s: &[f64]) -> ControlOutputs {
        ControlOutputs {
            command: self.command(s),
            tau: Vec6::from_column_slice(&s[..6]),
            theta_est: self.theta_nom,
        }
    }

    fn state_label(&self, i: usize) -> String {
        format!("external.{}[{i}]", self.output.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_three_outputs_and_names_a_bad_one() {
        for o in [
            ExternalOutput::Tau,
            ExternalOutput::U,
            ExternalOutput::Actuators,
        ] {
            assert_eq!(ExternalOutput::parse(o.name()).unwrap(), o);
        }
        let e = ExternalOutput::parse("force").unwrap_err().to_string();
        assert!(
            e.contains("controller.output") && e.contains("force"),
            "{e}"
        );
    }

    #[test]
    fn set_points_become_the_input_vector() {
        let c = External {
            output: ExternalOutput::Actuators,
            initial: Vec6::zeros(),
            theta_nom: Vec8::zeros(),
        };
        let a = [100.0, 200.0, 0.5, -0.25, 0.1, -0.2];
        match c.command(&a) {
            Command::Actuator(u) => assert_eq!(u, input_of(&Vec6::from(a))),
            other => panic!("{other:?}"),
        }
    }
}
