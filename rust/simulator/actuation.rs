//! The actuation seam: how a controller's [`Command`] becomes the wrench the plant feels.
//!
//! The ideal actuation ([`Ideal`], the paper's) realises the command exactly: a wrench command
//! `F` gives `N3_plant + B_plant B_model^-1 (F - N3_model)` (just `F` when plant and model share
//! aerodynamics), an input-vector command `u` gives `N3_plant + B_plant u` (docs/model.md section
//! 3.6). Physical actuators (limits, lag, rate limits; docs/model.md section 10) are another
//! implementation with states of their own, integrated after the controller's
//! ([`crate::simulator::layout`]).
//!
//! Adding an actuation model: a new file with a type implementing [`Actuation`] and one line in
//! the simulator's dispatch (`rust/simulator/mod.rs`).

use std::fmt::Debug;

pub use crate::actuators::Flags;
use crate::control::Command;
use crate::dynamics::Plant;
use crate::error::SimError;
use crate::Vec6;

/// The wrench of one evaluation and which actuators are at a limit.
#[derive(Debug, Clone, Copy)]
pub struct Actuated {
    /// Body wrench `N3 + B u` on the plant (N m, N).
    pub wrench: Vec6,
    /// Channels at a position or rate limit (any: `adapt_when_saturated = "freeze"` holds the
    /// estimate; at the first stage of a step they are counted for the record).
    pub flags: Flags,
}

/// Commanded and applied input vectors and physical actuators of one evaluation (for the
/// record): `a = [F_1, F_2, mu_1, mu_2, delta_R, delta_E]` (N, rad).
#[derive(Debug, Clone, Copy)]
pub struct Inputs {
    pub u_cmd: Vec6,
    pub u: Vec6,
    pub a_cmd: Vec6,
    pub a: Vec6,
}

/// An actuation model (see the module documentation).
pub trait Actuation: Debug + Clone + Send + Sync {
    /// Number of states it integrates.
    const N: usize;

    /// Its states at t = 0 for the first command.
    fn initial_state(
        &self,
        plant: &Plant,
        cmd: &Command,
        y_air: &Vec6,
        s: &mut [f64],
    ) -> Result<(), SimError>;

    /// What an evaluation needs of the air-relative velocity alone (air data, aerodynamics),
    /// computed before the controller runs so that its latency (square roots, divisions)
    /// overlaps the controller's arithmetic.
    type Pre: Copy;

    /// [`Self::Pre`] at air-relative body velocity `y_air`.
    fn prepare(&self, plant: &Plant, y_air: &Vec6) -> Self::Pre;

    /// The wrench on the plant for command `cmd` at air-relative body velocity `y_air` and
    /// actuation states `s` (`pre` prepared at them); writes `ds = d s / dt`.
    #[allow(clippy::too_many_arguments)]
    fn actuate(
        &self,
        plant: &Plant,
        cmd: &Command,
        pre: &Self::Pre,
        y_air: &Vec6,
        s: &[f64],
        ds: &mut [f64],
        t_s: f64,
    ) -> Result<Actuated, SimError>;

    /// Commanded and applied input vectors (for the record).
    fn inputs(
        &self,
        plant: &Plant,
        cmd: &Command,
        y_air: &Vec6,
        s: &[f64],
        t_s: f64,
    ) -> Result<Inputs, SimError>;

    /// Whether the controller's adaptation is held while a channel is at a limit.
    fn freezes_adaptation(&self) -> bool {
        false
    }

    /// Label of actuation state `i`.
    fn state_label(&self, i: usize) -> String {
        format!("actuator[{i}]")
    }

    /// Natural magnitudes (SI) of its states (for the adaptive integrator's tolerances).
    fn state_scales(&self, out: &mut [f64]) {
        out.fill(1.0);
    }
}

/// Ideal actuators: the command is realised exactly and at once (no states).
#[derive(Debug, Clone, Copy, Default)]
pub struct Ideal;

impl Ideal {
    /// The wrench of a command realised exactly (also the physical actuators' wrench when no
    /// channel is lagged or clipped, so that limits that are never reached change nothing).
    #[inline(always)]
    pub fn wrench(plant: &Plant, cmd: &Command, y_air: &Vec6, t_s: f64) -> Result<Vec6, SimError> {
        Ok(match cmd {
            Command::Wrench(f) if plant.matched => *f,
            Command::Wrench(f) => {
                plant.wrench_of_model_command(&crate::dynamics::AirData::new(y_air), f, t_s)?
            }
            Command::Actuator(u) => plant.wrench_of_u(y_air, u),
        })
    }
}

impl Actuation for Ideal {
    const N: usize = 0;
    type Pre = ();

    #[inline(always)]
    fn prepare(&self, _: &Plant, _: &Vec6) {}

    fn initial_state(
        &self,
        _: &Plant,
        _: &Command,
        _: &Vec6,
        _: &mut [f64],
    ) -> Result<(), SimError> {
        Ok(())
    }

    #[inline(always)]
    fn actuate(
        &self,
        plant: &Plant,
        cmd: &Command,
        _pre: &(),
        y_air: &Vec6,
        _s: &[f64],
        _ds: &mut [f64],
        t_s: f64,
    ) -> Result<Actuated, SimError> {
        let wrench = Ideal::wrench(plant, cmd, y_air, t_s)?;
        Ok(Actuated {
            wrench,
            flags: Flags::default(),
        })
    }

    fn inputs(
        &self,
        plant: &Plant,
        cmd: &Command,
        y_air: &Vec6,
        _s: &[f64],
        t_s: f64,
    ) -> Result<Inputs, SimError> {
        let u = match cmd {
            Command::Wrench(f) => plant.u_for_wrench(y_air, f, t_s)?,
            Command::Actuator(u) => *u,
        };
        let a = crate::dynamics::actuators(&u);
        Ok(Inputs {
            u_cmd: u,
            u,
            a_cmd: a,
            a,
        })
    }
}
