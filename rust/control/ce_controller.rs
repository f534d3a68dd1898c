//! The certainty-equivalence (Slotine-Li) adaptive controller of docs/model.md section 13 as a
//! closed-loop [`Controller`] (the laws are in [`crate::control::ce`]). State: `thetahat` (8,
//! units of theta, docs/model.md section 3.2).
//!
//! Recorded: `raw` is `tau` (generalized force in the error coordinates, N m and N),
//! `theta_est` is `thetahat`. The sliding variable `s = z2 + lambda z1` follows from the
//! recorded `z1`, `z2` and `lambda`.

use crate::control::ce::{self, CeGains, CeScaled, STATE_LEN};
use crate::control::controller::{Command, ControlOutputs, Controller};
use crate::control::TrackingContext;
use crate::error::SimError;
use crate::simd::{Lane4, F4};
use crate::Vec8;

/// The CE controller: its gains, scaled by `thetahat(0)`, and `thetahat(0)`.
#[derive(Debug, Clone)]
pub struct CeController {
    pub gains: CeGains,
    /// `K`, `Gamma` scaled by `thetahat(0)` ([`CeGains::scaled`]).
    pub scaled: CeScaled,
    pub theta_hat0: Vec8,
}

impl CeController {
    pub fn new(gains: CeGains, theta_hat0: Vec8) -> Result<Self, SimError> {
        Ok(CeController {
            gains,
            scaled: gains.scaled(&theta_hat0)?,
            theta_hat0,
        })
    }
}

#[inline(always)]
fn state(s: &[f64]) -> &[f64; STATE_LEN] {
    s.try_into()
        .expect("the CE controller has STATE_LEN states")
}

impl Controller for CeController {
    const N: usize = STATE_LEN;

    fn initial_state(&self, _ctx: &TrackingContext, s: &mut [f64]) {
        s.copy_from_slice(self.theta_hat0.as_slice());
    }

    #[inline(always)]
    fn evaluate<V: Lane4>(&self, ctx: &TrackingContext<V>, s: &[f64], ds: &mut [f64]) -> Command {
        let ds: &mut [f64; STATE_LEN] = ds.try_into().expect("STATE_LEN derivatives");
        let (wrench, _) = ce::evaluate_into::<V>(ctx, &self.scaled, state(s), ds);
        Command::Wrench(wrench)
    }

    fn outputs(&self, ctx: &TrackingContext, s: &[f64]) -> ControlOutputs {
        let mut deriv = [0.0; STATE_LEN];
        let (wrench, _) = ce::evaluate_into::<F4>(ctx, &self.scaled, state(s), &mut deriv);
        ControlOutputs {
            command: Command::Wrench(wrench),
            // tau = P^T wrench (R^T P^T = I).
            tau: ctx.kin.p.tr_mul_vec(&wrench),
            theta_est: Vec8::from_column_slice(s),
        }
    }

    fn freeze_adaptation(&self, ds: &mut [f64]) {
        ds.fill(0.0);
    }

    fn state_label(&self, i: usize) -> String {
        format!("thetahat[{i}]")
    }

    /// thetahat_j: |thetahat_j(0)| (1e4 if 0).
    fn state_scales(&self, out: &mut [f64]) {
        for (o, t) in out.iter_mut().zip(self.theta_hat0.iter()) {
            *o = if *t == 0.0 { 1e4 } else { t.abs() };
        }
    }
}
