//! The plant (true airship) and the actuation path between controller and plant.
//!
//! The controller commands a body wrench `F = N3 + B u` (N m, N, body frame) computed with its
//! *model* parameters; the actuator vector is `u = B_model^-1 (F - N3_model)`. The plant
//! then feels `N3_plant + B_plant u`. When the plant's and the model's aerodynamic and
//! propeller data are identical ("matched"), that is exactly `F` and the solve is skipped in the
//! hot loop (u is still computed for the record).

use crate::control::Reg;
use crate::dynamics::{aero_forces, input_matrix, mass_matrix, AirData};
use crate::error::SimError;
use crate::params::AirshipParams;
use crate::{Mat6, Vec6, Vec8};

/// What the controller asks of the actuators.
#[derive(Debug, Clone, Copy)]
pub enum Command {
    /// A body wrench `N3 + B u` to be realised.
    Wrench(Vec6),
    /// The actuator vector u itself.
    Actuator(Vec6),
}

#[derive(Debug, Clone)]
pub struct Plant {
    pub prm: AirshipParams,
    pub model: AirshipParams,
    /// True parameter vector theta of the plant.
    pub theta: Vec8,
    pub m_inv: Mat6,
    /// Plant and model share aerodynamics and propeller geometry.
    pub matched: bool,
    pub munk: bool,
}

fn aero_matched(a: &AirshipParams, b: &AirshipParams) -> bool {
    a.rho_kg_m3 == b.rho_kg_m3
        && a.c_l1 == b.c_l1
        && a.c_m == b.c_m
        && a.c_n == b.c_n
        && a.c_x == b.c_x
        && a.c_y == b.c_y
        && a.c_z == b.c_z
        && a.x_p_m == b.x_p_m
        && a.y_p_m == b.y_p_m
        && a.z_p_m == b.z_p_m
        && a.xi_rad == b.xi_rad
}

impl Plant {
    pub fn new(prm: AirshipParams, model: AirshipParams, munk: bool) -> Result<Self, SimError> {
        prm.validate("plant")?;
        model.validate("model")?;
        let theta = prm.theta();
        let m_inv = mass_matrix(&theta)
            .try_inverse()
            .ok_or_else(|| SimError::config("plant", "theta", "mass matrix is singular"))?;
        Ok(Plant {
            prm,
            model,
            theta,
            m_inv,
            matched: aero_matched(&prm, &model),
            munk,
        })
    }

    /// `u = B_model^-1 (F - N3_model)`.
    #[inline]
    fn u_for_wrench_at(&self, ad: &AirData, wrench: &Vec6, t_s: f64) -> Result<Vec6, SimError> {
        let q = ad.q_pa(self.model.rho_kg_m3);
        input_matrix(&self.model, q)
            .lu()
            .solve(&(wrench - aero_forces(&self.model, ad)))
            .ok_or_else(|| SimError::SingularInput {
                t_s,
                matrix: "B".into(),
                detail: format!(
                    "dynamic pressure Q = {q:e} Pa at airspeed {:e} m/s",
                    ad.speed_m_s
                ),
            })
    }

    /// `N3_plant + B_plant u`.
    #[inline]
    fn wrench_of_u_at(&self, ad: &AirData, u: &Vec6) -> Vec6 {
        aero_forces(&self.prm, ad) + input_matrix(&self.prm, ad.q_pa(self.prm.rho_kg_m3)) * u
    }

    /// `u = B_model^-1 (F - N3_model)` at body velocity `y`.
    pub fn u_for_wrench(&self, y: &Vec6, wrench: &Vec6, t_s: f64) -> Result<Vec6, SimError> {
        self.u_for_wrench_at(&AirData::new(y), wrench, t_s)
    }

    /// `N3_plant + B_plant u` at body velocity `y`.
    pub fn wrench_of_u(&self, y: &Vec6, u: &Vec6) -> Vec6 {
        self.wrench_of_u_at(&AirData::new(y), u)
    }

    /// The wrench the plant actually feels for a command (the air data are computed once and
    /// shared by the model's and the plant's N3 and B).
    #[inline]
    pub fn applied_wrench(&self, y: &Vec6, cmd: &Command, t_s: f64) -> Result<Vec6, SimError> {
        match cmd {
            Command::Wrench(f) if self.matched => Ok(*f),
            Command::Wrench(f) => {
                let ad = AirData::new(y);
                Ok(self.wrench_of_u_at(&ad, &self.u_for_wrench_at(&ad, f, t_s)?))
            }
            Command::Actuator(u) => Ok(self.wrench_of_u(y, u)),
        }
    }

    /// The actuator vector of a command (for the record).
    #[inline]
    pub fn actuator_vector(&self, y: &Vec6, cmd: &Command, t_s: f64) -> Result<Vec6, SimError> {
        match cmd {
            Command::Wrench(f) => self.u_for_wrench(y, f, t_s),
            Command::Actuator(u) => Ok(*u),
        }
    }

    /// `ydot = M^-1 (T theta + wrench)`.
    #[inline]
    pub fn ydot(&self, t_reg: &Reg, wrench: &Vec6) -> Vec6 {
        self.m_inv * (t_reg.mul_vec(&self.theta) + wrench)
    }
}
