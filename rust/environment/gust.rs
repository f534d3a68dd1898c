//! The gust moment of the air-relative plant (docs/model.md section 11):
//!
//! `G_w = [-(m r_G) x a_w; 0]`, `m r_G = [theta_7, 0, theta_8] = [m x_g, 0, m z_g]` (kg m),
//! `a_w = R_g^T wdot` (the wind's acceleration along the path in the body frame, m/s^2).
//!
//! With neutral buoyancy the Froude-Krylov force cancels the translational part of a
//! time-varying uniform wind; what is left is the moment about the centre of volume of the
//! mass sitting at the centre of gravity. Ordered like the generalized forces
//! `[L, M, N, X, Y, Z]` (N m, N): the force part is zero.

use crate::{Mat3, Vec3, Vec6};

/// `G_w` from `theta_7 = m x_g`, `theta_8 = m z_g` (kg m), the body-to-Earth rotation `r_g`
/// and the wind's rate of change `wdot_ned_m_s2` (NED).
#[inline(always)]
pub fn gust_moment(m_x_g: f64, m_z_g: f64, r_g: &Mat3, wdot_ned_m_s2: &Vec3) -> Vec6 {
    gust_moment_body(m_x_g, m_z_g, &r_g.tr_mul(wdot_ned_m_s2))
}

/// `G_w` from the body-frame wind acceleration `a_w_m_s2`:
/// `-(m r_G) x a_w = [m z_g a_y, m x_g a_z - m z_g a_x, -m x_g a_y]`.
#[inline(always)]
pub fn gust_moment_body(m_x_g: f64, m_z_g: f64, a_w_m_s2: &Vec3) -> Vec6 {
    let a = a_w_m_s2;
    Vec6::new(
        m_z_g * a.y,
        m_x_g * a.z - m_z_g * a.x,
        -(m_x_g * a.y),
        0.0,
        0.0,
        0.0,
    )
}
