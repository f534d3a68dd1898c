//! Parsing of the configuration dict (built by `stratotrack.scenario.Scenario.to_config`) into
//! the core [`Scenario`]. Every failure is a [`SimError::Config`] naming the dotted path of the
//! offending entry (`plant.rho_kg_m3`, `controller.k_p`, ...), its value and why it is wrong.

use std::sync::Arc;

use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::actuation::Actuators;
use crate::control::{AdaptiveGains, CeDamping, CeGains, PidGains, PidMode};
use crate::error::SimError;
use crate::params::AirshipParams;
use crate::reference::fourier::MAX_TERMS;
use crate::reference::{AttitudeMode, Fourier, Helix, Line, Term, Trajectory};
use crate::scenario::{ControllerConfig, InitialState, Limits, Scenario};
use crate::{Vec3, Vec6, Vec8};

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

fn repr(v: &Bound<'_, PyAny>) -> String {
    v.repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "<unprintable>".into())
}

fn item<'py>(d: &Bound<'py, PyDict>, key: &str, path: &str) -> Result<Bound<'py, PyAny>, SimError> {
    match d.get_item(key) {
        Ok(Some(v)) => Ok(v),
        Ok(None) => Err(SimError::config(
            join(path, key),
            "<missing>",
            "is required",
        )),
        Err(e) => Err(SimError::config(join(path, key), "<error>", e.to_string())),
    }
}

fn number(v: &Bound<'_, PyAny>, name: &str) -> Result<f64, SimError> {
    if v.is_instance_of::<pyo3::types::PyString>() {
        return Err(SimError::config(
            name,
            repr(v),
            "must be a real number, not a string",
        ));
    }
    v.extract::<f64>()
        .map_err(|_| SimError::config(name, repr(v), "must be a real number"))
}

pub fn f64_at(d: &Bound<'_, PyDict>, key: &str, path: &str) -> Result<f64, SimError> {
    number(&item(d, key, path)?, &join(path, key))
}

pub fn arr_at<const K: usize>(
    d: &Bound<'_, PyDict>,
    key: &str,
    path: &str,
) -> Result<[f64; K], SimError> {
    let name = join(path, key);
    let v = item(d, key, path)?;
    let seq = seq(&v, &name, &format!("a sequence of {K} numbers"))?;
    if seq.len() != K {
        return Err(SimError::config(
            &name,
            repr(&v),
            format!("must have exactly {K} entries, got {}", seq.len()),
        ));
    }
    let mut out = [0.0; K];
    for (i, x) in seq.iter().enumerate() {
        out[i] = number(x, &format!("{name}[{i}]"))?;
    }
    Ok(out)
}

fn dict_at<'py>(
    d: &Bound<'py, PyDict>,
    key: &str,
    path: &str,
) -> Result<Bound<'py, PyDict>, SimError> {
    let v = item(d, key, path)?;
    v.cast_into::<PyDict>().map_err(|e| {
        SimError::config(
            join(path, key),
            repr(e.into_inner().as_any()),
            "must be a dict",
        )
    })
}

/// An optional sub-dict: absent or `None` is `None`.
fn optional_dict<'py>(
    d: &Bound<'py, PyDict>,
    key: &str,
) -> Result<Option<Bound<'py, PyDict>>, SimError> {
    match d.get_item(key) {
        Ok(None) => Ok(None),
        Ok(Some(v)) if v.is_none() => Ok(None),
        Ok(Some(_)) => dict_at(d, key, "").map(Some),
        Err(e) => Err(SimError::config(key, "<error>", e.to_string())),
    }
}

fn str_at(d: &Bound<'_, PyDict>, key: &str, path: &str) -> Result<String, SimError> {
    let v = item(d, key, path)?;
    v.extract::<String>()
        .map_err(|_| SimError::config(join(path, key), repr(&v), "must be a string"))
}

fn bool_at(d: &Bound<'_, PyDict>, key: &str, path: &str) -> Result<bool, SimError> {
    let v = item(d, key, path)?;
    v.extract::<bool>()
        .map_err(|_| SimError::config(join(path, key), repr(&v), "must be True or False"))
}

fn vec3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

/// Airship parameters (field names as in [`AirshipParams`]).
pub fn airship(d: &Bound<'_, PyDict>, path: &str) -> Result<AirshipParams, SimError> {
    let f = |k: &str| f64_at(d, k, path);
    let p = AirshipParams {
        mass_kg: f("mass_kg")?,
        volume_m3: f("volume_m3")?,
        rho_kg_m3: f("rho_kg_m3")?,
        x_g_m: f("x_g_m")?,
        z_g_m: f("z_g_m")?,
        x_p_m: f("x_p_m")?,
        y_p_m: f("y_p_m")?,
        z_p_m: f("z_p_m")?,
        i_x_kg_m2: f("i_x_kg_m2")?,
        i_y_kg_m2: f("i_y_kg_m2")?,
        i_z_kg_m2: f("i_z_kg_m2")?,
        i_xz_kg_m2: f("i_xz_kg_m2")?,
        xi_rad: f("xi_rad")?,
        k: arr_at::<3>(d, "k", path)?,
        c_l1: f("c_l1")?,
        c_m: arr_at::<4>(d, "c_m", path)?,
        c_n: arr_at::<4>(d, "c_n", path)?,
        c_x: arr_at::<2>(d, "c_x", path)?,
        c_y: arr_at::<4>(d, "c_y", path)?,
        c_z: arr_at::<4>(d, "c_z", path)?,
        g_m_s2: f("g_m_s2")?,
    };
    p.validate(path)?;
    Ok(p)
}

fn seq<'py>(
    v: &Bound<'py, PyAny>,
    name: &str,
    what: &str,
) -> Result<Vec<Bound<'py, PyAny>>, SimError> {
    v.try_iter()
        .and_then(|it| it.collect::<PyResult<Vec<_>>>())
        .map_err(|_| SimError::config(name, repr(v), format!("must be {what}")))
}

/// `{"kind": "fourier", "offset_m", "velocity_m_s", "terms": [(axis, amplitude_m, omega_rad_s, phase_rad), ...]}`.
fn fourier(d: &Bound<'_, PyDict>) -> Result<Arc<dyn Trajectory>, SimError> {
    let path = "trajectory";
    let v = item(d, "terms", path)?;
    let items = seq(
        &v,
        "trajectory.terms",
        "a sequence of (axis, amplitude_m, omega_rad_s, phase_rad)",
    )?;
    if items.len() > MAX_TERMS {
        return Err(SimError::config(
            "trajectory.terms",
            items.len(),
            format!("at most {MAX_TERMS} terms"),
        ));
    }
    let mut terms = Vec::with_capacity(items.len());
    for (k, t) in items.iter().enumerate() {
        let name = format!("trajectory.terms[{k}]");
        let parts = seq(t, &name, "(axis, amplitude_m, omega_rad_s, phase_rad)")?;
        if parts.len() != 4 {
            return Err(SimError::config(
                &name,
                repr(t),
                "must have 4 entries: (axis, amplitude_m, omega_rad_s, phase_rad)",
            ));
        }
        let axis = number(&parts[0], &format!("{name}.axis"))?;
        if !(axis == 0.0 || axis == 1.0 || axis == 2.0) {
            return Err(SimError::config(
                format!("{name}.axis"),
                axis,
                "must be 0 (north), 1 (east) or 2 (down)",
            ));
        }
        terms.push(Term {
            axis: axis as usize,
            amplitude_m: number(&parts[1], &format!("{name}.amplitude_m"))?,
            omega_rad_s: number(&parts[2], &format!("{name}.omega_rad_s"))?,
            phase_rad: number(&parts[3], &format!("{name}.phase_rad"))?,
        });
    }
    Ok(Arc::new(Fourier::new(
        vec3(arr_at::<3>(d, "offset_m", path)?),
        vec3(arr_at::<3>(d, "velocity_m_s", path)?),
        terms,
    )?))
}

fn trajectory(d: &Bound<'_, PyDict>) -> Result<Arc<dyn Trajectory>, SimError> {
    let path = "trajectory";
    match str_at(d, "kind", path)?.as_str() {
        "helix" => Ok(Arc::new(Helix::new(
            f64_at(d, "radius_m", path)?,
            f64_at(d, "rate_rad_s", path)?,
            f64_at(d, "climb_m_s", path)?,
            vec3(arr_at::<3>(d, "center_m", path)?),
            f64_at(d, "phase_rad", path)?,
        )?)),
        "line" => Ok(Arc::new(Line::new(
            vec3(arr_at::<3>(d, "start_m", path)?),
            vec3(arr_at::<3>(d, "velocity_m_s", path)?),
        )?)),
        "fourier" => fourier(d),
        other => Err(SimError::config(
            "trajectory.kind",
            format!("{other:?}"),
            "must be \"helix\", \"line\" or \"fourier\"",
        )),
    }
}

fn controller(d: &Bound<'_, PyDict>) -> Result<ControllerConfig, SimError> {
    let path = "controller";
    match str_at(d, "kind", path)?.as_str() {
        "adaptive" => Ok(ControllerConfig::Adaptive(AdaptiveGains {
            k_p: f64_at(d, "k_p", path)?,
            k_d: f64_at(d, "k_d", path)?,
            k_z: f64_at(d, "k_z", path)?,
            delta: f64_at(d, "delta", path)?,
        })),
        "pid" => Ok(ControllerConfig::Pid(PidGains {
            k_p: Vec6::from(arr_at::<6>(d, "k_p", path)?),
            k_i: Vec6::from(arr_at::<6>(d, "k_i", path)?),
            k_d: Vec6::from(arr_at::<6>(d, "k_d", path)?),
            mode: PidMode::parse(&str_at(d, "mode", path)?).map_err(|e| match e {
                SimError::Config { value, reason, .. } => SimError::Config {
                    param: "controller.mode".into(),
                    value,
                    reason,
                },
                other => other,
            })?,
        })),
        "ce" => Ok(ControllerConfig::Ce(CeGains {
            lambda_per_s: f64_at(d, "lambda_per_s", path)?,
            k_s_per_s: f64_at(d, "k_s_per_s", path)?,
            gamma_per_j: f64_at(d, "gamma_per_j", path)?,
            damping: CeDamping::parse(&str_at(d, "damping", path)?).map_err(|e| match e {
                SimError::Config { value, reason, .. } => SimError::Config {
                    param: "controller.damping".into(),
                    value,
                    reason,
                },
                other => other,
            })?,
        })),
        "open_loop" => Ok(ControllerConfig::OpenLoop {
            u_trim: Vec6::from(arr_at::<6>(d, "u_trim", path)?),
        }),
        other => Err(SimError::config(
            "controller.kind",
            format!("{other:?}"),
            "must be \"adaptive\", \"pid\", \"ce\" or \"open_loop\"",
        )),
    }
}

/// The whole scenario.
pub fn scenario(d: &Bound<'_, PyDict>) -> Result<Scenario, SimError> {
    let plant = airship(&dict_at(d, "plant", "")?, "plant")?;
    let model = airship(&dict_at(d, "model", "")?, "model")?;
    let wind = optional_dict(d, "wind")?
        .map(|w| super::realism::wind(&w))
        .transpose()?;
    let attitude_mode = match str_at(d, "attitude_mode", "")?.as_str() {
        "frenet" => AttitudeMode::Frenet,
        "level" => AttitudeMode::Level,
        // Level along the air-relative path velocity: the known mean wind (zero in still air).
        "air" => AttitudeMode::Air {
            w_mean_m_s: wind.as_ref().map_or_else(Vec3::zeros, |w| w.mean_m_s()),
        },
        other => {
            return Err(SimError::config(
                "attitude_mode",
                format!("{other:?}"),
                "must be \"frenet\", \"level\" or \"air\"",
            ))
        }
    };
    let ini = dict_at(d, "initial", "")?;
    let initial = InitialState {
        gamma_rad: vec3(arr_at::<3>(&ini, "gamma_rad", "initial")?),
        zeta_m: vec3(arr_at::<3>(&ini, "zeta_m", "initial")?),
        omega_rad_s: vec3(arr_at::<3>(&ini, "omega_rad_s", "initial")?),
        upsilon_m_s: vec3(arr_at::<3>(&ini, "upsilon_m_s", "initial")?),
    };
    let lim = dict_at(d, "limits", "")?;
    let limits = Limits {
        max_pitch_rad: f64_at(&lim, "max_pitch_rad", "limits")?,
        min_airspeed_m_s: f64_at(&lim, "min_airspeed_m_s", "limits")?,
        max_rate_rad_s: f64_at(&lim, "max_rate_rad_s", "limits")?,
        max_speed_m_s: f64_at(&lim, "max_speed_m_s", "limits")?,
        max_position_error_m: f64_at(&lim, "max_position_error_m", "limits")?,
    };
    let scn = Scenario {
        plant,
        model,
        trajectory: trajectory(&dict_at(d, "trajectory", "")?)?,
        attitude_mode,
        controller: controller(&dict_at(d, "controller", "")?)?,
        initial,
        theta_hat0: Vec8::from(arr_at::<8>(d, "theta_hat0", "")?),
        munk: bool_at(d, "munk", "")?,
        limits,
        actuators: optional_dict(d, "actuators")?
            .map(|a| Actuators::new(super::realism::actuators(&a)?))
            .transpose()?,
        wind,
    };
    scn.validate()?;
    Ok(scn)
}
