//! Sampled-data (digital) control of a built-in controller (docs/model.md section 15).
//!
//! The continuous loop integrated is the external one ([`crate::control::External`]: plant +
//! held command + actuation, `Loop<M, External, A, E>`), and the built-in controller `C`
//! runs as a discrete update at the sample instants `t_j = t0 + j T_s`, `T_s = m dt_s` (RK4
//! lands on them: `T_s` must be a whole number of steps). At `t_j`:
//!
//! 1. the tracking context `ctx_j` (docs/model.md section 5) is built from the plant state and
//!    the desired state at `t_j`;
//! 2. the command `c_j = kappa(ctx_j, xi_j)` (the controller's output map at its states
//!    `xi_j`) is written into the held command, and held on `[t_j, t_{j+1})` (zero-order
//!    hold);
//! 3. the controller's states are integrated over the period with the context held:
//!    `xi' = phi(ctx_j, xi)` from `xi_j` to `xi_{j+1}`, by `m` RK4 substeps of `dt_s` (the
//!    same step as the plant), with the adaptation held over the period if an actuator is at
//!    a limit at `t_j` (`adapt_when_saturated = "freeze"`).
//!
//! The recorded `tau` and `theta_est` are the controller's at its last update (held, like the
//! command). The update is eager: reaching a sample instant updates at once, so a run split
//! into `advance` calls anywhere on the step grid has the same bits as one run.

use std::sync::Arc;

use nalgebra::SVector;

use super::registry::AnyLoop;
use super::run_state::{HookClock, RunState};
use super::sensors::Sampler;
use super::snapshot::{self, Snapshot};
use super::stepped::{grid_step, measurement, start_actuators, AnyRun};
use super::{AdaptiveRunResult, Hook, Loop, Record, RunConfig, RunResult};
use crate::actuation::Actuation;
use crate::control::{Command, Controller, External, ExternalOutput, PidMode, TrackingContext};
use crate::dynamics::{Plant, PlantTerms};
use crate::environment::Environment;
use crate::error::SimError;
use crate::integrator::adaptive_config::AdaptiveConfig;
use crate::integrator::rk4_run::Rk4Pos;
use crate::integrator::tsit5_sampled::run_adaptive_sampled;
use crate::kinematics::Kinematics;
use crate::reference::ReferenceGenerator;
use crate::scenario::{ControllerConfig, Limits, Scenario};
use crate::simd::isa::Baseline;
use crate::simd::F4;
use crate::simulator::layout::{CONTROLLER, PLANT_N};
use crate::simulator::ClosedLoop;
use crate::{Vec3, Vec6, Vec8};

/// What the held command of a sampled controller is: a wrench for the laws that command one,
/// the input vector for those that command `u`.
pub fn held_output(cfg: &ControllerConfig) -> ExternalOutput {
    match cfg {
        // Exhaustive (no `_` arm): a new controller must say what it commands.
        ControllerConfig::Pid(g) if g.mode == PidMode::Actuator => ExternalOutput::U,
        ControllerConfig::Pid(_) => ExternalOutput::Tau,
        ControllerConfig::Adaptive(_) | ControllerConfig::Ce(_) => ExternalOutput::Tau,
        ControllerConfig::OpenLoop { .. } | ControllerConfig::Lqr(_) => ExternalOutput::U,
        ControllerConfig::External { output, .. } => *output,
    }
}

/// A built-in controller `C` sampled every `sample_period_s` around the external loop of
/// `M = 12 + 6 + A::N` states.
#[derive(Debug)]
pub struct SampledLoop<const M: usize, C, A, E> {
    pub held: Loop<M, External, A, E>,
    pub controller: C,
    pub sample_period_s: f64,
}

impl<const M: usize, C: Controller, A: Actuation, E: Environment> SampledLoop<M, C, A, E> {
    pub fn new(
        plant: Plant,
        controller: C,
        actuation: A,
        env: E,
        cfg: &ControllerConfig,
        sample_period_s: f64,
        theta_nom: Vec8,
    ) -> Self {
        let ext = External {
            output: held_output(cfg),
            initial: Vec6::zeros(),
            theta_nom,
        };
        SampledLoop {
            held: Loop::new(plant, ext, actuation, env),
            controller,
            sample_period_s,
        }
    }

    fn steps_per_sample(&self, dt_s: f64) -> Result<usize, SimError> {
        steps_per_sample(self.sample_period_s, dt_s)
    }
}

/// Steps of `dt_s` per sample period `ts`, or an error naming `sample_period_s`.
pub(crate) fn steps_per_sample(ts: f64, dt_s: f64) -> Result<usize, SimError> {
    let m = (ts / dt_s).round();
    if m < 1.0 || (m * dt_s - ts).abs() > 1e-9 * ts {
        return Err(SimError::config(
            "sample_period_s",
            ts,
            format!(
                "must be a whole number of RK4 steps dt_s = {dt_s} s (nearest: {} s)",
                m.max(1.0) * dt_s
            ),
        ));
    }
    Ok(m as usize)
}

/// The tracking context of a measurement (the [`super::MEASUREMENT`] layout: attitude,
/// position, body rates and ground-relative body velocity as measured) and the reference.
fn measured_context(plant: &Plant, m: &[f64], xref: &crate::reference::XRef) -> TrackingContext {
    let x = Vec6::from_column_slice(&m[1..7]);
    let y = Vec6::from_column_slice(&m[7..13]);
    let kin =
        Kinematics::on_lanes::<F4>(&Vec3::new(x[0], x[1], x[2]), &Vec3::new(y[0], y[1], y[2]));
    let terms = PlantTerms {
        t_rows: crate::dynamics::rows::coriolis(&kin.trig, &y, plant.prm.g_m_s2, plant.munk),
        kin,
    };
    TrackingContext::from_terms(terms, &x, &y, xref)
}

fn rk4_only(what: &str) -> SimError {
    SimError::config(
        "sample_period_s",
        "set",
        format!("sampled control runs with fixed-step RK4 only: {what} is not available"),
    )
}

impl<const M: usize, C, A, E> AnyLoop for SampledLoop<M, C, A, E>
where
    C: Controller + 'static,
    A: Actuation + 'static,
    E: Environment + 'static,
    E::Stepper: Send + Sync,
{
    fn n_states(&self) -> usize {
        M + C::FULL_N
    }

    fn state_scales(&self) -> Vec<f64> {
        let held = ClosedLoop::state_scales(&self.held);
        let mut c = vec![1.0; C::FULL_N];
        self.controller.state_scales(&mut c);
        compose(&held, &c)
    }

    fn run_fixed(
        &self,
        refgen: &ReferenceGenerator,
        scn: &Scenario,
        cfg: &RunConfig,
        n_steps: usize,
        chunk: usize,
        hook: Hook,
    ) -> RunResult {
        let mut run = match SampledRun::start(self, refgen, scn, 0.0, cfg.dt_s, cfg.record_every) {
            Ok(r) => r,
            Err(e) => {
                return RunResult {
                    record: Record::default(),
                    error: Some(e),
                }
            }
        };
        let mut clock = HookClock::new(0, chunk, n_steps);
        let res = run
            .advance_steps(self, n_steps, &mut clock, hook)
            .and_then(|()| run.st.finish(&self.held, &run.refgen));
        let record = match run.st.record_now(&self.held, &run.refgen) {
            Ok(r) => r,
            Err(_) => run.st.record,
        };
        RunResult {
            record,
            error: res.err(),
        }
    }

    fn start(
        self: Arc<Self>,
        refgen: &ReferenceGenerator,
        scn: &Scenario,
        t0_s: f64,
        dt_s: f64,
        record_every: usize,
    ) -> Result<Box<dyn AnyRun>, SimError> {
        let run = SampledRun::start(&self, refgen, scn, t0_s, dt_s, record_every)?;
        Ok(Box::new(Stepping { l: self, run }))
    }

    fn states_fixed(
        &self,
        _: &ReferenceGenerator,
        _: &Scenario,
        _: f64,
        _: usize,
        _: &mut dyn FnMut(Vec<f64>),
    ) -> Result<(), SimError> {
        Err(SimError::config(
            "sample_period_s",
            self.sample_period_s,
            "states() is not defined for sampled control (the controller's states change at the samples only): use run() or start()",
        ))
    }

    fn run_adaptive(
        &self,
        refgen: &ReferenceGenerator,
        scn: &Scenario,
        cfg: &AdaptiveConfig,
        n_rec: usize,
        atol_full: &[f64],
        chunk: usize,
        hook: Hook,
    ) -> AdaptiveRunResult {
        // The sample instants as the adaptive run's time events.
        run_adaptive_sampled(self, refgen, scn, cfg, n_rec, atol_full, chunk, hook)
    }

    fn rhs(&self, _: &ReferenceGenerator, _: f64, _: f64, _: &[f64]) -> Result<Vec<f64>, SimError> {
        Err(rk4_only("the closed-loop right-hand side"))
    }
}

/// The documented layout of a sampled loop: plant 12, the controller's states, the held
/// command 6, the actuation's states (`held` in the external loop's layout).
fn compose(held: &[f64], ctrl: &[f64]) -> Vec<f64> {
    let mut v = Vec::with_capacity(held.len() + ctrl.len());
    v.extend_from_slice(&held[..PLANT_N]);
    v.extend_from_slice(ctrl);
    v.extend_from_slice(&held[PLANT_N..]);
    v
}

/// The run state of a sampled loop: the external loop's run state, the controller's states
/// (after the last update: at the next sample instant) and the sampling clock.
pub(crate) struct SampledRun<const M: usize, E: Environment, A: Actuation> {
    st: RunState<M, Loop<M, External, A, E>>,
    refgen: ReferenceGenerator,
    limits: Limits,
    fingerprint: u64,
    /// Steps per sample period.
    m: usize,
    /// The step of the next update.
    next_sample: usize,
    xi: Vec<f64>,
    /// RK4 work of the controller's states: k1..k4 and the stage state.
    work: [Vec<f64>; 5],
    /// The sensors, if the scenario has them (the controller then reads their measurement).
    sampler: Option<Sampler>,
    failure: Option<SimError>,
}

impl<const M: usize, E, A> SampledRun<M, E, A>
where
    A: Actuation,
    E: Environment,
{
    fn start<C: Controller>(
        l: &SampledLoop<M, C, A, E>,
        refgen: &ReferenceGenerator,
        scn: &Scenario,
        t0_s: f64,
        dt_s: f64,
        record_every: usize,
    ) -> Result<Self, SimError> {
        let m = l.steps_per_sample(dt_s)?;
        let k0 = super::stepped::start_step(t0_s, dt_s, record_every)?;
        let st = RunState::start(&l.held, refgen, scn, dt_s, record_every, k0, 1, true)?;
        let mut run = SampledRun {
            st,
            refgen: refgen.clone(),
            limits: scn.limits,
            fingerprint: snapshot::fingerprint(scn),
            m,
            next_sample: k0,
            xi: vec![0.0; C::N],
            work: Default::default(),
            sampler: scn.sensors.clone().map(Sampler::new),
            failure: None,
        };
        run.update(l, true)?;
        Ok(run)
    }

    /// The update at the sample instant `t_j` (steps 1-3 of the module documentation; at the
    /// start, `init`, the controller's states are initialised from the first context).
    fn update<C: Controller>(
        &mut self,
        l: &SampledLoop<M, C, A, E>,
        init: bool,
    ) -> Result<(), SimError> {
        let held = &l.held;
        let ctx = match &mut self.sampler {
            None => context(held, &self.st.pos),
            Some(smp) => {
                let truth = measurement(held, &self.refgen, &self.st.pos)?;
                measured_context(&held.plant, smp.sample(truth), &self.st.pos.c0.xref)
            }
        };
        if init {
            l.controller.initial_state(&ctx, &mut self.xi);
        }
        let o = l.controller.outputs(&ctx, &self.xi);
        let v = held_command(o.command, held.controller.output)?;
        let pos = &mut self.st.pos;
        pos.s.as_mut_slice()[CONTROLLER..CONTROLLER + 6].copy_from_slice(v.as_slice());
        if pos.k == pos.k_start && self.st.pending {
            start_actuators(held, &self.refgen, pos)?;
        }
        let freeze = held.actuation.freezes_adaptation() && {
            let mut ds = SVector::<f64, M>::zeros();
            held.rhs::<Baseline>(&pos.c0, &pos.s, &mut ds)?.any()
        };
        integrate_controller(
            &l.controller,
            &ctx,
            &mut self.xi,
            &mut self.work,
            pos.dt_s,
            self.m,
            freeze,
        );
        self.next_sample = pos.k + self.m;
        self.st.patch = Some((o.tau, o.theta_est));
        self.st.flush(held, &self.refgen)
    }

    /// Take the steps to `n_to`, updating the controller at every sample instant reached.
    fn advance_steps<C: Controller>(
        &mut self,
        l: &SampledLoop<M, C, A, E>,
        n_to: usize,
        clock: &mut HookClock,
        hook: Hook,
    ) -> Result<(), SimError> {
        self.st.flush(&l.held, &self.refgen)?;
        loop {
            if self.st.pos.k == self.next_sample {
                self.update(l, false)?;
            }
            if self.st.pos.k >= n_to {
                return Ok(());
            }
            let seg = self.next_sample.min(n_to);
            self.st
                .advance(&l.held, &self.refgen, &self.limits, seg, clock, &mut *hook)?;
        }
    }
}

/// The held command's value of a sampled controller's command (of the kind it is held as).
pub(crate) fn held_command(cmd: Command, out: ExternalOutput) -> Result<Vec6, SimError> {
    match (cmd, out) {
        (Command::Wrench(f), ExternalOutput::Tau) => Ok(f),
        (Command::Actuator(u), ExternalOutput::U) => Ok(u),
        (c, out) => Err(SimError::config(
            "controller",
            format!("{c:?}"),
            format!(
                "a sampled controller's command must stay of one kind (held as {})",
                out.name()
            ),
        )),
    }
}

/// The tracking context of the external loop's plant state and reference at `pos`.
fn context<const M: usize, A: Actuation, E: Environment>(
    held: &Loop<M, External, A, E>,
    pos: &Rk4Pos<M, Loop<M, External, A, E>>,
) -> TrackingContext {
    held.context::<F4>(&pos.s, &pos.c0.xref, &pos.c0.env).0
}

/// `xi' = phi(ctx, xi)` over `m` RK4 substeps of `h` with the context held (the arithmetic of
/// `crate::integrator::rk4`).
pub(crate) fn integrate_controller<C: Controller>(
    c: &C,
    ctx: &TrackingContext,
    xi: &mut [f64],
    work: &mut [Vec<f64>; 5],
    h: f64,
    m: usize,
    freeze: bool,
) {
    let n = C::N;
    if n == 0 {
        return;
    }
    for w in work.iter_mut() {
        w.resize(n, 0.0);
    }
    let [k1, k2, k3, k4, stage] = work;
    let f = |x: &[f64], out: &mut [f64]| {
        c.evaluate::<F4>(ctx, x, out);
        if freeze {
            c.freeze_adaptation(out);
        }
    };
    let (hh, h6) = (0.5 * h, h / 6.0);
    for _ in 0..m {
        f(xi, k1);
        for i in 0..n {
            stage[i] = xi[i] + k1[i] * hh;
        }
        f(stage, k2);
        for i in 0..n {
            stage[i] = xi[i] + k2[i] * hh;
        }
        f(stage, k3);
        for i in 0..n {
            stage[i] = xi[i] + k3[i] * h;
        }
        f(stage, k4);
        for i in 0..n {
            xi[i] += (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * h6;
        }
    }
}

/// A stepped run of a sampled loop ([`AnyRun`]).
struct Stepping<const M: usize, C, A: Actuation, E: Environment> {
    l: Arc<SampledLoop<M, C, A, E>>,
    run: SampledRun<M, E, A>,
}

impl<const M: usize, C, A, E> AnyRun for Stepping<M, C, A, E>
where
    C: Controller + 'static,
    A: Actuation + 'static,
    E: Environment + 'static,
    E::Stepper: Send + Sync,
{
    fn t_s(&self) -> f64 {
        self.run.st.t_s()
    }

    fn k(&self) -> usize {
        self.run.st.pos.k
    }

    fn dt_s(&self) -> f64 {
        self.run.st.pos.dt_s
    }

    fn record_every(&self) -> usize {
        self.run.st.record_every
    }

    fn external(&self) -> Option<ExternalOutput> {
        None
    }

    fn advance_to(
        &mut self,
        t_s: f64,
        command: Option<&[f64]>,
        chunk: usize,
        hook: Hook,
    ) -> Result<(), SimError> {
        let t = self.t_s();
        super::stepped::check_advance(self.run.failure.as_ref(), t, t_s, command)?;
        let n_to = grid_step(t_s, self.dt_s())?;
        if n_to < self.k() {
            return Err(super::stepped::backwards(t_s, t));
        }
        let mut clock = HookClock::new(self.k(), chunk, n_to);
        let res = self.run.advance_steps(&self.l, n_to, &mut clock, hook);
        if let Err(e) = &res {
            if !matches!(e, SimError::Interrupted { .. }) {
                self.run.failure = Some(e.clone());
            }
        }
        res
    }

    fn measure(&self) -> Result<Vec<f64>, SimError> {
        match &self.run.sampler {
            // what the controller read at its last sample
            Some(smp) => Ok(smp.held.clone()),
            None => measurement(&self.l.held, &self.run.refgen, &self.run.st.pos),
        }
    }

    fn record(&self) -> Result<Record, SimError> {
        self.run.st.record_now(&self.l.held, &self.run.refgen)
    }

    fn state(&self) -> Vec<f64> {
        let held = self.l.held.full_state(&self.run.st.pos.s);
        let mut c = vec![0.0; C::FULL_N];
        self.l.controller.full_state(&self.run.xi, &mut c);
        compose(&held, &c)
    }

    fn failure(&self) -> Option<&SimError> {
        self.run.failure.as_ref()
    }

    fn snapshot(&self) -> Result<Vec<u8>, SimError> {
        super::stepped::check_snapshot(self.run.failure.as_ref(), self.t_s())?;
        let (r, p) = (&self.run, &self.run.st.pos);
        // [next_sample, xi (C::N), has patch, patch (14), sensors...]
        let mut extra = vec![r.next_sample as f64];
        extra.extend_from_slice(&r.xi);
        match r.st.patch {
            Some((tau, th)) => {
                extra.push(1.0);
                extra.extend_from_slice(tau.as_slice());
                extra.extend_from_slice(th.as_slice());
            }
            None => extra.extend_from_slice(&[0.0; 15]),
        }
        if let Some(smp) = &r.sampler {
            extra.extend(smp.to_numbers());
        }
        Ok(snapshot::encode(&Snapshot {
            fingerprint: r.fingerprint,
            n_states: M,
            dt_s: p.dt_s,
            k_start: p.k_start,
            k: p.k,
            record_every: r.st.record_every,
            next_record: r.st.next_record,
            pending: r.st.pending,
            state: p.s.as_slice().to_vec(),
            xref: p.c0.xref,
            extra,
            record: r.st.record.clone(),
        }))
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<(), SimError> {
        let snap = snapshot::decode(bytes, self.run.fingerprint, M)?;
        let n = C::N;
        let e = &snap.extra;
        let malformed = || {
            SimError::config(
                "snapshot",
                "bytes",
                format!(
                    "is not a snapshot of a sampled run of this controller ({} extra numbers)",
                    e.len()
                ),
            )
        };
        if e.len() < 16 + n {
            return Err(malformed());
        }
        let mut sampler = self.run.sampler.clone();
        let ok = match &mut sampler {
            Some(smp) => smp.restore(&e[16 + n..]),
            None => e.len() == 16 + n,
        };
        if !ok {
            return Err(malformed());
        }
        let m = self.l.steps_per_sample(snap.dt_s)?;
        let s = SVector::<f64, M>::from_column_slice(&snap.state);
        let pos = Rk4Pos::resume(&self.l.held, snap.dt_s, snap.k_start, snap.k, s, snap.xref)?;
        let patch = (e[1 + n] == 1.0).then(|| {
            (
                Vec6::from_column_slice(&e[2 + n..8 + n]),
                Vec8::from_column_slice(&e[8 + n..16 + n]),
            )
        });
        let r = &mut self.run;
        r.st = RunState {
            pos,
            record: snap.record,
            record_every: snap.record_every,
            next_record: snap.next_record,
            defer: true,
            pending: snap.pending,
            patch,
        };
        r.m = m;
        r.next_sample = e[0] as usize;
        r.xi = e[1..1 + n].to_vec();
        r.sampler = sampler;
        r.failure = None;
        Ok(())
    }
}
