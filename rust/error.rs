//! The error type of the core. Every variant carries the numbers needed to debug: the parameter
//! or state, its value and (for run-time failures) the simulated time in seconds.
//!
//! The Python binding maps the variants to exceptions: `Config` -> `ConfigurationError`
//! (also a `ValueError`), `Diverged`/`NonFinite` -> `DivergenceError`, `EulerSingularity` /
//! `AirspeedTooLow` / `SingularInput` -> `SingularityError`, `FrenetDegenerate` /
//! `FrenetFlip` -> `ReferenceError`, `Interrupted` -> `KeyboardInterrupt`.

use thiserror::Error;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// A configuration value is out of its valid range, non-finite, or inconsistent.
    #[error("invalid {param} = {value}: {reason}")]
    Config {
        param: String,
        value: String,
        reason: String,
    },

    /// A state left its plausible range (or an internal signal blew up).
    #[error("simulation diverged at t = {t_s} s: {state} = {value:e} exceeds the limit {limit:e}")]
    Diverged {
        t_s: f64,
        state: String,
        value: f64,
        limit: f64,
    },

    /// A state or signal became NaN or infinite.
    #[error("simulation produced a non-finite value at t = {t_s} s: {state} = {value}")]
    NonFinite { t_s: f64, state: String, value: f64 },

    /// The pitch angle reached the Euler-angle singularity |theta| -> pi/2.
    #[error(
        "pitch theta = {theta_rad} rad reached the Euler singularity (limit |theta| < {limit_rad} rad) at t = {t_s} s"
    )]
    EulerSingularity {
        t_s: f64,
        theta_rad: f64,
        limit_rad: f64,
    },

    /// The airspeed is too low for the input matrix B to be invertible.
    #[error(
        "airspeed V = {speed_m_s} m/s is below the minimum {min_m_s} m/s at t = {t_s} s: the input matrix B is singular at zero airspeed"
    )]
    AirspeedTooLow {
        t_s: f64,
        speed_m_s: f64,
        min_m_s: f64,
    },

    /// A matrix that must be inverted is singular (B, or the mass matrix).
    #[error("matrix {matrix} is singular at t = {t_s} s ({detail})")]
    SingularInput {
        t_s: f64,
        matrix: String,
        detail: String,
    },

    /// The desired attitude of the reference does not exist: zero curvature or a degenerate
    /// Frenet frame (frenet mode), or zero horizontal path speed (level and air modes, where the
    /// desired heading is that of the horizontal path velocity).
    #[error("{}", degenerate_text(*.t_s, .what, *.value))]
    FrenetDegenerate { t_s: f64, what: String, value: f64 },

    /// The sign of e_b3 changed, which flips the desired body frame.
    #[error("the reference's Frenet frame flips at t = {t_s} s: e_b3 = {e_b3:e} changed sign (it was {sigma} at t = 0)")]
    FrenetFlip { t_s: f64, e_b3: f64, sigma: f64 },

    /// The adaptive integrator's step fell below its minimum (a singular or very non-smooth
    /// solution, or tolerances too tight for double precision).
    #[error("the adaptive step h = {h_s:e} s fell below the minimum {h_min_s:e} s at t = {t_s} s: the solution is singular or not smooth there, or rtol/atol are too tight")]
    StepTooSmall { t_s: f64, h_s: f64, h_min_s: f64 },

    /// The run was interrupted (Ctrl-C, or a cancellation request).
    #[error("simulation interrupted at t = {t_s} s")]
    Interrupted { t_s: f64 },
}

impl SimError {
    /// Shorthand for a configuration error.
    pub fn config(
        param: impl Into<String>,
        value: impl std::fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        SimError::Config {
            param: param.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// Simulated time at which a run-time error happened (None for configuration errors).
    pub fn time_s(&self) -> Option<f64> {
        match self {
            SimError::Config { .. } => None,
            SimError::Diverged { t_s, .. }
            | SimError::NonFinite { t_s, .. }
            | SimError::EulerSingularity { t_s, .. }
            | SimError::AirspeedTooLow { t_s, .. }
            | SimError::SingularInput { t_s, .. }
            | SimError::FrenetDegenerate { t_s, .. }
            | SimError::FrenetFlip { t_s, .. }
            | SimError::StepTooSmall { t_s, .. }
            | SimError::Interrupted { t_s } => Some(*t_s),
        }
    }
}

/// The message of [`SimError::FrenetDegenerate`]: a zero horizontal speed (level and air
/// modes: the desired heading is undefined) is not about the Frenet frame.
fn degenerate_text(t_s: f64, what: &str, value: f64) -> String {
    if what.starts_with("desired heading") {
        format!(
            "the desired heading flips at t = {t_s} s: {what} = {value:e} rad in one step; \
             the path reverses, or its (air-relative) horizontal speed passes near zero"
        )
    } else if what.starts_with("speed") || what.starts_with("air-relative speed") {
        format!(
            "the desired attitude is undefined at t = {t_s} s: {what} = {value:e}; \
             the (air-relative) path velocity must not vanish (a path that stops or reverses)"
        )
    } else if what.starts_with("horizontal") {
        format!(
            "the desired heading is undefined at t = {t_s} s: {what} = {value:e}; \
             attitude_mode=\"level\" and \"air\" need a non-zero horizontal path speed"
        )
    } else {
        format!(
            "the reference's Frenet frame degenerates at t = {t_s} s: {what} = {value:e} \
             (use attitude_mode=\"level\" for straight paths)"
        )
    }
}

/// Check that a configuration number is finite.
pub fn check_finite(param: &str, value: f64) -> Result<f64, SimError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(SimError::config(param, value, "must be finite"))
    }
}

/// Check that a configuration number is finite and strictly positive.
pub fn check_positive(param: &str, value: f64) -> Result<f64, SimError> {
    check_finite(param, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(SimError::config(param, value, "must be > 0"))
    }
}
