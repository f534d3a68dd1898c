//! The closed-loop simulator: fixed-step RK4 over the plant + controller states, recording
//! every `record_every` steps, with run-time checks after every step.
//!
//! Time runs from 0 to `t_final_s` in `n_steps = t_final_s / dt_s` steps (`t_k = k dt_s`,
//! no accumulated drift). Per step the reference is evaluated at `t + dt/2` and `t + dt` only
//! (the `t` evaluation is the previous step's `t + dt`); psi_c is kept continuous by choosing
//! the 2 pi branch nearest the previous psi_c (at t = 0: nearest the plant's initial psi).
//!
//! A failing run keeps what it recorded so far ([`RunResult::error`] says why it stopped).

pub mod adaptive_config;
pub mod adaptive_run;
pub mod build;
mod checks;
pub mod loops;
pub mod plant;
mod record;

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

use nalgebra::SVector;

pub use adaptive_config::AdaptiveConfig;
pub use adaptive_run::{run_batch_adaptive, AdaptiveRunResult};
pub use loops::{AdaptiveLoop, ClosedLoop, Outputs, PidLoop, ADAPTIVE_FULL_N, ADAPTIVE_N, PID_N};
pub use plant::Plant;
pub use record::Record;

use crate::error::SimError;
use crate::integrator::{rk4_step, Rhs, Rk4Work};
use crate::reference::{ReferenceGenerator, XRef};
use crate::scenario::{ControllerConfig, Limits, Scenario};
use crate::Vec6;
use build::{Avx2, Baseline, Build};
use checks::{check_outputs, check_state};
use std::marker::PhantomData;

/// Most samples one run may record (each sample holds 80 numbers): about 6.4 GB.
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

#[derive(Debug, Clone)]
enum LoopKind {
    Adaptive(AdaptiveLoop),
    Pid(PidLoop),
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
        let kind = match scenario.controller {
            ControllerConfig::Adaptive(gains) => LoopKind::Adaptive(AdaptiveLoop {
                plant,
                gains,
                theta_hat0: scenario.theta_hat0,
            }),
            ControllerConfig::Pid(gains) => LoopKind::Pid(PidLoop {
                plant,
                gains,
                theta_nom: scenario.theta_hat0,
                m_nom: crate::dynamics::mass_matrix(&scenario.theta_hat0),
            }),
        };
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

    /// Number of closed-loop states in the spec's layout (80 adaptive, 18 PID).
    pub fn n_states(&self) -> usize {
        match self.kind {
            LoopKind::Adaptive(_) => ADAPTIVE_FULL_N,
            LoopKind::Pid(_) => PID_N,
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
        match &self.kind {
            LoopKind::Adaptive(l) => {
                run_loop(l, &self.refgen, &self.scenario, cfg, n_steps, chunk, hook)
            }
            LoopKind::Pid(l) => {
                run_loop(l, &self.refgen, &self.scenario, cfg, n_steps, chunk, hook)
            }
        }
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
        match &self.kind {
            LoopKind::Adaptive(l) => {
                states_loop(l, &self.refgen, &self.scenario, cfg.dt_s, n, &mut push)?
            }
            LoopKind::Pid(l) => {
                states_loop(l, &self.refgen, &self.scenario, cfg.dt_s, n, &mut push)?
            }
        }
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
    let d = refgen.eval_x(0.0, x0[2])?;
    let s = l.initial_state(&x0, &y0, &d);
    check_state(l, 0.0, &s, &d, &scn.limits)?;
    on_step(0, 0.0, &s, &d)?;
    #[cfg(target_arch = "x86_64")]
    if crate::simd::avx2_enabled() {
        // SAFETY: the CPU has AVX2 (checked at run time by `avx2_enabled`).
        return unsafe { steps_avx2(l, refgen, &scn.limits, dt, n, s, d, on_step) };
    }
    steps::<N, L, Baseline>(l, refgen, &scn.limits, dt, n, s, d, on_step)
}

type OnStep<'a, const N: usize> =
    dyn FnMut(usize, f64, &SVector<f64, N>, &XRef) -> Result<(), SimError> + 'a;

/// The step loop from the state `s` at t = 0 (reference `d`), with build `B` of the
/// right-hand side's large parts ([`build`]). Inlined into [`steps_avx2`] as well, so that the
/// same source is compiled once for the baseline instruction set and once for AVX2 (same
/// operations in the same order: the results are bit-identical, `tests/simd_builds.rs`
/// checks it).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn steps<const N: usize, L: ClosedLoop<N>, B: Build>(
    l: &L,
    refgen: &ReferenceGenerator,
    lim: &Limits,
    dt: f64,
    n: usize,
    mut s: SVector<f64, N>,
    mut d: XRef,
    on_step: &mut OnStep<N>,
) -> Result<(), SimError> {
    let f = LoopRhs::<L, B>::new(l);
    let mut work = Rk4Work::default();
    for k in 0..n {
        let t = k as f64 * dt;
        let t_next = (k + 1) as f64 * dt;
        let psi = d.x_c[2];
        let c0 = (t, d);
        let (x_half, x1) = refgen.eval_x2(t + 0.5 * dt, t_next, psi)?;
        let (c_half, c1) = ((t + 0.5 * dt, x_half), (t_next, x1));
        rk4_step(&f, &mut s, dt, &c0, &c_half, &c1, &mut work)?;
        d = c1.1;
        check_state(l, t_next, &s, &d, lim)?;
        on_step(k + 1, t_next, &s, &d)?;
    }
    Ok(())
}

/// A closed loop as the integrator's right-hand side in build `B`; the stage context is the
/// stage time and the reference at that time.
pub struct LoopRhs<'a, L, B>(pub &'a L, pub PhantomData<B>);

impl<'a, L, B> LoopRhs<'a, L, B> {
    pub fn new(l: &'a L) -> Self {
        LoopRhs(l, PhantomData)
    }
}

impl<const N: usize, L: ClosedLoop<N>, B: Build> Rhs<N> for LoopRhs<'_, L, B> {
    type Ctx = (f64, XRef);
    type Error = SimError;
    #[inline(always)]
    fn eval(
        &self,
        c: &(f64, XRef),
        x: &SVector<f64, N>,
        ds: &mut SVector<f64, N>,
    ) -> Result<(), SimError> {
        self.0.rhs::<B>(c.0, x, &c.1, ds)
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
fn steps_avx2<const N: usize, L: ClosedLoop<N>>(
    l: &L,
    refgen: &ReferenceGenerator,
    lim: &Limits,
    dt: f64,
    n: usize,
    s: SVector<f64, N>,
    d: XRef,
    on_step: &mut OnStep<N>,
) -> Result<(), SimError> {
    steps::<N, L, Avx2>(l, refgen, lim, dt, n, s, d, on_step)
}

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
    let res = integrate(l, refgen, scn, cfg.dt_s, n, &mut |k, t, s, xr| {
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
    integrate(l, refgen, scn, dt, n, &mut |_, _, s, _| {
        push(l.full_state(s));
        Ok(())
    })
}

/// Steps between two looks at the cancel flag of a batch run.
pub const CANCEL_CHECK_STEPS: usize = 2048;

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
    let interrupted = |t_s: f64| SimError::Interrupted { t_s };
    Ok(pool.install(|| {
        sims.par_iter()
            .map(|sim| {
                let res = if cancel.load(Ordering::Relaxed) {
                    RunResult {
                        record: Record::default(),
                        error: Some(interrupted(0.0)),
                    }
                } else {
                    sim.run_with(cfg, CANCEL_CHECK_STEPS, &mut |k, _| {
                        if cancel.load(Ordering::Relaxed) {
                            Err(interrupted(k as f64 * cfg.dt_s))
                        } else {
                            Ok(())
                        }
                    })
                };
                done.fetch_add(1, Ordering::Relaxed);
                res
            })
            .collect()
    }))
}
