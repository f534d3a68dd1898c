//! Ideal actuators (the paper's): the command is realised exactly and at once, no states.

use super::{Actuated, Actuation, Flags, Inputs};
use crate::control::Command;
use crate::dynamics::Plant;
use crate::error::SimError;
use crate::Vec6;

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
    type Mode = ();
    type Guards = [f64; 0];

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
            actuators_cmd: a,
            actuators: a,
        })
    }
}
