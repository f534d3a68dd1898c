//! Configuration of an adaptive run ([`super::tsit5_driver`]): horizon, sample grid,
//! tolerances, step limits and their validation. The default absolute tolerances are `rtol`
//! times the closed loop's natural scales ([`crate::simulator::ClosedLoop::state_scales`]: one scale per
//! block of the state, SI units, given by the plant, the controller and the actuation).

use super::tsit5::StepControl;
use crate::error::{check_finite, SimError};
use crate::simulator::{MAX_RECORDS, MAX_STEPS};

/// Most accepted steps kept with [`AdaptiveConfig::keep_steps`] by default (16 B each: 160 MB;
/// python/stratotrack/run/args.py `MAX_KEPT_STEPS`).
pub const MAX_KEPT_STEPS: usize = 10_000_000;

/// Horizon, recording grid, tolerances and step limits of one adaptive run.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptiveConfig {
    pub t_final_s: f64,
    /// Interval of the recorded samples (the dense output is sampled there).
    pub record_dt_s: f64,
    /// Relative tolerance (> 0).
    pub rtol: f64,
    /// Absolute tolerances in the documented layout (docs/model.md section 1.1) (`Simulator::n_states()` numbers, SI units of
    /// each state); `None`: `rtol * scale` with the block scales of
    /// [`crate::simulator::ClosedLoop::state_scales`].
    /// The adaptive loop's 12 structurally zero Yf entries are not integrated: their values
    /// are ignored.
    pub atol: Option<Vec<f64>>,
    /// Smallest step (s) before the run stops with [`SimError::StepTooSmall`].
    pub h_min_s: f64,
    /// Largest step (s).
    pub h_max_s: f64,
    /// Keep the (t, h) of every accepted step in the result (for step-size plots).
    pub keep_steps: bool,
    /// Keep every located state event in the result (counts per kind are always kept).
    pub keep_events: bool,
    /// Most steps (accepted + rejected) before the run stops with a configuration error
    /// naming `h_min_s`; default [`MAX_STEPS`] (1e11, the RK4 limit). A run's limit, settable
    /// so that tests reach it without 1e11 steps.
    pub max_steps: u64,
    /// Most steps kept with `keep_steps` before the run stops with a configuration error
    /// naming `keep_steps`; default [`MAX_KEPT_STEPS`].
    pub max_kept_steps: usize,
}

impl AdaptiveConfig {
    /// Defaults: h_min = 1e-10 s, no step-size limit, no step history, the documented step
    /// limits ([`MAX_STEPS`], [`MAX_KEPT_STEPS`]).
    pub fn new(t_final_s: f64, record_dt_s: f64, rtol: f64) -> Self {
        AdaptiveConfig {
            t_final_s,
            record_dt_s,
            rtol,
            atol: None,
            h_min_s: StepControl::default().h_min_s,
            h_max_s: f64::INFINITY,
            keep_steps: false,
            keep_events: false,
            max_steps: MAX_STEPS,
            max_kept_steps: MAX_KEPT_STEPS,
        }
    }

    /// Validate against a simulator with `n_states` states; returns the number of record
    /// intervals (samples - 1).
    pub fn n_records(&self, n_states: usize) -> Result<usize, SimError> {
        let (t, dt) = (self.t_final_s, self.record_dt_s);
        if !t.is_finite() || t < 0.0 {
            return Err(SimError::config("t_final_s", t, "must be finite and >= 0"));
        }
        if !dt.is_finite() || dt <= 0.0 {
            return Err(SimError::config(
                "record_dt_s",
                dt,
                "must be finite and > 0",
            ));
        }
        if !self.rtol.is_finite() || self.rtol <= 0.0 {
            return Err(SimError::config(
                "rtol",
                self.rtol,
                "must be finite and > 0",
            ));
        }
        if self.rtol < 1e-14 {
            return Err(SimError::config(
                "rtol",
                self.rtol,
                "must be >= 1e-14 (tighter is below double-precision round-off)",
            ));
        }
        if let Some(a) = &self.atol {
            if a.len() != n_states {
                return Err(SimError::config(
                    "atol",
                    format!("{} values", a.len()),
                    format!("must have one value per state ({n_states})"),
                ));
            }
            if let Some(i) = a.iter().position(|v| !v.is_finite() || *v < 0.0) {
                return Err(SimError::config(
                    format!("atol[{i}]"),
                    a[i],
                    "must be finite and >= 0",
                ));
            }
        }
        check_finite("h_min_s", self.h_min_s)?;
        if !(self.h_min_s > 0.0) {
            return Err(SimError::config("h_min_s", self.h_min_s, "must be > 0"));
        }
        if !(self.h_max_s >= self.h_min_s) {
            return Err(SimError::config(
                "h_max_s",
                self.h_max_s,
                format!("must be >= h_min_s = {}", self.h_min_s),
            ));
        }
        let n = (t / dt).round();
        if (n * dt - t).abs() > 1e-9 * t.max(dt) {
            return Err(SimError::config(
                "t_final_s",
                t,
                format!(
                    "must be a whole number of record_dt_s = {dt} (nearest: {} s)",
                    n * dt
                ),
            ));
        }
        if n + 1.0 > MAX_RECORDS as f64 {
            return Err(SimError::config(
                "record_dt_s",
                dt,
                format!("would record {} samples (limit {MAX_RECORDS})", n + 1.0),
            ));
        }
        Ok(n as usize)
    }
}
