//! Aerodynamic forces and moments `N3 = [L_a, M_a, N_a, X_a, Y_a, Z_a]` (spec 3.5), in the body
//! frame (N m, N). Still air: the airspeed is the body velocity `[u, v, w]` (m/s).
//! `alpha = atan2(w, u)` (angle of attack), `beta = atan2(v cos(alpha), u)` (sideslip), rad.

use crate::params::AirshipParams;
use crate::Vec6;

/// Airspeed quantities shared by N3 and B.
#[derive(Debug, Clone, Copy)]
pub struct AirData {
    /// Airspeed V (m/s).
    pub speed_m_s: f64,
    /// Dynamic pressure Q = rho V^2 / 2 (Pa).
    pub q_pa: f64,
    pub alpha_rad: f64,
    pub beta_rad: f64,
}

impl AirData {
    #[inline]
    pub fn new(rho_kg_m3: f64, y: &Vec6) -> Self {
        let (u, v, w) = (y[3], y[4], y[5]);
        let v2 = u * u + v * v + w * w;
        let alpha = w.atan2(u);
        let beta = (v * alpha.cos()).atan2(u);
        AirData {
            speed_m_s: v2.sqrt(),
            q_pa: 0.5 * rho_kg_m3 * v2,
            alpha_rad: alpha,
            beta_rad: beta,
        }
    }
}

/// `N3` at the given air data.
#[inline]
pub fn aero_forces(prm: &AirshipParams, ad: &AirData) -> Vec6 {
    let q = ad.q_pa;
    let (sa, ca) = ad.alpha_rad.sin_cos();
    let (sb, cb) = ad.beta_rad.sin_cos();
    let s2a = 2.0 * sa * ca;
    let s2b = 2.0 * sb * cb;
    let ca2 = (0.5 * ad.alpha_rad).cos();
    let sa2 = (0.5 * ad.alpha_rad).sin();
    let cb2 = (0.5 * ad.beta_rad).cos();
    let sbb = sb * sb.abs();
    let saa = sa * sa.abs();
    let (cm, cn, cx, cy, cz) = (&prm.c_m, &prm.c_n, &prm.c_x, &prm.c_y, &prm.c_z);
    Vec6::new(
        q * prm.c_l1 * sbb,
        -q * (cm[0] * ca2 * s2a + cm[1] * s2a + cm[2] * saa),
        q * (cn[0] * cb2 * s2b + cn[1] * s2b + cn[2] * sbb),
        -q * (cx[0] * ca * ca * cb * cb + cx[1] * s2a * sa2),
        -q * (cy[0] * cb2 * s2b + cy[1] * s2b + cy[2] * sbb),
        -q * (cz[0] * ca2 * s2a + cz[1] * s2a + cz[2] * saa),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_flight_has_drag_only() {
        let prm = AirshipParams::default();
        let y = Vec6::new(0.0, 0.0, 0.0, 5.0, 0.0, 0.0);
        let ad = AirData::new(prm.rho_kg_m3, &y);
        assert_eq!(ad.alpha_rad, 0.0);
        assert_eq!(ad.beta_rad, 0.0);
        let n3 = aero_forces(&prm, &ad);
        let q = 0.5 * 0.089 * 25.0;
        assert!((n3[3] + q * 657.0).abs() < 1e-12);
        for i in [0, 1, 2, 4, 5] {
            assert_eq!(n3[i], 0.0);
        }
    }

    #[test]
    fn known_answer_at_incidence() {
        let prm = AirshipParams::default();
        let (u, v, w) = (10.0f64, 1.0f64, 2.0f64);
        let y = Vec6::new(0.0, 0.0, 0.0, u, v, w);
        let ad = AirData::new(prm.rho_kg_m3, &y);
        let a = w.atan2(u);
        let b = (v * a.cos()).atan2(u);
        let q = 0.5 * 0.089 * (u * u + v * v + w * w);
        let n3 = aero_forces(&prm, &ad);
        let want_m = -q
            * 7.7e4
            * ((a / 2.0).cos() * (2.0 * a).sin() + (2.0 * a).sin() + a.sin() * a.sin().abs());
        let want_x =
            -q * 657.0 * (a.cos().powi(2) * b.cos().powi(2) + (2.0 * a).sin() * (a / 2.0).sin());
        let want_l = q * 2.4e4 * b.sin() * b.sin().abs();
        assert!((n3[1] - want_m).abs() < 1e-9 * want_m.abs());
        assert!((n3[3] - want_x).abs() < 1e-9 * want_x.abs());
        assert!((n3[0] - want_l).abs() < 1e-9 * want_l.abs());
        assert!(
            n3[1] < 0.0 && n3[5] < 0.0,
            "restoring pitch moment and lift sign"
        );
    }
}
