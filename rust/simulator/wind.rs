//! Wind as an [`Environment`]: the air-relative plant of docs/model.md section 11.
//!
//! Wind `w(t, zeta) = w_mean + w_shear (h - h_ref) + w_turb(t)` (NED, m/s) with altitude
//! `h = -zeta_D` (m), a constant mean vector, a constant shear vector (m/s per m of altitude)
//! around `h_ref`, and a time-only part `w_turb` ([`WindTime`]: turbulence or explicit gusts).
//! Evaluated at the centre of volume (the hull's extent is neglected).
//!
//! The plant integrates the air-relative body velocity `y_r = [omega; v_r]`, `v_r = v - R_g^T w`:
//!
//! ```text
//! zetadot  = R_g v_r + w            (= R_g v with the ground-relative v)
//! M ydot_r = T(gamma, y_r) theta + N3(y_r) + B(Q_r) u + G_w
//! G_w      = [ -(m r_G) x a_w ; 0 ],  m r_G = [theta_7, 0, theta_8],  a_w = R_g^T wdot
//! wdot     = dw_turb/dt + w_shear dh/dt,  dh/dt = -zetadot_D
//! ```
//!
//! The controller sees the ground-relative `y = [omega; v_r + R_g^T w]` (navigation) and the
//! actuation the air-relative `y_r` (air data). With zero wind every term above is an exact
//! zero and the loop is bit-identical to still air.

use crate::dynamics::rows::{self, Rows};
use crate::dynamics::Plant;
use crate::error::{check_finite, SimError};
use crate::kinematics::Kinematics;
use crate::simd::Lane4;
use crate::simulator::environment::Environment;
use crate::{Vec3, Vec6};
use std::fmt::Debug;

/// The time-only part of the wind: `w_turb(t)` and its time derivative (NED, m/s and m/s^2).
pub trait WindTime: Debug + Clone + Send + Sync {
    /// Per-run state of the fixed-step evaluation.
    type Stepper: Send;
    /// `(w_turb(t), dw_turb/dt(t))`, exact.
    fn at(&self, t_s: f64) -> (Vec3, Vec3);
    /// The fixed-step evaluator of a run with step `dt_s` from t = 0.
    fn stepper(&self, dt_s: f64) -> Self::Stepper;
    /// The values at `t_k + dt/2` and `t_k + dt` of step `k` (called for k = 0, 1, ...).
    fn advance(&self, st: &mut Self::Stepper, k: usize) -> ((Vec3, Vec3), (Vec3, Vec3));
}

/// No time-varying part.
#[derive(Debug, Clone, Copy, Default)]
pub struct Steady;

impl WindTime for Steady {
    type Stepper = ();
    #[inline(always)]
    fn at(&self, _t_s: f64) -> (Vec3, Vec3) {
        (Vec3::zeros(), Vec3::zeros())
    }
    fn stepper(&self, _dt_s: f64) {}
    #[inline(always)]
    fn advance(&self, _: &mut (), _k: usize) -> ((Vec3, Vec3), (Vec3, Vec3)) {
        (self.at(0.0), self.at(0.0))
    }
}

/// The time-varying parts a scenario can choose (one match per stage evaluation).
#[derive(Debug, Clone, Default)]
pub enum AnyWindTime {
    #[default]
    Steady,
}

impl WindTime for AnyWindTime {
    type Stepper = ();
    #[inline(always)]
    fn at(&self, t_s: f64) -> (Vec3, Vec3) {
        match self {
            AnyWindTime::Steady => Steady.at(t_s),
        }
    }
    fn stepper(&self, _dt_s: f64) {}
    #[inline(always)]
    fn advance(&self, _st: &mut (), _k: usize) -> ((Vec3, Vec3), (Vec3, Vec3)) {
        match self {
            AnyWindTime::Steady => Steady.advance(&mut (), 0),
        }
    }
}

/// Mean wind, shear and a time-varying part `T`.
#[derive(Debug, Clone)]
pub struct Wind<T> {
    /// `w_mean` (NED, m/s).
    pub mean_m_s: Vec3,
    /// `dw/dh` (NED, m/s per m of altitude).
    pub shear_per_m: Vec3,
    /// Altitude `h_ref` (m) at which the shear term vanishes.
    pub h_ref_m: f64,
    pub time: T,
}

/// The time-only part at one stage time.
#[derive(Debug, Clone, Copy)]
pub struct WindStage {
    pub w_m_s: Vec3,
    pub dw_dt_m_s2: Vec3,
}

impl From<(Vec3, Vec3)> for WindStage {
    #[inline(always)]
    fn from((w_m_s, dw_dt_m_s2): (Vec3, Vec3)) -> Self {
        WindStage { w_m_s, dw_dt_m_s2 }
    }
}

/// What the right-hand side carries from the ground velocity to the plant's equation.
#[derive(Debug, Clone, Copy)]
pub struct WindLocal {
    pub dw_dt_m_s2: Vec3,
}

impl<T> Wind<T> {
    /// Finite mean, shear and reference altitude.
    pub fn validate(&self) -> Result<(), SimError> {
        for i in 0..3 {
            check_finite(&format!("wind.mean_m_s[{i}]"), self.mean_m_s[i])?;
            check_finite(&format!("wind.shear_per_m[{i}]"), self.shear_per_m[i])?;
        }
        check_finite("wind.h_ref_m", self.h_ref_m).map(|_| ())
    }
}

impl<T: WindTime> Wind<T> {
    /// The wind (NED, m/s) at stage `st` and position `zeta` (m, NED).
    #[inline(always)]
    pub fn wind_at(&self, st: &WindStage, zeta: &Vec3) -> Vec3 {
        let h = -zeta.z;
        self.mean_m_s + self.shear_per_m * (h - self.h_ref_m) + st.w_m_s
    }
}

impl<T: WindTime> Environment for Wind<T> {
    type Stage = WindStage;
    type Stepper = T::Stepper;
    type Local = WindLocal;

    fn stage_at(&self, t_s: f64) -> WindStage {
        self.time.at(t_s).into()
    }

    fn stepper(&self, dt_s: f64) -> T::Stepper {
        self.time.stepper(dt_s)
    }

    #[inline(always)]
    fn advance(&self, st: &mut T::Stepper, k: usize) -> (WindStage, WindStage) {
        let (a, b) = self.time.advance(st, k);
        (a.into(), b.into())
    }

    #[inline(always)]
    fn ground_velocity(
        &self,
        stage: &WindStage,
        x: &Vec6,
        y_air: &Vec6,
        kin: &Kinematics,
    ) -> (Vec6, WindLocal) {
        let w = self.wind_at(stage, &Vec3::new(x[3], x[4], x[5]));
        // R_g^T w (P's linear block is R_g^T).
        let wb = kin.p.g * w;
        let y = Vec6::new(
            y_air[0],
            y_air[1],
            y_air[2],
            y_air[3] + wb.x,
            y_air[4] + wb.y,
            y_air[5] + wb.z,
        );
        (
            y,
            WindLocal {
                dw_dt_m_s2: stage.dw_dt_m_s2,
            },
        )
    }

    fn wind_m_s(&self, stage: &WindStage, x: &Vec6) -> Vec3 {
        self.wind_at(stage, &Vec3::new(x[3], x[4], x[5]))
    }

    #[inline(always)]
    fn plant_ydot<V: Lane4>(
        &self,
        plant: &Plant,
        local: &WindLocal,
        kin: &Kinematics,
        _t_rows: &Rows<V>,
        y_air: &Vec6,
        xdot: &Vec6,
        wrench: &Vec6,
    ) -> Vec6 {
        let t_air: Rows<V> = rows::coriolis(&kin.trig, y_air, plant.prm.g_m_s2, plant.munk);
        let wdot = local.dw_dt_m_s2 + self.shear_per_m * (-xdot[5]);
        let a_w = kin.p.g * wdot;
        let m_rg = Vec3::new(plant.theta[6], 0.0, plant.theta[7]);
        let g_w = -m_rg.cross(&a_w);
        let f = Vec6::new(
            wrench[0] + g_w.x,
            wrench[1] + g_w.y,
            wrench[2] + g_w.z,
            wrench[3],
            wrench[4],
            wrench[5],
        );
        plant.ydot(&t_air, &f)
    }
}
