//! The fixed-step RK4 run of a closed loop from t = 0 to `t_final_s` in `n` steps
//! (`t_k = k dt_s`, no accumulated drift): one [`crate::simulator::run_state`] advanced to
//! step `n` (`run_fixed`; `states_fixed` for the state after every step), on the one step
//! loop of [`super::rk4_run`]. [`step`] is one step of it, [`rk4_step_in`] one step for
//! benchmarks.

use nalgebra::SVector;

use super::loop_rhs::{Ctx, LoopRhs};
use super::rk4_run::Rk4Pos;
use crate::actuation::Flags;
use crate::environment::Environment;
use crate::error::SimError;
use crate::integrator::{rk4_step_info, Rk4Work};
use crate::reference::{ReferenceGenerator, XRef};
use crate::scenario::Scenario;
use crate::simd::isa::{Isa, Kernel};
use crate::simulator::run_state::{HookClock, RunState};
use crate::simulator::{ClosedLoop, Hook, Record, RunConfig, RunResult, StageCtx};

/// One RK4 step of size `dt` from `(t, s)` (stage context `c0` at `t`) to `t_next`, the
/// reference evaluated at `t + dt/2` and `t_next` in one call (the `t` evaluation is the
/// previous step's), the environment's stages given; returns the stage context at `t_next`
/// and the actuators at a limit at the start of the step.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn step<const N: usize, L: ClosedLoop<N>, I: Isa>(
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
    let cap = n.div_ceil(every) + 1;
    let mut st = match RunState::start(l, refgen, scn, cfg.dt_s, every, 0, cap, false) {
        Ok(st) => st,
        Err(e) => {
            return RunResult {
                record: Record::default(),
                error: Some(e),
            }
        }
    };
    let mut clock = HookClock::new(0, chunk, n);
    let res = st
        .advance(l, refgen, &scn.limits, n, &mut clock, hook)
        .and_then(|()| st.finish(l, refgen));
    st.sync_events();
    RunResult {
        record: st.record,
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
    let mut on_step = |_: usize, _: f64, s: &SVector<f64, N>, _: &XRef, _: Flags| {
        push(l.full_state(s));
        Ok(())
    };
    let mut pos = Rk4Pos::start(l, refgen, scn, dt, 0, &mut on_step)?;
    pos.steps(l, refgen, &scn.limits, n, &mut on_step)
}
