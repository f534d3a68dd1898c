//! Running a closed loop with the adaptive Tsitouras 5(4) integrator
//! ([`crate::integrator::tsit5`]) instead of fixed-step RK4.
//!
//! * Steps are chosen by the error controller; samples are recorded on the fixed grid
//!   `t_j = j record_dt_s` (j = 0..n, `t_n = t_final_s`) from the dense output, so a result
//!   looks like an RK4 result recorded every `record_dt_s`.
//! * The run-time checks of the RK4 loop (`crate::simulator::checks`) run after every accepted step and
//!   on every interpolated sample; the reference is evaluated at each stage time (the closed
//!   loop as a [`StageRhs`]), with the 2 pi branch of psi_c taken nearest the step's start.
//! * Tolerances: scalar `rtol`, per-component `atol` in the state's SI units. By default
//!   `atol_i = rtol * scale_i` with a scale per block
//!   ([`crate::simulator::ClosedLoop::state_scales`]), so that one
//!   number sets the accuracy of every block relative to its natural size.
//! * The hook is called every `chunk` accepted steps with (samples recorded, samples in total).
//!
//! Counts of accepted/rejected steps and right-hand-side evaluations come with the result.

use nalgebra::SVector;

use super::adaptive_config::AdaptiveConfig;
use super::events::EventLog;
use super::loop_rhs::{Ctx, LoopRhs};
use super::tsit5::{StepControl, StepError, StepStats, Tolerances, Tsit5};
use super::tsit5_events::{HeldStageLoop, StateEvents};
use super::{Rhs, StageRhs};
use crate::actuation::Actuation;
use crate::environment::Environment;
use crate::error::SimError;
use crate::reference::{Desired, ReferenceGenerator};
use crate::scenario::{Limits, Scenario};
use crate::simd::isa::{self, Isa, Kernel};
use crate::simulator::checks::{check_heading, check_outputs, check_state, wind_cause};
use crate::simulator::{AdaptiveRunResult, ClosedLoop, Hook, Outputs, Record, StageCtx};

/// The default limit of the step history ([`AdaptiveConfig::max_kept_steps`]); the run stops
/// with a configuration error naming `keep_steps` beyond it.
pub use super::adaptive_config::MAX_KEPT_STEPS;

/// A closed loop as a right-hand side whose contexts (time, reference, environment) can be
/// built at any stage time, in build `I` (the environment's time part is evaluated exactly at
/// each stage time: an adaptive step has no fixed half step to rotate phasors by).
pub(crate) struct StageLoop<'a, L, I> {
    pub f: LoopRhs<'a, L, I>,
    pub refgen: &'a ReferenceGenerator,
}

impl<const N: usize, L: ClosedLoop<N>, I: Isa> Rhs<N> for StageLoop<'_, L, I> {
    type Ctx = Ctx<L, N>;
    type Error = SimError;
    #[inline(always)]
    fn eval(
        &self,
        c: &Ctx<L, N>,
        x: &SVector<f64, N>,
        ds: &mut SVector<f64, N>,
    ) -> Result<(), SimError> {
        self.f.eval(c, x, ds)
    }
}

impl<const N: usize, L: ClosedLoop<N>, I: Isa> StageRhs<N> for StageLoop<'_, L, I> {
    #[inline(always)]
    fn context_at(&self, t_s: f64, near: &Ctx<L, N>) -> Result<Ctx<L, N>, SimError> {
        Ok(StageCtx {
            t_s,
            xref: self.refgen.eval_x_on(self.f.1, t_s, near.xref.x_c[2])?,
            env: self.f.0.environment().stage_at(t_s),
        })
    }
    #[inline(always)]
    fn context_pair(
        &self,
        t_a_s: f64,
        t_b_s: f64,
        near: &Ctx<L, N>,
    ) -> Result<(Ctx<L, N>, Ctx<L, N>), SimError> {
        let (a, b) = self
            .refgen
            .eval_x2_on(self.f.1, t_a_s, t_b_s, near.xref.x_c[2])?;
        let env = self.f.0.environment();
        Ok((
            StageCtx {
                t_s: t_a_s,
                xref: a,
                env: env.stage_at(t_a_s),
            },
            StageCtx {
                t_s: t_b_s,
                xref: b,
                env: env.stage_at(t_b_s),
            },
        ))
    }
}

fn step_error(e: StepError<SimError>) -> SimError {
    match e {
        StepError::Rhs(e) => e,
        StepError::StepTooSmall { t_s, h_s, h_min_s } => {
            SimError::StepTooSmall { t_s, h_s, h_min_s }
        }
    }
}

/// What one adaptive run needs besides the loop.
struct Plan<'a, const N: usize, L: ClosedLoop<N>> {
    refgen: &'a ReferenceGenerator,
    lim: &'a Limits,
    s0: SVector<f64, N>,
    c0: Ctx<L, N>,
    t_final_s: f64,
    record_dt_s: f64,
    n_rec: usize,
    tol: Tolerances<N>,
    ctl: StepControl,
    /// [`AdaptiveConfig::max_steps`] and [`AdaptiveConfig::max_kept_steps`].
    max_steps: u64,
    max_kept_steps: usize,
}

/// Mutable outputs of a run.
struct Sink<'h> {
    rec: Record,
    stats: StepStats,
    steps: Option<Vec<(f64, f64)>>,
    /// The state events located (counts per kind, times with `keep_events`).
    events: EventLog,
    chunk: usize,
    hook: Hook<'h>,
}

/// The time events of an adaptive run (docs/model.md section 15: the sample instants of a
/// sampled controller): the run ends a step exactly on each, applies its jump to the state
/// and restarts the integrator there (FSAL invalidated, the proposed step kept).
pub(crate) trait TimeEvents<const N: usize, L: ClosedLoop<N>> {
    /// The event at the start `t0` (before the first sample is recorded).
    fn start(&mut self, l: &L, c: &Ctx<L, N>, s: &mut SVector<f64, N>) -> Result<(), SimError>;
    /// The time of the next event (`f64::INFINITY`: none).
    fn next_s(&self) -> f64;
    /// The event at `c.t_s` (= [`TimeEvents::next_s`]): its jump of the state `s`.
    fn apply(&mut self, l: &L, c: &Ctx<L, N>, s: &mut SVector<f64, N>) -> Result<(), SimError>;
    /// The recorded outputs that the events hold (a sampled controller's `tau`, estimate).
    fn patch(&self, out: &mut Outputs);
}

/// No time events (a continuous run: the step loop of before, the same code).
pub(crate) struct NoEvents;

impl<const N: usize, L: ClosedLoop<N>> TimeEvents<N, L> for NoEvents {
    #[inline(always)]
    fn start(&mut self, _: &L, _: &Ctx<L, N>, _: &mut SVector<f64, N>) -> Result<(), SimError> {
        Ok(())
    }
    #[inline(always)]
    fn next_s(&self) -> f64 {
        f64::INFINITY
    }
    #[inline(always)]
    fn apply(&mut self, _: &L, _: &Ctx<L, N>, _: &mut SVector<f64, N>) -> Result<(), SimError> {
        Ok(())
    }
    #[inline(always)]
    fn patch(&self, _: &mut Outputs) {}
}

/// Record sample `t_s` of state `s` (reference `d` at `t_s`, outputs checked, with the
/// events' held outputs).
#[inline(always)]
fn record_sample<const N: usize, L: ClosedLoop<N>, T: TimeEvents<N, L>>(
    l: &L,
    ev: &T,
    t_s: f64,
    s: &SVector<f64, N>,
    d: &Desired,
    rec: &mut Record,
) -> Result<(), SimError> {
    let mut out = l.outputs(t_s, s, d)?;
    ev.patch(&mut out);
    check_outputs(t_s, &out, d)?;
    rec.push(t_s, s.as_slice(), d, &out);
    Ok(())
}

/// The adaptive step loop as a kernel (compiled for the baseline and for AVX2 like the RK4
/// loop, the build chosen once per run; same operations in the same order in both).
struct AdaptiveSteps<'a, 'b, 'h, const N: usize, L: ClosedLoop<N>, T> {
    l: &'a L,
    p: &'a Plan<'a, N, L>,
    sink: &'b mut Sink<'h>,
    ev: &'b mut T,
}

impl<const N: usize, L: ClosedLoop<N>, T: TimeEvents<N, L>> Kernel
    for AdaptiveSteps<'_, '_, '_, N, L, T>
{
    type Output = Result<(), SimError>;
    #[inline(always)]
    fn run<I: Isa>(self, isa: I) -> Self::Output {
        let AdaptiveSteps { l, p, sink, ev } = self;
        let f = StageLoop {
            f: LoopRhs::new(l, isa),
            refgen: p.refgen,
        };
        if <L::Act as Actuation>::HAS_EVENTS {
            // The actuation's mode held, its switches located (tsit5_events.rs).
            adaptive_steps(l, &HeldStageLoop::new(f), p, sink, ev)
        } else {
            adaptive_steps(l, &f, p, sink, ev)
        }
    }
}

#[inline(always)]
fn adaptive_steps<const N: usize, L: ClosedLoop<N>, F: StateEvents<N, L>, T: TimeEvents<N, L>>(
    l: &L,
    f: &F,
    p: &Plan<N, L>,
    sink: &mut Sink,
    ev: &mut T,
) -> Result<(), SimError> {
    let t_end = p.t_final_s;
    f.start(&p.c0, &p.s0)?;
    let mut it = Tsit5::new(f, 0.0, p.s0, p.c0, p.tol, p.ctl, t_end).map_err(step_error)?;
    f.restarted();
    let mut buf = SVector::<f64, N>::zeros();
    let (mut j, mut next_hook) = (1usize, sink.chunk as u64);
    let mut psi_prev = p.c0.xref.x_c[2];
    let mut t_ev = ev.next_s();
    let res = (|| {
        while it.t() < t_end {
            // A time event ends the step on it (the step is cut to reach it).
            let t_to = if t_ev < t_end { t_ev } else { t_end };
            it.step(f, t_to).map_err(|e| match e {
                // steps shrunk to nothing on a non-finite error norm: a wind gone non-finite?
                StepError::StepTooSmall { .. } => {
                    wind_near(l, it.t(), it.y(), p).unwrap_or_else(|| step_error(e))
                }
                e => step_error(e),
            })?;
            // A state event inside the step ends it there.
            let state_event = match f.locate(&it)? {
                Some(t_star) => {
                    it.cut_to(f, t_star).map_err(step_error)?;
                    true
                }
                None => false,
            };
            let (t, s, c) = (it.t(), it.y(), it.ctx());
            check_state(l, t, s, &c.xref, p.lim)?;
            check_heading(t, psi_prev, c.xref.x_c[2])?;
            psi_prev = c.xref.x_c[2];
            let st = it.stats();
            if st.accepted + st.rejected > p.max_steps {
                let max = p.max_steps as f64;
                return Err(SimError::config(
                    "h_min_s",
                    p.ctl.h_min_s,
                    format!("the adaptive run exceeded {max:e} steps (the RK4 limit) at t = {t} s; raise h_min_s or loosen rtol/atol"),
                ));
            }
            if let Some(v) = sink.steps.as_mut() {
                if v.len() >= p.max_kept_steps {
                    return Err(SimError::config(
                        "keep_steps",
                        true,
                        format!("the step history reached {} steps at t = {t} s; use keep_steps=False or a shorter run", p.max_kept_steps),
                    ));
                }
                // (a step cut at a state event: its length to the cut)
                let h = if state_event {
                    t - it.last_step_start_s()
                } else {
                    it.last_step_s()
                };
                v.push((t, h));
            }
            let psi = c.xref.x_c[2];
            // The samples inside the step; at a time event those before it, then its jump
            // and the restart, then the sample on it (with the state after the jump).
            let at_event = state_event || t == t_ev;
            for last in [false, true] {
                if !last && !at_event {
                    continue;
                }
                let s = it.y();
                while j <= p.n_rec {
                    let tj = if j == p.n_rec {
                        t_end
                    } else {
                        j as f64 * p.record_dt_s
                    };
                    if tj > t || (!last && tj == t) {
                        break;
                    }
                    // The full desired state (body rates, R_c) only where it is recorded.
                    let d = p.refgen.eval(tj, psi)?;
                    if tj == t {
                        record_sample(l, ev, tj, s, &d, &mut sink.rec)?;
                    } else {
                        it.dense_into(tj, &mut buf);
                        check_state(l, tj, &buf, &d.xref(), p.lim)?;
                        record_sample(l, ev, tj, &buf, &d, &mut sink.rec)?;
                    }
                    j += 1;
                }
                if !last {
                    if t == t_ev {
                        let mut s_new = *it.y();
                        ev.apply(l, it.ctx(), &mut s_new)?;
                        it.restart(f, s_new).map_err(step_error)?;
                        t_ev = ev.next_s();
                    }
                    // The switches crossed (and those a jump caused), then the restart
                    // with the new mode.
                    if f.switch(it.ctx(), it.y(), &mut sink.events)? || state_event {
                        it.restart(f, *it.y()).map_err(step_error)?;
                    }
                    f.restarted();
                }
            }
            if it.stats().accepted >= next_hook {
                next_hook += sink.chunk as u64;
                (sink.hook)(j - 1, p.n_rec)?;
            }
        }
        Ok(())
    })();
    it.count_evals(f.extra_evals());
    sink.stats = it.stats();
    res
}

/// The wind as the cause of steps shrunk to nothing at `(t_s, s)`: non-finite or absurd there,
/// or a little later (the steps' stages look ahead; a vanishing turbulence length makes the
/// wind non-finite just after the start). Off the hot path.
#[cold]
#[inline(never)]
fn wind_near<const N: usize, L: ClosedLoop<N>>(
    l: &L,
    t_s: f64,
    s: &SVector<f64, N>,
    p: &Plan<N, L>,
) -> Option<SimError> {
    [0.0, 1e-6, 1e-3, 1e-1]
        .iter()
        .map(|dt| (t_s + dt).min(p.t_final_s))
        .find_map(|t| wind_cause(l, t, s, p.lim))
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn run_adaptive<const N: usize, L: ClosedLoop<N>>(
    l: &L,
    refgen: &ReferenceGenerator,
    scn: &Scenario,
    cfg: &AdaptiveConfig,
    n_rec: usize,
    atol_full: &[f64],
    chunk: usize,
    hook: Hook,
) -> AdaptiveRunResult {
    run_adaptive_events(
        l,
        &mut NoEvents,
        refgen,
        scn,
        cfg,
        n_rec,
        atol_full,
        chunk,
        hook,
    )
}

/// [`run_adaptive`] with the time events `ev` (`atol_full` in `l`'s own documented layout).
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_adaptive_events<const N: usize, L: ClosedLoop<N>, T: TimeEvents<N, L>>(
    l: &L,
    ev: &mut T,
    refgen: &ReferenceGenerator,
    scn: &Scenario,
    cfg: &AdaptiveConfig,
    n_rec: usize,
    atol_full: &[f64],
    chunk: usize,
    hook: Hook,
) -> AdaptiveRunResult {
    let mut sink = Sink {
        rec: Record::default(),
        stats: StepStats::default(),
        steps: cfg.keep_steps.then(Vec::new),
        events: EventLog::new(cfg.keep_events),
        chunk: chunk.max(1),
        hook,
    };
    let res = (|| {
        sink.rec = Record::try_with_capacity(n_rec + 1)?;
        let (x0, y0) = (scn.initial.x(), scn.initial.y());
        let c0 = StageCtx {
            t_s: 0.0,
            xref: refgen.eval_x(0.0, x0[2])?,
            env: l.environment().stage_at(0.0),
        };
        let mut s0 = l.initial_state(&x0, &y0, &c0)?;
        ev.start(l, &c0, &mut s0)?;
        check_state(l, 0.0, &s0, &c0.xref, &scn.limits)?;
        let d = refgen.eval(0.0, x0[2])?;
        record_sample(l, &*ev, 0.0, &s0, &d, &mut sink.rec)?;
        if n_rec == 0 {
            return Ok(());
        }
        let mut atol = SVector::<f64, N>::zeros();
        for i in 0..N {
            atol[i] = atol_full[l.full_index(i)];
        }
        let plan = Plan {
            refgen,
            lim: &scn.limits,
            s0,
            c0,
            t_final_s: cfg.t_final_s,
            record_dt_s: cfg.record_dt_s,
            n_rec,
            tol: Tolerances {
                rtol: cfg.rtol,
                atol,
            },
            ctl: StepControl {
                h_min_s: cfg.h_min_s,
                h_max_s: cfg.h_max_s,
                ..StepControl::default()
            },
            max_steps: cfg.max_steps,
            max_kept_steps: cfg.max_kept_steps,
        };
        isa::select(AdaptiveSteps {
            l,
            p: &plan,
            sink: &mut sink,
            ev,
        })
    })();
    AdaptiveRunResult {
        record: sink.rec,
        error: res.err(),
        stats: sink.stats,
        steps: sink.steps.unwrap_or_default(),
        events: sink.events,
    }
}
