//! `stratotrack._core.run` and `time_run`: the one run entry point, for a single simulator or
//! a batch, with either integrator.
//!
//! The integrator is a value, read by derived code from its dict (built by the Python
//! integrators' `to_config`):
//! * `{"kind": "rk4", "dt_s", "record_every"}`: fixed-step RK4 (a constant step size),
//!   recording every `record_every` steps;
//! * `{"kind": "adaptive", "record_dt_s", "rtol", "atol": None | [per state], "h_min_s",
//!   "h_max_s", "keep_steps"}`: the adaptive Tsitouras 5(4) pair, recording every
//!   `record_dt_s` from its dense output.
//!
//! Every run returns `(arrays, error, stats)`: the recorded signals, `None` or the exception
//! instance that stopped the run early (so that the Python layer attaches the partial result
//! to it), and the step counters (`accepted`, `rejected`, `rhs_evals`, and the step history
//! `step_t`, `step_h` when kept). Inputs are copied, the GIL is released, Ctrl-C,
//! `cancel_runs()` and the progress callback are serviced while it runs ([`super::supervise`]).

use std::panic::{catch_unwind, AssertUnwindSafe};

use numpy::PyArray1;
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde::Deserialize;

use super::convert::{from_py, tagged, Count, Flag, Real};
use super::errors::{internal, panic_text, to_pyerr};
use super::simulator::{record_dict, PySimulator};
use super::supervise::{
    best_wall_time, not_interrupted, raise_with_results, run_supervised, threads_arg, RunHook,
};
use crate::error::SimError;
use crate::simulator::{
    AdaptiveConfig, AdaptiveRunResult, Record, RunConfig, RunResult, Simulator,
};

/// Steps between two checks for Ctrl-C in a single run (about 1-2 ms of work): RK4 steps,
/// accepted adaptive steps.
const FIXED_CHUNK: usize = 2048;
const ADAPTIVE_CHUNK: usize = 256;

#[derive(Deserialize)]
pub struct FixedStepCfg {
    dt_s: Real,
    record_every: Count,
}

#[derive(Deserialize)]
pub struct AdaptiveStepCfg {
    record_dt_s: Real,
    rtol: Real,
    #[serde(default)]
    atol: Option<Vec<Real>>,
    h_min_s: Real,
    h_max_s: Real,
    #[serde(default)]
    keep_steps: Option<Flag>,
}

tagged! {
    /// The integrator dict.
    pub enum IntegratorCfg {
        "rk4" => Fixed(FixedStepCfg),
        "adaptive" => Adaptive(AdaptiveStepCfg),
    }
}

/// The step control of a run from t = 0 to `t_final_s`.
pub enum Integration {
    Fixed(RunConfig),
    Adaptive(AdaptiveConfig),
}

/// One run's outcome with either integrator.
pub struct Outcome {
    pub record: Record,
    pub error: Option<SimError>,
    /// Accepted and rejected steps, right-hand-side evaluations.
    pub stats: [u64; 3],
    /// `(t, h)` of every accepted step, when kept.
    pub steps: Vec<(f64, f64)>,
}

impl From<RunResult> for Outcome {
    fn from(r: RunResult) -> Self {
        let n = r.record.steps;
        Outcome {
            record: r.record,
            error: r.error,
            // A fixed step is always accepted; RK4 has four stages.
            stats: [n, 0, 4 * n],
            steps: Vec::new(),
        }
    }
}

impl From<AdaptiveRunResult> for Outcome {
    fn from(r: AdaptiveRunResult) -> Self {
        // The adaptive run logs its events beside the record.
        let mut record = r.record;
        record.events = r.events;
        Outcome {
            record,
            error: r.error,
            stats: [r.stats.accepted, r.stats.rejected, r.stats.rhs_evals],
            steps: r.steps,
        }
    }
}

impl Integration {
    /// Read the integrator dict for a run to `t_final_s`.
    pub fn read(integrator: &Bound<'_, PyAny>, t_final_s: f64) -> Result<Self, SimError> {
        Ok(match from_py::<IntegratorCfg>(integrator, "", &[])? {
            IntegratorCfg::Fixed(c) => {
                if c.record_every.0 < 1 {
                    return Err(SimError::config(
                        "record_every",
                        c.record_every.0,
                        "must be >= 1",
                    ));
                }
                Integration::Fixed(RunConfig {
                    t_final_s,
                    dt_s: c.dt_s.0,
                    record_every: c.record_every.0,
                })
            }
            IntegratorCfg::Adaptive(c) => Integration::Adaptive(AdaptiveConfig {
                t_final_s,
                record_dt_s: c.record_dt_s.0,
                rtol: c.rtol.0,
                atol: c.atol.map(|a| a.into_iter().map(|r| r.0).collect()),
                h_min_s: c.h_min_s.0,
                h_max_s: c.h_max_s.0,
                keep_steps: c.keep_steps.is_some_and(|f| f.0),
                ..AdaptiveConfig::new(t_final_s, c.record_dt_s.0, c.rtol.0)
            }),
        })
    }

    /// Check the run against `sim`; the units of its progress (steps or samples).
    fn units(&self, sim: &Simulator) -> Result<usize, SimError> {
        match self {
            Integration::Fixed(cfg) => cfg.n_steps(),
            Integration::Adaptive(cfg) => cfg.n_records(sim.n_states()),
        }
    }

    /// Run `sim` with `check(done, n)` called every few thousand steps.
    fn run_with(
        &self,
        sim: &Simulator,
        check: &mut dyn FnMut(usize, usize) -> Result<(), SimError>,
    ) -> Outcome {
        match self {
            Integration::Fixed(cfg) => sim.run_with(cfg, FIXED_CHUNK, check).into(),
            Integration::Adaptive(cfg) => sim.run_adaptive_with(cfg, ADAPTIVE_CHUNK, check).into(),
        }
    }

    /// Simulated time after `done` units.
    fn time_at(&self, done: usize) -> f64 {
        match self {
            Integration::Fixed(cfg) => done as f64 * cfg.dt_s,
            Integration::Adaptive(cfg) => done as f64 * cfg.record_dt_s,
        }
    }
}

/// What one run returns to Python.
type Out<'py> = (Bound<'py, PyDict>, Option<Py<PyAny>>, Bound<'py, PyDict>);

fn stats_dict<'py>(py: Python<'py>, o: &Outcome) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("accepted", o.stats[0])?;
    d.set_item("rejected", o.stats[1])?;
    d.set_item("rhs_evals", o.stats[2])?;
    let (t, h): (Vec<f64>, Vec<f64>) = o.steps.iter().copied().unzip();
    d.set_item("step_t", PyArray1::from_vec(py, t))?;
    d.set_item("step_h", PyArray1::from_vec(py, h))?;
    Ok(d)
}

/// The Python value of one run; `py_err` is what stopped it from Python (Ctrl-C becomes our
/// `KeyboardInterrupt`, whose message and `t_s` give the simulated time).
fn output<'py>(py: Python<'py>, o: Outcome, py_err: Option<PyErr>) -> PyResult<Out<'py>> {
    let stats = stats_dict(py, &o)?;
    let err = match (py_err, o.error) {
        (Some(e), error) if e.is_instance_of::<PyKeyboardInterrupt>(py) => {
            let t_s = error.as_ref().and_then(|e| e.time_s()).unwrap_or(f64::NAN);
            Some(
                to_pyerr(py, &SimError::Interrupted { t_s })
                    .into_value(py)
                    .into_any(),
            )
        }
        (Some(e), _) => Some(e.into_value(py).into_any()),
        (None, Some(e)) => Some(to_pyerr(py, &e).into_value(py).into_any()),
        (None, None) => None,
    };
    Ok((record_dict(py, o.record)?, err, stats))
}

fn run_one<'py>(
    py: Python<'py>,
    sim: &Simulator,
    integ: &Integration,
    progress: Option<Py<PyAny>>,
) -> PyResult<Out<'py>> {
    let total = integ.units(sim).map_err(|e| to_pyerr(py, &e))?;
    let mut hook = RunHook::new(py, total, progress);
    let outcome = py.detach(|| {
        catch_unwind(AssertUnwindSafe(|| {
            let mut check = |done: usize, n: usize| hook.check(done, n, integ.time_at(done));
            integ.run_with(sim, &mut check)
        }))
    });
    match outcome {
        Ok(o) => output(py, o, hook.err),
        Err(p) => Err(internal(py, &panic_text(p.as_ref()))),
    }
}

fn run_many<'py>(
    py: Python<'py>,
    sims: &[Py<PySimulator>],
    integ: &Integration,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Vec<Out<'py>>> {
    let refs: Vec<&Simulator> = sims.iter().map(|s| &s.get().inner).collect();
    for s in &refs {
        integ.units(s).map_err(|e| to_pyerr(py, &e))?;
    }
    let total = refs.len();
    let (results, py_err) = run_supervised(py, total, progress.as_ref(), |cancel, done| {
        Ok(match integ {
            Integration::Fixed(cfg) => {
                crate::simulator::run_batch(&refs, cfg, threads, cancel, done)?
                    .into_iter()
                    .map(Outcome::from)
                    .collect::<Vec<_>>()
            }
            Integration::Adaptive(cfg) => {
                crate::simulator::run_batch_adaptive(&refs, cfg, threads, cancel, done)?
                    .into_iter()
                    .map(Outcome::from)
                    .collect()
            }
        })
    })?;
    let finished = not_interrupted(results.iter().map(|r| &r.error));
    let items = results
        .into_iter()
        .map(|o| output(py, o, None))
        .collect::<PyResult<Vec<_>>>()?;
    match py_err {
        None => Ok(items),
        // Stopped by Ctrl-C, a cancellation or the progress callback: raise, with every result
        // (finished runs complete, the others partial) on the exception's `results`.
        Some(e) => Err(raise_with_results(py, e, items, finished, total)),
    }
}

/// Run `target` (a `Simulator`: one run, `(arrays, error, stats)`; a list of them: a batch in
/// parallel on `threads` worker threads, a list of `(arrays, error, stats)` in input order)
/// from t = 0 to `t_final_s` with `integrator` (its dict). `progress(done, total)` is called
/// about 100 times per run (steps or samples) or as runs of a batch finish. Configuration
/// errors raise; Ctrl-C stops every run within a few thousand steps and raises
/// `KeyboardInterrupt` (a batch's results on its `results`).
#[pyfunction]
#[pyo3(signature = (target, integrator, t_final_s, threads = None, progress = None))]
pub fn run<'py>(
    py: Python<'py>,
    target: &Bound<'py, PyAny>,
    integrator: &Bound<'py, PyAny>,
    t_final_s: f64,
    threads: Option<i64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let integ = Integration::read(integrator, t_final_s).map_err(|e| to_pyerr(py, &e))?;
    if let Ok(sim) = target.cast::<PySimulator>() {
        if threads.is_some() {
            let e = SimError::config("threads", format!("{threads:?}"), "applies to a batch only");
            return Err(to_pyerr(py, &e));
        }
        let out = run_one(py, &sim.get().inner, &integ, progress)?;
        return Ok(out.into_pyobject(py)?.into_any());
    }
    let sims: Vec<Py<PySimulator>> = target.extract().map_err(|_| {
        let e = SimError::config(
            "target",
            target
                .get_type()
                .name()
                .map_or("?".into(), |n| n.to_string()),
            "must be a Simulator or a list of Simulators",
        );
        to_pyerr(py, &e)
    })?;
    let threads = threads_arg(py, threads)?;
    let items = run_many(py, &sims, &integ, threads, progress)?;
    Ok(PyList::new(py, items)?.into_any())
}

/// Benchmark helper: the shortest wall time (s) of `repeats` runs of `sim` with `integrator`
/// measured inside Rust, with no Python object created (the "pure Rust time" of a run).
#[pyfunction]
#[pyo3(signature = (sim, integrator, t_final_s, repeats = 5))]
pub fn time_run(
    py: Python<'_>,
    sim: PyRef<'_, PySimulator>,
    integrator: &Bound<'_, PyAny>,
    t_final_s: f64,
    repeats: i64,
) -> PyResult<f64> {
    let integ = Integration::read(integrator, t_final_s).map_err(|e| to_pyerr(py, &e))?;
    let inner = &sim.inner;
    integ.units(inner).map_err(|e| to_pyerr(py, &e))?;
    best_wall_time(py, repeats, || match &integ {
        Integration::Fixed(cfg) => Outcome::from(inner.run(cfg)),
        Integration::Adaptive(cfg) => Outcome::from(inner.run_adaptive(cfg)),
    })
}

/// The default absolute tolerances of `sim` for `rtol` (documented layout, `n_states` numbers).
#[pyfunction]
pub fn default_atol(sim: PyRef<'_, PySimulator>, rtol: f64) -> Vec<f64> {
    sim.inner.default_atol(rtol)
}
