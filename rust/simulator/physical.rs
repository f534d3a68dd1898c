//! Physical actuators as an [`Actuation`]: limits, first-order lags and rate limits
//! (docs/model.md section 10; the model itself is [`crate::actuators::Actuators`]).
//!
//! The controller's command becomes `u_cmd` (a wrench command `F` through the model's
//! `u = B_model^-1 (F - N3_model)` at the air data of the air-relative velocity), the actuators
//! turn it into the applied `u` (clamped component-wise in physical space; lagged channels from
//! their states), and the plant feels `N3_plant + B_plant u`. When no channel is lagged or
//! clipped the applied `u` is the command bit for bit, and the wrench is taken exactly as the
//! ideal actuation takes it, so limits that are never reached change nothing (bit-identical).
//! Otherwise, when plant and model share aerodynamics and propellers, the wrench is
//! `F + B (u - u_cmd)` (= `N3 + B u`, one aerodynamics evaluation less).
//!
//! States: six lag states in channel order `[F_1, F_2, mu_1, mu_2, delta_R, delta_E]` (N, rad),
//! integrated after the controller's; channels without a lag keep derivative 0.

use crate::actuators::{Actuators, AdaptWhenSaturated, Flags, CHANNEL_NAMES};
use crate::control::Command;
use crate::dynamics::{AirData, Plant};
use crate::error::SimError;
use crate::simulator::actuation::{Actuated, Actuation, Ideal, Inputs};
use crate::Vec6;

/// Physical actuators (see the module documentation).
#[derive(Debug, Clone)]
pub struct Physical {
    pub model: Actuators,
}

impl Physical {
    /// `u_cmd` of a command at the air data `ad` of the air-relative velocity.
    #[inline(always)]
    fn u_cmd(plant: &Plant, cmd: &Command, ad: &AirData, t_s: f64) -> Result<Vec6, SimError> {
        match cmd {
            Command::Wrench(f) => plant.u_for_wrench_at(ad, f, t_s),
            Command::Actuator(u) => Ok(*u),
        }
    }
}

#[inline(always)]
fn lag(s: &[f64]) -> &[f64; 6] {
    s.try_into().expect("six lag states")
}

impl Actuation for Physical {
    const N: usize = 6;

    fn initial_state(
        &self,
        plant: &Plant,
        cmd: &Command,
        y_air: &Vec6,
        s: &mut [f64],
    ) -> Result<(), SimError> {
        let u = Self::u_cmd(plant, cmd, &AirData::new(y_air), 0.0)?;
        s.copy_from_slice(&self.model.initial_state(&u));
        Ok(())
    }

    #[inline(always)]
    fn actuate(
        &self,
        plant: &Plant,
        cmd: &Command,
        y_air: &Vec6,
        s: &[f64],
        ds: &mut [f64],
        t_s: f64,
    ) -> Result<Actuated, SimError> {
        let ad = AirData::new(y_air);
        let u_cmd = Self::u_cmd(plant, cmd, &ad, t_s)?;
        let out: &mut [f64; 6] = ds.try_into().expect("six lag states");
        let (u, flags) = self.model.eval(&u_cmd, lag(s), out);
        let wrench = if u == u_cmd {
            Ideal::wrench(plant, cmd, y_air, t_s)?
        } else {
            match cmd {
                // F = N3 + B u_cmd when plant and model share aerodynamics and propellers, so
                // N3 + B u = F + B (u - u_cmd): one aerodynamics evaluation less (equal to
                // round-off).
                Command::Wrench(f) if plant.matched => f + plant.b_mul_at(&ad, &(u - u_cmd)),
                _ => plant.wrench_of_u_at(&ad, &u),
            }
        };
        Ok(Actuated { wrench, flags })
    }

    fn inputs(
        &self,
        plant: &Plant,
        cmd: &Command,
        y_air: &Vec6,
        s: &[f64],
        t_s: f64,
    ) -> Result<Inputs, SimError> {
        let u_cmd = Self::u_cmd(plant, cmd, &AirData::new(y_air), t_s)?;
        let (u, _): (Vec6, Flags) = self.model.applied_u(&u_cmd, lag(s));
        Ok(Inputs {
            u_cmd,
            u,
            a_cmd: self.model.commanded(&u_cmd),
            a: self.model.applied_actuators(&u_cmd, lag(s)),
        })
    }

    fn freezes_adaptation(&self) -> bool {
        self.model.adapt_when_saturated() == AdaptWhenSaturated::Freeze
    }

    /// Thrusts 10 N, angles 1e-3 rad.
    fn state_scales(&self, out: &mut [f64]) {
        out[..2].fill(10.0);
        out[2..].fill(1e-3);
    }

    fn state_label(&self, i: usize) -> String {
        format!("actuator {} (lag state)", CHANNEL_NAMES[i])
    }
}
