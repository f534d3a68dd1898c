//! The two instruction-set builds of the hot loop.
//!
//! The step loop is compiled twice from the same source: for the baseline x86-64 instruction
//! set and for AVX2 (see `steps_avx2` in the parent module). Inlining the whole right-hand
//! side into the step loop measured slower than keeping its two large parts, the tracking
//! context and the controller, as functions of their own, so [`Build`] gives each build its
//! own out-of-line copy of those two. The AVX2 copies are only entered after a run-time check
//! (a cached flag read, a few instructions), so using [`Avx2`] on a CPU without AVX2 falls
//! back to the baseline copies instead of faulting. Same operations in the same order in both
//! builds: bit-identical results (`tests/simd_builds.rs`).

use crate::control::adaptive::{self, AdaptiveGains, STATE_LEN};
use crate::control::TrackingContext;
use crate::reference::XRef;
use crate::simd::F4;
#[cfg(target_arch = "x86_64")]
use crate::simd::{cpu_has_avx2, Avx4};
use crate::{Vec6, Vec8};

/// One instruction-set build of the right-hand side's two large parts.
pub trait Build {
    fn context(x: &Vec6, y: &Vec6, d: &XRef, g_m_s2: f64, munk: bool) -> TrackingContext;
    fn evaluate(
        ctx: &TrackingContext,
        g: &AdaptiveGains,
        s: &[f64; STATE_LEN],
        deriv: &mut [f64; STATE_LEN],
    ) -> (Vec6, Vec8);
}

/// The baseline x86-64 (SSE2) build, also the only one on other architectures.
pub struct Baseline;

/// The AVX2 build (falls back to [`Baseline`] where the CPU has no AVX2).
pub struct Avx2;

#[inline(never)]
fn context_baseline(x: &Vec6, y: &Vec6, d: &XRef, g_m_s2: f64, munk: bool) -> TrackingContext {
    TrackingContext::new(x, y, d, g_m_s2, munk)
}

#[inline(never)]
fn evaluate_baseline(
    ctx: &TrackingContext,
    g: &AdaptiveGains,
    s: &[f64; STATE_LEN],
    deriv: &mut [f64; STATE_LEN],
) -> (Vec6, Vec8) {
    adaptive::evaluate_into::<F4>(ctx, g, s, deriv)
}

impl Build for Baseline {
    #[inline(always)]
    fn context(x: &Vec6, y: &Vec6, d: &XRef, g_m_s2: f64, munk: bool) -> TrackingContext {
        context_baseline(x, y, d, g_m_s2, munk)
    }
    #[inline(always)]
    fn evaluate(
        ctx: &TrackingContext,
        g: &AdaptiveGains,
        s: &[f64; STATE_LEN],
        deriv: &mut [f64; STATE_LEN],
    ) -> (Vec6, Vec8) {
        evaluate_baseline(ctx, g, s, deriv)
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
fn context_avx2(x: &Vec6, y: &Vec6, d: &XRef, g_m_s2: f64, munk: bool) -> TrackingContext {
    TrackingContext::new(x, y, d, g_m_s2, munk)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
fn evaluate_avx2(
    ctx: &TrackingContext,
    g: &AdaptiveGains,
    s: &[f64; STATE_LEN],
    deriv: &mut [f64; STATE_LEN],
) -> (Vec6, Vec8) {
    adaptive::evaluate_into::<Avx4>(ctx, g, s, deriv)
}

impl Build for Avx2 {
    #[inline(always)]
    fn context(x: &Vec6, y: &Vec6, d: &XRef, g_m_s2: f64, munk: bool) -> TrackingContext {
        #[cfg(target_arch = "x86_64")]
        if cpu_has_avx2() {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { context_avx2(x, y, d, g_m_s2, munk) };
        }
        context_baseline(x, y, d, g_m_s2, munk)
    }
    #[inline(always)]
    fn evaluate(
        ctx: &TrackingContext,
        g: &AdaptiveGains,
        s: &[f64; STATE_LEN],
        deriv: &mut [f64; STATE_LEN],
    ) -> (Vec6, Vec8) {
        #[cfg(target_arch = "x86_64")]
        if cpu_has_avx2() {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { evaluate_avx2(ctx, g, s, deriv) };
        }
        evaluate_baseline(ctx, g, s, deriv)
    }
}
