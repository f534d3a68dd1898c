//! Actuation: how a controller's [`Command`] becomes the wrench the plant feels.
//!
//! * [`Actuation`] (this file): the seam every actuation model implements;
//! * [`ideal`]: [`Ideal`], the paper's: the command is realised exactly. A wrench command `F`
//!   gives `N3_plant + B_plant B_model^-1 (F - N3_model)` (just `F` when plant and model share
//!   aerodynamics), an input-vector command `u` gives `N3_plant + B_plant u` (docs/model.md
//!   section 3.6);
//! * [`physical`]: [`Physical`], the physical actuators (limits, lag, rate limits;
//!   docs/model.md section 10) as an actuation with states of their own, integrated after the
//!   controller's ([`crate::simulator::layout`]);
//! * the physical actuators' model: [`actuator_config`] (each limit optional, per-channel lag
//!   and rate limit, `adapt_when_saturated`) and its validation, [`actuator_limits`] (angle
//!   wrapping and the vectoring arc's nearer-bound clamp), [`actuator_model`] (the validated
//!   model [`Actuators`]: `sat`, the lag derivatives, the applied input, flags) and
//!   `lag_fast_path` (the lag derivatives of every channel lagged over the whole circle on
//!   two-lane values; x86-64, the same bits as the general code);
//! * the discrete mode and the events (docs/model.md section 19): [`mode`] ([`PhysMode`]: which
//!   channels are limited, the vectoring branch; the event functions' layout; [`EventKind`]),
//!   [`held`] (the model evaluated with a mode held, the event functions, the switch).
//!
//! The physical actuators are `a = [F_1, F_2, mu_1, mu_2, delta_R, delta_E]` (thrusts in N,
//! vectoring angles, rudder and elevator in rad), related to the input vector by
//! `u(a) = [F_1 cos mu_1, F_2 cos mu_2, F_1 sin mu_1, F_2 sin mu_2, delta_R, delta_E]`,
//! `F_i = hypot(u_i, u_{i+2})`, `mu_i = atan2(u_{i+2}, u_i)`. Sign conventions are those of
//! the input matrix `B` (docs/model.md section 3.6): `mu_i = 0` thrusts along the propeller's
//! horizontal axis, `mu_i = pi/2` along +z body (down). Component-wise clamping in physical
//! space is the allocation under saturation (a choice, see docs/realism.md).
//!
//! Adding an actuation model: a new file here with a type implementing [`Actuation`], its
//! export below, and one line in the registry (`rust/simulator/registry.rs`).

pub mod actuator_config;
pub mod actuator_limits;
pub mod actuator_model;
pub mod held;
pub mod ideal;
#[cfg(target_arch = "x86_64")]
mod lag_fast_path;
pub mod mode;
pub mod physical;

pub use actuator_config::{ActuatorConfig, AdaptWhenSaturated, ChannelDynamics, VectoringRange};
pub use actuator_model::{
    input_of, Actuators, Flags, CHANNEL_NAMES, ELEVATOR, F1, F2, F_EPS_FRACTION, F_EPS_UNLIMITED_N,
    MU1, MU2, RUDDER,
};
pub use ideal::Ideal;
pub use mode::{Event, EventKind, ModeLike, PhysMode, N_EVENT_KINDS};
pub use physical::Physical;

#[cfg(test)]
mod actuator_config_tests;
#[cfg(test)]
mod actuator_tests;
#[cfg(test)]
mod held_tests;
#[cfg(test)]
mod vectoring_branch_tests;

use std::fmt::Debug;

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
    pub actuators_cmd: Vec6,
    pub actuators: Vec6,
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

    /// The discrete mode of its switches (docs/model.md section 19); `Default` is the mode
    /// that decides each switch from its sign at every evaluation (no mode carried).
    type Mode: ModeLike;
    /// Its event functions' values (a fixed-size array; empty without switches).
    type Guards: Copy + Debug + Default + Send + Sync + AsRef<[f64]>;
    /// Whether it has switches at all (false: the step loop takes no event path).
    const HAS_EVENTS: bool = false;

    /// [`Self::actuate`] with the mode `mode` held (the right-hand side is smooth while it
    /// is); with `g`, also the event functions at this evaluation. A model without switches
    /// ignores both.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn actuate_mode(
        &self,
        plant: &Plant,
        cmd: &Command,
        pre: &Self::Pre,
        y_air: &Vec6,
        s: &[f64],
        ds: &mut [f64],
        t_s: f64,
        _mode: &Self::Mode,
        _g: Option<&mut Self::Guards>,
    ) -> Result<Actuated, SimError> {
        self.actuate(plant, cmd, pre, y_air, s, ds, t_s)
    }

    /// The held mode of a state whose event functions (evaluated with the default mode)
    /// are `g`: the sign pattern of `g`.
    fn mode_from(&self, _g: &Self::Guards) -> Self::Mode {
        Self::Mode::default()
    }

    /// The sign event function `i` has in `mode`: `+1` (expects `g_i >= 0`), `-1` (expects
    /// `g_i <= 0`), `0` (not an event).
    fn expected(&self, _mode: &Self::Mode, _i: usize) -> f64 {
        0.0
    }

    /// Whether a sign change of component `i` at `g` is bookkeeping only (no event, no
    /// location: the right-hand side does not change there).
    fn bookkeeping(&self, _i: usize, _g: &Self::Guards) -> bool {
        false
    }

    /// `mode` with its bookkeeping-only disagreements with `g` settled.
    fn settle(&self, mode: &Self::Mode, _g: &Self::Guards) -> Self::Mode {
        *mode
    }

    /// Switch component `i` of `mode` (its event function crossed zero; `g` at the crossing):
    /// the new mode and the event `(kind, channel, direction)`; `None` without switches.
    fn switch(
        &self,
        _mode: &Self::Mode,
        _i: usize,
        _g: &Self::Guards,
    ) -> Option<(Self::Mode, EventKind, u8, i8)> {
        None
    }

    /// `mode` made to agree with `g` (evaluated in `mode`) in every component outside
    /// `keep` (bit `i`: component `i`): the instant switches where the state jumps or a
    /// switch made others due at once; `log` is called with each `(kind, channel,
    /// direction)`. The caller repeats it until nothing changes (the rate functions depend
    /// on the position mode).
    fn reconcile(
        &self,
        mode: &Self::Mode,
        _g: &Self::Guards,
        _keep: u64,
        _log: &mut dyn FnMut(EventKind, u8, i8),
    ) -> Self::Mode {
        *mode
    }

    /// Whether `mode` holds the adaptation (`adapt_when_saturated = "freeze"` and a channel
    /// limited): a function of the mode, so it toggles only at events.
    fn frozen_in(&self, _mode: &Self::Mode) -> bool {
        false
    }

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
