//! Python binding (`stratotrack._core`), compiled only with the `python` feature.
//!
//! A thin layer: configuration dicts built by the Python package (`stratotrack.scenario`) are
//! parsed into the core's [`Scenario`](crate::scenario::Scenario) with errors naming the
//! parameter; runs execute with the GIL released; results come back as numpy arrays; core
//! errors map by variant to the exceptions of `stratotrack.errors`. No Rust panic crosses the
//! boundary: every entry point runs inside `catch_unwind` and turns a panic into
//! `stratotrack.errors.InternalError`.

mod adaptive;
mod cancel;
mod config;
mod errors;
mod model;
mod realism;
mod simulator;
mod supervise;

use pyo3::prelude::*;

#[pymodule]
mod _core {
    #[pymodule_export]
    use super::adaptive::{default_atol, run_adaptive, run_batch_adaptive, time_run_adaptive};
    #[pymodule_export]
    use super::realism::{check_actuators, dryden_sinusoids, wind_eval};
    #[pymodule_export]
    use super::simulator::{run_batch, PySimulator};

    use pyo3::prelude::*;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        m.add("ADAPTIVE_STATES", crate::simulator::ADAPTIVE_N)?;
        m.add("PID_STATES", crate::simulator::PID_N)?;
        super::cancel::install_sigint_handler();
        super::model::register(m)?;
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
    fn theta_of(params: &Bound<'_, pyo3::types::PyDict>) -> PyResult<Vec<f64>> {
        let p = super::config::airship(params, "plant")
            .map_err(|e| super::errors::to_pyerr(params.py(), &e))?;
        Ok(p.theta().as_slice().to_vec())
    }
}
