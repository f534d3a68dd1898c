//! Dryden turbulence (MIL-F-8785C form) realised as a seeded sum of sinusoids
//! (docs/model.md section 11.1).
//!
//! One-sided spectra over angular frequency `omega >= 0` (rad/s), `integral Phi = sigma^2`,
//! with `x = L omega / V_ref`:
//!
//! * `Phi_u = sigma_u^2 (2 L_u / (pi V_ref)) / (1 + x^2)`
//! * `Phi_v = sigma_v^2 (L_v / (pi V_ref)) (1 + 3 x^2) / (1 + x^2)^2`, `Phi_w` alike.
//!
//! Axes: `u` along the mean wind's horizontal direction (north without one), `v` across it,
//! horizontal, to the right, `w` down. Realisation per axis: `N` bins spread logarithmically
//! over `[lo, hi] V_ref / L` (default `[1e-2, 1e2]`), one frequency per bin at a log-uniform
//! jitter inside it, amplitude `sqrt(2 Phi(omega_k) d omega_k)` with `d omega_k` the bin's
//! width, a uniform phase; then one factor per axis makes `sum_k a_k^2 / 2 = sigma^2` (this
//! puts back the about 1 % of variance outside the band). The terms are `a_k sin(omega_k t +
//! phase_k)` (a uniform phase makes sin and cos the same process).
//!
//! Random numbers: [`SplitMix64`] seeded with `seed`, drawn per axis in the order u, v, w and
//! per bin in increasing frequency: the jitter, then the phase. The realisation is a
//! deterministic function of the configuration: the same on every platform.

use std::f64::consts::{PI, TAU};

use super::rng::SplitMix64;
use super::sinusoids::{Sinusoid, SinusoidSet};
use crate::error::{check_finite, check_positive, SimError};
use crate::{Mat3, Vec3};

/// Most frequencies per axis.
pub const MAX_PER_AXIS: usize = 1024;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrydenConfig {
    /// `[sigma_u, sigma_v, sigma_w]` (m/s), >= 0.
    pub sigma_m_s: [f64; 3],
    /// `[L_u, L_v, L_w]` (m), > 0.
    pub length_m: [f64; 3],
    /// `V_ref` (m/s), > 0: the airspeed that turns the spatial spectra into temporal ones.
    pub v_ref_m_s: f64,
    pub seed: u64,
    /// `N`, frequencies per axis (1..=1024).
    pub n_per_axis: usize,
    /// The band `[lo, hi]` in units of `V_ref / L`, `0 < lo < hi`.
    pub band_v_per_l: [f64; 2],
}

impl DrydenConfig {
    /// The stratosphere defaults of docs/model.md section 11.1 for the airspeed `v_ref_m_s`:
    /// `sigma = 0.9 m/s`, `L = 533 m` on every axis, N = 64, band `[1e-2, 1e2] V/L`, seed 0.
    pub fn stratosphere(v_ref_m_s: f64) -> Self {
        DrydenConfig {
            sigma_m_s: [0.9; 3],
            length_m: [533.0; 3],
            v_ref_m_s,
            seed: 0,
            n_per_axis: 64,
            band_v_per_l: [1e-2, 1e2],
        }
    }

    /// Check every value; errors name `wind.turbulence.<field>`.
    pub fn validate(&self) -> Result<(), SimError> {
        let p = "wind.turbulence";
        for i in 0..3 {
            let name = format!("{p}.sigma_m_s[{i}]");
            let s = check_finite(&name, self.sigma_m_s[i])?;
            if !(s >= 0.0) {
                return Err(SimError::config(name, s, "must be >= 0"));
            }
            check_positive(&format!("{p}.length_m[{i}]"), self.length_m[i])?;
        }
        check_positive(&format!("{p}.v_ref_m_s"), self.v_ref_m_s)?;
        if !(1..=MAX_PER_AXIS).contains(&self.n_per_axis) {
            return Err(SimError::config(
                format!("{p}.n_per_axis"),
                self.n_per_axis,
                format!("must be between 1 and {MAX_PER_AXIS}"),
            ));
        }
        let [lo, hi] = self.band_v_per_l;
        let name = format!("{p}.band_v_per_l");
        let text = format!("({lo}, {hi})");
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi) {
            return Err(SimError::config(
                name,
                text,
                "needs 0 < lo < hi, both finite",
            ));
        }
        Ok(())
    }

    /// `Phi_axis(omega)` (m^2/s^2 per rad/s), axis 0 = u, 1 = v, 2 = w.
    pub fn spectrum(&self, axis: usize, omega_rad_s: f64) -> f64 {
        let (s, l, v) = (self.sigma_m_s[axis], self.length_m[axis], self.v_ref_m_s);
        let x2 = (l * omega_rad_s / v).powi(2);
        if axis == 0 {
            s * s * (2.0 * l / (PI * v)) / (1.0 + x2)
        } else {
            s * s * (l / (PI * v)) * (1.0 + 3.0 * x2) / ((1.0 + x2) * (1.0 + x2))
        }
    }

    /// `integral_0^omega Phi_axis` in closed form: `sigma^2 (2/pi) atan x` for u,
    /// `sigma^2 (2 atan x - x / (1 + x^2)) / pi` for v and w.
    pub fn cumulative_variance(&self, axis: usize, omega_rad_s: f64) -> f64 {
        let s2 = self.sigma_m_s[axis].powi(2);
        let x = self.length_m[axis] * omega_rad_s / self.v_ref_m_s;
        if axis == 0 {
            s2 * 2.0 / PI * x.atan()
        } else {
            s2 * (2.0 * x.atan() - x / (1.0 + x * x)) / PI
        }
    }

    /// The bin edges `[lo, hi] V/L` of `axis` (rad/s): `edge_k = lo exp(k D)`,
    /// `D = ln(hi / lo) / N`; bin `k` is `[edge_k, edge_k exp(D)]`.
    pub fn band_rad_s(&self, axis: usize) -> (f64, f64) {
        let s = self.v_ref_m_s / self.length_m[axis];
        (self.band_v_per_l[0] * s, self.band_v_per_l[1] * s)
    }

    /// The `(u, v, w)` frame in NED for a mean wind (columns `e_u, e_v, e_w`); `None` when the
    /// mean wind has no horizontal part (then `u, v, w` = north, east, down).
    pub fn frame(mean_wind_ned_m_s: &Vec3) -> Option<Mat3> {
        let (n, e) = (mean_wind_ned_m_s.x, mean_wind_ned_m_s.y);
        let h = n.hypot(e);
        if !(h > 0.0) {
            return None;
        }
        let (c, s) = (n / h, e / h);
        Some(Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0))
    }

    /// The realisation for the mean wind `mean_wind_ned_m_s` (which fixes the u direction).
    /// Axes with `sigma = 0` get no terms. Call [`Self::validate`] first.
    pub fn realise(&self, mean_wind_ned_m_s: &Vec3) -> SinusoidSet {
        let n = self.n_per_axis;
        let mut rng = SplitMix64::new(self.seed);
        let mut terms = Vec::with_capacity(3 * n);
        for axis in 0..3 {
            let (lo, hi) = self.band_rad_s(axis);
            let d = (hi / lo).ln() / n as f64;
            let grow = d.exp_m1();
            let first = terms.len();
            let mut var = 0.0;
            for k in 0..n {
                let jitter = rng.next_f64();
                let phase = TAU * rng.next_f64();
                let edge = lo * (k as f64 * d).exp();
                let omega = edge * (jitter * d).exp();
                let a2 = 2.0 * self.spectrum(axis, omega) * (edge * grow);
                var += 0.5 * a2;
                terms.push(Sinusoid {
                    axis,
                    amplitude_m_s: a2.sqrt(),
                    omega_rad_s: omega,
                    phase_rad: phase,
                });
            }
            let sigma = self.sigma_m_s[axis];
            if sigma == 0.0 {
                terms.truncate(first);
                continue;
            }
            let scale = sigma / var.sqrt();
            for t in &mut terms[first..] {
                t.amplitude_m_s *= scale;
            }
        }
        SinusoidSet::in_frame(Self::frame(mean_wind_ned_m_s), terms)
    }
}
