//! The closed loops' right-hand side in an instruction-set build ([`crate::simd::isa`]).
//!
//! Each closed loop's right-hand side (tracking context, controller, plant) is one
//! out-of-line kernel per build (`RhsKernel`), with the build's four-lane type (`Sse4` /
//! `Avx4`, `F4` elsewhere) for the row products: the step loops of the drivers
//! ([`super::rk4_driver`], [`super::tsit5_driver`]) stay small, the right-hand side keeps its
//! values in registers (inlining it into the step loop measured slower; splitting it into
//! context and controller copied a 1 kB context per stage). The step loop passes its build's
//! token on ([`LoopRhs`]), so the AVX2 copies are reached without checking the CPU again. Same
//! operations in the same order in both builds: bit-identical results (`tests/simd_builds.rs`).

use nalgebra::SVector;

use crate::actuation::{Actuation, Flags};
use crate::environment::Environment;
use crate::error::SimError;
use crate::integrator::{Rhs, RhsInfo};
use crate::simd::isa::{Baseline, Isa, IsaLanes, Kernel};
use crate::simulator::{ClosedLoop, StageCtx};

/// The stage context of loop `L`.
pub type Ctx<L, const N: usize> = StageCtx<<<L as ClosedLoop<N>>::Env as Environment>::Stage>;

/// `lp`'s right-hand side ([`ClosedLoop::rhs_with`]) at stage `c`, as a kernel.
pub(crate) struct RhsKernel<'a, const N: usize, L: ClosedLoop<N>> {
    pub lp: &'a L,
    pub c: &'a Ctx<L, N>,
    pub s: &'a SVector<f64, N>,
    pub ds: &'a mut SVector<f64, N>,
}

impl<const N: usize, L: ClosedLoop<N>> Kernel for RhsKernel<'_, N, L> {
    type Output = Result<Flags, SimError>;
    #[inline(always)]
    fn run<I: Isa>(self, _: I) -> Self::Output {
        self.lp.rhs_with::<I::L4>(self.c, self.s, self.ds)
    }
}

/// `lp`'s right-hand side with the actuation's mode held ([`ClosedLoop::rhs_mode`]) at stage
/// `c`, as a kernel; with `GUARDS`, also the event functions into `g`.
pub(crate) struct ModeKernel<'a, const N: usize, L: ClosedLoop<N>, const GUARDS: bool> {
    pub lp: &'a L,
    pub c: &'a Ctx<L, N>,
    pub mode: &'a Mode<L, N>,
    pub s: &'a SVector<f64, N>,
    pub ds: &'a mut SVector<f64, N>,
    pub g: &'a mut Guards<L, N>,
}

/// The mode of loop `L`'s actuation.
pub type Mode<L, const N: usize> = <<L as ClosedLoop<N>>::Act as Actuation>::Mode;
/// The event functions of loop `L`'s actuation.
pub type Guards<L, const N: usize> = <<L as ClosedLoop<N>>::Act as Actuation>::Guards;

impl<const N: usize, L: ClosedLoop<N>, const GUARDS: bool> Kernel for ModeKernel<'_, N, L, GUARDS> {
    type Output = Result<Flags, SimError>;
    #[inline(always)]
    fn run<I: Isa>(self, _: I) -> Self::Output {
        let g = if GUARDS { Some(self.g) } else { None };
        self.lp
            .rhs_mode::<I::L4>(self.c, self.mode, self.s, self.ds, g)
    }
}

/// A closed loop as the integrator's right-hand side in build `I` with the actuation's mode
/// held (`.2`); [`RhsInfo::eval_info`] also gives the event functions.
pub struct HeldRhs<'a, L, I, M>(pub &'a L, pub I, pub M);

impl<const N: usize, L: ClosedLoop<N>, I: Isa> Rhs<N> for HeldRhs<'_, L, I, Mode<L, N>> {
    type Ctx = Ctx<L, N>;
    type Error = SimError;
    #[inline(always)]
    fn eval(
        &self,
        c: &Ctx<L, N>,
        x: &SVector<f64, N>,
        ds: &mut SVector<f64, N>,
    ) -> Result<(), SimError> {
        let mut g = Guards::<L, N>::default();
        self.1
            .run(ModeKernel::<N, L, false> {
                lp: self.0,
                c,
                mode: &self.2,
                s: x,
                ds,
                g: &mut g,
            })
            .map(|_| ())
    }
}

impl<const N: usize, L: ClosedLoop<N>, I: Isa> RhsInfo<N> for HeldRhs<'_, L, I, Mode<L, N>> {
    /// The actuators at a limit and the event functions.
    type Info = (Flags, Guards<L, N>);
    #[inline(always)]
    fn eval_info(
        &self,
        c: &Ctx<L, N>,
        x: &SVector<f64, N>,
        ds: &mut SVector<f64, N>,
    ) -> Result<(Flags, Guards<L, N>), SimError> {
        let mut g = Guards::<L, N>::default();
        let flags = self.1.run(ModeKernel::<N, L, true> {
            lp: self.0,
            c,
            mode: &self.2,
            s: x,
            ds,
            g: &mut g,
        })?;
        Ok((flags, g))
    }
}

/// A closed loop's right-hand side in the build named by type, for [`ClosedLoop::rhs`]
/// (benchmarks, tests): checks the CPU at each call and runs the [`Baseline`] copy where the
/// build is not available. Implemented for every [`Isa`].
pub trait Build: Isa {
    /// `lp`'s right-hand side in this build's out-of-line copy.
    fn rhs<const N: usize, L: ClosedLoop<N>>(
        lp: &L,
        c: &Ctx<L, N>,
        s: &SVector<f64, N>,
        ds: &mut SVector<f64, N>,
    ) -> Result<Flags, SimError>;
}

impl<B: Isa> Build for B {
    #[inline(always)]
    fn rhs<const N: usize, L: ClosedLoop<N>>(
        lp: &L,
        c: &Ctx<L, N>,
        s: &SVector<f64, N>,
        ds: &mut SVector<f64, N>,
    ) -> Result<Flags, SimError> {
        let k = RhsKernel { lp, c, s, ds };
        match B::detect() {
            Some(isa) => isa.run(k),
            None => Baseline.run(k),
        }
    }
}

/// A closed loop as the integrator's right-hand side in build `I` (holding its token); the
/// stage context is the stage time and the reference at that time.
pub struct LoopRhs<'a, L, I>(pub &'a L, pub I);

impl<'a, L, I: Isa> LoopRhs<'a, L, I> {
    pub fn new(l: &'a L, isa: I) -> Self {
        LoopRhs(l, isa)
    }
}

impl<const N: usize, L: ClosedLoop<N>, I: Isa> Rhs<N> for LoopRhs<'_, L, I> {
    type Ctx = Ctx<L, N>;
    type Error = SimError;
    #[inline(always)]
    fn eval(
        &self,
        c: &Ctx<L, N>,
        x: &SVector<f64, N>,
        ds: &mut SVector<f64, N>,
    ) -> Result<(), SimError> {
        self.eval_info(c, x, ds).map(|_| ())
    }
}

impl<const N: usize, L: ClosedLoop<N>, I: Isa> RhsInfo<N> for LoopRhs<'_, L, I> {
    /// The actuators at a limit.
    type Info = Flags;
    #[inline(always)]
    fn eval_info(
        &self,
        c: &Ctx<L, N>,
        x: &SVector<f64, N>,
        ds: &mut SVector<f64, N>,
    ) -> Result<Flags, SimError> {
        self.1.run(RhsKernel {
            lp: self.0,
            c,
            s: x,
            ds,
        })
    }
}
