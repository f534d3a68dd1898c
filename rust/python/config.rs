//! The scenario dict (built by `stratotrack.Scenario.to_config`) as derived configuration
//! types, converted into the core [`Scenario`]. Shape and type are read by derived code
//! ([`super::convert`]); ranges are checked where the core builds each value
//! (`AirshipParams::validate`, the trajectories' constructors, `Scenario::validate`). Every
//! failure is a [`SimError::Config`] naming the dotted path (`plant.rho_kg_m3`,
//! `controller.k_p`, `trajectory.terms[0].omega_rad_s`), the value and why.

use std::sync::Arc;

use pyo3::prelude::*;
use serde::Deserialize;

use super::convert::{
    from_py, reals, reason_error, tagged, vec3, Flag, Keyword, Real, Seed, TupleNames, Word,
};
use super::realism::{ActuatorsCfg, WindCfg, WIND_TUPLES};
use crate::actuation::Actuators;
use crate::control::lqr::Mat6x12;
use crate::control::{
    AdaptiveGains, CeDamping, CeGains, ExternalOutput, LqrGains, PidGains, PidMode,
};
use crate::error::SimError;
use crate::params::AirshipParams;
use crate::reference::fourier::MAX_TERMS;
use crate::reference::{AttitudeMode, Fourier, Helix, Line, Term, Trajectory};
use crate::scenario::{ControllerConfig, InitialState, Limits, Scenario};
use crate::simulator::sensors::{Sensors, CHANNELS, MAX_DELAY};
use crate::{Mat6, Vec3, Vec6, Vec8};

/// Declare a configuration struct whose fields convert one by one (`Into`) into the core
/// struct of the same field names.
macro_rules! mirror {
    ($(#[$m:meta])* $name:ident => $core:path { $($field:ident : $ty:ty),+ $(,)? }) => {
        $(#[$m])*
        #[derive(Deserialize)]
        pub struct $name { $(pub $field: $ty),+ }

        impl From<$name> for $core {
            fn from(c: $name) -> Self {
                Self { $($field: Conv::conv(c.$field)),+ }
            }
        }
    };
}

/// The conversions of the leaf types into the core's field types.
trait Conv<T> {
    fn conv(self) -> T;
}
impl Conv<f64> for Real {
    fn conv(self) -> f64 {
        self.0
    }
}
impl<const K: usize> Conv<[f64; K]> for [Real; K] {
    fn conv(self) -> [f64; K] {
        reals(self)
    }
}
impl Conv<Vec3> for [Real; 3] {
    fn conv(self) -> Vec3 {
        vec3(self)
    }
}
impl Conv<Vec6> for [Real; 6] {
    fn conv(self) -> Vec6 {
        Vec6::from(reals(self))
    }
}
impl Conv<Mat6x12> for [[Real; 12]; 6] {
    fn conv(self) -> Mat6x12 {
        Mat6x12::from_fn(|i, j| self[i][j].0)
    }
}
impl Conv<Mat6> for [[Real; 6]; 6] {
    fn conv(self) -> Mat6 {
        Mat6::from_fn(|i, j| self[i][j].0)
    }
}
impl<T> Conv<T> for Word<T> {
    fn conv(self) -> T {
        self.0
    }
}

impl Keyword for PidMode {
    fn parse_keyword(s: &str) -> Result<Self, SimError> {
        PidMode::parse(s)
    }
}
impl Keyword for CeDamping {
    fn parse_keyword(s: &str) -> Result<Self, SimError> {
        CeDamping::parse(s)
    }
}

mirror! {
    /// Airship parameters (field names as in [`AirshipParams`]).
    AirshipCfg => AirshipParams {
        mass_kg: Real, volume_m3: Real, rho_kg_m3: Real,
        x_g_m: Real, z_g_m: Real, x_p_m: Real, y_p_m: Real, z_p_m: Real,
        i_x_kg_m2: Real, i_y_kg_m2: Real, i_z_kg_m2: Real, i_xz_kg_m2: Real,
        xi_rad: Real, k: [Real; 3], c_l1: Real, c_m: [Real; 4], c_n: [Real; 4],
        c_x: [Real; 2], c_y: [Real; 4], c_z: [Real; 4], g_m_s2: Real,
    }
}

mirror! { AdaptiveCfg => AdaptiveGains { k_p: Real, k_d: Real, k_z: Real, delta: Real } }
mirror! { PidCfg => PidGains { k_p: [Real; 6], k_i: [Real; 6], k_d: [Real; 6], mode: Word<PidMode> } }
mirror! {
    CeCfg => CeGains { lambda_per_s: Real, k_s_per_s: Real, gamma_per_j: Real, damping: Word<CeDamping> }
}
mirror! {
    LqrCfg => LqrGains { k: [[Real; 12]; 6], k_i: [[Real; 6]; 6], u_ff: [Real; 6], gamma_0: [Real; 3] }
}
mirror! {
    InitialCfg => InitialState {
        gamma_rad: [Real; 3], zeta_m: [Real; 3], omega_rad_s: [Real; 3], upsilon_m_s: [Real; 3],
    }
}
mirror! {
    LimitsCfg => Limits {
        max_pitch_rad: Real, min_airspeed_m_s: Real, max_rate_rad_s: Real, max_speed_m_s: Real,
        max_position_error_m: Real,
    }
}

#[derive(Deserialize)]
pub struct OpenLoopCfg {
    pub u_trim: [Real; 6],
}

/// `{"kind": "external", "output": "tau" | "u" | "actuators", "initial": [6 numbers]}`.
#[derive(Deserialize)]
pub struct ExternalCfg {
    pub output: Word<ExternalOutput>,
    pub initial: [Real; 6],
}

impl Keyword for ExternalOutput {
    fn parse_keyword(s: &str) -> Result<Self, SimError> {
        ExternalOutput::parse(s)
    }
}

tagged! {
    /// `controller`: `{"kind": "adaptive" | "pid" | "ce" | "open_loop" | "external" | "lqr", gains...}`
    /// (the LQR's 114 gains make its variant large: read once per run).
    #[allow(clippy::large_enum_variant)]
    pub enum ControllerCfg {
        "adaptive" => Adaptive(AdaptiveCfg),
        "pid" => Pid(PidCfg),
        "ce" => Ce(CeCfg),
        "open_loop" => OpenLoop(OpenLoopCfg),
        "external" => External(ExternalCfg),
        "lqr" => Lqr(LqrCfg),
    }
}

impl From<ControllerCfg> for ControllerConfig {
    fn from(c: ControllerCfg) -> Self {
        match c {
            ControllerCfg::Adaptive(g) => ControllerConfig::Adaptive(g.into()),
            ControllerCfg::Pid(g) => ControllerConfig::Pid(g.into()),
            ControllerCfg::Ce(g) => ControllerConfig::Ce(g.into()),
            ControllerCfg::OpenLoop(g) => ControllerConfig::OpenLoop {
                u_trim: g.u_trim.conv(),
            },
            ControllerCfg::External(g) => ControllerConfig::External {
                output: g.output.conv(),
                initial: g.initial.conv(),
            },
            ControllerCfg::Lqr(g) => ControllerConfig::Lqr(g.into()),
        }
    }
}

#[derive(Deserialize)]
pub struct HelixCfg {
    radius_m: Real,
    rate_rad_s: Real,
    climb_m_s: Real,
    center_m: [Real; 3],
    phase_rad: Real,
}

#[derive(Deserialize)]
pub struct LineCfg {
    start_m: [Real; 3],
    velocity_m_s: [Real; 3],
}

/// A Fourier term `(axis, amplitude_m, omega_rad_s, phase_rad)`.
type TermCfg = (Axis, Real, Real, Real);

#[derive(Deserialize)]
pub struct FourierCfg {
    offset_m: [Real; 3],
    velocity_m_s: [Real; 3],
    terms: Vec<TermCfg>,
}

tagged! {
    /// `trajectory`: `{"kind": "helix" | "line" | "fourier", ...}`.
    pub enum TrajectoryCfg {
        "helix" => Helix(HelixCfg),
        "line" => Line(LineCfg),
        "fourier" => Fourier(FourierCfg),
    }
}

/// An axis of NED: 0 (north), 1 (east) or 2 (down), given as a number.
#[derive(Clone, Copy)]
pub struct Axis(pub usize);

impl<'de> Deserialize<'de> for Axis {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let Real(a) = Real::deserialize(d)?;
        if a == 0.0 || a == 1.0 || a == 2.0 {
            Ok(Axis(a as usize))
        } else {
            Err(reason_error("must be 0 (north), 1 (east) or 2 (down)"))
        }
    }
}

impl TrajectoryCfg {
    fn build(self) -> Result<Arc<dyn Trajectory>, SimError> {
        Ok(match self {
            TrajectoryCfg::Helix(h) => Arc::new(Helix::new(
                h.radius_m.0,
                h.rate_rad_s.0,
                h.climb_m_s.0,
                vec3(h.center_m),
                h.phase_rad.0,
            )?),
            TrajectoryCfg::Line(l) => Arc::new(Line::new(vec3(l.start_m), vec3(l.velocity_m_s))?),
            TrajectoryCfg::Fourier(f) => {
                if f.terms.len() > MAX_TERMS {
                    return Err(SimError::config(
                        "trajectory.terms",
                        f.terms.len(),
                        format!("at most {MAX_TERMS} terms"),
                    ));
                }
                let terms = f
                    .terms
                    .iter()
                    .map(|(axis, a, w, p)| Term {
                        axis: axis.0,
                        amplitude_m: a.0,
                        omega_rad_s: w.0,
                        phase_rad: p.0,
                    })
                    .collect();
                Arc::new(Fourier::new(vec3(f.offset_m), vec3(f.velocity_m_s), terms)?)
            }
        })
    }
}

/// `attitude_mode`.
#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AttitudeCfg {
    Frenet,
    Level,
    /// Level along the air-relative path velocity (the known mean wind; zero in still air).
    Air,
}

/// The whole scenario dict.
#[derive(Deserialize)]
pub struct ScenarioCfg {
    plant: AirshipCfg,
    model: AirshipCfg,
    trajectory: TrajectoryCfg,
    attitude_mode: AttitudeCfg,
    controller: ControllerCfg,
    initial: InitialCfg,
    theta_hat0: [Real; 8],
    munk: Flag,
    limits: LimitsCfg,
    #[serde(default)]
    actuators: Option<ActuatorsCfg>,
    #[serde(default)]
    wind: Option<WindCfg>,
    #[serde(default)]
    sample_period_s: Option<Real>,
    #[serde(default)]
    sensors: Option<SensorsCfg>,
}

/// `sensors`: per channel (docs of `crate::simulator::sensors`) noise sigma, bias and delay
/// (whole samples), and the seed.
#[derive(Deserialize)]
pub struct SensorsCfg {
    sigma: [Real; CHANNELS],
    bias: [Real; CHANNELS],
    delay: [Real; CHANNELS],
    seed: Seed,
}

impl SensorsCfg {
    fn build(self) -> Result<Sensors, SimError> {
        let mut delay = [0usize; CHANNELS];
        for (c, d) in self.delay.iter().enumerate() {
            let v = d.0;
            if !(v >= 0.0 && v.fract() == 0.0 && v <= MAX_DELAY as f64) {
                return Err(SimError::config(
                    format!("sensors.delay[{c}]"),
                    v,
                    format!("must be a whole number of samples in [0, {MAX_DELAY}]"),
                ));
            }
            delay[c] = v as usize;
        }
        Ok(Sensors {
            sigma: reals(self.sigma),
            bias: reals(self.bias),
            delay,
            seed: self.seed.0,
        })
    }
}

/// Tuples named in the scenario dict's lists.
const SCENARIO_TUPLES: TupleNames = &[
    (
        "trajectory.terms",
        &["axis", "amplitude_m", "omega_rad_s", "phase_rad"],
    ),
    WIND_TUPLES[0],
];

/// Airship parameters read from `obj` (at `path`) and validated.
pub fn airship(obj: &Bound<'_, PyAny>, path: &str) -> Result<AirshipParams, SimError> {
    let p: AirshipParams = from_py::<AirshipCfg>(obj, path, &[])?.into();
    p.validate(path)?;
    Ok(p)
}

/// The whole scenario, validated.
pub fn scenario(obj: &Bound<'_, PyAny>) -> Result<Scenario, SimError> {
    let cfg: ScenarioCfg = from_py(obj, "", SCENARIO_TUPLES)?;
    let plant: AirshipParams = cfg.plant.into();
    plant.validate("plant")?;
    let model: AirshipParams = cfg.model.into();
    model.validate("model")?;
    let wind = cfg.wind.map(WindCfg::build).transpose()?;
    let attitude_mode = match cfg.attitude_mode {
        AttitudeCfg::Frenet => AttitudeMode::Frenet,
        AttitudeCfg::Level => AttitudeMode::Level,
        AttitudeCfg::Air => AttitudeMode::Air {
            w_mean_m_s: wind.as_ref().map_or_else(Vec3::zeros, |w| w.mean_m_s()),
        },
    };
    let scn = Scenario {
        plant,
        model,
        trajectory: cfg.trajectory.build()?,
        attitude_mode,
        controller: cfg.controller.into(),
        initial: cfg.initial.into(),
        theta_hat0: Vec8::from(reals(cfg.theta_hat0)),
        munk: cfg.munk.0,
        limits: cfg.limits.into(),
        actuators: cfg
            .actuators
            .map(|a| Actuators::new(a.build()?))
            .transpose()?,
        wind,
        sample_period_s: cfg.sample_period_s.map(|r| r.0),
        sensors: cfg.sensors.map(SensorsCfg::build).transpose()?,
    };
    scn.validate()?;
    Ok(scn)
}
