//! Physical actuators as an [`Actuation`]: limits, first-order lags and rate limits
//! (docs/model.md section 10; the model itself is [`crate::actuation::Actuators`]).
//!
//! The controller's command becomes `u_cmd` (a wrench command `F` through the model's
//! `u = B_model^-1 (F - N3_model)` at the air data of the air-relative velocity), the actuators
//! turn it into the applied `u` (clamped component-wise in physical space; lagged channels from
//! their states), and the plant feels `N3_plant + B_plant u`. When no channel is lagged or
//! clipped the applied `u` is the command bit for bit, and the wrench is taken exactly as the
//! ideal actuation takes it, so limits that are never reached change nothing (bit-identical).
//! Otherwise, when plant and model share aerodynamics and propellers, the wrench is
//! `F + B (u - u_cmd)` (= `N3 + B u`, one aerodynamics evaluation less). With every channel
//! lagged the applied `u` is the lag states' `u(a)` alone, and the wrench is
//! `N3_plant + B_plant u` directly (sharing `N3` with the solve for `u_cmd`): it does not wait
//! for the controller, whose command then only feeds the lag derivatives (equal to the
//! `F + B (u - u_cmd)` form to round-off).
//!
//! States: six lag states in channel order `[F_1, F_2, mu_1, mu_2, delta_R, delta_E]` (N, rad),
//! integrated after the controller's; channels without a lag keep derivative 0.

use crate::actuation::mode::Guards;
use crate::actuation::{Actuated, Actuation, Ideal, Inputs};
use crate::actuation::{Actuators, AdaptWhenSaturated, EventKind, Flags, PhysMode, CHANNEL_NAMES};
use crate::control::Command;
use crate::dynamics::{aero_forces, AirData, Plant};
use crate::error::SimError;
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

/// What [`Physical`] computes of the state before the controller runs: the air data (square
/// roots and divisions, whose latency the controller's arithmetic hides) and, with every
/// channel lagged, `N3_model` (zero otherwise). The lag states themselves are read after the
/// controller, so the previous stage's lag derivatives (the longest chain of the evaluation:
/// `u_cmd`, `hypot`, `atan2`, clamps) can still be running while this one starts.
#[derive(Debug, Clone, Copy)]
pub struct Pre {
    ad: AirData,
    n3_model: Vec6,
}

impl Actuation for Physical {
    const N: usize = 6;
    type Pre = Pre;
    type Mode = PhysMode;
    type Guards = Guards;
    const HAS_EVENTS: bool = true;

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
    fn prepare(&self, plant: &Plant, y_air: &Vec6) -> Pre {
        let ad = AirData::new(y_air);
        Pre {
            ad,
            n3_model: if self.model.all_lagged() {
                aero_forces(&plant.model, &ad)
            } else {
                Vec6::zeros()
            },
        }
    }

    #[inline(always)]
    fn actuate(
        &self,
        plant: &Plant,
        cmd: &Command,
        pre: &Pre,
        y_air: &Vec6,
        s: &[f64],
        ds: &mut [f64],
        t_s: f64,
    ) -> Result<Actuated, SimError> {
        self.actuate_mode(plant, cmd, pre, y_air, s, ds, t_s, &PhysMode::AUTO, None)
    }

    #[inline(always)]
    fn actuate_mode(
        &self,
        plant: &Plant,
        cmd: &Command,
        pre: &Pre,
        y_air: &Vec6,
        s: &[f64],
        ds: &mut [f64],
        t_s: f64,
        mode: &PhysMode,
        g: Option<&mut Guards>,
    ) -> Result<Actuated, SimError> {
        let ad = &pre.ad;
        let out: &mut [f64; 6] = ds.try_into().expect("six lag states");
        if self.model.all_lagged() {
            // The applied input is the lag states' `u(a)`: the wrench `N3_plant + B_plant u`
            // does not wait for the controller (only the lag derivatives need `u_cmd`), and
            // runs next to them.
            let n3_plant = plant.n3_plant_from_model(ad, &pre.n3_model);
            let wrench = plant.wrench_of_u_with(ad, &n3_plant, &self.model.lagged_input(lag(s)));
            let u_cmd = match cmd {
                Command::Wrench(f) => plant.u_for_wrench_with(ad, &pre.n3_model, f, t_s)?,
                Command::Actuator(u_cmd) => *u_cmd,
            };
            let flags = self.model.lag_derivs_mode(mode, &u_cmd, lag(s), out);
            if let Some(g) = g {
                *g = self.model.guards(mode, &u_cmd, lag(s));
            }
            return Ok(Actuated { wrench, flags });
        }
        let u_cmd = Self::u_cmd(plant, cmd, ad, t_s)?;
        let (u, flags) = self.model.eval_mode(mode, &u_cmd, lag(s), out);
        if let Some(g) = g {
            *g = self.model.guards(mode, &u_cmd, lag(s));
        }
        let wrench = if u == u_cmd {
            Ideal::wrench(plant, cmd, y_air, t_s)?
        } else {
            match cmd {
                // F = N3 + B u_cmd when plant and model share aerodynamics and propellers, so
                // N3 + B u = F + B (u - u_cmd): one aerodynamics evaluation less (equal to
                // round-off).
                Command::Wrench(f) if plant.matched => f + plant.b_mul_at(ad, &(u - u_cmd)),
                _ => plant.wrench_of_u_at(ad, &u),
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
            actuators_cmd: self.model.commanded(&u_cmd),
            actuators: self.model.applied_actuators(&u_cmd, lag(s)),
        })
    }

    fn mode_from(&self, g: &Guards) -> PhysMode {
        PhysMode::from_guards(g)
    }

    fn expected(&self, mode: &PhysMode, i: usize) -> f64 {
        self.model.expected(mode, i)
    }

    fn bookkeeping(&self, i: usize, g: &Guards) -> bool {
        self.model.bookkeeping(i, g)
    }

    fn settle(&self, mode: &PhysMode, g: &Guards) -> PhysMode {
        self.model.settle(mode, g)
    }

    fn switch(
        &self,
        mode: &PhysMode,
        i: usize,
        g: &Guards,
    ) -> Option<(PhysMode, EventKind, u8, i8)> {
        Some(self.model.switch(mode, i, g))
    }

    fn reconcile(
        &self,
        mode: &PhysMode,
        g: &Guards,
        keep: u64,
        log: &mut dyn FnMut(EventKind, u8, i8),
    ) -> PhysMode {
        self.model.reconcile(mode, g, keep, log)
    }

    fn frozen_in(&self, mode: &PhysMode) -> bool {
        self.freezes_adaptation() && mode.any_limited()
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::AdaptiveGains;
    use crate::params::AirshipParams;
    use crate::scenario::{ControllerConfig, Scenario};

    /// With every channel lagged the wrench `N3 + B u(a)` equals the `F + B (u - u_cmd)` form
    /// of a matched plant to round-off, and is `N3_plant + B_plant u(a)` for a mismatched one;
    /// the derivatives and flags are the model's `eval`.
    #[test]
    fn all_lagged_wrench_is_n3_plus_b_u() {
        let g = AdaptiveGains {
            k_p: 0.02,
            k_d: 0.4,
            k_z: 1.0,
            delta: 10.0,
        };
        let model = Scenario::stratosphere(ControllerConfig::Adaptive(g), 0)
            .unwrap()
            .actuators
            .unwrap();
        assert!(model.all_lagged());
        let phys = Physical { model };
        let prm = AirshipParams::default();
        let matched = Plant::new(prm, prm, true).unwrap();
        let other = AirshipParams {
            rho_kg_m3: 0.95 * prm.rho_kg_m3,
            ..prm
        };
        let mismatched = Plant::new(other, prm, true).unwrap();
        for k in 0..50 {
            let x = k as f64;
            let y = Vec6::new(0.01, -0.02, 0.03, 6.0 + (0.3 * x).sin(), 0.5, -0.2);
            let f = Vec6::new(
                1e5 * (0.7 * x).cos(),
                -2e5,
                3e4 * (0.2 * x).sin(),
                4e3,
                -5e3 * (0.9 * x).cos(),
                6e3,
            );
            let lag = [
                5e3,
                4e3 * (0.5 * x).cos().abs(),
                0.3,
                -1.2 + 0.1 * x,
                0.1,
                -0.2,
            ];
            let ad = AirData::new(&y);
            for plant in [&matched, &mismatched] {
                let mut ds = [0.0; 6];
                let pre = phys.prepare(plant, &y);
                let a = phys
                    .actuate(plant, &Command::Wrench(f), &pre, &y, &lag, &mut ds, 0.0)
                    .unwrap();
                let u_cmd = plant.u_for_wrench_at(&ad, &f, 0.0).unwrap();
                let mut d_eval = [0.0; 6];
                let (u, flags) = phys.model.eval(&u_cmd, &lag, &mut d_eval);
                assert_eq!(a.flags, flags);
                assert_eq!(ds, d_eval);
                let want = plant.wrench_of_u_at(&ad, &u);
                assert_eq!(a.wrench, want, "N3_plant + B_plant u, bit for bit");
                if plant.matched {
                    let diff = f + plant.b_mul_at(&ad, &(u - u_cmd));
                    assert!((a.wrench - diff).amax() <= 1e-12 * f.amax(), "case {k}");
                }
            }
        }
    }
}
