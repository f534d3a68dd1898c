//! The closed loops' right-hand side in an instruction-set build ([`crate::simd::isa`]).
//!
//! The step loop runs as one kernel of the run's build (`Steps` in the parent module, entered
//! once per run by `isa::select`). Inside it, each closed loop's right-hand side (tracking
//! context, controller, plant) is one out-of-line kernel per build ([`RhsKernel`]), with the
//! build's four-lane type (`Sse4` / `Avx4`, `F4` elsewhere) for the row products: the step
//! loop stays small, the right-hand side keeps its values in registers (inlining it into the
//! step loop measured slower; splitting it into context and controller copied a 1 kB context
//! per stage). The step loop passes its build's token on, so the AVX2 copies are reached
//! without checking the CPU again. Same operations in the same order in both builds:
//! bit-identical results (`tests/simd_builds.rs`).

use nalgebra::SVector;

use crate::error::SimError;
use crate::reference::XRef;
use crate::simd::isa::{Baseline, Isa, IsaLanes, Kernel};
use crate::simulator::loops::ClosedLoop;

/// `lp`'s right-hand side ([`ClosedLoop::rhs_with`]) at `t_s`, as a kernel.
pub(crate) struct RhsKernel<'a, const N: usize, L> {
    pub lp: &'a L,
    pub t_s: f64,
    pub s: &'a SVector<f64, N>,
    pub d: &'a XRef,
    pub ds: &'a mut SVector<f64, N>,
}

impl<const N: usize, L: ClosedLoop<N>> Kernel for RhsKernel<'_, N, L> {
    type Output = Result<(), SimError>;
    #[inline(always)]
    fn run<I: Isa>(self, _: I) -> Self::Output {
        self.lp.rhs_with::<I::L4>(self.t_s, self.s, self.d, self.ds)
    }
}

/// A closed loop's right-hand side in the build named by type, for [`ClosedLoop::rhs`]
/// (benchmarks, tests): checks the CPU at each call and runs the [`Baseline`] copy where the
/// build is not available. Implemented for every [`Isa`].
pub trait Build: Isa {
    /// `lp`'s right-hand side in this build's out-of-line copy.
    fn rhs<const N: usize, L: ClosedLoop<N>>(
        lp: &L,
        t_s: f64,
        s: &SVector<f64, N>,
        d: &XRef,
        ds: &mut SVector<f64, N>,
    ) -> Result<(), SimError>;
}

impl<B: Isa> Build for B {
    #[inline(always)]
    fn rhs<const N: usize, L: ClosedLoop<N>>(
        lp: &L,
        t_s: f64,
        s: &SVector<f64, N>,
        d: &XRef,
        ds: &mut SVector<f64, N>,
    ) -> Result<(), SimError> {
        let k = RhsKernel { lp, t_s, s, d, ds };
        match B::detect() {
            Some(isa) => isa.run(k),
            None => Baseline.run(k),
        }
    }
}
