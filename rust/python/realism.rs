//! Parsing of the actuator and wind dicts (built by `stratotrack.realism`: `Actuators.to_config`,
//! `Wind.to_config`) into [`ActuatorConfig`] and [`WindConfig`], and the functions that expose
//! the wind to Python (`dryden_sinusoids`, `wind_eval`) and validate the actuators
//! (`check_actuators`). Every failure is a [`SimError::Config`] naming the dotted path
//! (`actuators.thrust_lag_s`, `wind.turbulence.sigma_m_s[1]`, ...).
//!
//! Dict layout:
//! * actuators: `thrust_max_n`, `vectoring_range_rad` (`[lo, hi]`), `rudder_max_rad`,
//!   `elevator_max_rad`, `{thrust,vectoring,rudder,elevator}_lag_s`, `thrust_rate_n_s`,
//!   `{vectoring,rudder,elevator}_rate_rad_s` (each a number, or `None`/absent = unset) and
//!   `adapt_when_saturated` (`"continue"` | `"freeze"`, absent = continue);
//! * wind: `mean_m_s`, `shear_per_m` (3 numbers each, NED), `h_ref_m`, `turbulence`: `None`,
//!   `{"kind": "sinusoids", "terms": [(axis, amplitude_m_s, omega_rad_s, phase_rad), ...]}` or
//!   `{"kind": "dryden", "sigma_m_s": [u, v, w], "length_m": [u, v, w], "v_ref_m_s", "seed",
//!   "n_per_axis", "band_v_per_l": [lo, hi]}`.

use std::panic::{catch_unwind, AssertUnwindSafe};

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use super::config::{arr_at, f64_at};
use super::errors::{internal, panic_text, to_pyerr};
use crate::actuation::{
    ActuatorConfig, Actuators, AdaptWhenSaturated, ChannelDynamics, VectoringRange,
};
use crate::environment::{DrydenConfig, Sinusoid, Turbulence, Wind, WindConfig, MAX_SINUSOIDS};
use crate::error::SimError;
use crate::Vec3;

fn repr(v: &Bound<'_, PyAny>) -> String {
    v.repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "<unprintable>".into())
}

/// The entry `key`, `None` when absent or Python `None`.
fn get<'py>(
    d: &Bound<'py, PyDict>,
    key: &str,
    path: &str,
) -> Result<Option<Bound<'py, PyAny>>, SimError> {
    match d.get_item(key) {
        Ok(Some(v)) if v.is_none() => Ok(None),
        Ok(v) => Ok(v),
        Err(e) => Err(SimError::config(
            format!("{path}.{key}"),
            "<error>",
            e.to_string(),
        )),
    }
}

fn number(v: &Bound<'_, PyAny>, name: &str) -> Result<f64, SimError> {
    if v.is_instance_of::<PyString>() || v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(SimError::config(name, repr(v), "must be a real number"));
    }
    v.extract::<f64>()
        .map_err(|_| SimError::config(name, repr(v), "must be a real number"))
}

fn opt_f64(d: &Bound<'_, PyDict>, key: &str, path: &str) -> Result<Option<f64>, SimError> {
    get(d, key, path)?
        .map(|v| number(&v, &format!("{path}.{key}")))
        .transpose()
}

fn items<'py>(
    v: &Bound<'py, PyAny>,
    name: &str,
    what: &str,
) -> Result<Vec<Bound<'py, PyAny>>, SimError> {
    if v.is_instance_of::<PyString>() {
        return Err(SimError::config(name, repr(v), format!("must be {what}")));
    }
    v.try_iter()
        .and_then(|it| it.collect::<PyResult<Vec<_>>>())
        .map_err(|_| SimError::config(name, repr(v), format!("must be {what}")))
}

fn dynamics(
    d: &Bound<'_, PyDict>,
    kind: &str,
    rate_key: &str,
) -> Result<ChannelDynamics, SimError> {
    Ok(ChannelDynamics {
        lag_s: opt_f64(d, &format!("{kind}_lag_s"), "actuators")?,
        rate: opt_f64(d, rate_key, "actuators")?,
    })
}

/// The actuator dict -> a validated [`ActuatorConfig`].
pub fn actuators(d: &Bound<'_, PyDict>) -> Result<ActuatorConfig, SimError> {
    let p = "actuators";
    let vectoring = match get(d, "vectoring_range_rad", p)? {
        None => VectoringRange::WholeCircle,
        Some(v) => {
            let name = "actuators.vectoring_range_rad";
            let xs = items(&v, name, "a pair (min_rad, max_rad) or None")?;
            if xs.len() != 2 {
                return Err(SimError::config(
                    name,
                    repr(&v),
                    "must have exactly 2 entries",
                ));
            }
            VectoringRange::Arc {
                min_rad: number(&xs[0], &format!("{name}[0]"))?,
                max_rad: number(&xs[1], &format!("{name}[1]"))?,
            }
        }
    };
    let adapt = match get(d, "adapt_when_saturated", p)? {
        None => AdaptWhenSaturated::Continue,
        Some(v) => AdaptWhenSaturated::parse(&v.extract::<String>().map_err(|_| {
            SimError::config(
                "actuators.adapt_when_saturated",
                repr(&v),
                "must be a string",
            )
        })?)?,
    };
    let cfg = ActuatorConfig {
        thrust_max_n: opt_f64(d, "thrust_max_n", p)?,
        vectoring,
        rudder_max_rad: opt_f64(d, "rudder_max_rad", p)?,
        elevator_max_rad: opt_f64(d, "elevator_max_rad", p)?,
        thrust: dynamics(d, "thrust", "thrust_rate_n_s")?,
        vectoring_dynamics: dynamics(d, "vectoring", "vectoring_rate_rad_s")?,
        rudder: dynamics(d, "rudder", "rudder_rate_rad_s")?,
        elevator: dynamics(d, "elevator", "elevator_rate_rad_s")?,
        adapt_when_saturated: adapt,
    };
    cfg.validate()?;
    Ok(cfg)
}

fn integer<T: for<'a, 'py> FromPyObject<'a, 'py>>(
    v: &Bound<'_, PyAny>,
    name: &str,
    what: &str,
) -> Result<T, SimError> {
    if v.is_instance_of::<pyo3::types::PyBool>() || !v.is_instance_of::<pyo3::types::PyInt>() {
        return Err(SimError::config(name, repr(v), format!("must be {what}")));
    }
    v.extract::<T>()
        .map_err(|_| SimError::config(name, repr(v), format!("must be {what}")))
}

fn required<'py>(
    d: &Bound<'py, PyDict>,
    key: &str,
    path: &str,
) -> Result<Bound<'py, PyAny>, SimError> {
    get(d, key, path)?
        .ok_or_else(|| SimError::config(format!("{path}.{key}"), "<missing>", "is required"))
}

fn sinusoid_terms(d: &Bound<'_, PyDict>, path: &str) -> Result<Vec<Sinusoid>, SimError> {
    let name = format!("{path}.terms");
    let what = "a sequence of (axis, amplitude_m_s, omega_rad_s, phase_rad)";
    let list = items(&required(d, "terms", path)?, &name, what)?;
    if list.len() > MAX_SINUSOIDS {
        return Err(SimError::config(
            &name,
            list.len(),
            format!("at most {MAX_SINUSOIDS} terms"),
        ));
    }
    let mut terms = Vec::with_capacity(list.len());
    for (k, t) in list.iter().enumerate() {
        let tn = format!("{name}[{k}]");
        let parts = items(t, &tn, "(axis, amplitude_m_s, omega_rad_s, phase_rad)")?;
        if parts.len() != 4 {
            return Err(SimError::config(
                &tn,
                repr(t),
                "must have 4 entries: (axis, amplitude_m_s, omega_rad_s, phase_rad)",
            ));
        }
        let axis = number(&parts[0], &format!("{tn}.axis"))?;
        if !(axis == 0.0 || axis == 1.0 || axis == 2.0) {
            return Err(SimError::config(
                format!("{tn}.axis"),
                axis,
                "must be 0 (north), 1 (east) or 2 (down)",
            ));
        }
        terms.push(Sinusoid {
            axis: axis as usize,
            amplitude_m_s: number(&parts[1], &format!("{tn}.amplitude_m_s"))?,
            omega_rad_s: number(&parts[2], &format!("{tn}.omega_rad_s"))?,
            phase_rad: number(&parts[3], &format!("{tn}.phase_rad"))?,
        });
    }
    Ok(terms)
}

fn dryden(d: &Bound<'_, PyDict>, path: &str) -> Result<DrydenConfig, SimError> {
    Ok(DrydenConfig {
        sigma_m_s: arr_at::<3>(d, "sigma_m_s", path)?,
        length_m: arr_at::<3>(d, "length_m", path)?,
        v_ref_m_s: number(
            &required(d, "v_ref_m_s", path)?,
            &format!("{path}.v_ref_m_s"),
        )?,
        seed: integer::<u64>(
            &required(d, "seed", path)?,
            &format!("{path}.seed"),
            "an integer in [0, 2^64)",
        )?,
        n_per_axis: integer::<usize>(
            &required(d, "n_per_axis", path)?,
            &format!("{path}.n_per_axis"),
            "a positive integer",
        )?,
        band_v_per_l: arr_at::<2>(d, "band_v_per_l", path)?,
    })
}

/// The wind dict -> a [`WindConfig`] (validated when the [`Wind`] is built).
pub fn wind_config(d: &Bound<'_, PyDict>) -> Result<WindConfig, SimError> {
    let p = "wind";
    let turbulence = match get(d, "turbulence", p)? {
        None => Turbulence::None,
        Some(v) => {
            let t = v.cast_into::<PyDict>().map_err(|e| {
                SimError::config(
                    "wind.turbulence",
                    repr(e.into_inner().as_any()),
                    "must be a dict or None",
                )
            })?;
            let tp = "wind.turbulence";
            let kind = required(&t, "kind", tp)?;
            match kind.extract::<String>().as_deref() {
                Ok("sinusoids") => Turbulence::Sinusoids(sinusoid_terms(&t, tp)?),
                Ok("dryden") => Turbulence::Dryden(dryden(&t, tp)?),
                _ => {
                    return Err(SimError::config(
                        "wind.turbulence.kind",
                        repr(&kind),
                        "must be \"sinusoids\" or \"dryden\"",
                    ))
                }
            }
        }
    };
    let v3 = |a: [f64; 3]| Vec3::new(a[0], a[1], a[2]);
    Ok(WindConfig {
        mean_m_s: v3(arr_at::<3>(d, "mean_m_s", p)?),
        shear_per_m: v3(arr_at::<3>(d, "shear_per_m", p)?),
        h_ref_m: f64_at(d, "h_ref_m", p)?,
        turbulence,
    })
}

/// The wind dict -> a validated [`Wind`] (the Dryden turbulence realised).
pub fn wind(d: &Bound<'_, PyDict>) -> Result<Wind, SimError> {
    Wind::new(&wind_config(d)?)
}

fn guarded<T>(py: Python<'_>, f: impl FnOnce() -> Result<T, SimError>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(to_pyerr(py, &e)),
        Err(p) => Err(internal(py, &panic_text(p.as_ref()))),
    }
}

/// Validate an actuator dict in the core (raises `ConfigurationError`).
#[pyfunction]
pub fn check_actuators(config: &Bound<'_, PyDict>) -> PyResult<()> {
    guarded(config.py(), || {
        Actuators::new(actuators(config)?).map(|_| ())
    })
}

/// The turbulence of a wind dict as explicit sinusoids on NED axes:
/// `[(axis, amplitude_m_s, omega_rad_s, phase_rad), ...]` with
/// `w_turb,axis(t) += amplitude sin(omega t + phase)` (empty without turbulence).
#[pyfunction]
pub fn dryden_sinusoids(wind_config: &Bound<'_, PyDict>) -> PyResult<Vec<(usize, f64, f64, f64)>> {
    guarded(wind_config.py(), || {
        let w = wind(wind_config)?;
        Ok(w.turbulence()
            .map(|s| s.ned_terms())
            .unwrap_or_default()
            .iter()
            .map(|t| (t.axis, t.amplitude_m_s, t.omega_rad_s, t.phase_rad))
            .collect())
    })
}

/// Two (n, 3) arrays.
type ArrayPair<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

/// The wind `w(t, zeta)` and its rate along the path `wdot` (each an (n, 3) array, NED) at
/// the times `t_s` for the position `zeta_m` and ground velocity `zetadot_m_s`, exactly
/// evaluated.
#[pyfunction]
pub fn wind_eval<'py>(
    wind_config: &Bound<'py, PyDict>,
    t_s: Vec<f64>,
    zeta_m: [f64; 3],
    zetadot_m_s: [f64; 3],
) -> PyResult<ArrayPair<'py>> {
    let py = wind_config.py();
    let w = guarded(py, || wind(wind_config))?;
    let (z, zd) = (Vec3::from(zeta_m), Vec3::from(zetadot_m_s));
    let n = t_s.len();
    let (mut vel, mut rate) = (Vec::with_capacity(3 * n), Vec::with_capacity(3 * n));
    for &t in &t_s {
        let turb = w.turbulence_at(t);
        vel.extend_from_slice(w.velocity(&turb, &z).as_slice());
        rate.extend_from_slice(w.rate(&turb, &zd).as_slice());
    }
    Ok((
        PyArray1::from_vec(py, vel).reshape([n, 3])?,
        PyArray1::from_vec(py, rate).reshape([n, 3])?,
    ))
}
