//! A resumable fixed-step RK4 run: the integrator's position ([`Rk4Pos`]: plant, controller
//! and actuation states, the step index `k` with `t_k = k dt_s`, the stage context at `t_k`,
//! the turbulence stepper), the record so far and the recording clock. [`RunState::advance`]
//! takes the steps to any later step `n_to`; a whole run from t = 0
//! ([`crate::integrator::rk4_driver::run_fixed`]) is one `advance`, so a run split into any
//! number of `advance` calls on the step grid has the same bits as one run.
//!
//! The run behind one virtual call ([`AnyRun`], built by the registry's
//! `AnyLoop::start`, [`super::stepped`]) adds the held external command, the measurement and
//! the snapshot ([`super::snapshot`]).
//!
//! Recording: the sample at step `k` is taken when `k - k_start` is a multiple of
//! `record_every` (the start itself included). With a command from outside (`defer`), a
//! sample due at the time a call of `advance` ends waits (`pending`) until the command for
//! that time is known (the next `advance`, [`RunState::flush`]), so that a recorded `u` is
//! the command applied from the sample's time on, as in a continuous run.

use nalgebra::SVector;

use crate::actuation::Flags;
use crate::error::SimError;
use crate::integrator::rk4_run::{OnStep, Rk4Pos};
use crate::reference::{ReferenceGenerator, XRef};
use crate::scenario::{Limits, Scenario};
use crate::simulator::checks::check_outputs;
use crate::simulator::signals::SignalId;
use crate::simulator::{ClosedLoop, Hook, Record};
use crate::{Vec6, Vec8};

/// Where a fixed-step run stands and what it recorded (see the module documentation).
pub(crate) struct RunState<const N: usize, L: ClosedLoop<N>> {
    pub pos: Rk4Pos<N, L>,
    pub record: Record,
    pub record_every: usize,
    /// The next step to record.
    pub next_record: usize,
    /// Whether a sample due at the end of an `advance` waits for the next command.
    pub defer: bool,
    /// Whether the sample at the current step is due and not yet recorded.
    pub pending: bool,
    /// The recorded controller output `(tau, theta_est)` instead of the loop's own (a sampled
    /// controller's, held since its last update; [`super::sampled`]).
    pub patch: Option<(Vec6, Vec8)>,
}

/// When the hook of a run is called: at step `next`, then every `chunk` steps up to `total`
/// (one clock for a run of several `advance` calls, so the hook keeps its cadence).
#[derive(Debug, Clone, Copy)]
pub(crate) struct HookClock {
    pub next: usize,
    pub chunk: usize,
    pub total: usize,
}

impl HookClock {
    /// For the steps `k -> total`, every `chunk` steps.
    pub fn new(k: usize, chunk: usize, total: usize) -> Self {
        let chunk = chunk.max(1);
        HookClock {
            next: k.saturating_add(chunk).min(total),
            chunk,
            total,
        }
    }
}

/// Push the sample at step `k` (time `t`, state `s`, reference `xr`) to `rec`: the full
/// desired state (body rates, `R_c`) is evaluated only where it is recorded.
#[inline]
fn record_sample<const N: usize, L: ClosedLoop<N>>(
    l: &L,
    refgen: &ReferenceGenerator,
    rec: &mut Record,
    t: f64,
    s: &SVector<f64, N>,
    xr: &XRef,
    patch: Option<(Vec6, Vec8)>,
) -> Result<(), SimError> {
    let d = refgen.eval(t, xr.x_c[2])?;
    let mut out = l.outputs(t, s, &d)?;
    if let Some((tau, theta_est)) = patch {
        out.tau = tau;
        out.theta_est = theta_est;
    }
    check_outputs(t, &out, &d)?;
    rec.push(t, s.as_slice(), &d, &out);
    Ok(())
}

impl<const N: usize, L: ClosedLoop<N>> RunState<N, L> {
    /// The scenario's initial state at `t0 = k_start dt_s`, checked and recorded; room for
    /// `capacity` samples (with `defer`, the start's sample waits for the first command).
    #[allow(clippy::too_many_arguments)]
    pub fn start(
        l: &L,
        refgen: &ReferenceGenerator,
        scn: &Scenario,
        dt_s: f64,
        record_every: usize,
        k_start: usize,
        capacity: usize,
        defer: bool,
    ) -> Result<Self, SimError> {
        let mut record = Record::try_with_capacity(capacity)?;
        let rec = &mut record;
        let on_start: &mut OnStep<N> = &mut |_, t, s, xr, _| {
            if defer {
                Ok(())
            } else {
                record_sample(l, refgen, rec, t, s, xr, None)
            }
        };
        let pos = Rk4Pos::start(l, refgen, scn, dt_s, k_start, on_start)?;
        Ok(RunState {
            pos,
            record,
            record_every,
            next_record: k_start + record_every,
            defer,
            pending: defer,
            patch: None,
        })
    }

    /// Whether the record's last sample is the current state.
    fn recorded_now(&self) -> bool {
        self.record.get(SignalId::T).last() == Some(&self.t_s())
    }

    /// Record the current state if it is not recorded yet (the end of a run whose
    /// `record_every` does not divide its steps: the record always ends at the final time).
    pub fn finish(&mut self, l: &L, refgen: &ReferenceGenerator) -> Result<(), SimError> {
        self.sync_events();
        if !self.pending && !self.recorded_now() {
            let (t, p) = (self.t_s(), &self.pos);
            record_sample(l, refgen, &mut self.record, t, &p.s, &p.c0.xref, self.patch)?;
        }
        Ok(())
    }

    /// The events so far into the record.
    pub fn sync_events(&mut self) {
        if self.record.events != self.pos.ms.log {
            self.record.events = self.pos.ms.log.clone();
        }
    }

    /// Record the sample that waits for the command at the current time, if one does.
    pub fn flush(&mut self, l: &L, refgen: &ReferenceGenerator) -> Result<(), SimError> {
        if self.pending {
            let (t, p) = (self.t_s(), &self.pos);
            record_sample(l, refgen, &mut self.record, t, &p.s, &p.c0.xref, self.patch)?;
            self.pending = false;
        }
        Ok(())
    }

    /// The record with the current state as its last sample: the waiting sample (taken with
    /// the command held now), or the state between two recording steps (as a whole run ends
    /// with its final state, [`RunState::finish`]).
    pub fn record_now(&self, l: &L, refgen: &ReferenceGenerator) -> Result<Record, SimError> {
        let mut rec = self.record.clone();
        rec.events = self.pos.ms.log.clone();
        if self.pending || !self.recorded_now() {
            let p = &self.pos;
            record_sample(
                l,
                refgen,
                &mut rec,
                self.t_s(),
                &p.s,
                &p.c0.xref,
                self.patch,
            )?;
        }
        Ok(rec)
    }

    /// Time of the state (s).
    pub fn t_s(&self) -> f64 {
        self.pos.time_of(self.pos.k)
    }

    /// Take the steps to step `n_to`, recording, and calling `hook(k, clock.total)` when the
    /// hook's clock is due (Ctrl-C, progress). Stops at the first error.
    pub fn advance(
        &mut self,
        l: &L,
        refgen: &ReferenceGenerator,
        lim: &Limits,
        n_to: usize,
        clock: &mut HookClock,
        hook: Hook,
    ) -> Result<(), SimError> {
        let (every, defer, patch) = (self.record_every, self.defer, self.patch);
        let (rec, next_record, pending) =
            (&mut self.record, &mut self.next_record, &mut self.pending);
        // Counters instead of `k % every` and `k % chunk` (two integer divisions per step).
        self.pos
            .steps(l, refgen, lim, n_to, &mut |k, t, s, xr, flags: Flags| {
                rec.count_limits(flags);
                if k == *next_record {
                    *next_record += every;
                    if defer && k == n_to {
                        *pending = true;
                    } else {
                        record_sample(l, refgen, rec, t, s, xr, patch)?;
                    }
                }
                if k == clock.next {
                    clock.next = clock.next.saturating_add(clock.chunk).min(clock.total);
                    hook(k, clock.total)?;
                }
                Ok(())
            })
    }
}
