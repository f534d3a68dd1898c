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
//! horizontal, to the right, `w` down.
//!
//! **The hull's cut** (amended 11.1): the point model holds only for wavelengths longer than
//! the hull, so the turbulence ends at `omega_hull = 2 pi V_ref / l_hull` (rad/s; `l_hull` =
//! `hull_length_m`, default 230 m) and the variance above it is not put back: the hull
//! averages the short gusts out. `l_hull = 0` is a point hull, `omega_hull = inf` (the first
//! edition of 11.1).
//!
//! Realisation per axis: `N` bins spread logarithmically over the band `[omega_lo, omega_hi]`,
//! `omega_lo = lo V_ref / L`, `omega_hi = min(hi V_ref / L, omega_hull)` (`[lo, hi]` =
//! `band_v_per_l`, default `[1e-2, 1e2]`, so by default `omega_hi = omega_hull`), one frequency
//! per bin at a log-uniform jitter inside it, amplitude `sqrt(2 Phi(omega_k) d omega_k)` with
//! `d omega_k` the bin's width, a uniform phase; then one factor per axis makes
//! `sum_k a_k^2 / 2 = integral_0^omega_hull Phi` in closed form (the variance below the band,
//! and between its end and the hull's cut if the band ends first, is kept by the common
//! factor; with `l_hull = 0` the target is `sigma^2`, as in the first edition). The terms are
//! `a_k sin(omega_k t + phase_k)` (a uniform phase makes sin and cos the same process).
//!
//! The first edition (band `[1e-2, 1e2] V/L`, variance `sigma^2`) is `hull_length_m = 0`
//! with the default band: the same realisation to the bit.
//!
//! Random numbers: [`SplitMix64`] seeded with `seed`, drawn per axis in the order u, v, w and
//! per bin in increasing frequency: the jitter, then the phase. The realisation is a
//! deterministic function of the configuration: the same on every platform (and for every
//! step size: the step only decides where it is sampled).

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
    /// `l_hull` (m), >= 0: the turbulence ends at `2 pi V_ref / l_hull`; 0 = a point (no cut).
    pub hull_length_m: f64,
}

/// The stratosphere airship's hull length (m): Table 1's volume as a 3:1 prolate spheroid,
/// `2 (27 Vol / (4 pi))^(1/3)` = 233 m, rounded (docs/model.md section 11.1).
pub const HULL_LENGTH_M: f64 = 230.0;

impl DrydenConfig {
    /// The stratosphere defaults of docs/model.md section 11.1 for the airspeed `v_ref_m_s`:
    /// `sigma = 0.9 m/s`, `L = 533 m` on every axis, N = 64, band `[1e-2, 1e2] V/L` cut at
    /// the hull (`l_hull` = [`HULL_LENGTH_M`]), seed 0.
    pub fn stratosphere(v_ref_m_s: f64) -> Self {
        DrydenConfig {
            sigma_m_s: [0.9; 3],
            length_m: [533.0; 3],
            v_ref_m_s,
            seed: 0,
            n_per_axis: 64,
            band_v_per_l: [1e-2, 1e2],
            hull_length_m: HULL_LENGTH_M,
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
        let name = format!("{p}.hull_length_m");
        let l = check_finite(&name, self.hull_length_m)?;
        if !(l >= 0.0) {
            return Err(SimError::config(
                name,
                l,
                "must be >= 0 (0: a point, no cut)",
            ));
        }
        let cut = self.hull_cut_rad_s();
        for i in 0..3 {
            let lo = self.band_v_per_l[0] * self.v_ref_m_s / self.length_m[i];
            if !(lo < cut) {
                return Err(SimError::config(
                    name,
                    l,
                    format!(
                        "the hull's cut 2 pi v_ref_m_s / hull_length_m = {cut} rad/s must lie \
                         above the band's lower end band_v_per_l[0] v_ref_m_s / length_m[{i}] \
                         = {lo} rad/s"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// `omega_hull = 2 pi V_ref / l_hull` (rad/s), infinite for a point hull (`l_hull = 0`).
    pub fn hull_cut_rad_s(&self) -> f64 {
        if self.hull_length_m == 0.0 {
            f64::INFINITY
        } else {
            TAU * self.v_ref_m_s / self.hull_length_m
        }
    }

    /// The variance the amplitudes of `axis` sum to, `sum a_k^2 / 2 =
    /// integral_0^omega_hull Phi_axis` (m^2/s^2): [`Self::cumulative_variance`] at the hull's
    /// cut, `sigma^2` for a point hull.
    pub fn target_variance(&self, axis: usize) -> f64 {
        let cut = self.hull_cut_rad_s();
        if cut.is_finite() {
            self.cumulative_variance(axis, cut)
        } else {
            self.sigma_m_s[axis].powi(2)
        }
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

    /// The band `(omega_lo, omega_hi)` of `axis` (rad/s): `omega_lo = lo V/L`, `omega_hi =
    /// min(hi V/L, omega_hull)`. Bin edges: `edge_k = omega_lo exp(k D)`,
    /// `D = ln(omega_hi / omega_lo) / N`; bin `k` is `[edge_k, edge_k exp(D)]`.
    pub fn band_rad_s(&self, axis: usize) -> (f64, f64) {
        let s = self.v_ref_m_s / self.length_m[axis];
        let hi = self.band_v_per_l[1] * s;
        (self.band_v_per_l[0] * s, hi.min(self.hull_cut_rad_s()))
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
            // A point hull keeps the first edition's operations (the same bits).
            let scale = if self.hull_length_m == 0.0 {
                sigma / var.sqrt()
            } else {
                (self.target_variance(axis) / var).sqrt()
            };
            for t in &mut terms[first..] {
                t.amplitude_m_s *= scale;
            }
        }
        SinusoidSet::in_frame(Self::frame(mean_wind_ned_m_s), terms)
    }
}
