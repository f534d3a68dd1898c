//! The actuator and wind dicts (built by `stratotrack.realism`: `Actuators.to_config`,
//! `Wind.to_config`) as derived configuration types ([`super::convert`]), converted into
//! [`ActuatorConfig`] and [`WindConfig`], and the functions that expose the wind to Python
//! (`dryden_sinusoids`, `wind_eval`) and validate the actuators (`check_actuators`). Every
//! failure is a [`SimError::Config`] naming the dotted path (`actuators.thrust_lag_s`,
//! `wind.turbulence.sigma_m_s[1]`, ...).
//!
//! Dict layout:
//! * actuators: `thrust_max_n`, `vectoring_range_rad` (`[lo, hi]`), `rudder_max_rad`,
//!   `elevator_max_rad`, `{thrust,vectoring,rudder,elevator}_lag_s`, `thrust_rate_n_s`,
//!   `{vectoring,rudder,elevator}_rate_rad_s` (each a number, or `None`/absent = unset) and
//!   `adapt_when_saturated` (`"continue"` | `"freeze"`, absent = continue);
//! * wind: `mean_m_s`, `shear_per_m` (3 numbers each, NED), `h_ref_m`, `turbulence`: `None`,
//!   `{"kind": "sinusoids", "terms": [(axis, amplitude_m_s, omega_rad_s, phase_rad), ...]}` or
//!   `{"kind": "dryden", "sigma_m_s": [u, v, w], "length_m": [u, v, w], "v_ref_m_s", "seed",
//!   "n_per_axis", "band_v_per_l": [lo, hi], "hull_length_m"}`.

use std::panic::{catch_unwind, AssertUnwindSafe};

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use serde::Deserialize;

use super::config::Axis;
use super::convert::{from_py, reals, tagged, vec3, Count, Keyword, Real, Seed, TupleNames, Word};
use super::errors::{internal, panic_text, to_pyerr};
use crate::actuation::{
    ActuatorConfig, Actuators, AdaptWhenSaturated, ChannelDynamics, VectoringRange,
};
use crate::environment::{DrydenConfig, Sinusoid, Turbulence, Wind, WindConfig, MAX_SINUSOIDS};
use crate::error::SimError;
use crate::Vec3;

impl Keyword for AdaptWhenSaturated {
    fn parse_keyword(s: &str) -> Result<Self, SimError> {
        AdaptWhenSaturated::parse(s)
    }
}

/// The actuator dict: every entry optional (absent or `None` = unset).
#[derive(Default, Deserialize)]
#[serde(default)]
pub struct ActuatorsCfg {
    thrust_max_n: Option<Real>,
    vectoring_range_rad: Option<[Real; 2]>,
    rudder_max_rad: Option<Real>,
    elevator_max_rad: Option<Real>,
    thrust_lag_s: Option<Real>,
    thrust_rate_n_s: Option<Real>,
    vectoring_lag_s: Option<Real>,
    vectoring_rate_rad_s: Option<Real>,
    rudder_lag_s: Option<Real>,
    rudder_rate_rad_s: Option<Real>,
    elevator_lag_s: Option<Real>,
    elevator_rate_rad_s: Option<Real>,
    adapt_when_saturated: Option<Word<AdaptWhenSaturated>>,
}

fn num(x: Option<Real>) -> Option<f64> {
    x.map(|r| r.0)
}

fn channel(lag_s: Option<Real>, rate: Option<Real>) -> ChannelDynamics {
    ChannelDynamics {
        lag_s: num(lag_s),
        rate: num(rate),
    }
}

impl ActuatorsCfg {
    /// The validated [`ActuatorConfig`].
    pub fn build(self) -> Result<ActuatorConfig, SimError> {
        let cfg = ActuatorConfig {
            thrust_max_n: num(self.thrust_max_n),
            vectoring: match self.vectoring_range_rad {
                None => VectoringRange::WholeCircle,
                Some([lo, hi]) => VectoringRange::Arc {
                    min_rad: lo.0,
                    max_rad: hi.0,
                },
            },
            rudder_max_rad: num(self.rudder_max_rad),
            elevator_max_rad: num(self.elevator_max_rad),
            thrust: channel(self.thrust_lag_s, self.thrust_rate_n_s),
            vectoring_dynamics: channel(self.vectoring_lag_s, self.vectoring_rate_rad_s),
            rudder: channel(self.rudder_lag_s, self.rudder_rate_rad_s),
            elevator: channel(self.elevator_lag_s, self.elevator_rate_rad_s),
            adapt_when_saturated: self
                .adapt_when_saturated
                .map_or(AdaptWhenSaturated::Continue, |w| w.0),
        };
        cfg.validate()?;
        Ok(cfg)
    }
}

/// A turbulence sinusoid `(axis, amplitude_m_s, omega_rad_s, phase_rad)`.
type SinusoidCfg = (Axis, Real, Real, Real);

#[derive(Deserialize)]
pub struct SinusoidsCfg {
    terms: Vec<SinusoidCfg>,
}

#[derive(Deserialize)]
pub struct DrydenCfg {
    sigma_m_s: [Real; 3],
    length_m: [Real; 3],
    v_ref_m_s: Real,
    seed: Seed,
    n_per_axis: Count,
    band_v_per_l: [Real; 2],
    hull_length_m: Real,
}

tagged! {
    /// `wind.turbulence`: `{"kind": "sinusoids" | "dryden", ...}` (or `None`).
    pub enum TurbulenceCfg {
        "sinusoids" => Sinusoids(SinusoidsCfg),
        "dryden" => Dryden(DrydenCfg),
    }
}

/// The wind dict.
#[derive(Deserialize)]
pub struct WindCfg {
    mean_m_s: [Real; 3],
    shear_per_m: [Real; 3],
    h_ref_m: Real,
    #[serde(default)]
    turbulence: Option<TurbulenceCfg>,
}

/// Tuples named in the wind dict's lists.
pub const WIND_TUPLES: TupleNames = &[(
    "wind.turbulence.terms",
    &["axis", "amplitude_m_s", "omega_rad_s", "phase_rad"],
)];

impl WindCfg {
    /// The [`WindConfig`] (validated when the [`Wind`] is built).
    pub fn config(self) -> Result<WindConfig, SimError> {
        let turbulence = match self.turbulence {
            None => Turbulence::None,
            Some(TurbulenceCfg::Sinusoids(s)) => {
                if s.terms.len() > MAX_SINUSOIDS {
                    return Err(SimError::config(
                        "wind.turbulence.terms",
                        s.terms.len(),
                        format!("at most {MAX_SINUSOIDS} terms"),
                    ));
                }
                Turbulence::Sinusoids(
                    s.terms
                        .iter()
                        .map(|(axis, a, w, p)| Sinusoid {
                            axis: axis.0,
                            amplitude_m_s: a.0,
                            omega_rad_s: w.0,
                            phase_rad: p.0,
                        })
                        .collect(),
                )
            }
            Some(TurbulenceCfg::Dryden(d)) => Turbulence::Dryden(DrydenConfig {
                sigma_m_s: reals(d.sigma_m_s),
                length_m: reals(d.length_m),
                v_ref_m_s: d.v_ref_m_s.0,
                seed: d.seed.0,
                n_per_axis: d.n_per_axis.0,
                band_v_per_l: reals(d.band_v_per_l),
                hull_length_m: d.hull_length_m.0,
            }),
        };
        Ok(WindConfig {
            mean_m_s: vec3(self.mean_m_s),
            shear_per_m: vec3(self.shear_per_m),
            h_ref_m: self.h_ref_m.0,
            turbulence,
        })
    }

    /// The validated [`Wind`] (the Dryden turbulence realised).
    pub fn build(self) -> Result<Wind, SimError> {
        Wind::new(&self.config()?)
    }
}

/// The actuator dict -> a validated [`ActuatorConfig`].
pub fn actuators(obj: &Bound<'_, PyAny>) -> Result<ActuatorConfig, SimError> {
    from_py::<ActuatorsCfg>(obj, "actuators", &[])?.build()
}

/// The wind dict -> a validated [`Wind`].
pub fn wind(obj: &Bound<'_, PyAny>) -> Result<Wind, SimError> {
    from_py::<WindCfg>(obj, "wind", WIND_TUPLES)?.build()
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
pub fn check_actuators(config: &Bound<'_, PyAny>) -> PyResult<()> {
    guarded(config.py(), || {
        Actuators::new(actuators(config)?).map(|_| ())
    })
}

/// The turbulence of a wind dict as explicit sinusoids on NED axes:
/// `[(axis, amplitude_m_s, omega_rad_s, phase_rad), ...]` with
/// `w_turb,axis(t) += amplitude sin(omega t + phase)` (empty without turbulence).
#[pyfunction]
pub fn dryden_sinusoids(wind_config: &Bound<'_, PyAny>) -> PyResult<Vec<(usize, f64, f64, f64)>> {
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
    wind_config: &Bound<'py, PyAny>,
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
