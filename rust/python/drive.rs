//! `_core.Run.drive`: the sample loop of a Python controller in the loop
//! (`Simulator.run(..., controller=obj)`, `python/stratotrack/run/external.py`), in one call.
//!
//! For `k = 0..=n` with `t_k` the run's time (`k_j dt_s` on the step grid):
//!
//! ```text
//! m <- the measurement at t_k           written into the loop's one float array (no allocation)
//! c <- update(t_k, m)                   with the GIL; an Exception becomes wrap(e, t_k)
//! c <- a float64 (6,) ndarray, read in place; anything else through check(c, t_k)
//! advance to min(t0 + (k + 1) Ts, t_final) with c held      with the GIL released
//! Ctrl-C / cancel_runs() / progress(k + 1, n)               serviced at every sample
//! ```
//!
//! The last pass (`k = n`, at `t_final_s`) integrates nothing: it gives the final recorded
//! sample its command, as the Python loop did. The times are `t0 + (k + 1) * Ts` (no
//! accumulated sum), the same IEEE operations as the former Python loop, so records are
//! bit-identical to it.
//!
//! The `Measurement` handed to `update` is the same object at every sample: its arrays are
//! read-only views of one buffer that the next sample overwrites, and its one-wide fields
//! (`t_s`, `airspeed_m_s`, `alpha_rad`, `beta_rad`) are set again (documented in
//! docs/stepping.md; `Measurement.copy()` keeps one). Every core call runs inside
//! `catch_unwind` (a panic becomes `InternalError`); no Python exception is lost.

use std::panic::{catch_unwind, AssertUnwindSafe};

use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyException, PyKeyboardInterrupt};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyString};

use super::errors::{internal, panic_text, to_pyerr};
use super::supervise::RunHook;
use crate::error::SimError;
use crate::simulator::{AnyRun, MEASUREMENT, MEASUREMENT_FLOATS};

/// Steps between two checks for Ctrl-C inside one long sample period (about 1-2 ms of work).
const CHUNK: usize = 2048;

/// What the Python side of the loop gives (`external._Loop`), read once per run.
pub struct Callbacks<'py> {
    /// `controller.update`.
    pub update: Bound<'py, PyAny>,
    /// `check(command, t_s)`: the command as a float64 (6,) array, or a `ControllerError`.
    pub check: Bound<'py, PyAny>,
    /// `wrap(exc, t_s)`: the `ControllerError` chained to what `update` raised.
    pub wrap: Bound<'py, PyAny>,
    /// `progress(done, total)` or `None`.
    pub progress: Option<Py<PyAny>>,
    /// The writable buffer of the measurement (`MEASUREMENT_FLOATS` float64).
    pub buffer: Bound<'py, PyArray1<f64>>,
    /// The `Measurement` of read-only views of `buffer`.
    pub measurement: Bound<'py, PyAny>,
}

impl<'py> Callbacks<'py> {
    /// From the attributes of `lp` (`update`, `check`, `wrap`, `progress`, `buffer`,
    /// `measurement`).
    pub fn read(lp: &Bound<'py, PyAny>) -> PyResult<Self> {
        let progress = lp.getattr("progress")?;
        let buffer = lp.getattr("buffer")?.cast_into::<PyArray1<f64>>()?;
        if buffer.len() != MEASUREMENT_FLOATS || !buffer.is_contiguous() {
            let e = SimError::config(
                "buffer",
                format!("{} numbers", buffer.len()),
                format!("must be {MEASUREMENT_FLOATS} contiguous float64"),
            );
            return Err(to_pyerr(lp.py(), &e));
        }
        Ok(Callbacks {
            update: lp.getattr("update")?,
            check: lp.getattr("check")?,
            wrap: lp.getattr("wrap")?,
            progress: (!progress.is_none()).then(|| progress.unbind()),
            buffer,
            measurement: lp.getattr("measurement")?,
        })
    }
}

/// The one-wide fields of the measurement: (offset in the array, name).
fn scalar_fields(py: Python<'_>) -> Vec<(usize, Bound<'_, PyString>)> {
    let mut at = 0;
    let mut out = Vec::new();
    for (name, w, _) in MEASUREMENT {
        if *w == 1 {
            out.push((at, PyString::intern(py, name)));
        }
        at += w;
    }
    out
}

/// The command `raw` as 6 finite numbers: a float64 (6,) ndarray is read in place;
/// anything else (a list, another dtype or shape, a non-finite entry) goes through
/// `check(raw, t_s)`, which converts it or raises the `ControllerError` naming the field.
fn command(raw: &Bound<'_, PyAny>, check: &Bound<'_, PyAny>, t_s: f64) -> PyResult<[f64; 6]> {
    if let Some(c) = read_fast(raw) {
        return Ok(c);
    }
    let clean = check.call1((raw, t_s))?;
    read_fast(&clean).ok_or_else(|| {
        internal(
            raw.py(),
            "the command check returned something other than 6 finite float64",
        )
    })
}

/// A float64 ndarray of shape (6,) (any strides) with finite entries, read in place.
fn read_fast(raw: &Bound<'_, PyAny>) -> Option<[f64; 6]> {
    let a = raw.cast::<PyArray1<f64>>().ok()?;
    let ro = a.try_readonly().ok()?;
    let v = ro.as_array();
    if v.len() != 6 {
        return None;
    }
    let mut c = [0.0; 6];
    for (o, x) in c.iter_mut().zip(v.iter()) {
        *o = *x;
    }
    c.iter().all(|v| v.is_finite()).then_some(c)
}

/// Run the sample loop on `run` (see the module documentation): `n` samples of period `ts_s`
/// from `t0_s` (the run's time), then the command at `t_final_s`.
pub fn drive(
    py: Python<'_>,
    run: &mut Box<dyn AnyRun>,
    cb: &Callbacks<'_>,
    t0_s: f64,
    ts_s: f64,
    t_final_s: f64,
    n: usize,
) -> PyResult<()> {
    let dt = run.dt_s();
    // The samples' hook (Ctrl-C, cancel_runs(), progress in samples) and the steps' hook
    // (Ctrl-C inside one long period).
    let mut samples = RunHook::new(py, n, cb.progress.as_ref().map(|p| p.clone_ref(py)));
    let mut steps = RunHook::new(py, 0, None);
    let scalars = scalar_fields(py);
    let dict = cb.measurement.getattr("__dict__")?.cast_into::<PyDict>()?;
    for k in 0..=n {
        let t_k = run.t_s();
        let m = catch_unwind(AssertUnwindSafe(|| run.measure()))
            .map_err(|p| internal(py, &panic_text(p.as_ref())))?
            .map_err(|e| to_pyerr(py, &e))?;
        cb.buffer
            .try_readwrite()
            .map_err(|_| internal(py, "the measurement buffer is borrowed"))?
            .as_slice_mut()?
            .copy_from_slice(&m);
        for (at, name) in &scalars {
            dict.set_item(name, PyFloat::new(py, m[*at]))?;
        }
        let raw = match cb.update.call1((t_k, &cb.measurement)) {
            Ok(r) => r,
            Err(e) if e.is_instance_of::<PyException>(py) => {
                return Err(PyErr::from_value(cb.wrap.call1((e.into_value(py), t_k))?));
            }
            Err(e) => return Err(e), // KeyboardInterrupt, SystemExit: as they are
        };
        let c = command(&raw, &cb.check, t_k)?;
        drop(raw);
        let t_next = (t0_s + (k + 1) as f64 * ts_s).min(t_final_s);
        let res = py.detach(|| {
            catch_unwind(AssertUnwindSafe(|| {
                // Serviced at every sample below: inside a period only every CHUNK steps.
                let mut check = |j: usize, to: usize| {
                    if j == to {
                        Ok(())
                    } else {
                        steps.check(j, to, j as f64 * dt)
                    }
                };
                run.advance_to(t_next, Some(&c), CHUNK, &mut check)
            }))
        });
        match res {
            Err(p) => return Err(internal(py, &panic_text(p.as_ref()))),
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(stopped(py, &e, steps.err.take())),
        }
        if k < n {
            if let Err(e) = samples.check(k + 1, n, run.t_s()) {
                return Err(stopped(py, &e, samples.err.take()));
            }
        }
    }
    Ok(())
}

/// The exception of a run stopped by `e`, with `py_err` what stopped it from Python, if
/// anything did (Ctrl-C becomes our `KeyboardInterrupt` with the simulated time).
fn stopped(py: Python<'_>, e: &SimError, py_err: Option<PyErr>) -> PyErr {
    match py_err {
        Some(pe) if pe.is_instance_of::<PyKeyboardInterrupt>(py) => to_pyerr(py, e),
        Some(pe) => pe,
        None => to_pyerr(py, e),
    }
}
