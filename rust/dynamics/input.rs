//! Input matrix B (docs/model.md section 3.6, reconstructed) and actuator outputs (Remark 3).
//!
//! `u = [F_1 cos mu_1, F_2 cos mu_2, F_1 sin mu_1, F_2 sin mu_2, delta_R, delta_E]`.
//! Propeller 1 (u1, u3) sits at (x_p, +y_p, z_p), propeller 2 (u2, u4) at (x_p, -y_p, z_p) in the
//! body frame; the cos part of each thrust points along (cos xi, +-sin xi, 0), the sin part along
//! +z body. Rudder and elevator act through the 4th coefficients (two surfaces each).
//! `det B = 16 Q^2 y_p c (C_m4 + x_p C_z4)(C_n4 s + C_y4 x_p s - C_y4 y_p c)`, so B is singular
//! at zero airspeed, for y_p = 0 and for cos xi = 0.

use crate::params::AirshipParams;
use crate::{Mat6, Vec6};

/// `B(Q)` for dynamic pressure `q_pa` (Pa).
#[inline]
pub fn input_matrix(prm: &AirshipParams, q_pa: f64) -> Mat6 {
    let (s, c) = prm.xi_rad.sin_cos();
    let (xp, yp, zp) = (prm.x_p_m, prm.y_p_m, prm.z_p_m);
    let m4 = 2.0 * q_pa * prm.c_m[3];
    let n4 = 2.0 * q_pa * prm.c_n[3];
    let y4 = 2.0 * q_pa * prm.c_y[3];
    let z4 = 2.0 * q_pa * prm.c_z[3];
    Mat6::new(
        -zp * s,
        zp * s,
        yp,
        -yp,
        0.0,
        0.0,
        zp * c,
        zp * c,
        -xp,
        -xp,
        0.0,
        -m4,
        xp * s - yp * c,
        -xp * s + yp * c,
        0.0,
        0.0,
        -n4,
        0.0,
        c,
        c,
        0.0,
        0.0,
        0.0,
        0.0,
        s,
        -s,
        0.0,
        0.0,
        y4,
        0.0,
        0.0,
        0.0,
        1.0,
        1.0,
        0.0,
        -z4,
    )
}

/// Actuator outputs of Remark 3 from u: `[F_1 (N), F_2 (N), mu_1 (rad), mu_2 (rad),
/// delta_R, delta_E]` with `F_i = hypot(u_i, u_{i+2})`, `mu_i = atan2(u_{i+2}, u_i)`.
#[inline]
pub fn actuators(u: &Vec6) -> Vec6 {
    Vec6::new(
        u[0].hypot(u[2]),
        u[1].hypot(u[3]),
        u[2].atan2(u[0]),
        u[3].atan2(u[1]),
        u[4],
        u[5],
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Vec3;

    #[test]
    fn determinant_closed_form() {
        let prm = AirshipParams::default();
        for q in [0.3, 1.1125, 7.0] {
            let b = input_matrix(&prm, q);
            let (s, c) = prm.xi_rad.sin_cos();
            let (xp, yp) = (prm.x_p_m, prm.y_p_m);
            let (cm4, cn4, cy4, cz4) = (prm.c_m[3], prm.c_n[3], prm.c_y[3], prm.c_z[3]);
            let want =
                16.0 * q * q * yp * c * (cm4 + xp * cz4) * (cn4 * s + cy4 * xp * s - cy4 * yp * c);
            let det = b.determinant();
            assert!(
                (det - want).abs() < 1e-9 * want.abs(),
                "det {det:e} vs {want:e}"
            );
        }
        assert!(input_matrix(&prm, 0.0).determinant().abs() < 1e-6);
    }

    #[test]
    fn thrust_columns_are_moment_and_force() {
        let prm = AirshipParams::default();
        let b = input_matrix(&prm, 1.0);
        let (s, c) = prm.xi_rad.sin_cos();
        let cases = [
            (
                0,
                Vec3::new(prm.x_p_m, prm.y_p_m, prm.z_p_m),
                Vec3::new(c, s, 0.0),
            ),
            (
                1,
                Vec3::new(prm.x_p_m, -prm.y_p_m, prm.z_p_m),
                Vec3::new(c, -s, 0.0),
            ),
            (2, Vec3::new(prm.x_p_m, prm.y_p_m, prm.z_p_m), Vec3::z()),
            (3, Vec3::new(prm.x_p_m, -prm.y_p_m, prm.z_p_m), Vec3::z()),
        ];
        for (j, r, f) in cases {
            let m = r.cross(&f);
            let col = b.column(j);
            let want = Vec6::new(m.x, m.y, m.z, f.x, f.y, f.z);
            assert!((col - want).norm() < 1e-12, "column {j}");
        }
    }

    #[test]
    fn actuators_invert_thrust_decomposition() {
        let (f1, f2, m1, m2) = (1200.0f64, 800.0f64, 0.4f64, -2.0f64);
        let u = Vec6::new(
            f1 * m1.cos(),
            f2 * m2.cos(),
            f1 * m1.sin(),
            f2 * m2.sin(),
            0.1,
            -0.2,
        );
        let a = actuators(&u);
        let want = Vec6::new(f1, f2, m1, m2, 0.1, -0.2);
        assert!((a - want).norm() < 1e-12);
    }
}
