//! The closed-loop simulator: fixed-step RK4 over the plant + controller states, recording
//! every `record_every` steps, with run-time checks after every step.
//!
//! Time runs from 0 to `t_final_s` in `n_steps = t_final_s / dt_s` steps (`t_k = k dt_s`,
//! no accumulated drift). Per step the reference is evaluated at `t + dt/2` and `t + dt` only
//! (the `t` evaluation is the previous step's `t + dt`); psi_c is kept continuous by choosing
//! the 2 pi branch nearest the previous psi_c (at t = 0: nearest the plant's initial psi).
//!
//! A failing run keeps what it recorded so far ([`RunResult::error`] says why it stopped).

pub mod actuation;
pub mod adaptive_config;
pub mod build;
mod checks;
pub mod environment;
pub mod layout;
pub mod loops;
pub mod physical;
mod record;
pub mod wind;

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

use nalgebra::SVector;

pub use crate::dynamics::Plant;
use crate::environment::Wind;
pub use actuation::{Actuation, Flags, Ideal};
pub use adaptive_config::AdaptiveConfig;
pub use adaptive_run::{run_batch_adaptive, AdaptiveRunResult};
pub use environment::{Environment, StillAir};
pub use loops::{ClosedLoop, Loop, Outputs, StageCtx};
use physical::Physical;
pub use record::Record;

pub use build::{rk4_step_in, LoopRhs};

use crate::control::{AdaptiveController, CeController, Controller, OpenLoop, PidController};
use crate::error::SimError;
use crate::reference::{ReferenceGenerator, XRef};
use crate::scenario::{ControllerConfig, Scenario};
use crate::simd::isa;
use crate::Vec6;
use build::Steps;
use checks::{check_outputs, check_state};

/// Most samples one run may record (each sample holds 81 numbers): about 6.5 GB.
pub const MAX_RECORDS: usize = 10_000_000;
/// Most steps one run may take.
pub const MAX_STEPS: u64 = 100_000_000_000;

/// Step size, horizon and recording cadence of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunConfig {
    pub t_final_s: f64,
    pub dt_s: f64,
    pub record_every: usize,
}

impl RunConfig {
    /// Validate and return the number of steps.
    pub fn n_steps(&self) -> Result<usize, SimError> {
        let (t, dt) = (self.t_final_s, self.dt_s);
        if !dt.is_finite() || dt <= 0.0 {
            return Err(SimError::config("dt_s", dt, "must be finite and > 0"));
        }
        if !t.is_finite() || t < 0.0 {
            return Err(SimError::config("t_final_s", t, "must be finite and >= 0"));
        }
        if self.record_every < 1 {
            return Err(SimError::config(
                "record_every",
                self.record_every,
                "must be >= 1",
            ));
        }
        let n = (t / dt).round();
        if n as u64 > MAX_STEPS {
            return Err(SimError::config(
                "dt_s",
                dt,
                format!("t_final_s / dt_s = {n:e} steps exceeds the limit {MAX_STEPS:e}"),
            ));
        }
        if (n * dt - t).abs() > 1e-9 * t.max(dt) {
            return Err(SimError::config(
                "t_final_s",
                t,
                format!(
                    "must be a whole number of steps dt_s = {dt} (nearest: {} s)",
                    n * dt
                ),
            ));
        }
        if n == 0.0 && t > 0.0 {
            return Err(SimError::config(
                "t_final_s",
                t,
                format!("is shorter than half a step dt_s = {dt}: the run would take no step"),
            ));
        }
        let n = n as usize;
        if n / self.record_every + 1 > MAX_RECORDS {
            return Err(SimError::config(
                "record_every",
                self.record_every,
                format!(
                    "would record {} samples (limit {MAX_RECORDS}); record less often",
                    n / self.record_every + 1
                ),
            ));
        }
        Ok(n)
    }
}

/// The recorded part of a run and, if it stopped early, why.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub record: Record,
    pub error: Option<SimError>,
}

/// Called every `chunk` steps with (steps done, total); returning an error stops the run
/// (used for Ctrl-C and progress bars).
pub type Hook<'a> = &'a mut dyn FnMut(usize, usize) -> Result<(), SimError>;

/// States of the closed loop of controller `C` with ideal actuators.
const fn ideal_n<C: Controller>() -> usize {
    layout::n_states(C::N, Ideal::N)
}

/// States of the closed loop of controller `C` with physical actuators.
const fn physical_n<C: Controller>() -> usize {
    layout::n_states(C::N, Physical::N)
}

/// States integrated by the adaptive loop (ideal actuators).
pub const ADAPTIVE_N: usize = ideal_n::<AdaptiveController>();
/// States of the adaptive loop in the documented layout (with the zero block of Yf).
pub const ADAPTIVE_FULL_N: usize = layout::PLANT_N + AdaptiveController::FULL_N;
/// States of the PID loop (ideal actuators).
pub const PID_N: usize = ideal_n::<PidController>();
/// States of the certainty-equivalence loop (ideal actuators).
pub const CE_N: usize = ideal_n::<CeController>();

/// A loop with ideal actuators in still air (the paper's).
pub type IdealLoop<const N: usize, C> = Loop<N, C, Ideal, StillAir>;
/// The paper's adaptive loop.
pub type AdaptiveLoop = IdealLoop<ADAPTIVE_N, AdaptiveController>;
/// The paper's PID loop.
pub type PidLoop = IdealLoop<PID_N, PidController>;
/// The certainty-equivalence loop.
pub type CeLoop = IdealLoop<CE_N, CeController>;

/// The four loops of controller `C`: ideal or physical actuators (`N` or `NP` states), still
/// air or wind. Each is a monomorphized, fully inlined right-hand side; matched once per run,
/// so the variants' sizes do not matter.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
enum Worlds<const N: usize, const NP: usize, C> {
    Ideal(Loop<N, C, Ideal, StillAir>),
    IdealWind(Loop<N, C, Ideal, Wind>),
    Physical(Loop<NP, C, Physical, StillAir>),
    PhysicalWind(Loop<NP, C, Physical, Wind>),
}

impl<const N: usize, const NP: usize, C: Controller> Worlds<N, NP, C> {
    fn new(scn: &Scenario, plant: Plant, c: C) -> Self {
        match (&scn.actuators, &scn.wind) {
            (None, None) => Worlds::Ideal(Loop::new(plant, c, Ideal, StillAir)),
            (None, Some(w)) => Worlds::IdealWind(Loop::new(plant, c, Ideal, w.clone())),
            (Some(a), None) => {
                Worlds::Physical(Loop::new(plant, c, Physical { model: *a }, StillAir))
            }
            (Some(a), Some(w)) => {
                Worlds::PhysicalWind(Loop::new(plant, c, Physical { model: *a }, w.clone()))
            }
        }
    }
}

/// Every closed loop the simulator can run, by controller.
#[derive(Debug, Clone)]
enum LoopKind {
    Adaptive(Worlds<ADAPTIVE_N, { physical_n::<AdaptiveController>() }, AdaptiveController>),
    Pid(Worlds<PID_N, { physical_n::<PidController>() }, PidController>),
    Ce(Worlds<CE_N, { physical_n::<CeController>() }, CeController>),
    Open(Worlds<{ ideal_n::<OpenLoop>() }, { physical_n::<OpenLoop>() }, OpenLoop>),
}

/// `$body` with `$l` bound to the loop of `$w`, a [`Worlds`].
macro_rules! with_world {
    ($w:expr, $l:ident => $body:expr) => {
        match $w {
            $crate::simulator::Worlds::Ideal($l) => $body,
            $crate::simulator::Worlds::IdealWind($l) => $body,
            $crate::simulator::Worlds::Physical($l) => $body,
            $crate::simulator::Worlds::PhysicalWind($l) => $body,
        }
    };
}

/// `$body` with `$l` bound to the loop of every variant.
macro_rules! with_loop {
    ($kind:expr, $l:ident => $body:expr) => {
        match $kind {
            $crate::simulator::LoopKind::Adaptive(w) => with_world!(w, $l => $body),
            $crate::simulator::LoopKind::Pid(w) => with_world!(w, $l => $body),
            $crate::simulator::LoopKind::Ce(w) => with_world!(w, $l => $body),
            $crate::simulator::LoopKind::Open(w) => with_world!(w, $l => $body),
        }
    };
}

// After the loop macros (textual scope).
pub mod adaptive_run;

/// The closed loop of a validated scenario.
fn loop_kind(scn: &Scenario, plant: Plant) -> Result<LoopKind, SimError> {
    let theta_hat0 = scn.theta_hat0;
    Ok(match scn.controller {
        ControllerConfig::Adaptive(gains) => LoopKind::Adaptive(Worlds::new(
            scn,
            plant,
            AdaptiveController { gains, theta_hat0 },
        )),
        ControllerConfig::Pid(gains) => LoopKind::Pid(Worlds::new(
            scn,
            plant,
            PidController::new(gains, theta_hat0),
        )),
        ControllerConfig::Ce(gains) => LoopKind::Ce(Worlds::new(
            scn,
            plant,
            CeController::new(gains, theta_hat0)?,
        )),
        ControllerConfig::OpenLoop { u_trim } => LoopKind::Open(Worlds::new(
            scn,
            plant,
            OpenLoop {
                u_trim,
                theta_nom: theta_hat0,
            },
        )),
    })
}

/// A validated scenario, ready to run any number of times (runs do not mutate it).
#[derive(Debug, Clone)]
pub struct Simulator {
    scenario: Scenario,
    refgen: ReferenceGenerator,
    kind: LoopKind,
}

impl Simulator {
    pub fn new(scenario: Scenario) -> Result<Self, SimError> {
        scenario.validate()?;
        let refgen =
            ReferenceGenerator::new(Arc::clone(&scenario.trajectory), scenario.attitude_mode)?;
        let plant = Plant::new(scenario.plant, scenario.model, scenario.munk)?;
        let kind = loop_kind(&scenario, plant)?;
        Ok(Simulator {
            scenario,
            refgen,
            kind,
        })
    }

    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    pub fn reference(&self) -> &ReferenceGenerator {
        &self.refgen
    }

    /// Number of closed-loop states in the documented layout (80 adaptive, 18 PID, 12 open loop,
    /// plus the actuators' states).
    pub fn n_states(&self) -> usize {
        fn full<const N: usize, L: ClosedLoop<N>>(_: &L) -> usize {
            N
        }
        match &self.kind {
            LoopKind::Adaptive(w) => ADAPTIVE_FULL_N + with_world!(w, l => full(l)) - ADAPTIVE_N,
            k => with_loop!(k, l => full(l)),
        }
    }

    /// Run with a hook called every `chunk` steps.
    pub fn run_with(&self, cfg: &RunConfig, chunk: usize, hook: Hook) -> RunResult {
        let n_steps = match cfg.n_steps() {
            Ok(n) => n,
            Err(e) => {
                return RunResult {
                    record: Record::default(),
                    error: Some(e),
                }
            }
        };
        with_loop!(&self.kind, l => run_loop(l, &self.refgen, &self.scenario, cfg, n_steps, chunk, hook))
    }

    /// Run to the end (no hook).
    pub fn run(&self, cfg: &RunConfig) -> RunResult {
        self.run_with(cfg, usize::MAX, &mut |_, _| Ok(()))
    }

    /// The full closed-loop state after each step, for tests and diagnostics: returns the states
    /// at t = 0, dt, ..., n dt (n + 1 vectors of `n_states()` numbers).
    pub fn trajectory_states(&self, cfg: &RunConfig) -> Result<Vec<Vec<f64>>, SimError> {
        let n = cfg.n_steps()?;
        let mut out = Vec::with_capacity(n + 1);
        let mut push = |s: Vec<f64>| out.push(s);
        with_loop!(&self.kind, l => states_loop(l, &self.refgen, &self.scenario, cfg.dt_s, n, &mut push))?;
        Ok(out)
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
pub(crate) type OnStep<'a, const N: usize> =
    dyn FnMut(usize, f64, &SVector<f64, N>, &XRef, Flags) -> Result<(), SimError> + 'a;

fn run_loop<const N: usize, L: ClosedLoop<N>>(
    l: &L,
    refgen: &ReferenceGenerator,
    scn: &Scenario,
    cfg: &RunConfig,
    n: usize,
    chunk: usize,
    hook: Hook,
) -> RunResult {
    let every = cfg.record_every;
    let mut rec = match Record::try_with_capacity(n / every + 1) {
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
        if k == next_record {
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

fn states_loop<const N: usize, L: ClosedLoop<N>>(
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

/// Steps between two looks at the cancel flag of a batch run.
pub const CANCEL_CHECK_STEPS: usize = 2048;

/// `run(sim)` for every simulator on `threads` worker threads (rayon; `None`: all cores), in
/// input order; `done` counts finished runs (for progress reports from another thread).
pub(crate) fn par_runs<T: Send>(
    sims: &[&Simulator],
    threads: Option<usize>,
    done: &AtomicUsize,
    run: impl Fn(&Simulator) -> T + Sync,
) -> Result<Vec<T>, SimError> {
    use rayon::prelude::*;
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        builder = builder.num_threads(n);
    }
    let pool = builder.build().map_err(|e| {
        SimError::config(
            "threads",
            format!("{threads:?}"),
            format!("cannot start the thread pool: {e}"),
        )
    })?;
    Ok(pool.install(|| {
        sims.par_iter()
            .map(|sim| {
                let res = run(sim);
                done.fetch_add(1, Ordering::Relaxed);
                res
            })
            .collect()
    }))
}

/// Run many simulators on `threads` worker threads (rayon; `None`: all cores). Results are in
/// input order and identical to single runs. `done` counts finished runs (for progress
/// reports from another thread); setting `cancel` stops every run within
/// [`CANCEL_CHECK_STEPS`] steps (their results end with [`SimError::Interrupted`]).
pub fn run_batch(
    sims: &[&Simulator],
    cfg: &RunConfig,
    threads: Option<usize>,
    cancel: &AtomicBool,
    done: &AtomicUsize,
) -> Result<Vec<RunResult>, SimError> {
    let interrupted = |t_s: f64| SimError::Interrupted { t_s };
    par_runs(sims, threads, done, |sim| {
        if cancel.load(Ordering::Relaxed) {
            return RunResult {
                record: Record::default(),
                error: Some(interrupted(0.0)),
            };
        }
        sim.run_with(cfg, CANCEL_CHECK_STEPS, &mut |k, _| {
            if cancel.load(Ordering::Relaxed) {
                Err(interrupted(k as f64 * cfg.dt_s))
            } else {
                Ok(())
            }
        })
    })
}
