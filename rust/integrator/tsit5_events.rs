//! State events of the closed loop under the adaptive integrator (docs/model.md section 19,
//! the event functions and modes of `crate::actuation`, the root finder of
//! [`super::events`]).
//!
//! The right-hand side is evaluated with the actuation's discrete mode `m` held (smooth
//! inside every step). After an accepted step the event functions `g` at its end come from
//! the FSAL stage (evaluated with `m`, [`StageRhs::eval_fsal`]); a component of the wrong
//! sign for `m` ([`events::pending`]) marks a crossing inside the step. Its earliest time
//! `t*` is the root of `phi(t) = max_i -expected_i g_i(t, dense(t))` over those components
//! on the step's free interpolant (Illinois, [`events::illinois`], one evaluation of `g` per
//! iteration, to `EVENT_TIME_RTOL max(1, |t|)` s), taken at or just after the crossing.
//! The step then ends at `t*` with the interpolant's state (**[choice]**: no extra step; the
//! interpolant's local error is `O(h^5)`, the order the step's error control holds, while an
//! exact step of length `t* - t_k` would cost six more evaluations and could be rejected),
//! the samples up to `t*` come from that step, the crossed components switch the mode
//! ([`Actuation::switch`], logged as [`Event`]s, with the freeze toggles), and the integrator
//! restarts at `t*` (FSAL invalidated, the proposed step kept). Times in s.

use std::cell::Cell;

use nalgebra::SVector;

use super::events::{self, EventLog, EVENT_TIME_RTOL, MAX_EVENTS_PER_STEP};
use super::loop_rhs::{Ctx, Guards, HeldRhs, Mode};
use super::tsit5::Tsit5;
use super::tsit5_driver::StageLoop;
use super::{Rhs, RhsInfo, StageRhs};
use crate::actuation::{Actuation, Event, EventKind};
use crate::error::SimError;
use crate::simd::isa::Isa;
use crate::simulator::ClosedLoop;

/// What the step loop asks of a right-hand side about state events: nothing for a loop
/// without switches ([`StageLoop`]: the step loop of before), the location and the switch
/// for one with ([`HeldStageLoop`]).
pub(crate) trait StateEvents<const N: usize, L: ClosedLoop<N>>:
    StageRhs<N, Ctx = Ctx<L, N>, Error = SimError>
{
    /// The earliest crossing inside the last accepted step of `it`, if one.
    fn locate(&self, it: &Tsit5<N, Ctx<L, N>>) -> Result<Option<f64>, SimError>;
    /// Switch the mode at the state `s` at `c` (the step cut at the crossing), log the
    /// events; returns whether the mode changed.
    fn switch(
        &self,
        c: &Ctx<L, N>,
        s: &SVector<f64, N>,
        log: &mut EventLog,
    ) -> Result<bool, SimError>;
    /// The mode of the state at the start (`s` at `c`).
    fn start(&self, c: &Ctx<L, N>, s: &SVector<f64, N>) -> Result<(), SimError>;
    /// After a (re)start of the integrator: its FSAL stage's event functions are those at
    /// the start of the next step.
    fn restarted(&self);
    /// Evaluations spent locating and switching (not the integrator's).
    fn extra_evals(&self) -> u64;
}

impl<const N: usize, L: ClosedLoop<N>, I: Isa> StateEvents<N, L> for StageLoop<'_, L, I> {
    #[inline(always)]
    fn locate(&self, _: &Tsit5<N, Ctx<L, N>>) -> Result<Option<f64>, SimError> {
        Ok(None)
    }
    #[inline(always)]
    fn switch(
        &self,
        _: &Ctx<L, N>,
        _: &SVector<f64, N>,
        _: &mut EventLog,
    ) -> Result<bool, SimError> {
        Ok(false)
    }
    #[inline(always)]
    fn start(&self, _: &Ctx<L, N>, _: &SVector<f64, N>) -> Result<(), SimError> {
        Ok(())
    }
    #[inline(always)]
    fn restarted(&self) {}
    #[inline(always)]
    fn extra_evals(&self) -> u64 {
        0
    }
}

/// The closed loop with its actuation's mode held, as the adaptive integrator's right-hand
/// side: the mode and the event functions of the last FSAL stage in cells (the integrator
/// takes the right-hand side by reference).
pub(crate) struct HeldStageLoop<'a, const N: usize, L: ClosedLoop<N>, I> {
    pub stage: StageLoop<'a, L, I>,
    pub mode: Cell<Mode<L, N>>,
    /// `g` of the last [`StageRhs::eval_fsal`] (the end of the last step, or a restart).
    pub g_end: Cell<Guards<L, N>>,
    /// `g` at the start of the step being taken (the end of the step before).
    pub g_start: Cell<Guards<L, N>>,
    /// Evaluations of `g` outside the integrator's stages.
    pub evals: Cell<u64>,
}

impl<'a, const N: usize, L: ClosedLoop<N>, I: Isa> HeldStageLoop<'a, N, L, I> {
    pub fn new(stage: StageLoop<'a, L, I>) -> Self {
        HeldStageLoop {
            stage,
            mode: Cell::new(Default::default()),
            g_end: Cell::new(Default::default()),
            g_start: Cell::new(Default::default()),
            evals: Cell::new(0),
        }
    }

    #[inline(always)]
    fn held(&self) -> HeldRhs<'a, L, I, Mode<L, N>> {
        HeldRhs(self.stage.f.0, self.stage.f.1, self.mode.get())
    }

    /// `g` at `(c, s)` with the mode held (one evaluation).
    fn guards(&self, c: &Ctx<L, N>, s: &SVector<f64, N>) -> Result<Guards<L, N>, SimError> {
        let mut ds = SVector::<f64, N>::zeros();
        self.evals.set(self.evals.get() + 1);
        Ok(self.held().eval_info(c, s, &mut ds)?.1)
    }
}

impl<const N: usize, L: ClosedLoop<N>, I: Isa> Rhs<N> for HeldStageLoop<'_, N, L, I> {
    type Ctx = Ctx<L, N>;
    type Error = SimError;
    #[inline(always)]
    fn eval(
        &self,
        c: &Ctx<L, N>,
        x: &SVector<f64, N>,
        ds: &mut SVector<f64, N>,
    ) -> Result<(), SimError> {
        self.held().eval(c, x, ds)
    }
}

impl<const N: usize, L: ClosedLoop<N>, I: Isa> StageRhs<N> for HeldStageLoop<'_, N, L, I> {
    #[inline(always)]
    fn context_at(&self, t_s: f64, near: &Ctx<L, N>) -> Result<Ctx<L, N>, SimError> {
        self.stage.context_at(t_s, near)
    }
    #[inline(always)]
    fn context_pair(
        &self,
        t_a_s: f64,
        t_b_s: f64,
        near: &Ctx<L, N>,
    ) -> Result<(Ctx<L, N>, Ctx<L, N>), SimError> {
        self.stage.context_pair(t_a_s, t_b_s, near)
    }
    /// The FSAL stage with the event functions (kept in `g_end`).
    #[inline(always)]
    fn eval_fsal(
        &self,
        c: &Ctx<L, N>,
        x: &SVector<f64, N>,
        ds: &mut SVector<f64, N>,
    ) -> Result<(), SimError> {
        let (_, g) = self.held().eval_info(c, x, ds)?;
        self.g_end.set(g);
        Ok(())
    }
}

impl<const N: usize, L: ClosedLoop<N>, I: Isa> StateEvents<N, L> for HeldStageLoop<'_, N, L, I> {
    fn locate(&self, it: &Tsit5<N, Ctx<L, N>>) -> Result<Option<f64>, SimError> {
        let act = self.stage.f.0.actuation();
        let mode = self.mode.get();
        let (g0, g1) = (self.g_start.get(), self.g_end.get());
        // The next step starts where this one ends (unless cut at a crossing: `switch`
        // then sets `g_start` anew).
        self.g_start.set(g1);
        let bits = events::pending(act, &mode, &g1);
        if bits == 0 {
            return Ok(None);
        }
        let (a, b) = (it.last_step_start_s(), it.t());
        let fa = events::phi_max(act, &mode, &g0, bits);
        let fb = events::phi_max(act, &mode, &g1, bits);
        if !(fa <= 0.0) {
            // Already across at the step's start (a crossing at the restart itself).
            return Ok(Some(a));
        }
        let mut buf = SVector::<f64, N>::zeros();
        let near = *it.ctx();
        let phi = |t: f64| -> Result<f64, SimError> {
            it.dense_into(t, &mut buf);
            let c = self.stage.context_at(t, &near)?;
            let g = self.guards(&c, &buf)?;
            Ok(events::phi_max(act, &mode, &g, bits))
        };
        let tol = EVENT_TIME_RTOL * b.abs().max(1.0);
        Ok(Some(events::illinois(phi, a, fa, b, fb, tol)?))
    }

    fn switch(
        &self,
        c: &Ctx<L, N>,
        s: &SVector<f64, N>,
        log: &mut EventLog,
    ) -> Result<bool, SimError> {
        let act = self.stage.f.0.actuation();
        let mut mode = self.mode.get();
        let frozen = act.frozen_in(&mode);
        let mut changed = false;
        for _ in 0..MAX_EVENTS_PER_STEP {
            let g = self.guards(c, s)?;
            let bits = events::pending(act, &mode, &g);
            if bits == 0 {
                self.mode.set(act.settle(&mode, &g));
                if act.frozen_in(&self.mode.get()) != frozen {
                    let kind = if frozen {
                        EventKind::FreezeOff
                    } else {
                        EventKind::FreezeOn
                    };
                    log.push(Event {
                        t_s: c.t_s,
                        kind,
                        channel: 0,
                        direction: 0,
                    });
                }
                return Ok(changed);
            }
            for i in 0..64 {
                if bits & (1 << i) != 0 {
                    if let Some((m, kind, channel, direction)) = act.switch(&mode, i, &g) {
                        mode = m;
                        changed = true;
                        log.push(Event {
                            t_s: c.t_s,
                            kind,
                            channel,
                            direction,
                        });
                    }
                }
            }
            self.mode.set(mode);
        }
        Err(SimError::config(
            "actuators",
            c.t_s,
            format!(
                "more than {MAX_EVENTS_PER_STEP} switches at t = {} s (chattering)",
                c.t_s
            ),
        ))
    }

    fn start(&self, c: &Ctx<L, N>, s: &SVector<f64, N>) -> Result<(), SimError> {
        let act = self.stage.f.0.actuation();
        self.mode.set(Default::default());
        let g = self.guards(c, s)?;
        self.mode.set(act.settle(&act.mode_from(&g), &g));
        Ok(())
    }
    fn restarted(&self) {
        self.g_start.set(self.g_end.get());
    }
    fn extra_evals(&self) -> u64 {
        self.evals.get()
    }
}
