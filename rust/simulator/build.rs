//! The two instruction-set builds of the hot loop.
//!
//! The step loop is compiled twice from the same source: for the baseline x86-64 instruction
//! set and for AVX2 (see `steps_avx2` in the parent module). Each closed loop's right-hand
//! side (tracking context, controller, plant) is one out-of-line function per build, with the
//! build's four-lane type (`Sse4` / `Avx4`, `F4` elsewhere) for the row products: the step
//! loop stays small, the right-hand side keeps its values in registers (inlining it into the
//! step loop measured slower; splitting it into context and controller copied a 1 kB context
//! per stage). The AVX2 copies are only entered after a
//! run-time check (a cached flag read, a few instructions), so using [`Avx2`] on a CPU without
//! AVX2 falls back to the baseline copies instead of faulting. Same operations in the same
//! order in both builds: bit-identical results (`tests/simd_builds.rs`).

use nalgebra::SVector;

use crate::error::SimError;
#[cfg(target_arch = "x86_64")]
use crate::simd::{cpu_has_avx2, Avx4};
use crate::simulator::actuation::Flags;
use crate::simulator::environment::Environment;
use crate::simulator::loops::ClosedLoop;
use crate::simulator::loops::StageCtx;

/// The baseline build's lanes: two SSE2 registers on x86-64, the portable type elsewhere.
#[cfg(target_arch = "x86_64")]
type BaseLanes = crate::simd::Sse4;
#[cfg(not(target_arch = "x86_64"))]
type BaseLanes = crate::simd::F4;

/// The stage context of loop `L`.
pub type Ctx<L, const N: usize> = StageCtx<<<L as ClosedLoop<N>>::Env as Environment>::Stage>;

/// One instruction-set build of a closed loop's right-hand side.
pub trait Build {
    /// `lp`'s right-hand side ([`ClosedLoop::rhs_with`]) in this build's out-of-line copy.
    fn rhs<const N: usize, L: ClosedLoop<N>>(
        lp: &L,
        c: &Ctx<L, N>,
        s: &SVector<f64, N>,
        ds: &mut SVector<f64, N>,
    ) -> Result<Flags, SimError>;
}

/// The baseline x86-64 (SSE2) build, also the only one on other architectures.
pub struct Baseline;

/// The AVX2 build (falls back to [`Baseline`] where the CPU has no AVX2).
pub struct Avx2;

#[inline(never)]
fn rhs_baseline<const N: usize, L: ClosedLoop<N>>(
    lp: &L,
    c: &Ctx<L, N>,
    s: &SVector<f64, N>,
    ds: &mut SVector<f64, N>,
) -> Result<Flags, SimError> {
    lp.rhs_with::<BaseLanes>(c, s, ds)
}

impl Build for Baseline {
    #[inline(always)]
    fn rhs<const N: usize, L: ClosedLoop<N>>(
        lp: &L,
        c: &Ctx<L, N>,
        s: &SVector<f64, N>,
        ds: &mut SVector<f64, N>,
    ) -> Result<Flags, SimError> {
        rhs_baseline(lp, c, s, ds)
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
fn rhs_avx2<const N: usize, L: ClosedLoop<N>>(
    lp: &L,
    c: &Ctx<L, N>,
    s: &SVector<f64, N>,
    ds: &mut SVector<f64, N>,
) -> Result<Flags, SimError> {
    lp.rhs_with::<Avx4>(c, s, ds)
}

impl Build for Avx2 {
    #[inline(always)]
    fn rhs<const N: usize, L: ClosedLoop<N>>(
        lp: &L,
        c: &Ctx<L, N>,
        s: &SVector<f64, N>,
        ds: &mut SVector<f64, N>,
    ) -> Result<Flags, SimError> {
        #[cfg(target_arch = "x86_64")]
        if cpu_has_avx2() {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { rhs_avx2(lp, c, s, ds) };
        }
        rhs_baseline(lp, c, s, ds)
    }
}
