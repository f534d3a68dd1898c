//! The one fixed-step RK4 step loop, over a resumable position ([`Rk4Pos`]): the plant,
//! controller and actuation states, the step index `k` (`t_k = k dt_s`, computed from `k`,
//! never accumulated), the stage context at `t_k` and the environment's stepper (the
//! turbulence phasors). [`Rk4Pos::steps`] takes the steps `k -> n_to`; a whole run
//! ([`super::rk4_driver::run_fixed`]) is one call of it from `k = 0`, a stepped run
//! ([`crate::simulator::run_state`]) any number of calls, with the same bits either way.
//!
//! The step loop is one kernel of the run's instruction-set build (`Steps`, entered once per
//! call by `isa::select`); per step the reference is evaluated at `t + dt/2` and `t + dt` only
//! (the `t` evaluation is the previous step's `t + dt`), the environment's stages are advanced
//! once per step, and the run-time checks (`crate::simulator::checks`) run after every step.

use nalgebra::SVector;

use super::loop_rhs::{Ctx, LoopRhs};
use super::rk4_driver::step;
use super::rk4_events::{loop_steps_events, ModeState};
use crate::actuation::{Actuation, Flags};
use crate::environment::Environment;
use crate::error::SimError;
use crate::integrator::Rk4Work;
use crate::reference::{ReferenceGenerator, XRef};
use crate::scenario::{Limits, Scenario};
use crate::simd::isa::{self, Isa, Kernel};
use crate::simulator::checks::{check_heading, check_state};
use crate::simulator::{ClosedLoop, StageCtx};
use crate::Vec6;

/// Called after each step with (k, t_k, state, reference at t_k, the actuators at a limit at
/// the start of step k - 1); for the initial state with k = `k_start` and no flags.
pub(crate) type OnStep<'a, const N: usize> =
    dyn FnMut(usize, f64, &SVector<f64, N>, &XRef, Flags) -> Result<(), SimError> + 'a;

/// The environment's stepper taken again to a step, and the stage it gave last.
pub(crate) type Replayed<const N: usize, L> = (
    <<L as ClosedLoop<N>>::Env as Environment>::Stepper,
    Option<<<L as ClosedLoop<N>>::Env as Environment>::Stage>,
);

/// Where a fixed-step RK4 run of loop `L` stands (see the module documentation).
pub(crate) struct Rk4Pos<const N: usize, L: ClosedLoop<N>> {
    /// Steps taken from t = 0: the state is at `t_k = k dt_s`.
    pub k: usize,
    /// The step the run started at (`t0 = k_start dt_s`).
    pub k_start: usize,
    pub dt_s: f64,
    pub s: SVector<f64, N>,
    /// The stage context at `t_k`.
    pub c0: Ctx<L, N>,
    pub stepper: <L::Env as Environment>::Stepper,
    /// The actuation's mode and the events so far (docs/model.md section 19).
    pub ms: ModeState<N, L>,
}

impl<const N: usize, L: ClosedLoop<N>> Rk4Pos<N, L> {
    /// Time of step `k` (s).
    #[inline]
    pub fn time_of(&self, k: usize) -> f64 {
        k as f64 * self.dt_s
    }

    /// The scenario's initial state at `t0 = k_start dt_s`, checked, with `on_step` called
    /// for it (k = `k_start`).
    pub fn start(
        l: &L,
        refgen: &ReferenceGenerator,
        scn: &Scenario,
        dt_s: f64,
        k_start: usize,
        on_step: &mut OnStep<N>,
    ) -> Result<Self, SimError> {
        let t0 = k_start as f64 * dt_s;
        let (x0, y0): (Vec6, Vec6) = (scn.initial.x(), scn.initial.y());
        let c0 = StageCtx {
            t_s: t0,
            xref: refgen.eval_x(t0, x0[2])?,
            env: l.environment().stage_at(t0),
        };
        let s = l.initial_state(&x0, &y0, &c0)?;
        check_state(l, t0, &s, &c0.xref, &scn.limits)?;
        let (stepper, _) = Self::replay(l, dt_s, k_start)?;
        on_step(k_start, t0, &s, &c0.xref, Flags::default())?;
        Ok(Rk4Pos {
            k: k_start,
            k_start,
            dt_s,
            s,
            c0,
            stepper,
            ms: ModeState::new(),
        })
    }

    /// The environment's stepper after `k` steps of `dt_s` from t = 0, taken again (the
    /// stepper is deterministic: the same calls give the same bits), and the stage at `t_k`
    /// it gave (none for k = 0).
    pub fn replay(l: &L, dt_s: f64, k: usize) -> Result<Replayed<N, L>, SimError> {
        let env = l.environment();
        let mut stepper = env.stepper(dt_s)?;
        let mut last = None;
        for j in 0..k {
            last = Some(env.advance(&mut stepper, j).1);
        }
        Ok((stepper, last))
    }

    /// A position at step `k` with state `s` and reference `xref` at `t_k` (a snapshot's),
    /// the stepper and the stage context rebuilt by [`Rk4Pos::replay`].
    pub fn resume(
        l: &L,
        dt_s: f64,
        k_start: usize,
        k: usize,
        s: SVector<f64, N>,
        xref: XRef,
    ) -> Result<Self, SimError> {
        let (stepper, last) = Self::replay(l, dt_s, k)?;
        let t = k as f64 * dt_s;
        // At the start the stage is the exact one (as `start` takes it), later the stepper's.
        let env = match last {
            Some(e) if k > k_start => e,
            _ => l.environment().stage_at(t),
        };
        Ok(Rk4Pos {
            k,
            k_start,
            dt_s,
            s,
            c0: StageCtx { t_s: t, xref, env },
            stepper,
            ms: ModeState::new(),
        })
    }

    /// Take the steps `k -> n_to`, calling `on_step` after each; stops at the first error
    /// (the position then holds the last step that passed its checks... or, for an error in
    /// `on_step`, the step it was called for).
    pub fn steps(
        &mut self,
        l: &L,
        refgen: &ReferenceGenerator,
        lim: &Limits,
        n_to: usize,
        on_step: &mut OnStep<N>,
    ) -> Result<(), SimError> {
        isa::select(Steps {
            l,
            refgen,
            lim,
            pos: self,
            n_to,
            on_step,
        })
    }
}

/// The step loop of [`Rk4Pos::steps`] as a kernel: compiled once for the baseline instruction
/// set and once for AVX2, the build chosen once per call (`isa::select`) and its token passed
/// on to the right-hand side and the reference (same operations in the same order: the
/// results are bit-identical, `tests/simd_builds.rs` checks it).
struct Steps<'a, 'b, const N: usize, L: ClosedLoop<N>> {
    l: &'a L,
    refgen: &'a ReferenceGenerator,
    lim: &'a Limits,
    pos: &'a mut Rk4Pos<N, L>,
    n_to: usize,
    on_step: &'a mut OnStep<'b, N>,
}

impl<const N: usize, L: ClosedLoop<N>> Kernel for Steps<'_, '_, N, L> {
    type Output = Result<(), SimError>;
    #[inline(always)]
    fn run<I: Isa>(self, isa: I) -> Self::Output {
        let Steps {
            l,
            refgen,
            lim,
            pos,
            n_to,
            on_step,
        } = self;
        let f = LoopRhs::new(l, isa);
        let mut work = Rk4Work::default();
        let dt = pos.dt_s;
        // The state and the context as locals (kept in registers), written back at the end.
        let (mut s, mut c0, mut k) = (pos.s, pos.c0, pos.k);
        let stepper = &mut pos.stepper;
        if <L::Act as Actuation>::HAS_EVENTS {
            let res = loop_steps_events(
                l,
                refgen,
                lim,
                isa,
                stepper,
                dt,
                n_to,
                &mut s,
                &mut c0,
                &mut k,
                &mut pos.ms,
                &mut work,
                on_step,
            );
            pos.s = s;
            pos.c0 = c0;
            pos.k = k;
            return res;
        }
        let res = loop_steps(
            l, refgen, lim, &f, stepper, dt, n_to, &mut s, &mut c0, &mut k, &mut work, on_step,
        );
        pos.s = s;
        pos.c0 = c0;
        pos.k = k;
        res
    }
}

/// The steps `k -> n_to` of [`Steps`] (inlined into each build's copy; a closure would be
/// compiled for the baseline build only).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn loop_steps<const N: usize, L: ClosedLoop<N>, I: Isa>(
    l: &L,
    refgen: &ReferenceGenerator,
    lim: &Limits,
    f: &LoopRhs<'_, L, I>,
    stepper: &mut <L::Env as Environment>::Stepper,
    dt: f64,
    n_to: usize,
    s: &mut SVector<f64, N>,
    c0: &mut Ctx<L, N>,
    k: &mut usize,
    work: &mut Rk4Work<N>,
    on_step: &mut OnStep<N>,
) -> Result<(), SimError> {
    let env = l.environment();
    while *k < n_to {
        let t_next = (*k + 1) as f64 * dt;
        let (e_half, e1) = env.advance(stepper, *k);
        let (c1, flags) = step(f, refgen, c0, dt, t_next, e_half, e1, s, work)?;
        check_state(l, t_next, s, &c1.xref, lim)?;
        check_heading(t_next, c0.xref.x_c[2], c1.xref.x_c[2])?;
        *k += 1;
        *c0 = c1;
        on_step(*k, t_next, s, &c1.xref, flags)?;
    }
    Ok(())
}
