//! The lag derivatives of the common configuration — every channel lagged, the vectoring over
//! the whole circle (the stratosphere preset's) — on two-lane values: both propellers at once,
//! both surfaces at once, without branches (docs/model.md section 10).
//!
//! The same IEEE operations as the general code of [`super::actuator_model`] (`props` and
//! `derivs_from`), lane by lane, hence the same bits (`tests.rs` compares them): `F_cmd` by
//! `hypot`'s formula, `mu_cmd` by [`crate::fastmath::atan2_lanes`] (bit-identical to the scalar
//! `atan2`), the clamps as mask selects in the same comparison order (a NaN passes through as
//! it does there). Inputs outside the fast ranges of `hypot` (`F_cmd^2` below 1e-300, a zero
//! command included) or of the angle wrap (a NaN, or beyond 2^31 turns) return `None`
//! before anything is written, and the caller takes the general code. SSE2 pairs, so x86-64
//! only; elsewhere the general code runs.

use std::arch::x86_64::_mm_movemask_pd;
use std::f64::consts::{PI, TAU};

use super::actuator_model::{Actuators, Flags};
use crate::fastmath::atan2_lanes;
use crate::simd::{Lane4, Pd2};
use crate::Vec6;

/// `hypot`'s fast range of `x^2 + y^2` (as in [`crate::fastmath::hypot`]).
const HYPOT_MIN_SQ: f64 = 1.0e-300;

/// The two lanes of a mask as bits 0 and 1.
#[inline(always)]
fn bits(mask: Pd2) -> u8 {
    // SAFETY: SSE2 is part of the x86-64 baseline.
    unsafe { _mm_movemask_pd(mask.0) as u8 }
}

/// [`super::actuator_limits::wrap_pi`] lanewise (the same operations, [`crate::fastmath::round`] by
/// truncation), or `None` where an angle is NaN or beyond 2^31 turns.
#[inline(always)]
fn wrap_pi(x: Pd2) -> Option<Pd2> {
    const HALF_BELOW: f64 = 0.49999999999999994; // 0.5 - 2^-54, as in `round`
    let pi = Pd2::splat(PI);
    let inside = x.gt_mask(-pi).and(x.le_mask(pi));
    if inside.all() {
        return Some(x);
    }
    let q = x / TAU;
    if !q.abs().lt_mask(Pd2::splat(2_147_483_648.0)).all() {
        return None;
    }
    let sign = Pd2::splat(-0.0);
    let r = (q + sign.and(q).or(Pd2::splat(HALF_BELOW))).trunc_small();
    let y = x - (sign.andnot(r).or(sign.and(q))) * TAU;
    let y = Pd2::select(
        y.le_mask(-pi),
        y + TAU,
        Pd2::select(y.gt_mask(pi), y - TAU, y),
    );
    Some(Pd2::select(inside, x, y))
}

/// `if up { r } else if dn { -r } else { v }` lanewise, with the masks.
#[inline(always)]
fn clamp_sym(v: Pd2, r: Pd2) -> (Pd2, Pd2) {
    let (up, dn) = (v.gt_mask(r), v.lt_mask(-r));
    (Pd2::select(up, r, Pd2::select(dn, -r, v)), up.or(dn))
}

impl Actuators {
    /// The lag derivatives and flags of [`Actuators::lag_derivs`] for a model with every
    /// channel lagged and no vectoring range (not checked here), with the propellers' weights
    /// below 1 (bits) and their wrapped vectoring errors (what a held mode is checked
    /// against), or `None` outside the fast ranges (see the module documentation; `out` is
    /// then untouched).
    #[inline(always)]
    pub(super) fn derivs_lagged_circle(
        &self,
        u: &Vec6,
        lag: &[f64; 6],
        out: &mut [f64; 6],
    ) -> Option<(Flags, u8, [f64; 2])> {
        let (u, l) = (u.as_slice(), &lag[..]);
        let two = |s: &[f64], j: usize| Pd2::load(&s[j..j + 2]);
        let (ux, uz) = (two(u, 0), two(u, 2));
        let f2 = ux * ux + uz * uz;
        let in_hypot = f2
            .ge_mask(Pd2::splat(HYPOT_MIN_SQ))
            .and(f2.le_mask(Pd2::splat(f64::MAX)));
        if !in_hypot.all() {
            return None;
        }
        let f_cmd = f2.sqrt();
        let diff = wrap_pi(atan2_lanes(uz, ux) - two(l, 2))?;
        let inv_tau = |j| two(&self.inv_tau, j);
        let f_max = Pd2::splat(self.f_max_n);
        let f_clip = f_cmd.gt_mask(f_max);
        let raw_f = (Pd2::select(f_clip, f_max, f_cmd) - two(l, 0)) * inv_tau(0);
        // `min(1, F_cmd / F_eps)` as `f64::min` (1 for a NaN ratio).
        let one = Pd2::splat(1.0);
        let w = f_cmd / self.f_eps_n;
        let w_lin = w.lt_mask(one);
        let raw_mu = (Pd2::select(w_lin, w, one) * diff) * inv_tau(2);
        let (sat, s_clip) = clamp_sym(two(u, 4), two(&self.surface_max_rad, 0));
        let raw_s = (sat - two(l, 4)) * inv_tau(4);
        let mut rate = 0u8;
        for (j, raw) in [(0, raw_f), (2, raw_mu), (4, raw_s)] {
            let (v, hit) = clamp_sym(raw, two(&self.rate, j));
            v.store(&mut out[j..j + 2]);
            rate |= bits(hit) << j;
        }
        let flags = Flags {
            position: bits(f_clip) | (bits(s_clip) << 4),
            rate,
        };
        Some((flags, bits(w_lin), [diff.lo(), diff.hi()]))
    }
}
