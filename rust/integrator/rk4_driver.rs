//! The fixed-step RK4 run of a closed loop from t = 0: the step loop as one kernel of the
//! run's instruction-set build (`Steps`, entered once per run by `isa::select`), the recording
//! and the hooks around it (`run_fixed`, `states_fixed`); [`rk4_step_in`] is one of its
//! steps, for benchmarks.
//!
//! Time runs from 0 to `t_final_s` in `n` steps (`t_k = k dt_s`, no accumulated drift). Per
//! step the reference is evaluated at `t + dt/2` and `t + dt` only (the `t` evaluation is the
//! previous step's `t + dt`), the environment's stages are advanced once per step. The run-time
//! checks (`crate::simulator::checks`) run after every step.

use nalgebra::SVector;

use super::loop_rhs::{Ctx, LoopRhs};
use crate::actuation::Flags;
use crate::environment::Environment;
use crate::error::SimError;
use crate::integrator::{rk4_step_info, Rk4Work};
use crate::reference::{ReferenceGenerator, XRef};
use crate::scenario::{Limits, Scenario};
use crate::simd::isa::{self, Isa, Kernel};
use crate::simulator::checks::{check_heading, check_outputs, check_state};
use crate::simulator::{ClosedLoop, Hook, Record, RunConfig, RunResult, StageCtx};
use crate::Vec6;

/// The step loop from the state `s` at t = 0 (stage context `c0`), as a kernel: compiled once
/// for the baseline instruction set and once for AVX2, the run's build chosen once
/// (`isa::select`) and its token passed on to the right-hand side and the reference (same
/// operations in the same order: the results are bit-identical, `tests/simd_builds.rs`
/// checks it).
struct Steps<'a, 'b, const N: usize, L: ClosedLoop<N>> {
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
            check_heading(t_next, c0.xref.x_c[2], c1.xref.x_c[2])?;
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

/// Integrate from t = 0 for `n` steps, calling `on_step(k, t, s, d)` after each accepted step
/// (k = 1..=n) and once for the initial state (k = 0). Stops at the first error.
fn integrate<const N: usize, L: ClosedLoop<N>>(
    l: &L,
    refgen: &ReferenceGenerator,
    scn: &Scenario,
    dt: f64,
    n: usize,
    on_step: &mut OnStep<N>,
) -> Result<(), SimError> {
    let (x0, y0): (Vec6, Vec6) = (scn.initial.x(), scn.initial.y());
    let c0 = StageCtx {
        t_s: 0.0,
        xref: refgen.eval_x(0.0, x0[2])?,
        env: l.environment().stage_at(0.0),
    };
    let s = l.initial_state(&x0, &y0, &c0)?;
    check_state(l, 0.0, &s, &c0.xref, &scn.limits)?;
    on_step(0, 0.0, &s, &c0.xref, Flags::default())?;
    isa::select(Steps {
        l,
        refgen,
        lim: &scn.limits,
        dt,
        n,
        s,
        c0,
        on_step,
    })
}

/// Called with (k, t_k, state, reference at t_k, the actuators at a limit at the start of step
/// k - 1 (none for k = 0)).
type OnStep<'a, const N: usize> =
    dyn FnMut(usize, f64, &SVector<f64, N>, &XRef, Flags) -> Result<(), SimError> + 'a;

pub(crate) fn run_fixed<const N: usize, L: ClosedLoop<N>>(
    l: &L,
    refgen: &ReferenceGenerator,
    scn: &Scenario,
    cfg: &RunConfig,
    n: usize,
    chunk: usize,
    hook: Hook,
) -> RunResult {
    let every = cfg.record_every;
    // Every `every`-th step and the last one (t_final_s), also when `every` does not divide n.
    let mut rec = match Record::try_with_capacity(n.div_ceil(every) + 1) {
        Ok(r) => r,
        Err(e) => {
            return RunResult {
                record: Record::default(),
                error: Some(e),
            }
        }
    };
    let chunk = chunk.max(1);
    // Counters instead of `k % every` and `k % chunk` (two integer divisions per step).
    let (mut next_record, mut next_hook) = (0, chunk.min(n));
    let res = integrate(l, refgen, scn, cfg.dt_s, n, &mut |k, t, s, xr, flags| {
        if k > 0 {
            rec.count_limits(flags);
        }
        if k == next_record || k == n {
            next_record += every;
            // The full desired state (body rates, R_c) only where it is recorded.
            let d = refgen.eval(t, xr.x_c[2])?;
            let out = l.outputs(t, s, &d)?;
            check_outputs(t, &out, &d)?;
            rec.push(t, s.as_slice(), &d, &out);
        }
        if k == next_hook && k > 0 {
            next_hook = (next_hook + chunk).min(n);
            hook(k, n)?;
        }
        Ok(())
    });
    RunResult {
        record: rec,
        error: res.err(),
    }
}

pub(crate) fn states_fixed<const N: usize, L: ClosedLoop<N>>(
    l: &L,
    refgen: &ReferenceGenerator,
    scn: &Scenario,
    dt: f64,
    n: usize,
    push: &mut dyn FnMut(Vec<f64>),
) -> Result<(), SimError> {
    integrate(l, refgen, scn, dt, n, &mut |_, _, s, _, _| {
        push(l.full_state(s));
        Ok(())
    })
}
