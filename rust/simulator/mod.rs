//! The closed-loop simulator: a validated [`Scenario`] ready to run any number of times, with
//! the fixed-step RK4 driver ([`crate::integrator::rk4_driver`]) or the adaptive one
//! ([`crate::integrator::tsit5_driver`]), alone or in batches ([`batch`]).
//!
//! * [`closed_loop`]: plant + controller + actuation + environment, one generic type;
//! * [`layout`]: the named state layout;
//! * `record`: the recorded samples ([`Record`]), laid out by [`signals`] (the table of the
//!   recorded signals: name, width, unit, label);
//! * `checks`: the run-time checks after every step and on every sample;
//! * [`batch`]: many runs on a thread pool;
//! * [`registry`]: the one declaration of the controllers, actuations and environments, and
//!   the dispatch from a scenario to its monomorphized loop.
//! * `rhs_at`: the closed loop's right-hand side at one time and state (documented layout),
//!   [`Simulator::closed_loop_rhs`].
//! * `run_state`, [`stepped`], [`snapshot`]: a run you can step ([`Simulator::start`]), its
//!   measurement and its snapshot as bytes.
//!
//! Time runs from 0 to `t_final_s`; psi_c is kept continuous by choosing the 2 pi branch
//! nearest the previous psi_c (at t = 0: nearest the plant's initial psi). A failing run keeps
//! what it recorded so far ([`RunResult::error`] says why it stopped).

pub mod batch;
pub(crate) mod checks;
pub mod closed_loop;
pub mod layout;
#[cfg(test)]
mod limits_tests;
mod record;
pub mod registry;
#[cfg(test)]
mod registry_tests;
mod rhs_at;
pub(crate) mod run_state;
pub mod sampled;
pub mod sensors;
pub mod signals;
pub mod snapshot;
pub mod stepped;

use std::sync::Arc;

pub use crate::actuation::{Actuation, Flags, Ideal, Physical};
pub use crate::dynamics::Plant;
pub use crate::environment::{Environment, StillAir, Wind};
pub use crate::integrator::adaptive_config::AdaptiveConfig;
pub use crate::integrator::loop_rhs::LoopRhs;
pub use crate::integrator::rk4_driver::rk4_step_in;
pub use batch::{run_batch, run_batch_adaptive, ADAPTIVE_CANCEL_CHECK_STEPS, CANCEL_CHECK_STEPS};
pub use closed_loop::{ClosedLoop, Loop, Outputs, StageCtx};
pub use record::Record;
pub use registry::{AdaptiveLoop, CeLoop, IdealLoop, PidLoop, ADAPTIVE_N, CE_N, PID_N};
pub use signals::{Signal, SignalId, SAMPLE_BYTES, SAMPLE_FLOATS, SIGNALS};
pub use stepped::{AnyRun, MEASUREMENT, MEASUREMENT_FLOATS};

use crate::error::SimError;
use crate::integrator::tsit5::StepStats;
use crate::reference::ReferenceGenerator;
use crate::scenario::Scenario;
use registry::AnyLoop;

/// Most samples one run may record ([`SAMPLE_BYTES`] each: about 6.5 GB in all).
pub const MAX_RECORDS: usize = 10_000_000;
/// Most steps one run may take.
pub const MAX_STEPS: u64 = 100_000_000_000;

/// Step size, horizon and recording cadence of one run: samples at steps 0, `record_every`,
/// `2 record_every`, ... and at the last step (t = `t_final_s`) also when `record_every` does
/// not divide the number of steps, `n.div_ceil(record_every) + 1` samples in all.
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
        let samples = n.div_ceil(self.record_every) + 1;
        if samples > MAX_RECORDS {
            return Err(SimError::config(
                "record_every",
                self.record_every,
                format!("would record {samples} samples (limit {MAX_RECORDS}); record less often"),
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

/// The recorded part of an adaptive run, why it stopped early (if it did) and its work.
#[derive(Debug, Clone)]
pub struct AdaptiveRunResult {
    pub record: Record,
    pub error: Option<SimError>,
    pub stats: StepStats,
    /// (end time, size) of every accepted step if [`AdaptiveConfig::keep_steps`].
    pub steps: Vec<(f64, f64)>,
    /// The state events located (counts per kind; the events with
    /// [`AdaptiveConfig::keep_events`]).
    pub events: crate::integrator::events::EventLog,
}

/// Called every `chunk` steps with (steps done, total); returning an error stops the run
/// (used for Ctrl-C and progress bars).
pub type Hook<'a> = &'a mut dyn FnMut(usize, usize) -> Result<(), SimError>;

/// A validated scenario, ready to run any number of times (runs do not mutate it).
#[derive(Debug, Clone)]
pub struct Simulator {
    scenario: Scenario,
    refgen: ReferenceGenerator,
    kind: Arc<dyn AnyLoop>,
}

impl Simulator {
    pub fn new(scenario: Scenario) -> Result<Self, SimError> {
        scenario.validate()?;
        let refgen =
            ReferenceGenerator::new(Arc::clone(&scenario.trajectory), scenario.attitude_mode)?;
        let plant = Plant::new(scenario.plant, scenario.model, scenario.munk)?;
        let kind = registry::build_loop(&scenario, plant)?;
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
        self.kind.n_states()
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
        self.kind
            .run_fixed(&self.refgen, &self.scenario, cfg, n_steps, chunk, hook)
    }

    /// Run to the end (no hook).
    pub fn run(&self, cfg: &RunConfig) -> RunResult {
        self.run_with(cfg, usize::MAX, &mut |_, _| Ok(()))
    }

    /// A fixed-step RK4 run from the initial state at `t0_s` (a whole number of steps
    /// `dt_s`), recording every `record_every` steps, that advances on demand
    /// ([`AnyRun::advance_to`]).
    pub fn start(
        &self,
        t0_s: f64,
        dt_s: f64,
        record_every: usize,
    ) -> Result<Box<dyn AnyRun>, SimError> {
        Arc::clone(&self.kind).start(&self.refgen, &self.scenario, t0_s, dt_s, record_every)
    }

    /// The full closed-loop state after each step, for tests and diagnostics: returns the states
    /// at t = 0, dt, ..., n dt (n + 1 vectors of `n_states()` numbers).
    pub fn trajectory_states(&self, cfg: &RunConfig) -> Result<Vec<Vec<f64>>, SimError> {
        let n = cfg.n_steps()?;
        let mut out = Vec::with_capacity(n + 1);
        let mut push = |s: Vec<f64>| out.push(s);
        self.kind
            .states_fixed(&self.refgen, &self.scenario, cfg.dt_s, n, &mut push)?;
        Ok(out)
    }
}

impl Simulator {
    /// The absolute tolerances an adaptive run uses by default: `rtol` times the loop's
    /// natural scales ([`ClosedLoop::state_scales`], documented layout).
    pub fn default_atol(&self, rtol: f64) -> Vec<f64> {
        self.kind.state_scales().iter().map(|s| rtol * s).collect()
    }

    /// Run with the adaptive integrator, calling `hook(samples done, samples total)` every
    /// `chunk` accepted steps.
    pub fn run_adaptive_with(
        &self,
        cfg: &AdaptiveConfig,
        chunk: usize,
        hook: Hook,
    ) -> AdaptiveRunResult {
        let n_rec = match cfg.n_records(self.n_states()) {
            Ok(n) => n,
            Err(e) => {
                return AdaptiveRunResult {
                    record: Record::default(),
                    error: Some(e),
                    stats: StepStats::default(),
                    steps: Vec::new(),
                    events: Default::default(),
                }
            }
        };
        let atol = cfg
            .atol
            .clone()
            .unwrap_or_else(|| self.default_atol(cfg.rtol));
        self.kind
            .run_adaptive(&self.refgen, &self.scenario, cfg, n_rec, &atol, chunk, hook)
    }

    /// Run to the end with the adaptive integrator (no hook).
    pub fn run_adaptive(&self, cfg: &AdaptiveConfig) -> AdaptiveRunResult {
        self.run_adaptive_with(cfg, usize::MAX, &mut |_, _| Ok(()))
    }
}
