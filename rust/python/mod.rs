//! Python binding (`stratotrack._core`), compiled only with the `python` feature.
//!
//! A thin layer:
//! * configuration dicts built by the Python package (`to_config()` of `stratotrack.config`)
//!   are read by derived code ([`convert`]: serde through `pythonize`) into the core's
//!   [`Scenario`](crate::scenario::Scenario) ([`config`], [`realism`]), with errors naming the
//!   dotted path of the parameter;
//! * one run entry point, `run`, for a simulator or a batch with either integrator (a value:
//!   its dict), and one timing helper, `time_run` ([`run`]); runs execute with the GIL
//!   released, serviced for Ctrl-C and progress ([`supervise`], [`cancel`]);
//! * results come back as numpy arrays named by the table of recorded signals
//!   ([`crate::simulator::SIGNALS`], exported as `SIGNALS`);
//! * core errors map by variant to the exceptions of `stratotrack.errors` ([`errors`]).
//!
//! No Rust panic crosses the boundary: every entry point runs inside `catch_unwind` and turns
//! a panic into `stratotrack.errors.InternalError`.

mod cancel;
mod config;
mod convert;
mod drive;
mod errors;
mod linearize;
mod model;
mod realism;
mod run;
mod simulator;
mod stepping;
mod supervise;

use pyo3::prelude::*;

#[pymodule]
mod _core {
    #[pymodule_export]
    use super::realism::{check_actuators, dryden_sinusoids, wind_eval};
    #[pymodule_export]
    use super::run::{default_atol, run, time_run};
    #[pymodule_export]
    use super::simulator::PySimulator;
    #[pymodule_export]
    use super::stepping::PyRun;

    use pyo3::prelude::*;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        // The table of recorded signals: (name, width, unit, label) in record order; the run
        // outputs' arrays have these names (width 1: one-dimensional).
        let signals: Vec<_> = crate::simulator::SIGNALS
            .iter()
            .map(|s| (s.name, s.width, s.unit, s.label))
            .collect();
        m.add("SIGNALS", pyo3::types::PyTuple::new(m.py(), signals)?)?;
        // The measurement of a stepped run: (name, width, unit) in order.
        let fields: Vec<_> = crate::simulator::MEASUREMENT.to_vec();
        m.add(
            "MEASUREMENT_FIELDS",
            pyo3::types::PyTuple::new(m.py(), fields)?,
        )?;
        // The kinds of located state events (docs/model.md section 19), in the order of a
        // record's `event_counts`.
        let kinds: Vec<_> = crate::actuation::EventKind::ALL
            .iter()
            .map(|k| k.name())
            .collect();
        m.add("EVENT_KINDS", pyo3::types::PyTuple::new(m.py(), kinds)?)?;
        super::cancel::install_sigint_handler();
        super::model::register(m)?;
        super::linearize::register(m)?;
        Ok(())
    }

    /// Stop every run in progress, in every thread (each ends with `KeyboardInterrupt`
    /// within a few thousand steps); runs started afterwards are not affected.
    #[pyfunction]
    fn cancel_runs() {
        super::cancel::request();
    }

    /// Actuator outputs of Remark 3 for an (n, 6) array of u: (n, 6) array of
    /// [F_1, F_2, mu_1, mu_2, delta_R, delta_E].
    #[pyfunction]
    fn actuators<'py>(
        py: Python<'py>,
        u: numpy::PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        super::simulator::actuators_array(py, u)
    }

    /// Which build of the step loop runs: "avx2" or "baseline" (both give bit-identical
    /// results; the AVX2 build is chosen at run time where the CPU has it).
    #[pyfunction]
    fn simd_build() -> &'static str {
        if crate::simd::avx2_enabled() {
            "avx2"
        } else {
            "baseline"
        }
    }

    /// Force the baseline build of the step loop (`True`) or allow AVX2 again (`False`);
    /// process-wide, for benchmarks and tests.
    #[pyfunction]
    fn set_baseline_only(on: bool) {
        crate::simd::set_baseline_only(on);
    }

    /// The true parameter vector theta of an airship parameter dict.
    #[pyfunction]
    fn theta_of(params: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        let p = super::config::airship(params, "plant")
            .map_err(|e| super::errors::to_pyerr(params.py(), &e))?;
        Ok(p.theta().as_slice().to_vec())
    }
}
