//! The validated actuator model: saturation, lag dynamics and the applied input
//! (docs/model.md section 10).
//!
//! Channels `a = [F_1, F_2, mu_1, mu_2, delta_R, delta_E]` (N, N, rad, rad, rad, rad) and the
//! input `u = [F_1 cos mu_1, F_2 cos mu_2, F_1 sin mu_1, F_2 sin mu_2, delta_R, delta_E]`
//! (propeller `i` owns `u_i` and `u_{i+2}`). The lag states are six numbers in channel order;
//! the entries of channels without a lag are ignored (and get derivative 0).
//!
//! Hot-loop API (no allocation, everything by value or into caller-owned arrays):
//! [`Actuators::eval`] (applied `u` and the lag derivatives at once), or separately
//! [`Actuators::applied_u`] and [`Actuators::lag_derivs`]. The expensive functions
//! (`hypot`, `atan2`, `sin_cos`, the fast versions of [`crate::fastmath`]) run only for the
//! channels whose configuration needs them.

use super::actuator_config::{ActuatorConfig, AdaptWhenSaturated, VectoringRange};
use super::actuator_limits::{Arc, Clamped};
use super::held::{Auto, Decide};
use crate::error::SimError;
use crate::fastmath::{atan2, hypot, sin_cos};
use crate::Vec6;

/// Channel indices into `a` and into the lag states.
pub const F1: usize = 0;
pub const F2: usize = 1;
pub const MU1: usize = 2;
pub const MU2: usize = 3;
pub const RUDDER: usize = 4;
pub const ELEVATOR: usize = 5;
/// Channel names, in channel order.
pub const CHANNEL_NAMES: [&str; 6] = ["F_1", "F_2", "mu_1", "mu_2", "delta_R", "delta_E"];

/// Without a thrust limit, the near-zero-thrust scale `F_eps` (N).
pub const F_EPS_UNLIMITED_N: f64 = 100.0;
/// With a thrust limit, `F_eps = F_EPS_FRACTION F_max`.
pub const F_EPS_FRACTION: f64 = 0.01;

/// Per-channel limit flags of one evaluation (bit `j` = channel `j`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Flags {
    /// The command was clipped by `sat` (a position limit).
    pub position: u8,
    /// The lag's rate was clipped (set by the derivative evaluation only).
    pub rate: u8,
}

impl Flags {
    #[inline]
    pub fn at_position_limit(self, channel: usize) -> bool {
        self.position & (1 << channel) != 0
    }
    #[inline]
    pub fn rate_limited(self, channel: usize) -> bool {
        self.rate & (1 << channel) != 0
    }
    /// Any channel at a position or rate limit (the "saturated" of `adapt_when_saturated`).
    #[inline]
    pub fn any(self) -> bool {
        (self.position | self.rate) != 0
    }
    #[inline]
    pub fn union(self, o: Flags) -> Flags {
        Flags {
            position: self.position | o.position,
            rate: self.rate | o.rate,
        }
    }
}

/// One propeller's command: commanded and saturated thrust and angle. Fields that the
/// configuration does not need are not computed (left 0).
#[derive(Debug, Clone, Copy)]
pub(super) struct Prop {
    pub f_cmd: f64,
    pub f_sat: f64,
    pub f_clip: bool,
    pub mu_sat: f64,
    pub mu_clip: Clamped,
}

/// The validated actuator model, cheap to copy; build it with [`Actuators::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuators {
    config: ActuatorConfig,
    pub(super) f_max_n: f64,
    pub(super) thrust_limited: bool,
    pub(super) arc: Option<Arc>,
    pub(super) surface_max_rad: [f64; 2],
    pub(super) lagged: [bool; 6],
    /// Every channel lagged: the applied input is a function of the lag states alone.
    all_lagged: bool,
    /// Every channel lagged and no vectoring range: the derivatives' two-lane fast path.
    pub(super) lagged_circle: bool,
    pub(super) inv_tau: [f64; 6],
    pub(super) rate: [f64; 6],
    pub(super) f_eps_n: f64,
}

impl Actuators {
    /// Validate the configuration ([`ActuatorConfig::validate`]) and precompute the model.
    pub fn new(config: ActuatorConfig) -> Result<Self, SimError> {
        config.validate()?;
        let dynamics = config.channel_dynamics();
        let mut lagged = [false; 6];
        let mut inv_tau = [0.0; 6];
        let mut rate = [f64::INFINITY; 6];
        for (j, d) in dynamics.iter().enumerate() {
            if let Some(tau) = d.lag_s {
                lagged[j] = true;
                inv_tau[j] = 1.0 / tau;
                rate[j] = d.rate.unwrap_or(f64::INFINITY);
            }
        }
        let arc = match config.vectoring {
            VectoringRange::WholeCircle => None,
            VectoringRange::Arc { min_rad, max_rad } => Some(Arc::new(min_rad, max_rad)),
        };
        Ok(Actuators {
            config,
            f_max_n: config.thrust_max_n.unwrap_or(f64::INFINITY),
            thrust_limited: config.thrust_max_n.is_some(),
            arc,
            surface_max_rad: [
                config.rudder_max_rad.unwrap_or(f64::INFINITY),
                config.elevator_max_rad.unwrap_or(f64::INFINITY),
            ],
            lagged,
            all_lagged: lagged == [true; 6],
            lagged_circle: lagged == [true; 6] && arc.is_none(),
            inv_tau,
            rate,
            f_eps_n: config
                .thrust_max_n
                .map_or(F_EPS_UNLIMITED_N, |f| F_EPS_FRACTION * f),
        })
    }

    pub fn config(&self) -> &ActuatorConfig {
        &self.config
    }

    pub fn adapt_when_saturated(&self) -> AdaptWhenSaturated {
        self.config.adapt_when_saturated
    }

    /// Whether any channel has a lag (then the lag states join the integrated state).
    #[inline]
    pub fn any_lagged(&self) -> bool {
        self.lagged.iter().any(|&l| l)
    }

    /// Whether every channel has a lag (then the applied input is [`Self::lagged_input`], a
    /// function of the lag states alone).
    #[inline]
    pub fn all_lagged(&self) -> bool {
        self.all_lagged
    }

    /// Whether channel `j` has a lag.
    #[inline]
    pub fn lagged(&self, channel: usize) -> bool {
        self.lagged[channel]
    }

    /// No limit and no lag: the applied input is the command, bit for bit.
    pub fn is_ideal(&self) -> bool {
        self.config
            == ActuatorConfig {
                adapt_when_saturated: self.config.adapt_when_saturated,
                ..ActuatorConfig::default()
            }
    }

    /// The near-zero-thrust scale `F_eps` (N) of the vectoring lag's weighting.
    pub fn f_eps_n(&self) -> f64 {
        self.f_eps_n
    }

    /// Both propellers' commands; with `full`, every field, else only what the configuration
    /// needs (the propellers share their configuration, so both need the same).
    #[inline(always)]
    pub(super) fn props<D: Decide>(&self, d: &D, u: &Vec6, full: bool) -> [Prop; 2] {
        let need_mu = full || self.lagged[MU1] || self.arc.is_some();
        let need_f = need_mu || self.thrust_limited || self.lagged[F1];
        let mut p = [Prop {
            f_cmd: 0.0,
            f_sat: 0.0,
            f_clip: false,
            mu_sat: 0.0,
            mu_clip: Clamped::Inside,
        }; 2];
        if need_f {
            for (i, pi) in p.iter_mut().enumerate() {
                pi.f_cmd = hypot(u[i], u[i + 2]);
                pi.f_clip = d.f_clip(i, pi.f_cmd, self.f_max_n);
                pi.f_sat = if pi.f_clip { self.f_max_n } else { pi.f_cmd };
            }
        }
        if need_mu {
            let mu = atan2_pair([u[2], u[3]], [u[0], u[1]]);
            for (i, (pi, m)) in p.iter_mut().zip(mu).enumerate() {
                (pi.mu_sat, pi.mu_clip) = match &self.arc {
                    Some(arc) => d.arc(arc, i, m),
                    None => (m, Clamped::Inside),
                };
            }
        }
        p
    }

    #[inline(always)]
    fn position_bits(p: &[Prop; 2]) -> u8 {
        let mut bits = 0u8;
        for (i, pi) in p.iter().enumerate() {
            if pi.f_clip {
                bits |= 1 << i;
            }
            if pi.mu_clip != Clamped::Inside {
                bits |= 1 << (2 + i);
            }
        }
        bits
    }

    /// `(value, clipped)` of surface `k` (0 rudder, 1 elevator) for the command `v`.
    #[inline(always)]
    fn surface_sat(&self, k: usize, v: f64) -> (f64, bool) {
        Auto.surface(k, v, self.surface_max_rad[k])
    }

    #[inline(always)]
    fn applied_from<D: Decide>(
        &self,
        d: &D,
        p: &[Prop; 2],
        u: &Vec6,
        lag: &[f64; 6],
    ) -> (Vec6, Flags) {
        let mut out = *u;
        let mut position = Self::position_bits(p);
        let sc_lag = if self.lagged[MU1] {
            sin_cos_pair([lag[MU1], lag[MU2]])
        } else {
            [(0.0, 1.0); 2]
        };
        for (i, pi) in p.iter().enumerate() {
            let clipped_mu = pi.mu_clip != Clamped::Inside;
            let (ox, oz) = if self.lagged[2 + i] {
                let (s, c) = sc_lag[i];
                let f = if self.lagged[i] { lag[i] } else { pi.f_sat };
                (f * c, f * s)
            } else if self.lagged[i] || clipped_mu {
                let f = if self.lagged[i] { lag[i] } else { pi.f_sat };
                let (s, c) = match (&self.arc, clipped_mu) {
                    (Some(arc), true) => arc.bound_sin_cos(pi.mu_clip),
                    _ if pi.f_cmd > 0.0 => (u[i + 2] / pi.f_cmd, u[i] / pi.f_cmd),
                    // No thrust commanded: no direction; take mu = 0.
                    _ => (0.0, 1.0),
                };
                (f * c, f * s)
            } else if pi.f_clip {
                // Only the magnitude is cut: scale the commanded components.
                let k = self.f_max_n / pi.f_cmd;
                (u[i] * k, u[i + 2] * k)
            } else {
                (u[i], u[i + 2])
            };
            out[i] = ox;
            out[i + 2] = oz;
        }
        for k in 0..2 {
            let j = RUDDER + k;
            let (v, clipped) = d.surface(k, u[j], self.surface_max_rad[k]);
            if clipped {
                position |= 1 << j;
            }
            out[j] = if self.lagged[j] { lag[j] } else { v };
        }
        (out, Flags { position, rate: 0 })
    }

    #[inline(always)]
    fn derivs_from<D: Decide>(
        &self,
        d: &D,
        p: &[Prop; 2],
        u: &Vec6,
        lag: &[f64; 6],
        out: &mut [f64; 6],
    ) -> u8 {
        let raw = self.raw_rates(d, p, u, lag);
        let mut bits = 0u8;
        for j in 0..6 {
            let (v, hit) = d.rate(j, raw[j], self.rate[j]);
            if hit {
                bits |= 1 << j;
            }
            out[j] = v;
        }
        bits
    }

    /// The unclamped lag rates `w_j (sat(a_cmd)_j - a_j) / tau_j` (0 without a lag).
    #[inline(always)]
    pub(super) fn raw_rates<D: Decide>(
        &self,
        d: &D,
        p: &[Prop; 2],
        u: &Vec6,
        lag: &[f64; 6],
    ) -> [f64; 6] {
        let mut raw = [0.0; 6];
        for (i, pi) in p.iter().enumerate() {
            if self.lagged[i] {
                raw[i] = (pi.f_sat - lag[i]) * self.inv_tau[i];
            }
            let j = 2 + i;
            if self.lagged[j] {
                let diff = match self.arc {
                    Some(_) => pi.mu_sat - lag[j],
                    None => d.circle_diff(i, pi.mu_sat - lag[j]),
                };
                let w = d.weight(i, pi.f_cmd, self.f_eps_n);
                raw[j] = (w * diff) * self.inv_tau[j];
            }
        }
        for k in 0..2 {
            let j = RUDDER + k;
            if self.lagged[j] {
                raw[j] = (d.surface(k, u[j], self.surface_max_rad[k]).0 - lag[j]) * self.inv_tau[j];
            }
        }
        raw
    }

    /// The applied input `u(a)` for the command `u_cmd` and the lag states `lag`, with the
    /// position flags. A propeller that is neither lagged nor clipped passes the command's
    /// own components unchanged (bit for bit); so does a surface. A propeller clipped only in
    /// thrust gets its commanded components scaled by `F_max / F_cmd` (= `u(a)`, direction
    /// kept); with a zero commanded thrust a lagged thrust acts along `mu = 0`.
    #[inline]
    pub fn applied_u(&self, u_cmd: &Vec6, lag: &[f64; 6]) -> (Vec6, Flags) {
        let p = self.props(&Auto, u_cmd, false);
        self.applied_from(&Auto, &p, u_cmd, lag)
    }

    /// [`Self::applied_u`] and [`Self::lag_derivs`] in one call (the command is decomposed
    /// once).
    #[inline]
    pub fn eval(&self, u_cmd: &Vec6, lag: &[f64; 6], out: &mut [f64; 6]) -> (Vec6, Flags) {
        self.eval_in(&Auto, u_cmd, lag, out)
    }

    /// [`Self::eval`] with the switches decided by `d` (a held mode, or [`Auto`]).
    #[inline(always)]
    pub(super) fn eval_in<D: Decide>(
        &self,
        d: &D,
        u_cmd: &Vec6,
        lag: &[f64; 6],
        out: &mut [f64; 6],
    ) -> (Vec6, Flags) {
        let p = self.props(d, u_cmd, false);
        let (u, mut flags) = self.applied_from(d, &p, u_cmd, lag);
        flags.rate = self.derivs_from(d, &p, u_cmd, lag, out);
        (u, flags)
    }

    /// With every channel lagged ([`Self::all_lagged`]): the applied input `u(a)` of the lag
    /// states, the same bits as the `u` of [`Self::eval`] (which then does not depend on the
    /// command). Meaningless otherwise.
    #[inline(always)]
    pub fn lagged_input(&self, lag: &[f64; 6]) -> Vec6 {
        let [(s1, c1), (s2, c2)] = sin_cos_pair([lag[MU1], lag[MU2]]);
        Vec6::new(
            lag[F1] * c1,
            lag[F2] * c2,
            lag[F1] * s1,
            lag[F2] * s2,
            lag[RUDDER],
            lag[ELEVATOR],
        )
    }

    /// The lag derivatives `adot_j = clamp(w_j (sat(a_cmd)_j - a_j) / tau_j, -r_j, r_j)` into
    /// `out` (0 for channels without a lag), with the flags of [`Self::eval`] (position flags
    /// of the propellers and of the surfaces, rate flags), without the applied input. `w_j = 1`
    /// except for the vectoring angles: `min(1, F_cmd,i / F_eps)`; their difference is
    /// wrapped into (-pi, pi] without a range limit.
    #[inline(always)]
    pub fn lag_derivs(&self, u_cmd: &Vec6, lag: &[f64; 6], out: &mut [f64; 6]) -> Flags {
        #[cfg(target_arch = "x86_64")]
        if self.lagged_circle {
            if let Some((flags, _, _)) = self.derivs_lagged_circle(u_cmd, lag, out) {
                return flags;
            }
        }
        self.lag_derivs_general(&Auto, u_cmd, lag, out)
    }

    /// [`Self::lag_derivs`] for every configuration (out of line: the hot loop inlines
    /// only the fast path).
    #[inline(never)]
    pub(super) fn lag_derivs_general<D: Decide>(
        &self,
        d: &D,
        u_cmd: &Vec6,
        lag: &[f64; 6],
        out: &mut [f64; 6],
    ) -> Flags {
        let p = self.props(d, u_cmd, false);
        let mut position = Self::position_bits(&p);
        for k in 0..2 {
            if d.surface(k, u_cmd[RUDDER + k], self.surface_max_rad[k]).1 {
                position |= 1 << (RUDDER + k);
            }
        }
        Flags {
            position,
            rate: self.derivs_from(d, &p, u_cmd, lag, out),
        }
    }

    /// The commanded actuators `a(u_cmd)` (mu in [-pi, pi]).
    #[inline]
    pub fn commanded(&self, u_cmd: &Vec6) -> Vec6 {
        Vec6::new(
            hypot(u_cmd[0], u_cmd[2]),
            hypot(u_cmd[1], u_cmd[3]),
            atan2(u_cmd[2], u_cmd[0]),
            atan2(u_cmd[3], u_cmd[1]),
            u_cmd[4],
            u_cmd[5],
        )
    }

    /// `sat(a(u_cmd))` with the position flags (mu as the representative in the arc, or the
    /// `atan2` value for the whole circle).
    #[inline]
    pub fn saturated(&self, u_cmd: &Vec6) -> (Vec6, Flags) {
        let p = self.props(&Auto, u_cmd, true);
        let mut position = Self::position_bits(&p);
        let (dr, cr) = self.surface_sat(0, u_cmd[4]);
        let (de, ce) = self.surface_sat(1, u_cmd[5]);
        position |= (u8::from(cr) << RUDDER) | (u8::from(ce) << ELEVATOR);
        let a = Vec6::new(p[0].f_sat, p[1].f_sat, p[0].mu_sat, p[1].mu_sat, dr, de);
        (a, Flags { position, rate: 0 })
    }

    /// The lag states at t = 0: `sat(a_cmd(0))` for every channel (the actuators are settled
    /// on the first command).
    pub fn initial_state(&self, u_cmd0: &Vec6) -> [f64; 6] {
        self.saturated(u_cmd0).0.into()
    }

    /// The applied actuators (for the record): the lag state of lagged channels, `sat(a_cmd)`
    /// of the others.
    pub fn applied_actuators(&self, u_cmd: &Vec6, lag: &[f64; 6]) -> Vec6 {
        let mut a = self.saturated(u_cmd).0;
        for j in 0..6 {
            if self.lagged[j] {
                a[j] = lag[j];
            }
        }
        a
    }
}

/// `atan2` of two pairs `(y_i, x_i)`: [`crate::fastmath::atan2`] per lane (two lanes of one
/// SSE2 register on x86-64, the same bits).
#[inline(always)]
fn atan2_pair(y: [f64; 2], x: [f64; 2]) -> [f64; 2] {
    #[cfg(target_arch = "x86_64")]
    {
        use crate::simd::Pd2;
        let a = crate::fastmath::atan2_lanes(Pd2::new(y[0], y[1]), Pd2::new(x[0], x[1]));
        [a.lo(), a.hi()]
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        [atan2(y[0], x[0]), atan2(y[1], x[1])]
    }
}

/// `(sin, cos)` of two angles: [`crate::fastmath::sin_cos`] per lane (the same bits).
#[inline(always)]
fn sin_cos_pair(x: [f64; 2]) -> [(f64, f64); 2] {
    #[cfg(target_arch = "x86_64")]
    {
        use crate::simd::Pd2;
        let (s, c) = crate::fastmath::sin_cos_lanes(Pd2::new(x[0], x[1]));
        [(s.lo(), c.lo()), (s.hi(), c.hi())]
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        [sin_cos(x[0]), sin_cos(x[1])]
    }
}

/// `u(a) = [F_1 cos mu_1, F_2 cos mu_2, F_1 sin mu_1, F_2 sin mu_2, delta_R, delta_E]`.
#[inline]
pub fn input_of(a: &Vec6) -> Vec6 {
    let (s1, c1) = sin_cos(a[MU1]);
    let (s2, c2) = sin_cos(a[MU2]);
    Vec6::new(
        a[F1] * c1,
        a[F2] * c2,
        a[F1] * s1,
        a[F2] * s2,
        a[RUDDER],
        a[ELEVATOR],
    )
}
