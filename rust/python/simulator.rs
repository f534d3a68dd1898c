//! `stratotrack._core.Simulator`: a frozen wrapper around the core
//! [`Simulator`](crate::simulator::Simulator), built from the scenario dict and checked at
//! t = 0; the record as a dict of numpy arrays. Runs go through [`super::run`].

use std::panic::{catch_unwind, AssertUnwindSafe};

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::errors::{internal, panic_text, to_pyerr};
use crate::error::SimError;
use crate::simulator::{Record, RunConfig, Simulator, SIGNALS};
use crate::Vec6;

#[pyclass(frozen, name = "Simulator", module = "stratotrack._core")]
pub struct PySimulator {
    pub(super) inner: Simulator,
}

fn array2<'py>(
    py: Python<'py>,
    v: Vec<f64>,
    n: usize,
    w: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyArray1::from_vec(py, v).reshape([n, w])
}

/// The record as a dict of numpy arrays (time-major), one per signal of the table
/// ([`crate::simulator::SIGNALS`], the same names; width 1 is one-dimensional).
pub(super) fn record_dict<'py>(py: Python<'py>, r: Record) -> PyResult<Bound<'py, PyDict>> {
    let n = r.n;
    let (steps, position_limited, rate_limited, event_counts) = (
        r.steps,
        r.position_limited_steps,
        r.rate_limited_steps,
        r.events.counts,
    );
    let d = PyDict::new(py);
    for (s, v) in SIGNALS.iter().zip(r.into_signals()) {
        if s.width == 1 {
            d.set_item(s.name, PyArray1::from_vec(py, v))?;
        } else {
            d.set_item(s.name, array2(py, v, n, s.width)?)?;
        }
    }
    d.set_item("steps", steps)?;
    d.set_item(
        "position_limited_steps",
        PyArray1::from_slice(py, &position_limited),
    )?;
    d.set_item(
        "rate_limited_steps",
        PyArray1::from_slice(py, &rate_limited),
    )?;
    d.set_item("event_counts", PyArray1::from_slice(py, &event_counts))?;
    Ok(d)
}

/// Most numbers `states()` may return (800 MB of f64).
const MAX_STATE_VALUES: usize = 100_000_000;

/// A failure of the closed loop at t = 0 (nothing simulated yet) is a configuration error: name
/// the part of the scenario to fix.
fn failure_at_t0(e: SimError) -> SimError {
    let (param, value) = match &e {
        SimError::Config { .. } => return e,
        SimError::FrenetDegenerate { what, value, .. } => {
            ("trajectory", format!("{what} = {value:?}"))
        }
        SimError::FrenetFlip { e_b3, .. } => ("trajectory", format!("e_b3 = {e_b3:?}")),
        SimError::NonFinite { state, value, .. } if state.starts_with("reference") => {
            ("trajectory", format!("{state} = {value:?}"))
        }
        SimError::NonFinite { state, value, .. } if state.starts_with("wind") => {
            ("wind", format!("{state} = {value:?}"))
        }
        SimError::NonFinite { state, value, .. } => ("scenario", format!("{state} = {value:?}")),
        SimError::EulerSingularity { theta_rad, .. } => {
            ("initial.gamma_rad", format!("theta = {theta_rad:?}"))
        }
        SimError::AirspeedTooLow { speed_m_s, .. } => {
            ("initial.upsilon_m_s", format!("airspeed = {speed_m_s:?}"))
        }
        SimError::Diverged { state, value, .. } => {
            let p = if state.starts_with("wind") {
                "wind"
            } else if state.starts_with("airspeed") {
                "initial.upsilon_m_s"
            } else if state.starts_with("position error") {
                "initial.zeta_m"
            } else if state.starts_with("y[") {
                "initial.omega_rad_s"
            } else {
                "scenario"
            };
            (p, format!("{state} = {value:?}"))
        }
        SimError::SingularInput { matrix, .. } => ("model", format!("matrix {matrix}")),
        SimError::StepTooSmall { h_s, .. } => ("scenario", format!("step {h_s:e} s")),
        SimError::Interrupted { .. } => ("scenario", "interrupted".to_string()),
    };
    SimError::config(
        param,
        value,
        format!("the closed loop is not defined at t = 0: {e}"),
    )
}

/// The `ConfigurationError` for a scenario that fails at t = 0, chained (`__cause__`) to the
/// simulation error (e.g. `TrajectoryError`) that the failure would raise during a run.
fn t0_pyerr(py: Python<'_>, e: SimError) -> PyErr {
    let is_config = matches!(e, SimError::Config { .. });
    let err = to_pyerr(py, &failure_at_t0(e.clone()));
    if !is_config {
        err.set_cause(py, Some(to_pyerr(py, &e)));
    }
    err
}

#[pymethods]
impl PySimulator {
    /// Build from a configuration dict (see `stratotrack.Scenario.to_config`).
    #[new]
    fn new(py: Python<'_>, config: &Bound<'_, PyAny>) -> PyResult<Self> {
        let scn = catch_unwind(AssertUnwindSafe(|| super::config::scenario(config)))
            .map_err(|p| internal(py, &panic_text(p.as_ref())))?
            .map_err(|e| to_pyerr(py, &e))?;
        let inner = catch_unwind(AssertUnwindSafe(|| Simulator::new(scn)))
            .map_err(|p| internal(py, &panic_text(p.as_ref())))?
            .map_err(|e| t0_pyerr(py, e))?;
        // Evaluate the closed loop once at t = 0 (reference, initial state against the limits,
        // finite controller output): a scenario that cannot even start is a configuration error.
        let probe = RunConfig {
            t_final_s: 0.0,
            // a sampled scenario's step must divide its sample period
            dt_s: inner.scenario().sample_period_s.unwrap_or(1.0),
            record_every: 1,
        };
        let res = catch_unwind(AssertUnwindSafe(|| inner.run(&probe)))
            .map_err(|p| internal(py, &panic_text(p.as_ref())))?;
        if let Some(e) = res.error {
            return Err(t0_pyerr(py, e));
        }
        // A finite wind faster than the speed limit at the start (a huge shear far from
        // h_ref_m) is the wind's fault, not the run's that would diverge from it.
        let w = res.record.wind();
        let speed = w
            .get(..3)
            .map_or(0.0, |w| (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt());
        let max_speed = inner.scenario().limits.max_speed_m_s;
        if speed > max_speed {
            return Err(t0_pyerr(
                py,
                SimError::Diverged {
                    t_s: 0.0,
                    state: "wind |w| (m/s) at the airship".into(),
                    value: speed,
                    limit: max_speed,
                },
            ));
        }
        Ok(PySimulator { inner })
    }

    /// Number of closed-loop states (80 adaptive, 18 PID, 20 certainty-equivalence).
    #[getter]
    fn n_states(&self) -> usize {
        self.inner.n_states()
    }

    /// Sign sigma of the Frenet frame fixed at t = 0 (+1 in level mode).
    #[getter]
    fn sigma(&self) -> f64 {
        self.inner.reference().sigma()
    }

    /// The full closed-loop state (n_steps + 1, n_states) at every step (for tests and
    /// diagnostics: memory grows with the number of steps).
    fn states<'py>(
        &self,
        py: Python<'py>,
        t_final_s: f64,
        dt_s: f64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let cfg = RunConfig {
            t_final_s,
            dt_s,
            record_every: 1,
        };
        let n_states = self.inner.n_states();
        let n = cfg.n_steps().map_err(|e| to_pyerr(py, &e))?;
        if (n + 1).saturating_mul(n_states) > MAX_STATE_VALUES {
            let e = SimError::config(
                "t_final_s",
                format!("{t_final_s:?}"),
                format!("states() would return {} x {n_states} numbers (limit {MAX_STATE_VALUES}); use run() with record_every", n + 1),
            );
            return Err(to_pyerr(py, &e));
        }
        let sim = &self.inner;
        let out = py
            .detach(|| catch_unwind(AssertUnwindSafe(|| sim.trajectory_states(&cfg))))
            .map_err(|p| internal(py, &panic_text(p.as_ref())))?
            .map_err(|e| to_pyerr(py, &e))?;
        let n = out.len();
        array2(py, out.into_iter().flatten().collect(), n, n_states)
    }

    /// A stepped fixed-step RK4 run from the initial state at `t0_s` (`_core.Run`).
    #[pyo3(signature = (t0_s = 0.0, dt_s = 0.01, record_every = 1))]
    fn start(
        &self,
        py: Python<'_>,
        t0_s: f64,
        dt_s: f64,
        record_every: i64,
    ) -> PyResult<super::stepping::PyRun> {
        super::stepping::start(py, &self.inner, t0_s, dt_s, record_every)
    }

    fn __repr__(&self) -> String {
        format!(
            "<stratotrack._core.Simulator with {} states>",
            self.inner.n_states()
        )
    }
}

/// Remark 3 actuator outputs for each row of an (n, 6) array.
pub fn actuators_array<'py>(
    py: Python<'py>,
    u: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let shape = u.shape();
    if shape[1] != 6 {
        return Err(to_pyerr(
            py,
            &SimError::config("u", format!("shape {shape:?}"), "must have shape (n, 6)"),
        ));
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
