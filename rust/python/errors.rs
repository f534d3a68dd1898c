//! Mapping of [`SimError`] variants to the exception classes of `stratotrack.errors`.
//!
//! | variant | exception |
//! |---|---|
//! | `Config` | `ConfigurationError` (also a `ValueError`) |
//! | `Diverged`, `NonFinite` | `DivergenceError` |
//! | `EulerSingularity`, `AirspeedTooLow`, `SingularInput` | `SingularityError` |
//! | `FrenetDegenerate`, `FrenetFlip` | `TrajectoryError` |
//! | `StepTooSmall` | `SimulationError` |
//! | `Interrupted` | `KeyboardInterrupt` |
//!
//! Every `SimulationError` carries `t_s` (simulated time) and, where it applies, `state`,
//! `value` and `limit` attributes; `ConfigurationError` carries `param`, `value`, `reason`.

use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::error::SimError;

fn class_name(e: &SimError) -> &'static str {
    match e {
        SimError::Config { .. } => "ConfigurationError",
        SimError::Diverged { .. } | SimError::NonFinite { .. } => "DivergenceError",
        SimError::EulerSingularity { .. }
        | SimError::AirspeedTooLow { .. }
        | SimError::SingularInput { .. } => "SingularityError",
        SimError::FrenetDegenerate { .. } | SimError::FrenetFlip { .. } => "TrajectoryError",
        SimError::StepTooSmall { .. } => "SimulationError",
        SimError::Interrupted { .. } => "KeyboardInterrupt",
    }
}

/// Attributes set on the exception instance.
fn attributes<'py>(py: Python<'py>, e: &SimError) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t_s", e.time_s())?;
    match e {
        SimError::Config {
            param,
            value,
            reason,
        } => {
            d.set_item("param", param)?;
            d.set_item("value", value)?;
            d.set_item("reason", reason)?;
        }
        SimError::Diverged {
            state,
            value,
            limit,
            ..
        } => {
            d.set_item("state", state)?;
            d.set_item("value", value)?;
            d.set_item("limit", limit)?;
        }
        SimError::NonFinite { state, value, .. } => {
            d.set_item("state", state)?;
            d.set_item("value", value)?;
        }
        SimError::EulerSingularity {
            theta_rad,
            limit_rad,
            ..
        } => {
            d.set_item("state", "x[1] (theta)")?;
            d.set_item("value", theta_rad)?;
            d.set_item("limit", limit_rad)?;
        }
        SimError::AirspeedTooLow {
            speed_m_s, min_m_s, ..
        } => {
            d.set_item("state", "airspeed |[u, v, w]| (m/s)")?;
            d.set_item("value", speed_m_s)?;
            d.set_item("limit", min_m_s)?;
        }
        SimError::SingularInput { matrix, .. } => {
            d.set_item("state", matrix)?;
        }
        SimError::FrenetDegenerate { what, value, .. } => {
            d.set_item("state", what)?;
            d.set_item("value", value)?;
        }
        SimError::FrenetFlip { e_b3, .. } => {
            d.set_item("state", "e_b3")?;
            d.set_item("value", e_b3)?;
        }
        SimError::StepTooSmall { h_s, h_min_s, .. } => {
            d.set_item("value", h_s)?;
            d.set_item("limit", h_min_s)?;
        }
        SimError::Interrupted { .. } => {}
    }
    Ok(d)
}

/// Build the exception instance for a core error (not yet raised).
pub fn to_pyerr(py: Python<'_>, e: &SimError) -> PyErr {
    build(py, e).unwrap_or_else(|err| err)
}

/// Numbers printed by `Display` come out in full decimal (hundreds of digits for 1e-300):
/// shorten every such long number in a configuration value or reason to Rust's `Debug` form
/// (`1e-300`). Other text is kept as is.
fn tidy_numbers(text: &str) -> String {
    if text.len() <= 24 {
        return text.to_string();
    }
    let mut out = String::with_capacity(text.len().min(256));
    let mut token = String::new();
    let flush = |token: &mut String, out: &mut String| {
        if token.len() > 24 {
            if let Ok(x) = token.parse::<f64>() {
                out.push_str(&format!("{x:?}"));
                token.clear();
                return;
            }
        }
        out.push_str(token);
        token.clear();
    };
    for c in text.chars() {
        if c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E') {
            token.push(c);
        } else {
            flush(&mut token, &mut out);
            out.push(c);
        }
    }
    flush(&mut token, &mut out);
    out
}

fn build(py: Python<'_>, e: &SimError) -> PyResult<PyErr> {
    let tidied;
    let e = match e {
        SimError::Config {
            param,
            value,
            reason,
        } => {
            tidied = SimError::Config {
                param: param.clone(),
                value: tidy_numbers(value),
                reason: tidy_numbers(reason),
            };
            &tidied
        }
        other => other,
    };
    let msg = e.to_string();
    if let SimError::Interrupted { t_s } = e {
        let exc = py.get_type::<PyKeyboardInterrupt>().call1((msg,))?;
        exc.setattr("t_s", *t_s)?;
        return Ok(PyErr::from_value(exc));
    }
    let module = py.import("stratotrack.errors")?;
    let cls = module.getattr(class_name(e))?;
    let exc = cls.call1((msg,))?;
    for (k, v) in attributes(py, e)?.iter() {
        exc.setattr(k.extract::<String>()?, v)?;
    }
    Ok(PyErr::from_value(exc))
}

/// An internal error (a caught Rust panic): a bug in stratotrack, never the user's fault.
pub fn internal(py: Python<'_>, what: &str) -> PyErr {
    let msg = format!("internal error in stratotrack (please report): {what}");
    match py
        .import("stratotrack.errors")
        .and_then(|m| m.getattr("InternalError"))
        .and_then(|c| c.call1((msg.clone(),)))
    {
        Ok(exc) => PyErr::from_value(exc),
        Err(_) => PyRuntimeError::new_err(msg),
    }
}

/// Text of a panic payload.
pub fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}
