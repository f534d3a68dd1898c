//! The wind field as an [`Environment`]: the air-relative plant of docs/model.md section 11
//! (the field itself is [`super::wind_field`], its turbulence [`super::turbulence_stepper`] and
//! the gust moment [`super::gust`]).
//!
//! The plant integrates the air-relative body velocity `y_r = [omega; v_r]`, `v_r = v - R_g^T w`:
//!
//! ```text
//! zetadot  = R_g v_r + w            (= R_g v with the ground-relative v)
//! M ydot_r = T(gamma, y_r) theta + N3(y_r) + B(Q_r) u + G_w
//! G_w      = [ -(m r_G) x a_w ; 0 ],  m r_G = [theta_7, 0, theta_8],  a_w = R_g^T wdot
//! wdot     = dw_turb/dt + (dw/dzeta) zetadot
//! ```
//!
//! The controller sees the ground-relative `y = [omega; v_r + R_g^T w]` (navigation), the
//! actuation the air-relative `y_r` (air data). The time part of the wind (turbulence) is the
//! stage the step loop evaluates once per stage time, by the phasor stepper; the mean and the
//! shear are added at the state in the right-hand side. With zero wind every term above is an
//! exact zero and the loop is bit-identical to still air.

use super::{gust_moment_body, Environment, TurbSample, TurbulenceStepper, Wind};
use crate::dynamics::rows::{self, Rows};
use crate::dynamics::Plant;
use crate::error::SimError;
use crate::kinematics::Kinematics;
use crate::simd::Lane4;
use crate::{Vec3, Vec6};

impl Environment for Wind {
    type Stage = TurbSample;
    type Stepper = Option<TurbulenceStepper>;
    type Local = TurbSample;

    fn stage_at(&self, t_s: f64) -> TurbSample {
        self.turbulence_at(t_s)
    }

    fn stepper(&self, dt_s: f64) -> Result<Option<TurbulenceStepper>, SimError> {
        self.stepper(0.0, 0.5 * dt_s)
    }

    #[inline(always)]
    fn advance(&self, st: &mut Option<TurbulenceStepper>, _k: usize) -> (TurbSample, TurbSample) {
        match st {
            Some(s) => s.advance2(),
            None => (TurbSample::default(), TurbSample::default()),
        }
    }

    /// [`TurbulenceStepper::seek2`]: the same bits as `k` steps, in a time that does not grow
    /// with `k`.
    fn seek(
        &self,
        dt_s: f64,
        k: usize,
    ) -> Result<(Option<TurbulenceStepper>, Option<TurbSample>), SimError> {
        let mut st = Environment::stepper(self, dt_s)?;
        let stage = match &mut st {
            Some(s) => s.seek2(k as u64),
            None => TurbSample::default(),
        };
        Ok((st, (k > 0).then_some(stage)))
    }

    #[inline(always)]
    fn ground_velocity(
        &self,
        stage: &TurbSample,
        x: &Vec6,
        y_air: &Vec6,
        kin: &Kinematics,
    ) -> (Vec6, TurbSample) {
        let w = self.velocity(stage, &Vec3::new(x[3], x[4], x[5]));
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
        (y, *stage)
    }

    fn wind_m_s(&self, stage: &TurbSample, x: &Vec6) -> Vec3 {
        self.velocity(stage, &Vec3::new(x[3], x[4], x[5]))
    }

    fn wind_rate_m_s2(&self, stage: &TurbSample) -> Vec3 {
        stage.wdot_m_s2
    }

    #[inline(always)]
    fn plant_ydot<V: Lane4>(
        &self,
        plant: &Plant,
        local: &TurbSample,
        kin: &Kinematics,
        _t_rows: &Rows<V>,
        y_air: &Vec6,
        xdot: &Vec6,
        wrench: &Vec6,
    ) -> Vec6 {
        let t_air: Rows<V> = rows::coriolis(&kin.trig, y_air, plant.prm.g_m_s2, plant.munk);
        let wdot = self.rate(local, &Vec3::new(xdot[3], xdot[4], xdot[5]));
        let g_w = gust_moment_body(plant.theta[6], plant.theta[7], &(kin.p.g * wdot));
        plant.ydot(&t_air, &(wrench + g_w))
    }
}
