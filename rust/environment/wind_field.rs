//! The wind field `w(t, zeta) = w_mean + w_shear (h - h_ref) + w_turb(t)`, `h = -zeta_D`
//! (docs/model.md section 11): NED, m/s, evaluated at the centre of volume.
//!
//! Its rate of change along the path is `wdot = dw/dt + (dw/dzeta) zetadot
//! = dw_turb/dt - w_shear zetadot_D`. The time part (the turbulence and its derivative) comes
//! as a [`TurbSample`], exact ([`Wind::turbulence_at`]) or from the fixed-step
//! [`TurbulenceStepper`] ([`Wind::stepper`]); [`Wind::velocity`] and [`Wind::rate`] add the
//! mean and the shear at the state (a few flops, `#[inline]`).
//!
//! Use in a fixed-step RK4 loop (no allocation per step):
//!
//! ```
//! # use stratotrack::environment::*;
//! # use stratotrack::Vec3;
//! let wind = Wind::new(&WindConfig {
//!     mean_m_s: Vec3::new(5.0, 0.0, 0.0),
//!     turbulence: Turbulence::Dryden(DrydenConfig::stratosphere(12.0)),
//!     ..WindConfig::default()
//! })
//! .unwrap();
//! let dt = 0.01;
//! let mut turb = wind.stepper(0.0, 0.5 * dt).unwrap().expect("has turbulence");
//! for _step in 0..10 {
//!     let at_t = turb.current(); // the stage at t (stage 1)
//!     let (at_half, at_full) = turb.advance2(); // t + h/2 (stages 2, 3) and t + h (stage 4)
//!     // In each stage's right-hand side, with the stage's zeta and zetadot:
//!     let (zeta, zetadot) = (Vec3::new(0.0, 0.0, -20_000.0), Vec3::new(10.0, 0.0, 0.0));
//!     let w = wind.velocity(&at_half, &zeta);
//!     let wdot = wind.rate(&at_half, &zetadot);
//!     # let _ = (at_t, at_full, w, wdot);
//! }
//! ```

use super::dryden::DrydenConfig;
use super::sinusoids::{Sinusoid, SinusoidSet, TurbSample};
use super::turbulence_stepper::TurbulenceStepper;
use crate::error::{check_finite, SimError};
use crate::Vec3;

/// The turbulence part of a wind configuration.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Turbulence {
    #[default]
    None,
    /// Explicit terms on NED axes (a replayable gust).
    Sinusoids(Vec<Sinusoid>),
    /// The seeded Dryden realisation.
    Dryden(DrydenConfig),
}

#[derive(Debug, Clone, PartialEq)]
pub struct WindConfig {
    /// `w_mean` (m/s, NED).
    pub mean_m_s: Vec3,
    /// `w_shear`: change of the wind per metre of altitude (m/s per m, NED components).
    pub shear_per_m: Vec3,
    /// `h_ref` (m of altitude, `h = -zeta_D`) around which the shear acts.
    pub h_ref_m: f64,
    pub turbulence: Turbulence,
}

impl Default for WindConfig {
    /// Still air (shear reference at the paper's altitude, 20 km).
    fn default() -> Self {
        WindConfig {
            mean_m_s: Vec3::zeros(),
            shear_per_m: Vec3::zeros(),
            h_ref_m: 20_000.0,
            turbulence: Turbulence::None,
        }
    }
}

/// The validated wind, with the turbulence realised.
#[derive(Debug, Clone, PartialEq)]
pub struct Wind {
    mean_m_s: Vec3,
    shear_per_m: Vec3,
    h_ref_m: f64,
    turbulence: Option<SinusoidSet>,
}

impl Wind {
    /// Validate (errors name `wind.<field>`) and realise the turbulence.
    pub fn new(cfg: &WindConfig) -> Result<Self, SimError> {
        for i in 0..3 {
            check_finite(&format!("wind.mean_m_s[{i}]"), cfg.mean_m_s[i])?;
            check_finite(&format!("wind.shear_per_m[{i}]"), cfg.shear_per_m[i])?;
        }
        check_finite("wind.h_ref_m", cfg.h_ref_m)?;
        let turbulence = match &cfg.turbulence {
            Turbulence::None => None,
            Turbulence::Sinusoids(terms) => {
                Some(SinusoidSet::ned(terms.clone(), "wind.turbulence.terms")?)
            }
            Turbulence::Dryden(d) => {
                d.validate()?;
                Some(d.realise(&cfg.mean_m_s))
            }
        };
        Ok(Wind {
            mean_m_s: cfg.mean_m_s,
            shear_per_m: cfg.shear_per_m,
            h_ref_m: cfg.h_ref_m,
            turbulence: turbulence.filter(|s| !s.is_empty()),
        })
    }

    /// Zero mean, zero shear, no turbulence: the still-air plant applies.
    pub fn is_still_air(&self) -> bool {
        self.mean_m_s == Vec3::zeros()
            && self.shear_per_m == Vec3::zeros()
            && self.turbulence.is_none()
    }

    /// Constant in time and space (no shear, no turbulence).
    pub fn is_uniform_constant(&self) -> bool {
        self.shear_per_m == Vec3::zeros() && self.turbulence.is_none()
    }

    pub fn mean_m_s(&self) -> Vec3 {
        self.mean_m_s
    }

    pub fn shear_per_m(&self) -> Vec3 {
        self.shear_per_m
    }

    pub fn h_ref_m(&self) -> f64 {
        self.h_ref_m
    }

    /// The realised turbulence (`None` without one).
    pub fn turbulence(&self) -> Option<&SinusoidSet> {
        self.turbulence.as_ref()
    }

    /// The turbulence at `t_s`, exactly evaluated (zero without turbulence).
    pub fn turbulence_at(&self, t_s: f64) -> TurbSample {
        self.turbulence
            .as_ref()
            .map_or(TurbSample::default(), |s| s.eval(t_s))
    }

    /// A fixed-step evaluator of the turbulence from `t0_s` by half steps `half_step_s`
    /// (`None` without turbulence: use `TurbSample::default()`).
    pub fn stepper(
        &self,
        t0_s: f64,
        half_step_s: f64,
    ) -> Result<Option<TurbulenceStepper>, SimError> {
        self.turbulence
            .as_ref()
            .map(|s| {
                TurbulenceStepper::new(
                    s,
                    t0_s,
                    half_step_s,
                    super::turbulence_stepper::DEFAULT_RESYNC_EVERY,
                )
            })
            .transpose()
    }

    /// `w(t, zeta)` (m/s, NED) from the turbulence sample at `t` and the position `zeta_m`.
    #[inline(always)]
    pub fn velocity(&self, turb: &TurbSample, zeta_m: &Vec3) -> Vec3 {
        let dh = -zeta_m.z - self.h_ref_m;
        self.mean_m_s + self.shear_per_m * dh + turb.w_m_s
    }

    /// `wdot = dw/dt + (dw/dzeta) zetadot` (m/s^2, NED) along the path with ground velocity
    /// `zetadot_m_s`.
    #[inline(always)]
    pub fn rate(&self, turb: &TurbSample, zetadot_m_s: &Vec3) -> Vec3 {
        turb.wdot_m_s2 - self.shear_per_m * zetadot_m_s.z
    }
}
