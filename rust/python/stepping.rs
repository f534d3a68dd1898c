//! `stratotrack._core.Run`: a thin wrapper around a stepped run of the core
//! ([`crate::simulator::AnyRun`], from `_core.Simulator.start`). `advance` runs with the GIL
//! released, serviced for Ctrl-C every few thousand steps ([`super::supervise::RunHook`]);
//! every entry point runs inside `catch_unwind` (a panic becomes `InternalError`), and core
//! errors map to the exceptions of `stratotrack.errors` ([`super::errors`]).

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use super::errors::{internal, panic_text, to_pyerr};
use super::simulator::record_dict;
use super::supervise::RunHook;
use crate::error::SimError;
use crate::simulator::{AnyRun, Simulator};

/// Steps between two checks for Ctrl-C while advancing (about 1-2 ms of work).
const CHUNK: usize = 2048;

/// `f` inside `catch_unwind`, a panic as `InternalError`, a core error as its exception.
fn guarded<T>(py: Python<'_>, f: impl FnOnce() -> Result<T, SimError>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f))
        .map_err(|p| internal(py, &panic_text(p.as_ref())))?
        .map_err(|e| to_pyerr(py, &e))
}

/// What `record()` returns: the arrays, the error that stopped the run (or None), the counters.
type RecordOut<'py> = (Bound<'py, PyDict>, Option<Py<PyAny>>, Bound<'py, PyDict>);

#[pyclass(name = "Run", module = "stratotrack._core")]
pub struct PyRun {
    pub(super) inner: Box<dyn AnyRun>,
}

/// `sim.start(t0_s, dt_s, record_every)` (called by `_core.Simulator.start`).
pub fn start(
    py: Python<'_>,
    sim: &Simulator,
    t0_s: f64,
    dt_s: f64,
    record_every: i64,
) -> PyResult<PyRun> {
    if record_every < 1 {
        let e = SimError::config("record_every", record_every, "must be >= 1");
        return Err(to_pyerr(py, &e));
    }
    let inner = guarded(py, || sim.start(t0_s, dt_s, record_every as usize))?;
    Ok(PyRun { inner })
}

#[pymethods]
impl PyRun {
    /// Time of the state (s).
    #[getter]
    fn t_s(&self) -> f64 {
        self.inner.t_s()
    }

    /// Steps taken from t = 0 (`t_s = k dt_s`).
    #[getter]
    fn k(&self) -> usize {
        self.inner.k()
    }

    #[getter]
    fn dt_s(&self) -> f64 {
        self.inner.dt_s()
    }

    /// Steps between two recorded samples.
    #[getter]
    fn record_every(&self) -> usize {
        self.inner.record_every()
    }

    /// `"tau"`, `"u"` or `"actuators"` if the scenario's controller is external, else `None`.
    #[getter]
    fn external_output(&self) -> Option<&'static str> {
        self.inner.external().map(|o| o.name())
    }

    /// Whether the run failed (it then needs a snapshot restored to go on).
    #[getter]
    fn failed(&self) -> bool {
        self.inner.failure().is_some()
    }

    /// Integrate to `t_s` (on the step grid, not before the current time), the external
    /// controller's `command` (6 numbers) written first and held.
    #[pyo3(signature = (t_s, command = None))]
    fn advance(&mut self, py: Python<'_>, t_s: f64, command: Option<Vec<f64>>) -> PyResult<()> {
        let mut hook = RunHook::new(py, 0, None);
        let dt = self.inner.dt_s();
        let inner = &mut self.inner;
        let res = py.detach(|| {
            catch_unwind(AssertUnwindSafe(|| {
                let mut check = |k: usize, n: usize| hook.check(k, n, k as f64 * dt);
                inner.advance_to(t_s, command.as_deref(), CHUNK, &mut check)
            }))
        });
        match res {
            Err(p) => Err(internal(py, &panic_text(p.as_ref()))),
            Ok(Ok(())) => Ok(()),
            Ok(Err(e)) => match hook.err {
                Some(pe) if pe.is_instance_of::<PyKeyboardInterrupt>(py) => Err(to_pyerr(py, &e)),
                Some(pe) => Err(pe),
                None => Err(to_pyerr(py, &e)),
            },
        }
    }

    /// The measurement at the current time: one array of the `MEASUREMENT_FIELDS` in their
    /// order and widths (the Python `Measurement` takes views of it).
    fn measure<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let m = guarded(py, || self.inner.measure())?;
        Ok(numpy::PyArray1::from_vec(py, m))
    }

    /// The samples recorded so far, as `_core.run` returns them: `(arrays, error, stats)`.
    fn record<'py>(&self, py: Python<'py>) -> PyResult<RecordOut<'py>> {
        let rec = guarded(py, || self.inner.record())?;
        let steps = rec.steps;
        let err = self
            .inner
            .failure()
            .map(|e| to_pyerr(py, e).into_value(py).into_any());
        let stats = PyDict::new(py);
        stats.set_item("accepted", steps)?;
        stats.set_item("rejected", 0)?;
        stats.set_item("rhs_evals", 4 * steps)?;
        stats.set_item("step_t", numpy::PyArray1::<f64>::zeros(py, 0, false))?;
        stats.set_item("step_h", numpy::PyArray1::<f64>::zeros(py, 0, false))?;
        Ok((record_dict(py, rec)?, err, stats))
    }

    /// The closed-loop state at the current time (documented layout).
    fn state(&self) -> Vec<f64> {
        self.inner.state()
    }

    /// The whole run state as bytes (a versioned format; restore with `restore`).
    fn snapshot<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let b = guarded(py, || self.inner.snapshot())?;
        Ok(PyBytes::new(py, &b))
    }

    /// Continue from `snapshot` (bytes of `snapshot()` of a run of the same scenario).
    fn restore(&mut self, py: Python<'_>, snapshot: &[u8]) -> PyResult<()> {
        let inner = &mut self.inner;
        let res = py.detach(|| catch_unwind(AssertUnwindSafe(|| inner.restore(snapshot))));
        res.map_err(|p| internal(py, &panic_text(p.as_ref())))?
            .map_err(|e| to_pyerr(py, &e))
    }

    /// The sample loop of a Python controller (`external._Loop` `lp`: `update`, `check`,
    /// `wrap`, `progress`, `buffer`, `measurement`): `n_samples` samples of period
    /// `sample_period_s` from `t0_s` (the run's time), then the command at `t_final_s`, in
    /// one call ([`super::drive`]).
    fn drive(
        &mut self,
        py: Python<'_>,
        lp: &Bound<'_, PyAny>,
        t0_s: f64,
        sample_period_s: f64,
        t_final_s: f64,
        n_samples: usize,
    ) -> PyResult<()> {
        let cb = super::drive::Callbacks::read(lp)?;
        super::drive::drive(
            py,
            &mut self.inner,
            &cb,
            t0_s,
            sample_period_s,
            t_final_s,
            n_samples,
        )
    }

    fn __repr__(&self) -> String {
        format!("<stratotrack._core.Run at t = {} s>", self.inner.t_s())
    }
}
