//! `stratotrack._core.Simulator`: a frozen wrapper around the core
//! [`Simulator`](crate::simulator::Simulator). Runs copy their inputs, release the GIL, check
//! for Ctrl-C every few thousand steps and return `(arrays, error)` so that the Python layer can
//! attach the part recorded before a failure to the exception it raises.

use std::panic::{catch_unwind, AssertUnwindSafe};

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::errors::{internal, panic_text, to_pyerr};
use crate::error::SimError;
use crate::simulator::{Record, RunConfig, RunResult, Simulator};
use crate::Vec6;

/// Steps between two checks for Ctrl-C (about 1-2 ms of work).
const SIGNAL_CHUNK: usize = 2048;

#[pyclass(frozen, name = "Simulator", module = "stratotrack._core")]
pub struct PySimulator {
    inner: Simulator,
}

fn array2<'py>(py: Python<'py>, v: Vec<f64>, n: usize, w: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyArray1::from_vec(py, v).reshape([n, w])
}

/// The record as a dict of numpy arrays (time-major).
fn record_dict<'py>(py: Python<'py>, r: Record) -> PyResult<Bound<'py, PyDict>> {
    let n = r.n;
    let d = PyDict::new(py);
    d.set_item("t", PyArray1::from_vec(py, r.t))?;
    d.set_item("x", array2(py, r.x, n, 6)?)?;
    d.set_item("y", array2(py, r.y, n, 6)?)?;
    d.set_item("x_ref", array2(py, r.x_ref, n, 6)?)?;
    d.set_item("y_ref", array2(py, r.y_ref, n, 6)?)?;
    d.set_item("z1", array2(py, r.z1, n, 6)?)?;
    d.set_item("z2", array2(py, r.z2, n, 6)?)?;
    d.set_item("theta_est", array2(py, r.theta_est, n, 8)?)?;
    d.set_item("u", array2(py, r.u, n, 6)?)?;
    d.set_item("raw", array2(py, r.raw, n, 6)?)?;
    Ok(d)
}

/// Run one simulator with the GIL released; Ctrl-C and the progress callback are serviced
/// every `SIGNAL_CHUNK` steps.
fn run_detached(py: Python<'_>, sim: &Simulator, cfg: RunConfig, progress: Option<Py<PyAny>>) -> PyResult<(RunResult, Option<PyErr>)> {
    let mut py_err: Option<PyErr> = None;
    let total = cfg.n_steps().unwrap_or(0);
    let every = (total / 100).max(1);
    let mut next_progress = every;
    let outcome = py.detach(|| {
        catch_unwind(AssertUnwindSafe(|| {
            let mut hook = |done: usize, n: usize| -> Result<(), SimError> {
                Python::attach(|py| {
                    let r = py.check_signals().and_then(|_| match &progress {
                        Some(cb) if done >= next_progress || done == n => {
                            next_progress = done + every;
                            cb.call1(py, (done, n)).map(|_| ())
                        }
                        _ => Ok(()),
                    });
                    r.map_err(|e| {
                        py_err = Some(e);
                        SimError::Interrupted { t_s: done as f64 * cfg.dt_s }
                    })
                })
            };
            sim.run_with(&cfg, SIGNAL_CHUNK, &mut hook)
        }))
    });
    match outcome {
        Ok(res) => Ok((res, py_err)),
        Err(p) => Err(internal(py, &panic_text(p.as_ref()))),
    }
}

#[pymethods]
impl PySimulator {
    /// Build from a configuration dict (see `stratotrack.Scenario.to_config`).
    #[new]
    fn new(py: Python<'_>, config: &Bound<'_, PyDict>) -> PyResult<Self> {
        let scn = catch_unwind(AssertUnwindSafe(|| super::config::scenario(config)))
            .map_err(|p| internal(py, &panic_text(p.as_ref())))?
            .map_err(|e| to_pyerr(py, &e))?;
        let inner = catch_unwind(AssertUnwindSafe(|| Simulator::new(scn)))
            .map_err(|p| internal(py, &panic_text(p.as_ref())))?
            .map_err(|e| to_pyerr(py, &e))?;
        Ok(PySimulator { inner })
    }

    /// Number of closed-loop states (80 adaptive, 18 PID).
    #[getter]
    fn n_states(&self) -> usize {
        self.inner.n_states()
    }

    /// Sign sigma of the Frenet frame fixed at t = 0 (+1 in level mode).
    #[getter]
    fn sigma(&self) -> f64 {
        self.inner.reference().sigma()
    }

    /// Run from t = 0 to `t_final_s`. Returns `(arrays, error)`: a dict of numpy arrays of what
    /// was recorded and `None`, or the exception instance that stopped the run early.
    #[pyo3(signature = (t_final_s, dt_s, record_every = 1, progress = None))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        t_final_s: f64,
        dt_s: f64,
        record_every: i64,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<(Bound<'py, PyDict>, Option<Py<PyAny>>)> {
        if record_every < 1 {
            return Err(to_pyerr(py, &SimError::config("record_every", record_every, "must be >= 1")));
        }
        let cfg = RunConfig { t_final_s, dt_s, record_every: record_every as usize };
        if let Err(e) = cfg.n_steps() {
            return Err(to_pyerr(py, &e));
        }
        let (res, py_err) = run_detached(py, &self.inner, cfg, progress)?;
        let arrays = record_dict(py, res.record)?;
        let err = match (py_err, res.error) {
            (Some(e), _) => Some(e.into_value(py).into_any()),
            (None, Some(e)) => Some(to_pyerr(py, &e).into_value(py).into_any()),
            (None, None) => None,
        };
        Ok((arrays, err))
    }

    /// The full closed-loop state (n_steps + 1, n_states) at every step (for tests and
    /// diagnostics: memory grows with the number of steps).
    fn states<'py>(&self, py: Python<'py>, t_final_s: f64, dt_s: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let cfg = RunConfig { t_final_s, dt_s, record_every: 1 };
        let n_states = self.inner.n_states();
        let sim = &self.inner;
        let out = py
            .detach(|| catch_unwind(AssertUnwindSafe(|| sim.trajectory_states(&cfg))))
            .map_err(|p| internal(py, &panic_text(p.as_ref())))?
            .map_err(|e| to_pyerr(py, &e))?;
        let n = out.len();
        array2(py, out.into_iter().flatten().collect(), n, n_states)
    }

    fn __repr__(&self) -> String {
        format!("<stratotrack._core.Simulator with {} states>", self.inner.n_states())
    }
}

/// Remark 3 actuator outputs for each row of an (n, 6) array.
pub fn actuators_array<'py>(py: Python<'py>, u: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let shape = u.shape();
    if shape[1] != 6 {
        return Err(to_pyerr(py, &SimError::config("u", format!("shape {shape:?}"), "must have shape (n, 6)")));
    }
    let n = shape[0];
    let view = u.as_array();
    let mut out = Vec::with_capacity(6 * n);
    for row in view.rows() {
        let v = Vec6::from_iterator(row.iter().copied());
        out.extend_from_slice(crate::dynamics::actuators(&v).as_slice());
    }
    array2(py, out, n, 6)
}

