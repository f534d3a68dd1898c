//! The physical actuators evaluated with a held mode, their event functions and the switch of
//! a mode at an event (docs/model.md sections 10 and 19; the mode itself: [`super::mode`]).
//!
//! Every switch of [`Actuators`]' arithmetic goes through a [`Decide`]: [`Auto`] decides each
//! from its sign (the clamps: `F_cmd > F_max`, `|delta| > delta_max`, the arc's nearer end,
//! `min(1, F_cmd / F_eps)`, `wrap` into `(-pi, pi]`, the rate clamp), a held [`PhysMode`]
//! takes the mode's choice. Where the mode agrees with the signs both give the same
//! operations on the same values: the same bits.

use std::f64::consts::{FRAC_PI_2, TAU};

use super::actuator_limits::{wrap_pi, Arc, Clamped};
use super::actuator_model::{Actuators, Flags, MU1, RUDDER};
use super::mode::{
    sign_of, EventKind, Guards, PhysMode, Pos, Rate, G_COS, G_DIR, G_POS, G_RATE, G_RDIR, G_SIDE,
    G_WEIGHT, NG,
};
use crate::fastmath::{atan2, sin_cos};
use crate::Vec6;

/// How the switches of one evaluation are decided (see the module documentation).
pub(super) trait Decide {
    /// Whether propeller `i`'s commanded thrust is clipped to `f_max`.
    fn f_clip(&self, i: usize, f_cmd: f64, f_max: f64) -> bool;
    /// Propeller `i`'s angle `mu` (an `atan2` value) in the arc: its representative or a bound.
    fn arc(&self, arc: &Arc, i: usize, mu: f64) -> (f64, Clamped);
    /// Surface `k`'s `(value, clipped)` for command `v` and limit `m`.
    fn surface(&self, k: usize, v: f64, m: f64) -> (f64, bool);
    /// Propeller `i`'s vectoring weight `min(1, F_cmd / F_eps)`.
    fn weight(&self, i: usize, f_cmd: f64, f_eps: f64) -> f64;
    /// Propeller `i`'s vectoring error from the difference `mu_cmd - mu_lag` (whole circle).
    fn circle_diff(&self, i: usize, diff: f64) -> f64;
    /// Channel `j`'s `(rate, limited)` for the unclamped rate `raw` and limit `r`.
    fn rate(&self, j: usize, raw: f64, r: f64) -> (f64, bool);
}

/// Each switch from its sign at this evaluation.
#[derive(Debug, Clone, Copy)]
pub(super) struct Auto;

impl Decide for Auto {
    #[inline(always)]
    fn f_clip(&self, _: usize, f_cmd: f64, f_max: f64) -> bool {
        f_cmd > f_max
    }
    #[inline(always)]
    fn arc(&self, arc: &Arc, _: usize, mu: f64) -> (f64, Clamped) {
        arc.clamp(mu)
    }
    #[inline(always)]
    fn surface(&self, _: usize, v: f64, m: f64) -> (f64, bool) {
        if v > m {
            (m, true)
        } else if v < -m {
            (-m, true)
        } else {
            (v, false)
        }
    }
    #[inline(always)]
    fn weight(&self, _: usize, f_cmd: f64, f_eps: f64) -> f64 {
        (f_cmd / f_eps).min(1.0)
    }
    #[inline(always)]
    fn circle_diff(&self, _: usize, diff: f64) -> f64 {
        wrap_pi(diff)
    }
    #[inline(always)]
    fn rate(&self, _: usize, raw: f64, r: f64) -> (f64, bool) {
        if raw > r {
            (r, true)
        } else if raw < -r {
            (-r, true)
        } else {
            (raw, false)
        }
    }
}

/// A held mode (its `held` flag is not read: the caller chose it).
impl Decide for PhysMode {
    #[inline(always)]
    fn f_clip(&self, i: usize, _: f64, _: f64) -> bool {
        self.pos[i] != Pos::Free
    }
    #[inline(always)]
    fn arc(&self, arc: &Arc, i: usize, mu: f64) -> (f64, Clamped) {
        match self.pos[MU1 + i] {
            Pos::High => (arc.hi, Clamped::Hi),
            Pos::Low => (arc.lo, Clamped::Lo),
            Pos::Free => match arc.clamp(mu) {
                inside @ (_, Clamped::Inside) => inside,
                // Held free beyond an end: the representative nearest the arc's centre,
                // continuous through the end.
                _ => {
                    let c = 0.5 * (arc.lo + arc.hi);
                    (c + wrap_pi(mu - c), Clamped::Inside)
                }
            },
        }
    }
    #[inline(always)]
    fn surface(&self, k: usize, v: f64, m: f64) -> (f64, bool) {
        match self.pos[RUDDER + k] {
            Pos::High => (m, true),
            Pos::Low => (-m, true),
            Pos::Free => (v, false),
        }
    }
    #[inline(always)]
    fn weight(&self, i: usize, f_cmd: f64, f_eps: f64) -> f64 {
        if self.weight_sat[i] {
            1.0
        } else {
            f_cmd / f_eps
        }
    }
    #[inline(always)]
    fn circle_diff(&self, i: usize, diff: f64) -> f64 {
        let e = wrap_pi(diff);
        // The side's interval: (-pi/2, 3 pi/2] for +1, (-3 pi/2, pi/2] for -1 (docs/model.md
        // section 10); `wrap` already is the interval where the two agree.
        if self.side[i] > 0 {
            if e < -FRAC_PI_2 {
                e + TAU
            } else {
                e
            }
        } else if e > FRAC_PI_2 {
            e - TAU
        } else {
            e
        }
    }
    #[inline(always)]
    fn rate(&self, j: usize, raw: f64, r: f64) -> (f64, bool) {
        match self.rate[j] {
            Rate::Up => (r, true),
            Rate::Down => (-r, true),
            Rate::Free => (raw, false),
        }
    }
}

/// One switch of a mode: the new mode and what happened `(kind, channel, direction)`.
pub type Switched = (PhysMode, EventKind, u8, i8);

impl Actuators {
    /// [`Actuators::eval`] with the mode held (or [`PhysMode::AUTO`]).
    #[inline(always)]
    pub fn eval_mode(
        &self,
        mode: &PhysMode,
        u_cmd: &Vec6,
        lag: &[f64; 6],
        out: &mut [f64; 6],
    ) -> (Vec6, Flags) {
        if mode.held {
            self.eval_in(mode, u_cmd, lag, out)
        } else {
            self.eval_in(&Auto, u_cmd, lag, out)
        }
    }

    /// [`Actuators::lag_derivs`] with the mode held (or [`PhysMode::AUTO`]). The two-lane
    /// fast path runs first; where its sign decisions are the mode's (the common case:
    /// nothing switches) its values are the held code's, otherwise the general code runs
    /// with the mode held.
    #[inline(always)]
    pub fn lag_derivs_mode(
        &self,
        mode: &PhysMode,
        u_cmd: &Vec6,
        lag: &[f64; 6],
        out: &mut [f64; 6],
    ) -> Flags {
        if !mode.held {
            return self.lag_derivs(u_cmd, lag, out);
        }
        #[cfg(target_arch = "x86_64")]
        if self.lagged_circle {
            // The general code below writes every entry of `out` again if it runs.
            if let Some((flags, w_lin, diff)) = self.derivs_lagged_circle(u_cmd, lag, out) {
                let lin = u8::from(!mode.weight_sat[0]) | (u8::from(!mode.weight_sat[1]) << 1);
                let side_ok = |i: usize| {
                    if mode.side[i] > 0 {
                        !(diff[i] < -FRAC_PI_2)
                    } else {
                        !(diff[i] > FRAC_PI_2)
                    }
                };
                if flags.position == mode.position_bits()
                    && flags.rate == mode.rate_bits()
                    && w_lin == lin
                    && side_ok(0)
                    && side_ok(1)
                {
                    return flags;
                }
            }
        }
        self.lag_derivs_general(mode, u_cmd, lag, out)
    }

    /// The event functions at command `u_cmd` and lag states `lag`, the position mode held
    /// (its rate functions use the unclamped rate of that position mode; see
    /// [`super::mode`] for the layout).
    pub fn guards(&self, mode: &PhysMode, u_cmd: &Vec6, lag: &[f64; 6]) -> Guards {
        let mut g = [-1.0; NG];
        let (p, raw) = if mode.held {
            let p = self.props(mode, u_cmd, false);
            (p, self.raw_rates(mode, &p, u_cmd, lag))
        } else {
            let p = self.props(&Auto, u_cmd, false);
            (p, self.raw_rates(&Auto, &p, u_cmd, lag))
        };
        for i in 0..2 {
            g[G_DIR + i] = 1.0;
            g[G_SIDE + i] = 1.0;
            g[G_COS + i] = 1.0;
            if self.thrust_limited {
                g[G_POS + i] = p[i].f_cmd - self.f_max_n;
            }
            let j = MU1 + i;
            if let Some(arc) = &self.arc {
                let c = 0.5 * (arc.lo + arc.hi);
                let d = wrap_pi(atan2(u_cmd[i + 2], u_cmd[i]) - c);
                g[G_POS + j] = d.abs() - 0.5 * (arc.hi - arc.lo);
                g[G_DIR + j] = d;
                (g[G_SIDE + i], g[G_COS + i]) = sin_cos(d);
            } else if self.lagged[j] {
                let (s, c) = sin_cos(lag[j]);
                g[G_SIDE + i] = u_cmd[i + 2] * c - u_cmd[i] * s;
                g[G_COS + i] = u_cmd[i] * c + u_cmd[i + 2] * s;
            }
            if self.lagged[j] {
                g[G_WEIGHT + i] = p[i].f_cmd - self.f_eps_n;
            }
        }
        for k in 0..2 {
            let j = RUDDER + k;
            if self.surface_max_rad[k].is_finite() {
                g[G_POS + j] = u_cmd[j].abs() - self.surface_max_rad[k];
            }
            g[G_DIR + j] = u_cmd[j];
        }
        for j in 0..6 {
            if self.lagged[j] && self.rate[j].is_finite() {
                g[G_RATE + j] = raw[j].abs() - self.rate[j];
            }
            g[G_RDIR + j] = raw[j];
        }
        g
    }

    /// The held mode the state of command `u_cmd` and lag states `lag` is in (what the
    /// clamps decide there; the vectoring side from `sin e`).
    pub fn mode_at(&self, u_cmd: &Vec6, lag: &[f64; 6]) -> PhysMode {
        PhysMode::from_guards(&self.guards(&PhysMode::AUTO, u_cmd, lag))
    }

    /// The sign component `i` of the event functions has in `mode`: `+1` (expects `g >= 0`),
    /// `-1` (expects `g <= 0`) or `0` (no event in this mode or configuration).
    #[inline]
    pub fn expected(&self, mode: &PhysMode, i: usize) -> f64 {
        match i {
            _ if i < G_RATE => sign_of(mode.pos[i - G_POS] != Pos::Free),
            _ if i < G_WEIGHT => sign_of(mode.rate[i - G_RATE] != Rate::Free),
            _ if i < G_SIDE && self.lagged[MU1] => sign_of(mode.weight_sat[i - G_WEIGHT]),
            _ if i < G_SIDE => 0.0,
            _ if i < G_COS => {
                let p = i - G_SIDE;
                match (&self.arc, mode.pos[MU1 + p]) {
                    (Some(_), Pos::High) => 1.0,
                    (Some(_), Pos::Low) => -1.0,
                    (Some(_), Pos::Free) => 0.0,
                    (None, _) if self.lagged[MU1] => f64::from(mode.side[p]),
                    (None, _) => 0.0,
                }
            }
            _ => 0.0,
        }
    }

    /// Whether a sign change of component `i` at `g` is bookkeeping only (the vectoring
    /// error crossing 0, where both sides agree; no event).
    #[inline]
    pub fn bookkeeping(&self, i: usize, g: &Guards) -> bool {
        (G_SIDE..G_COS).contains(&i) && self.arc.is_none() && g[G_COS + i - G_SIDE] > 0.0
    }

    /// The mode with every bookkeeping-only disagreement of `g` settled (the side set to the
    /// sign of `sin e` where `cos e > 0`).
    pub fn settle(&self, mode: &PhysMode, g: &Guards) -> PhysMode {
        let mut m = *mode;
        if self.arc.is_none() && self.lagged[MU1] {
            for i in 0..2 {
                let gs = g[G_SIDE + i];
                if g[G_COS + i] > 0.0 && gs != 0.0 && (gs > 0.0) != (m.side[i] > 0) {
                    m.side[i] = -m.side[i];
                }
            }
        }
        m
    }

    /// `mode` made to agree with `g` outside the components in `keep` (see
    /// [`super::Actuation::reconcile`]).
    pub fn reconcile(
        &self,
        mode: &PhysMode,
        g: &Guards,
        keep: u64,
        log: &mut dyn FnMut(EventKind, u8, i8),
    ) -> PhysMode {
        let want = PhysMode::from_guards(g);
        let mut m = *mode;
        let free = |i: usize| keep & (1 << i) == 0;
        let pos_dir = |p: Pos| if p == Pos::High { 1 } else { -1 };
        let rate_dir = |r: Rate| if r == Rate::Up { 1 } else { -1 };
        for j in 0..6 {
            if free(G_POS + j) && m.pos[j] != want.pos[j] {
                if m.pos[j] != Pos::Free {
                    log(EventKind::PositionLeft, j as u8, pos_dir(m.pos[j]));
                }
                if want.pos[j] != Pos::Free {
                    log(EventKind::PositionEntered, j as u8, pos_dir(want.pos[j]));
                }
                m.pos[j] = want.pos[j];
            }
            if free(G_RATE + j) && m.rate[j] != want.rate[j] {
                if m.rate[j] != Rate::Free {
                    log(EventKind::RateLeft, j as u8, rate_dir(m.rate[j]));
                }
                if want.rate[j] != Rate::Free {
                    log(EventKind::RateEntered, j as u8, rate_dir(want.rate[j]));
                }
                m.rate[j] = want.rate[j];
            }
        }
        if self.lagged[MU1] {
            for i in 0..2 {
                let ch = (MU1 + i) as u8;
                if free(G_WEIGHT + i) && m.weight_sat[i] != want.weight_sat[i] {
                    m.weight_sat[i] = want.weight_sat[i];
                    let kind = if m.weight_sat[i] {
                        EventKind::WeightSaturated
                    } else {
                        EventKind::WeightLinear
                    };
                    log(kind, ch, 0);
                }
                let gs = g[G_SIDE + i];
                if self.arc.is_none()
                    && free(G_SIDE + i)
                    && gs != 0.0
                    && (gs > 0.0) != (m.side[i] > 0)
                {
                    m.side[i] = -m.side[i];
                    if g[G_COS + i] <= 0.0 {
                        log(EventKind::BranchFlip, ch, m.side[i]);
                    }
                }
            }
        }
        m
    }

    /// Switch component `i` of `mode` (its event function crossed zero at `g`).
    pub fn switch(&self, mode: &PhysMode, i: usize, g: &Guards) -> Switched {
        let mut m = *mode;
        if i < G_RATE {
            let j = i - G_POS;
            let (kind, dir) = if m.pos[j] == Pos::Free {
                let up = g[G_DIR + j] >= 0.0;
                m.pos[j] = if up { Pos::High } else { Pos::Low };
                (EventKind::PositionEntered, if up { 1 } else { -1 })
            } else {
                let dir = if m.pos[j] == Pos::High { 1 } else { -1 };
                m.pos[j] = Pos::Free;
                (EventKind::PositionLeft, dir)
            };
            return (m, kind, j as u8, dir);
        }
        if i < G_WEIGHT {
            let j = i - G_RATE;
            let (kind, dir) = if m.rate[j] == Rate::Free {
                let up = g[G_RDIR + j] >= 0.0;
                m.rate[j] = if up { Rate::Up } else { Rate::Down };
                (EventKind::RateEntered, if up { 1 } else { -1 })
            } else {
                let dir = if m.rate[j] == Rate::Up { 1 } else { -1 };
                m.rate[j] = Rate::Free;
                (EventKind::RateLeft, dir)
            };
            return (m, kind, j as u8, dir);
        }
        if i < G_SIDE {
            let p = i - G_WEIGHT;
            m.weight_sat[p] = !m.weight_sat[p];
            let kind = if m.weight_sat[p] {
                EventKind::WeightSaturated
            } else {
                EventKind::WeightLinear
            };
            return (m, kind, (MU1 + p) as u8, 0);
        }
        let p = i - G_SIDE;
        let dir = if self.arc.is_some() {
            m.pos[MU1 + p] = match m.pos[MU1 + p] {
                Pos::High => Pos::Low,
                Pos::Low => Pos::High,
                Pos::Free => Pos::Free,
            };
            if m.pos[MU1 + p] == Pos::High {
                1
            } else {
                -1
            }
        } else {
            m.side[p] = -m.side[p];
            m.side[p]
        };
        (m, EventKind::BranchFlip, (MU1 + p) as u8, dir)
    }
}
