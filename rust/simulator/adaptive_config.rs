//! Configuration of an adaptive run ([`super::adaptive_run`]): horizon, sample grid,
//! tolerances, step limits, their validation, and the default absolute tolerances (one scale
//! per block of the state, SI units).

use super::loops::{ADAPTIVE_FULL_N, ADAPTIVE_N};
use super::{LoopKind, Simulator, MAX_RECORDS};
use crate::control::regressor::REG_LEN;
use crate::error::{check_finite, SimError};
use crate::integrator::tsit5::StepControl;

/// Horizon, recording grid, tolerances and step limits of one adaptive run.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptiveConfig {
    pub t_final_s: f64,
    /// Interval of the recorded samples (the dense output is sampled there).
    pub record_dt_s: f64,
    /// Relative tolerance (> 0).
    pub rtol: f64,
    /// Absolute tolerances in the spec layout (`Simulator::n_states()` numbers, SI units of
    /// each state); `None`: `rtol * scale` with the block scales of [`default_scales_full`].
    /// The adaptive loop's 12 structurally zero Yf entries are not integrated: their values
    /// are ignored.
    pub atol: Option<Vec<f64>>,
    /// Smallest step (s) before the run stops with [`SimError::StepTooSmall`].
    pub h_min_s: f64,
    /// Largest step (s).
    pub h_max_s: f64,
    /// Keep the (t, h) of every accepted step in the result (for step-size plots).
    pub keep_steps: bool,
}

impl AdaptiveConfig {
    /// Defaults: h_min = 1e-10 s, no step limit, no step history.
    pub fn new(t_final_s: f64, record_dt_s: f64, rtol: f64) -> Self {
        AdaptiveConfig {
            t_final_s,
            record_dt_s,
            rtol,
            atol: None,
            h_min_s: StepControl::default().h_min_s,
            h_max_s: f64::INFINITY,
            keep_steps: false,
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

/// Natural magnitudes (SI) of the blocks of the spec layout; the default absolute tolerance
/// is `rtol` times these.
///
/// | block | states | scale |
/// |---|---|---|
/// | attitude phi, theta, psi | rad | 1 |
/// | position x_n, y_e, z_d | m | 100 |
/// | body rates p, q, r | rad/s | 0.01 |
/// | body velocities u, v, w | m/s | 1 |
/// | zf1, zf2 (rows 0-2 / 3-5), adaptive | like z1 / z2 | 0.01 / 1 |
/// | Yf, adaptive | (N or N m) / theta_j | 1 |
/// | thetahat_j, adaptive | units of theta_j | |thetahat_j(0)| (1e4 if 0) |
/// | int z1 dt, PID (rows 0-2 / 3-5) | rad s / m s | 1 / 100 |
///
/// Chosen from the magnitudes on the paper scenario (100 s, gain sets A and B): attitude
/// 0.1-1 rad, position up to 2e4 m, rates 0.02-0.3 rad/s, velocities 5-360 m/s, zf1/zf2
/// rows 0-2 1e-2..1e-1 and rows 3-5 20-160, Yf entries up to 1e-2..90 (decaying to 1e-10
/// after the transient), thetahat 6e4..3e8. The scales set a floor below which a block's
/// error is not resolved (a decayed Yf entry need not be integrated to 1e-9 of itself);
/// above it `rtol` alone controls (the norm's `rtol * |y|` term). Yf is the block that sets
/// the step on the helix: with scale 1e-3 instead of 1 a 100 s run of gain set A needs 3x
/// the steps (2157 vs 730 at rtol 1e-6) for a 3x smaller position error (1.2e-7 vs
/// 4.2e-7 m), i.e. no gain in time to accuracy; every other block changes the step count by
/// < 1 % when its scale is raised 1000x (docs/step-size.md).
pub fn default_scales_full(sim: &Simulator) -> Vec<f64> {
    let mut v = vec![1.0, 1.0, 1.0, 100.0, 100.0, 100.0];
    v.extend([0.01; 3]);
    v.extend([1.0; 3]);
    match &sim.kind {
        LoopKind::Adaptive(l) => {
            v.extend([0.01, 0.01, 0.01, 1.0, 1.0, 1.0]);
            v.extend([0.01, 0.01, 0.01, 1.0, 1.0, 1.0]);
            v.extend([1.0; 48]);
            v.extend(
                l.theta_hat0
                    .iter()
                    .map(|t| if *t == 0.0 { 1e4 } else { t.abs() }),
            );
        }
        LoopKind::Pid(_) => {
            v.extend([1.0, 1.0, 1.0, 100.0, 100.0, 100.0]);
        }
    }
    v
}

/// Index in the spec layout (80) of the adaptive loop's integrated state `i` (68).
pub(super) fn adaptive_full_index(i: usize) -> usize {
    const YF: usize = 24;
    match i {
        0..YF => i,
        _ if i < YF + REG_LEN => {
            // Compact Yf: rows 0-2 full (8 columns), rows 3-5 columns 4-7 (loops.rs labels).
            let k = i - YF;
            let (r, c) = if k < 24 {
                (k / 8, k % 8)
            } else {
                (3 + (k - 24) / 4, 4 + (k - 24) % 4)
            };
            YF + 6 * c + r
        }
        _ => i + (ADAPTIVE_FULL_N - ADAPTIVE_N),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compact_to_full_index_is_a_bijection_onto_the_nonzero_entries() {
        let mut seen = [false; ADAPTIVE_FULL_N];
        for i in 0..ADAPTIVE_N {
            let k = adaptive_full_index(i);
            assert!(!seen[k], "index {k} twice");
            seen[k] = true;
        }
        // The 12 zero entries of Yf: rows 3-5, columns 0-3 (full index 24 + 6 c + r).
        for c in 0..4 {
            for r in 3..6 {
                assert!(!seen[24 + 6 * c + r]);
            }
        }
        assert_eq!(adaptive_full_index(60), 72);
        assert_eq!(adaptive_full_index(67), 79);
    }
}
