//! Batches: many simulators on a thread pool (rayon), results in input order and identical to
//! single runs, with a shared cancel flag and a counter of finished runs.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use super::{AdaptiveRunResult, Record, RunConfig, RunResult, Simulator};
use crate::error::SimError;
use crate::integrator::adaptive_config::AdaptiveConfig;
use crate::integrator::tsit5::StepStats;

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

/// Accepted steps between two looks at the cancel flag of a batch run.
pub const ADAPTIVE_CANCEL_CHECK_STEPS: usize = 256;

/// [`run_batch`] with the adaptive integrator: results in input order, identical to
/// single runs; `cancel` stops every run within [`ADAPTIVE_CANCEL_CHECK_STEPS`] steps.
pub fn run_batch_adaptive(
    sims: &[&Simulator],
    cfg: &AdaptiveConfig,
    threads: Option<usize>,
    cancel: &AtomicBool,
    done: &AtomicUsize,
) -> Result<Vec<AdaptiveRunResult>, SimError> {
    let interrupted = |t_s: f64| SimError::Interrupted { t_s };
    par_runs(sims, threads, done, |sim| {
        if cancel.load(Ordering::Relaxed) {
            return AdaptiveRunResult {
                record: Record::default(),
                error: Some(interrupted(0.0)),
                stats: StepStats::default(),
                steps: Vec::new(),
                events: Default::default(),
            };
        }
        sim.run_adaptive_with(cfg, ADAPTIVE_CANCEL_CHECK_STEPS, &mut |k, _| {
            if cancel.load(Ordering::Relaxed) {
                Err(interrupted(k as f64 * cfg.record_dt_s))
            } else {
                Ok(())
            }
        })
    })
}
