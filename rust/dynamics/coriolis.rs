//! Coriolis/centripetal and gravity-buoyancy terms (docs/model.md section 3.4, row 5 reconstructed):
//! `N1 + N2 = T(gamma, y) theta`.
//!
//! N1 is the Kirchhoff rigid-body term `-[omega x h + nu x p; omega x p]` with `[h; p] = M y`,
//! *without* the Munk moment (the paper drops it); `munk = true` adds it back
//! (`-(m1 - m2) u w` on the pitch row, `-(m2 - m1) u v` on the yaw row, m1 = theta_5,
//! m2 = theta_6). N2 is the gravity-buoyancy couple under neutral buoyancy (B_f = m g).

use crate::kinematics::Trig;
use crate::{Mat68, Vec6};

/// `T(gamma, y)` with `N1 + N2 = T theta` (g in m/s^2).
#[inline]
pub fn coriolis_gravity(trig: &Trig, y: &Vec6, g_m_s2: f64, munk: bool) -> Mat68 {
    let (p, q, r, u, v, w) = (y[0], y[1], y[2], y[3], y[4], y[5]);
    let gcs = g_m_s2 * trig.cth * trig.sphi;
    let gcc = g_m_s2 * trig.cth * trig.cphi;
    let gs = g_m_s2 * trig.sth;
    let mut t = Mat68::zeros();
    t[(0, 1)] = q * r;
    t[(0, 2)] = -q * r;
    t[(0, 3)] = p * q;
    t[(0, 7)] = u * r - w * p - gcs;
    t[(1, 0)] = -p * r;
    t[(1, 2)] = p * r;
    t[(1, 3)] = r * r - p * p;
    t[(1, 6)] = v * p - u * q - gcc;
    t[(1, 7)] = v * r - w * q - gs;
    t[(2, 0)] = p * q;
    t[(2, 1)] = -p * q;
    t[(2, 3)] = -q * r;
    t[(2, 6)] = w * p - u * r + gcs;
    t[(3, 5)] = v * r - w * q;
    t[(3, 6)] = q * q + r * r;
    t[(3, 7)] = -p * r;
    t[(4, 4)] = -u * r;
    t[(4, 5)] = w * p;
    t[(4, 6)] = -p * q;
    t[(4, 7)] = -q * r;
    t[(5, 4)] = u * q;
    t[(5, 5)] = -v * p;
    t[(5, 6)] = -p * r;
    t[(5, 7)] = p * p + q * q;
    if munk {
        t[(1, 4)] -= u * w;
        t[(1, 5)] += u * w;
        t[(2, 4)] += u * v;
        t[(2, 5)] -= u * v;
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::mass::mass_matrix;
    use crate::kinematics::halves;
    use crate::params::AirshipParams;
    use crate::Vec3;

    use crate::test_util::lcg;

    /// Independent computation: Kirchhoff's equations from the momenta `M y`, minus the Munk
    /// moment unless requested, plus the gravity-buoyancy couple of the paper.
    fn kirchhoff(prm: &AirshipParams, gamma: &Vec3, y: &Vec6, munk: bool) -> Vec6 {
        let th = prm.theta();
        let hp = mass_matrix(&th) * y;
        let (h, plin) = halves(&hp);
        let (om, nu) = halves(y);
        let mom = -(om.cross(&h) + nu.cross(&plin));
        let force = -om.cross(&plin);
        let mut n1 = Vec6::new(mom.x, mom.y, mom.z, force.x, force.y, force.z);
        if !munk {
            let (m1, m2) = (th[4], th[5]);
            n1[1] += (m1 - m2) * nu.x * nu.z;
            n1[2] += (m2 - m1) * nu.x * nu.y;
        }
        // Gravity-buoyancy couple: weight m g at the CG r_g = (x_g, 0, z_g), buoyancy at the CV.
        let tr = Trig::new(gamma);
        let weight_body = tr.r_g().transpose() * Vec3::new(0.0, 0.0, prm.mass_kg * prm.g_m_s2);
        let rg = Vec3::new(prm.x_g_m, 0.0, prm.z_g_m);
        let couple = rg.cross(&weight_body);
        n1 + Vec6::new(couple.x, couple.y, couple.z, 0.0, 0.0, 0.0)
    }

    #[test]
    fn t_theta_matches_independent_kirchhoff() {
        let prm = AirshipParams::default();
        let th = prm.theta();
        let mut s = 11u64;
        for munk in [false, true] {
            for _ in 0..200 {
                let gamma = Vec3::new(lcg(&mut s) * 3.0, lcg(&mut s) * 1.5, lcg(&mut s) * 3.0);
                let y = Vec6::from_fn(|i, _| lcg(&mut s) * if i < 3 { 0.5 } else { 20.0 });
                let tt = coriolis_gravity(&Trig::new(&gamma), &y, prm.g_m_s2, munk) * th;
                let want = kirchhoff(&prm, &gamma, &y, munk);
                let err = (tt - want).norm() / want.norm();
                assert!(
                    err < 1e-13,
                    "munk={munk}: relative error {err:e}\n{tt}\n{want}"
                );
            }
        }
    }
}
