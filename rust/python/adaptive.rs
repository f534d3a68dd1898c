//! `stratotrack._core.run_adaptive` / `run_batch_adaptive`: the adaptive Tsitouras 5(4)
//! integrator ([`crate::simulator::adaptive_run`]) for Python. Same conventions as
//! [`super::simulator`]: inputs copied, GIL released, Ctrl-C serviced every few hundred
//! steps, `(arrays, error, stats)` returned so that the Python layer attaches the partial
//! record to the exception; `stats` holds the step counters (and the step history on request).

use std::panic::{catch_unwind, AssertUnwindSafe};

use numpy::PyArray1;
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::errors::{internal, panic_text, to_pyerr};
use super::simulator::{record_dict, PySimulator};
use super::supervise::{
    best_wall_time, not_interrupted, raise_with_results, run_supervised, threads_arg, RunHook,
};
use crate::error::SimError;
use crate::simulator::{run_batch_adaptive as core_batch, AdaptiveConfig, AdaptiveRunResult};

/// Accepted steps between two checks for Ctrl-C (a few ms of work).
const SIGNAL_CHUNK: usize = 256;

type Out<'py> = (Bound<'py, PyDict>, Option<Py<PyAny>>, Bound<'py, PyDict>);

fn config(
    t_final_s: f64,
    record_dt_s: f64,
    rtol: f64,
    atol: Option<Vec<f64>>,
    h_min_s: f64,
    h_max_s: f64,
    keep_steps: bool,
) -> AdaptiveConfig {
    AdaptiveConfig {
        t_final_s,
        record_dt_s,
        rtol,
        atol,
        h_min_s,
        h_max_s,
        keep_steps,
    }
}

/// The counters (and step history) as a dict.
fn stats_dict<'py>(py: Python<'py>, r: &AdaptiveRunResult) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("accepted", r.stats.accepted)?;
    d.set_item("rejected", r.stats.rejected)?;
    d.set_item("rhs_evals", r.stats.rhs_evals)?;
    let (t, h): (Vec<f64>, Vec<f64>) = r.steps.iter().copied().unzip();
    d.set_item("step_t", PyArray1::from_vec(py, t))?;
    d.set_item("step_h", PyArray1::from_vec(py, h))?;
    Ok(d)
}

fn output<'py>(
    py: Python<'py>,
    res: AdaptiveRunResult,
    py_err: Option<PyErr>,
) -> PyResult<Out<'py>> {
    let stats = stats_dict(py, &res)?;
    let err = match (py_err, res.error) {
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
    Ok((record_dict(py, res.record)?, err, stats))
}

/// Run `sim` from t = 0 to `t_final_s` with the adaptive integrator, recording every
/// `record_dt_s`. Returns `(arrays, error, stats)`; configuration errors raise.
#[pyfunction]
#[pyo3(signature = (sim, t_final_s, record_dt_s, rtol, atol = None, h_min_s = 1e-10,
                    h_max_s = f64::INFINITY, keep_steps = false, progress = None))]
#[allow(clippy::too_many_arguments)]
pub fn run_adaptive<'py>(
    py: Python<'py>,
    sim: PyRef<'py, PySimulator>,
    t_final_s: f64,
    record_dt_s: f64,
    rtol: f64,
    atol: Option<Vec<f64>>,
    h_min_s: f64,
    h_max_s: f64,
    keep_steps: bool,
    progress: Option<Py<PyAny>>,
) -> PyResult<Out<'py>> {
    let cfg = config(
        t_final_s,
        record_dt_s,
        rtol,
        atol,
        h_min_s,
        h_max_s,
        keep_steps,
    );
    let inner = &sim.inner;
    let total = cfg
        .n_records(inner.n_states())
        .map_err(|e| to_pyerr(py, &e))?;
    let mut hook = RunHook::new(py, total, progress);
    let outcome = py.detach(|| {
        catch_unwind(AssertUnwindSafe(|| {
            let mut check =
                |done: usize, n: usize| hook.check(done, n, done as f64 * cfg.record_dt_s);
            inner.run_adaptive_with(&cfg, SIGNAL_CHUNK, &mut check)
        }))
    });
    match outcome {
        Ok(res) => output(py, res, hook.err),
        Err(p) => Err(internal(py, &panic_text(p.as_ref()))),
    }
}

/// The default absolute tolerances of `sim` for `rtol` (documented layout, `n_states` numbers).
#[pyfunction]
pub fn default_atol(sim: PyRef<'_, PySimulator>, rtol: f64) -> Vec<f64> {
    sim.inner.default_atol(rtol)
}

/// Benchmark helper: the shortest wall time (s) of `repeats` adaptive runs inside Rust.
#[pyfunction]
#[pyo3(signature = (sim, t_final_s, record_dt_s, rtol, repeats = 5))]
pub fn time_run_adaptive(
    py: Python<'_>,
    sim: PyRef<'_, PySimulator>,
    t_final_s: f64,
    record_dt_s: f64,
    rtol: f64,
    repeats: i64,
) -> PyResult<f64> {
    let cfg = AdaptiveConfig::new(t_final_s, record_dt_s, rtol);
    let inner = &sim.inner;
    cfg.n_records(inner.n_states())
        .map_err(|e| to_pyerr(py, &e))?;
    best_wall_time(py, repeats, || inner.run_adaptive(&cfg))
}

/// Many simulators in parallel with the adaptive integrator (GIL released); a list of
/// `(arrays, error, stats)` in input order. Ctrl-C stops every run and raises.
#[pyfunction]
#[pyo3(signature = (sims, t_final_s, record_dt_s, rtol, atol = None, h_min_s = 1e-10,
                    h_max_s = f64::INFINITY, threads = None, progress = None))]
#[allow(clippy::too_many_arguments)]
pub fn run_batch_adaptive<'py>(
    py: Python<'py>,
    sims: Vec<Py<PySimulator>>,
    t_final_s: f64,
    record_dt_s: f64,
    rtol: f64,
    atol: Option<Vec<f64>>,
    h_min_s: f64,
    h_max_s: f64,
    threads: Option<i64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Vec<Out<'py>>> {
    let threads = threads_arg(py, threads)?;
    let cfg = config(t_final_s, record_dt_s, rtol, atol, h_min_s, h_max_s, false);
    let refs: Vec<&crate::simulator::Simulator> = sims.iter().map(|s| &s.get().inner).collect();
    for s in &refs {
        cfg.n_records(s.n_states()).map_err(|e| to_pyerr(py, &e))?;
    }
    let total = refs.len();
    let (results, py_err) = run_supervised(py, total, progress.as_ref(), |cancel, done| {
        core_batch(&refs, &cfg, threads, cancel, done)
    })?;
    let finished = not_interrupted(results.iter().map(|r| &r.error));
    let items = results
        .into_iter()
        .map(|r| output(py, r, None))
        .collect::<PyResult<Vec<_>>>()?;
    match py_err {
        None => Ok(items),
        // As `run_batch`: every result (finished runs complete, the others partial) on the
        // exception.
        Some(e) => Err(raise_with_results(py, e, items, finished, total)),
    }
}
