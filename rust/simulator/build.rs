//! The closed loops' right-hand side in an instruction-set build ([`crate::simd::isa`]).
//!
//! The step loop runs as one kernel of the run's build (`Steps`, entered once per run by
//! `isa::select` in the parent module; [`rk4_step_in`] is one of its steps, for benchmarks). Inside it, each closed loop's right-hand side (tracking
//! context, controller, plant) is one out-of-line kernel per build (`RhsKernel`), with the
//! build's four-lane type (`Sse4` / `Avx4`, `F4` elsewhere) for the row products: the step
//! loop stays small, the right-hand side keeps its values in registers (inlining it into the
//! step loop measured slower; splitting it into context and controller copied a 1 kB context
//! per stage). The step loop passes its build's token on, so the AVX2 copies are reached
//! without checking the CPU again. Same operations in the same order in both builds:
//! bit-identical results (`tests/simd_builds.rs`).

use nalgebra::SVector;

use super::checks::check_state;
use super::OnStep;
use crate::error::SimError;
use crate::integrator::{rk4_step_info, Rhs, RhsInfo, Rk4Work};
use crate::reference::{ReferenceGenerator, XRef};
use crate::scenario::Limits;
use crate::simd::isa::{Baseline, Isa, IsaLanes, Kernel};
use crate::simulator::actuation::Flags;
use crate::simulator::environment::Environment;
use crate::simulator::loops::{ClosedLoop, StageCtx};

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

/// The step loop from the state `s` at t = 0 (stage context `c0`), as a kernel: compiled once
/// for the baseline instruction set and once for AVX2, the run's build chosen once
/// (`isa::select`) and its token passed on to the right-hand side and the reference (same
/// operations in the same order: the results are bit-identical, `tests/simd_builds.rs`
/// checks it).
pub(super) struct Steps<'a, 'b, const N: usize, L: ClosedLoop<N>> {
    pub l: &'a L,
    pub refgen: &'a ReferenceGenerator,
    pub lim: &'a Limits,
    pub dt: f64,
    pub n: usize,
    pub s: SVector<f64, N>,
    pub c0: Ctx<L, N>,
    pub on_step: &'a mut OnStep<'b, N>,
}

impl<const N: usize, L: ClosedLoop<N>> Kernel for Steps<'_, '_, N, L> {
    type Output = Result<(), SimError>;
    #[inline(always)]
    fn run<I: Isa>(self, isa: I) -> Self::Output {
        let Steps {
            l,
            refgen,
            lim,
            dt,
            n,
            mut s,
            mut c0,
            on_step,
        } = self;
        let f = LoopRhs::new(l, isa);
        let mut work = Rk4Work::default();
        let env = l.environment();
        let mut stepper = env.stepper(dt)?;
        for k in 0..n {
            let t_next = (k + 1) as f64 * dt;
            let (e_half, e1) = env.advance(&mut stepper, k);
            let (c1, flags) = step(&f, refgen, &c0, dt, t_next, e_half, e1, &mut s, &mut work)?;
            check_state(l, t_next, &s, &c1.xref, lim)?;
            on_step(k + 1, t_next, &s, &c1.xref, flags)?;
            c0 = c1;
        }
        Ok(())
    }
}

/// One RK4 step of size `dt` from `(t, s)` (stage context `c0` at `t`) to `t_next`, the
/// reference evaluated at `t + dt/2` and `t_next` in one call (the `t` evaluation is the
/// previous step's), the environment's stages given; returns the stage context at `t_next`
/// and the actuators at a limit at the start of the step.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn step<const N: usize, L: ClosedLoop<N>, I: Isa>(
    f: &LoopRhs<'_, L, I>,
    refgen: &ReferenceGenerator,
    c0: &Ctx<L, N>,
    dt: f64,
    t_next: f64,
    e_half: <L::Env as Environment>::Stage,
    e1: <L::Env as Environment>::Stage,
    s: &mut SVector<f64, N>,
    work: &mut Rk4Work<N>,
) -> Result<(Ctx<L, N>, Flags), SimError> {
    let t_half = c0.t_s + 0.5 * dt;
    let (x_half, x1) = refgen.eval_x2_on(f.1, t_half, t_next, c0.xref.x_c[2])?;
    let c_half = StageCtx {
        t_s: t_half,
        xref: x_half,
        env: e_half,
    };
    let c1 = StageCtx {
        t_s: t_next,
        xref: x1,
        env: e1,
    };
    let flags = rk4_step_info(f, s, dt, c0, &c_half, &c1, work)?;
    Ok((c1, flags))
}

/// One RK4 step of `l` from `(t_s, s)` (reference `d` at `t_s`) to `t_s + dt_s` in build
/// `isa`, exactly as the step loop takes it, with the environment evaluated exactly at the
/// stage times (for benchmarks); returns the reference at `t_s + dt_s`.
#[allow(clippy::too_many_arguments)]
pub fn rk4_step_in<const N: usize, L: ClosedLoop<N>, I: Isa>(
    isa: I,
    l: &L,
    refgen: &ReferenceGenerator,
    t_s: f64,
    dt_s: f64,
    s: &mut SVector<f64, N>,
    d: &XRef,
    work: &mut Rk4Work<N>,
) -> Result<XRef, SimError> {
    isa.run(OneStep {
        f: LoopRhs::new(l, isa),
        refgen,
        t: t_s,
        dt: dt_s,
        s,
        d,
        work,
    })
}

/// [`rk4_step_in`] as a kernel.
struct OneStep<'a, const N: usize, L, I> {
    f: LoopRhs<'a, L, I>,
    refgen: &'a ReferenceGenerator,
    t: f64,
    dt: f64,
    s: &'a mut SVector<f64, N>,
    d: &'a XRef,
    work: &'a mut Rk4Work<N>,
}

impl<const N: usize, L: ClosedLoop<N>, J: Isa> Kernel for OneStep<'_, N, L, J> {
    type Output = Result<XRef, SimError>;
    #[inline(always)]
    fn run<I: Isa>(self, _: I) -> Self::Output {
        let (t, dt) = (self.t, self.dt);
        let env = self.f.0.environment();
        let c0 = StageCtx {
            t_s: t,
            xref: *self.d,
            env: env.stage_at(t),
        };
        let (e_half, e1) = (env.stage_at(t + 0.5 * dt), env.stage_at(t + dt));
        let (c1, _) = step(
            &self.f,
            self.refgen,
            &c0,
            dt,
            t + dt,
            e_half,
            e1,
            self.s,
            self.work,
        )?;
        Ok(c1.xref)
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
