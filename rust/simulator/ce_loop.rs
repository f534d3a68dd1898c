//! Plant + certainty-equivalence (Slotine-Li) adaptive controller (`docs/model.md`
//! section 13): 20 states, all SI.
//!
//! State layout: `x` 0..6 (`[phi, theta, psi]` rad, `[x_n, y_e, z_d]` m, NED), `y` 6..12
//! (`[p, q, r]` rad/s, `[u, v, w]` m/s, body frame), `thetahat` 12..20 (units of theta,
//! `docs/model.md` section 3.2).
//!
//! Outputs: `raw` is `tau` (generalized force in the error coordinates, N m and N),
//! `theta_est` is `thetahat`. The sliding variable `s = z2 + lambda z1` is not recorded
//! separately (it follows from the recorded `z1`, `z2` and `lambda`).
//!
//! As in the other loops, the kinematics, `T(gamma, y)` and the tracking errors are computed
//! once per right-hand-side evaluation ([`TrackingContext`]) and shared by controller and plant.

use nalgebra::SVector;

use crate::control::ce::{self, CeGains, CeScaled, STATE_LEN};
use crate::control::TrackingContext;
use crate::error::SimError;
use crate::reference::{Desired, XRef};
use crate::simd::{Lane4, F4};
use crate::simulator::loops::{ClosedLoop, Outputs};
use crate::simulator::plant::{Command, Plant};
use crate::{Vec6, Vec8};

/// States integrated by the CE loop.
pub const CE_N: usize = 12 + STATE_LEN;
const TH: usize = 12;
const X_LABELS: [&str; 6] = ["phi", "theta", "psi", "x_n", "y_e", "z_d"];
const Y_LABELS: [&str; 6] = ["p", "q", "r", "u", "v", "w"];

/// Plant + certainty-equivalence adaptive controller.
#[derive(Debug, Clone)]
pub struct CeLoop {
    pub plant: Plant,
    pub gains: CeGains,
    /// `K`, `Gamma` scaled by `thetahat(0)` ([`CeGains::scaled`]).
    pub scaled: CeScaled,
    pub theta_hat0: Vec8,
}

impl CeLoop {
    pub fn new(plant: Plant, gains: CeGains, theta_hat0: Vec8) -> Result<Self, SimError> {
        Ok(CeLoop {
            plant,
            gains,
            scaled: gains.scaled(&theta_hat0)?,
            theta_hat0,
        })
    }
}

#[inline(always)]
fn plant_states(s: &SVector<f64, CE_N>) -> (Vec6, Vec6) {
    (
        s.fixed_rows::<6>(0).into_owned(),
        s.fixed_rows::<6>(6).into_owned(),
    )
}

#[inline(always)]
fn controller_part(s: &SVector<f64, CE_N>) -> &[f64; STATE_LEN] {
    let (_, c) = s.as_slice().split_at(TH);
    c.try_into().expect("CE_N = 12 + STATE_LEN")
}

#[inline(always)]
fn controller_part_mut(s: &mut SVector<f64, CE_N>) -> &mut [f64; STATE_LEN] {
    let (_, c) = s.as_mut_slice().split_at_mut(TH);
    c.try_into().expect("CE_N = 12 + STATE_LEN")
}

impl ClosedLoop<CE_N> for CeLoop {
    fn plant(&self) -> &Plant {
        &self.plant
    }

    fn initial_state(&self, x0: &Vec6, y0: &Vec6, _d0: &XRef) -> SVector<f64, CE_N> {
        let mut s = SVector::<f64, CE_N>::zeros();
        s.fixed_rows_mut::<6>(0).copy_from(x0);
        s.fixed_rows_mut::<6>(6).copy_from(y0);
        s.fixed_rows_mut::<8>(TH).copy_from(&self.theta_hat0);
        s
    }

    /// Context, controller and plant in one function.
    #[inline(always)]
    fn rhs_with<V: Lane4>(
        &self,
        t_s: f64,
        s: &SVector<f64, CE_N>,
        d: &XRef,
        ds: &mut SVector<f64, CE_N>,
    ) -> Result<(), SimError> {
        let (x, y) = plant_states(s);
        let ctx = TrackingContext::<V>::on_lanes(&x, &y, d, self.plant.prm.g_m_s2, self.plant.munk);
        let (wrench, _) = ce::evaluate_into::<V>(
            &ctx,
            &self.scaled,
            controller_part(s),
            controller_part_mut(ds),
        );
        let wrench = self
            .plant
            .applied_wrench(&y, &Command::Wrench(wrench), t_s)?;
        ds.fixed_rows_mut::<6>(0).copy_from(&ctx.xdot);
        ds.fixed_rows_mut::<6>(6)
            .copy_from(&self.plant.ydot(&ctx.t_rows, &wrench));
        Ok(())
    }

    fn outputs(&self, t_s: f64, s: &SVector<f64, CE_N>, d: &Desired) -> Result<Outputs, SimError> {
        let (x, y) = plant_states(s);
        let ctx = TrackingContext::<F4>::on_lanes(
            &x,
            &y,
            &d.xref(),
            self.plant.prm.g_m_s2,
            self.plant.munk,
        );
        let mut deriv = [0.0; STATE_LEN];
        let th = controller_part(s);
        let (wrench, _) = ce::evaluate_into::<F4>(&ctx, &self.scaled, th, &mut deriv);
        let u = self
            .plant
            .actuator_vector(&y, &Command::Wrench(wrench), t_s)?;
        Ok(Outputs {
            z1: ctx.z1,
            z2: ctx.z2,
            u,
            // tau = P^T wrench (R^T P^T = I).
            raw: ctx.kin.p.tr_mul_vec(&wrench),
            theta_est: Vec8::from_column_slice(th),
        })
    }

    fn state_label(&self, i: usize) -> String {
        match i {
            0..=5 => format!("x[{i}] ({})", X_LABELS[i]),
            6..=11 => format!("y[{}] ({})", i - 6, Y_LABELS[i - 6]),
            _ => format!("thetahat[{}]", i - TH),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::AirshipParams;
    use crate::scenario::PAPER_THETA_HAT0;

    #[test]
    fn layout_and_labels() {
        let prm = AirshipParams::default();
        let plant = Plant::new(prm, prm, false).unwrap();
        let th0 = Vec8::from(PAPER_THETA_HAT0);
        let l = CeLoop::new(plant, CeGains::TUNED, th0).unwrap();
        let x0 = Vec6::new(0.1, 0.2, 0.3, 1.0, 2.0, 3.0);
        let y0 = Vec6::new(0.01, 0.02, 0.03, 5.0, 0.0, 0.0);
        let d = XRef {
            x_c: Vec6::zeros(),
            xdot_c: Vec6::zeros(),
            xddot_c: Vec6::zeros(),
        };
        let s = l.initial_state(&x0, &y0, &d);
        assert_eq!(s.fixed_rows::<6>(0).into_owned(), x0);
        assert_eq!(s.fixed_rows::<6>(6).into_owned(), y0);
        assert_eq!(s.fixed_rows::<8>(12).into_owned(), th0);
        assert_eq!(l.state_label(2), "x[2] (psi)");
        assert_eq!(l.state_label(9), "y[3] (u)");
        assert_eq!(l.state_label(19), "thetahat[7]");
    }
}
