//! Aerodynamic forces and moments `N3 = [L_a, M_a, N_a, X_a, Y_a, Z_a]` (docs/model.md section 3.5), in the body
//! frame (N m, N). Still air: the airspeed is the body velocity `[u, v, w]` (m/s).
//! `alpha = atan2(w, u)` (angle of attack), `beta = atan2(v cos(alpha), u)` (sideslip), rad.

use crate::params::AirshipParams;
use crate::Vec6;

/// Airspeed geometry shared by N3 and B (and by plant and model, which may differ in rho):
/// the airspeed and the sines and cosines of `alpha`, `beta`, `alpha/2`, `beta/2`, computed
/// from the velocity by algebra (square roots and divisions, no atan2/sin/cos): with
/// `alpha = atan2(w, u)`, `sin(alpha) = w / hypot(u, w)`, `cos(alpha) = u / hypot(u, w)`, and the
/// half angles from the half-angle formulas in their cancellation-free form.
#[derive(Debug, Clone, Copy)]
pub struct AirData {
    /// Airspeed V (m/s).
    pub speed_m_s: f64,
    /// V^2 (m^2/s^2).
    pub v2: f64,
    pub sa: f64,
    pub ca: f64,
    pub sb: f64,
    pub cb: f64,
    /// cos(alpha/2), sin(alpha/2), cos(beta/2).
    pub ca_half: f64,
    pub sa_half: f64,
    pub cb_half: f64,
}

/// `(sin, cos)` of `atan2(y, x)` (`(0, 1)` for `x = y = 0`).
#[inline(always)]
fn atan2_sin_cos(y: f64, x: f64) -> (f64, f64) {
    let r = crate::fastmath::hypot(x, y);
    if r > 0.0 {
        // One division (the reciprocal) instead of two: within an ulp or so of y / r, x / r.
        let inv = 1.0 / r;
        (y * inv, x * inv)
    } else {
        (0.0, 1.0)
    }
}

/// `(sin(a/2), cos(a/2))` for `a` in (-pi, pi] from `sin a`, `cos a`.
#[inline(always)]
fn half_angle(s: f64, c: f64) -> (f64, f64) {
    if c >= 0.0 {
        let ch = (0.5 * (1.0 + c)).sqrt();
        (s / (2.0 * ch), ch)
    } else {
        let sh = (0.5 * (1.0 - c)).sqrt().copysign(s);
        (sh, s / (2.0 * sh))
    }
}

impl AirData {
    #[inline(always)]
    pub fn new(y: &Vec6) -> Self {
        let (u, v, w) = (y[3], y[4], y[5]);
        let v2 = u * u + v * v + w * w;
        let (sa, ca) = atan2_sin_cos(w, u);
        let (sb, cb) = atan2_sin_cos(v * ca, u);
        let (sa_half, ca_half) = half_angle(sa, ca);
        let (_, cb_half) = half_angle(sb, cb);
        AirData {
            speed_m_s: v2.sqrt(),
            v2,
            sa,
            ca,
            sb,
            cb,
            ca_half,
            sa_half,
            cb_half,
        }
    }

    /// Dynamic pressure `Q = rho V^2 / 2` (Pa).
    #[inline(always)]
    pub fn q_pa(&self, rho_kg_m3: f64) -> f64 {
        0.5 * rho_kg_m3 * self.v2
    }

    /// Angle of attack `alpha = atan2(w, u)` (rad).
    pub fn alpha_rad(&self) -> f64 {
        self.sa.atan2(self.ca)
    }

    /// Sideslip `beta = atan2(v cos(alpha), u)` (rad).
    pub fn beta_rad(&self) -> f64 {
        self.sb.atan2(self.cb)
    }
}

/// `N3` at the given air data, with the dynamic pressure of `prm.rho_kg_m3`.
#[inline(always)]
pub fn aero_forces(prm: &AirshipParams, ad: &AirData) -> Vec6 {
    let q = ad.q_pa(prm.rho_kg_m3);
    let (sa, ca, sb, cb) = (ad.sa, ad.ca, ad.sb, ad.cb);
    let s2a = 2.0 * sa * ca;
    let s2b = 2.0 * sb * cb;
    let (ca2, sa2, cb2) = (ad.ca_half, ad.sa_half, ad.cb_half);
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

    /// The algebraic sines and cosines equal libm's of atan2 and of the half angles, in every
    /// quadrant (flying backwards and sideways included). The tolerance is set by the libm
    /// route, not ours: `cos(atan2(w, u))` near alpha = pi/2 carries the absolute rounding error
    /// of alpha (~2e-16), which becomes ~1e-13 relative on a small cosine.
    #[test]
    fn air_data_trig_matches_libm() {
        let mut seed = 9u64;
        let mut r = || crate::test_util::lcg(&mut seed);
        let mut cases: Vec<(f64, f64, f64)> = (0..2000)
            .map(|_| (r() * 20.0, r() * 20.0, r() * 20.0))
            .collect();
        cases.extend([
            (5.0, 0.0, 0.0),
            (-5.0, 0.0, 0.0),
            (0.0, 3.0, 0.0),
            (0.0, 0.0, -2.0),
            (1e-9, 1e-12, 1e-12),
            (-3.0, 0.0, 1e-300),
        ]);
        for (u, v, w) in cases {
            let ad = AirData::new(&Vec6::new(0.0, 0.0, 0.0, u, v, w));
            let a = w.atan2(u);
            let b = (v * a.cos()).atan2(u);
            let want = [
                a.sin(),
                a.cos(),
                b.sin(),
                b.cos(),
                (a / 2.0).cos(),
                (a / 2.0).sin(),
                (b / 2.0).cos(),
            ];
            let got = [
                ad.sa, ad.ca, ad.sb, ad.cb, ad.ca_half, ad.sa_half, ad.cb_half,
            ];
            for k in 0..7 {
                assert!(
                    (got[k] - want[k]).abs() < 1e-12,
                    "({u}, {v}, {w}) item {k}: {} vs {}",
                    got[k],
                    want[k]
                );
            }
        }
    }

    #[test]
    fn straight_flight_has_drag_only() {
        let prm = AirshipParams::default();
        let y = Vec6::new(0.0, 0.0, 0.0, 5.0, 0.0, 0.0);
        let ad = AirData::new(&y);
        assert_eq!(ad.alpha_rad(), 0.0);
        assert_eq!(ad.beta_rad(), 0.0);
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
        let ad = AirData::new(&y);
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
