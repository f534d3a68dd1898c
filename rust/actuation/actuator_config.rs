//! Configuration of the actuator model (docs/model.md section 10) and its validation.
//!
//! Every limit is optional (`None` = unlimited); every channel may have a first-order lag
//! `tau > 0` (s) and, only together with a lag, a rate limit `r > 0` (N/s for thrust, rad/s
//! for angles). The two propellers share the thrust and vectoring settings. Parameter names
//! in errors are those of the Python dataclass `stratotrack.Actuators`, prefixed `actuators.`.

use std::f64::consts::TAU;

use crate::error::{check_positive, SimError};

/// First-order lag and optional rate limit of one kind of channel.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ChannelDynamics {
    /// Time constant tau (s) of `adot = (sat(a_cmd) - a) / tau`; `None` = algebraic channel.
    pub lag_s: Option<f64>,
    /// Rate limit r (N/s for thrust, rad/s for angles); requires `lag_s`.
    pub rate: Option<f64>,
}

/// Admissible vectoring angles `mu_i` (rad).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum VectoringRange {
    /// No range limit: the whole circle, angle differences wrapped into (-pi, pi].
    #[default]
    WholeCircle,
    /// A limited arc `[min_rad, max_rad]` (`max - min <= 2 pi`, both in `[-2 pi, 2 pi]`), even
    /// when it is `[-pi, pi]`: angles outside go to the nearer bound by angular distance.
    Arc { min_rad: f64, max_rad: f64 },
}

/// What the adaptive law does while any actuator channel is at a limit (docs/model.md
/// section 10).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AdaptWhenSaturated {
    /// Keep adapting (saturation is a disturbance the controller is not told about).
    #[default]
    Continue,
    /// Hold `thetahat` (its derivative set to 0) while any channel is at a limit.
    Freeze,
}

impl AdaptWhenSaturated {
    /// `"continue"` or `"freeze"`.
    pub fn parse(s: &str) -> Result<Self, SimError> {
        match s {
            "continue" => Ok(AdaptWhenSaturated::Continue),
            "freeze" => Ok(AdaptWhenSaturated::Freeze),
            other => Err(SimError::config(
                "actuators.adapt_when_saturated",
                format!("{other:?}"),
                "must be \"continue\" or \"freeze\"",
            )),
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            AdaptWhenSaturated::Continue => "continue",
            AdaptWhenSaturated::Freeze => "freeze",
        }
    }
}

/// The whole actuator configuration. `ActuatorConfig::default()` is the ideal actuator
/// (no limit, no lag): the paper's.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorConfig {
    /// `F_max` (N): `0 <= F_i <= F_max`.
    pub thrust_max_n: Option<f64>,
    pub vectoring: VectoringRange,
    /// `|delta_R| <= rudder_max_rad`.
    pub rudder_max_rad: Option<f64>,
    /// `|delta_E| <= elevator_max_rad`.
    pub elevator_max_rad: Option<f64>,
    /// Thrust lag and rate (N/s), both propellers.
    pub thrust: ChannelDynamics,
    /// Vectoring-angle lag and rate (rad/s), both propellers.
    pub vectoring_dynamics: ChannelDynamics,
    /// Rudder lag and rate (rad/s).
    pub rudder: ChannelDynamics,
    /// Elevator lag and rate (rad/s).
    pub elevator: ChannelDynamics,
    pub adapt_when_saturated: AdaptWhenSaturated,
}

fn check_limit(param: &str, v: Option<f64>) -> Result<(), SimError> {
    match v {
        None => Ok(()),
        Some(x) if x.is_infinite() && x > 0.0 => Err(SimError::config(
            param,
            x,
            "must be finite (leave it unset for no limit)",
        )),
        Some(x) => check_positive(param, x).map(|_| ()),
    }
}

fn check_dynamics(kind: &str, rate_unit: &str, d: &ChannelDynamics) -> Result<(), SimError> {
    if let Some(tau) = d.lag_s {
        check_positive(&format!("actuators.{kind}_lag_s"), tau)?;
    }
    if let Some(r) = d.rate {
        let name = format!("actuators.{kind}_rate_{rate_unit}");
        if d.lag_s.is_none() {
            return Err(SimError::config(
                name,
                r,
                format!(
                    "a rate limit needs a lag: set actuators.{kind}_lag_s too (a rate-limited \
                     algebraic channel would chatter under RK4)"
                ),
            ));
        }
        check_positive(&name, r)?;
    }
    Ok(())
}

impl ActuatorConfig {
    /// Check every value: limits finite and > 0, the vectoring arc well formed, lags > 0,
    /// rates > 0 and only with a lag. The error names the parameter, its value and why.
    pub fn validate(&self) -> Result<(), SimError> {
        check_limit("actuators.thrust_max_n", self.thrust_max_n)?;
        if let VectoringRange::Arc { min_rad, max_rad } = self.vectoring {
            let name = "actuators.vectoring_range_rad";
            let text = format!("({min_rad}, {max_rad})");
            if !(min_rad.is_finite() && max_rad.is_finite()) {
                return Err(SimError::config(name, text, "both bounds must be finite"));
            }
            if !(min_rad <= max_rad) {
                return Err(SimError::config(name, text, "needs min <= max"));
            }
            if !(max_rad - min_rad <= TAU) {
                return Err(SimError::config(
                    name,
                    text,
                    "spans more than 2 pi (leave it unset for the whole circle)",
                ));
            }
            if !(min_rad >= -TAU && max_rad <= TAU) {
                return Err(SimError::config(
                    name,
                    text,
                    "both bounds must lie in [-2 pi, 2 pi]",
                ));
            }
        }
        check_limit("actuators.rudder_max_rad", self.rudder_max_rad)?;
        check_limit("actuators.elevator_max_rad", self.elevator_max_rad)?;
        check_dynamics("thrust", "n_s", &self.thrust)?;
        check_dynamics("vectoring", "rad_s", &self.vectoring_dynamics)?;
        check_dynamics("rudder", "rad_s", &self.rudder)?;
        check_dynamics("elevator", "rad_s", &self.elevator)?;
        Ok(())
    }

    /// The per-channel dynamics in channel order `[F_1, F_2, mu_1, mu_2, delta_R, delta_E]`.
    pub fn channel_dynamics(&self) -> [ChannelDynamics; 6] {
        [
            self.thrust,
            self.thrust,
            self.vectoring_dynamics,
            self.vectoring_dynamics,
            self.rudder,
            self.elevator,
        ]
    }
}
