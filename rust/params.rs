//! Airship parameters (docs/model.md section 3.1, Table 1 reconstructed) and the unknown parameter
//! vector theta (docs/model.md section 3.2).
//!
//! SI units: masses kg, lengths m, inertias kg m^2, density kg/m^3, angles rad. The aerodynamic
//! coefficients are dimensional (they include reference area and length): forces are
//! `Q * C` in N and moments `Q * C` in N m with `Q = rho V^2 / 2` in Pa.
//! `(x_g, z_g)` is the centre of gravity and `(x_p, +-y_p, z_p)` the propellers, in the body
//! frame relative to the centre of volume (x forward, y right, z down).

use crate::error::{check_finite, check_positive, SimError};
use crate::Vec8;

/// Physical parameters of the airship (plant) or of the controller's model of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirshipParams {
    pub mass_kg: f64,
    pub volume_m3: f64,
    pub rho_kg_m3: f64,
    pub x_g_m: f64,
    pub z_g_m: f64,
    pub x_p_m: f64,
    pub y_p_m: f64,
    pub z_p_m: f64,
    pub i_x_kg_m2: f64,
    pub i_y_kg_m2: f64,
    pub i_z_kg_m2: f64,
    pub i_xz_kg_m2: f64,
    /// Splay angle xi of the propellers (rad).
    pub xi_rad: f64,
    /// Ellipsoid added-mass factors k1, k2, k3.
    pub k: [f64; 3],
    pub c_l1: f64,
    pub c_m: [f64; 4],
    pub c_n: [f64; 4],
    pub c_x: [f64; 2],
    pub c_y: [f64; 4],
    pub c_z: [f64; 4],
    pub g_m_s2: f64,
}

impl Default for AirshipParams {
    /// Table 1 of the paper, with the choice y_p = 10 m (docs/model.md section 3.1).
    fn default() -> Self {
        AirshipParams {
            mass_kg: 5.6e4,
            volume_m3: 7.4e5,
            rho_kg_m3: 0.089,
            x_g_m: 5.0,
            z_g_m: 15.0,
            x_p_m: 4.0,
            y_p_m: 10.0,
            z_p_m: 40.0,
            i_x_kg_m2: 5e7,
            i_y_kg_m2: 2.9e8,
            i_z_kg_m2: 2.9e8,
            i_xz_kg_m2: -6e4,
            xi_rad: std::f64::consts::FRAC_PI_6,
            k: [0.17, 0.83, 0.52],
            c_l1: 2.4e4,
            c_m: [7.7e4; 4],
            c_n: [7.7e4; 4],
            c_x: [657.0; 2],
            c_y: [657.0; 4],
            c_z: [657.0; 4],
            g_m_s2: 9.81,
        }
    }
}

impl AirshipParams {
    /// `theta = [I_x, I_y + rho Vol k3, I_z + rho Vol k3, I_xz, m + rho Vol k1, m + rho Vol k2,
    /// m x_g, m z_g]`.
    pub fn theta(&self) -> Vec8 {
        let rv = self.rho_kg_m3 * self.volume_m3;
        Vec8::from([
            self.i_x_kg_m2,
            self.i_y_kg_m2 + rv * self.k[2],
            self.i_z_kg_m2 + rv * self.k[2],
            self.i_xz_kg_m2,
            self.mass_kg + rv * self.k[0],
            self.mass_kg + rv * self.k[1],
            self.mass_kg * self.x_g_m,
            self.mass_kg * self.z_g_m,
        ])
    }

    /// Check every field: finite, physically meaningful ranges, and an invertible input matrix
    /// geometry (y_p != 0, cos xi != 0). `prefix` names the parameter set in messages
    /// (e.g. "plant" or "model").
    pub fn validate(&self, prefix: &str) -> Result<(), SimError> {
        let name = |f: &str| format!("{prefix}.{f}");
        check_positive(&name("mass_kg"), self.mass_kg)?;
        check_positive(&name("volume_m3"), self.volume_m3)?;
        check_positive(&name("rho_kg_m3"), self.rho_kg_m3)?;
        check_finite(&name("x_g_m"), self.x_g_m)?;
        check_finite(&name("z_g_m"), self.z_g_m)?;
        check_finite(&name("x_p_m"), self.x_p_m)?;
        check_finite(&name("z_p_m"), self.z_p_m)?;
        check_finite(&name("y_p_m"), self.y_p_m)?;
        if self.y_p_m.abs() < 1e-6 {
            return Err(SimError::config(
                name("y_p_m"),
                self.y_p_m,
                "must be non-zero: the input matrix B is singular for y_p = 0 (det B is proportional to y_p)",
            ));
        }
        check_positive(&name("i_x_kg_m2"), self.i_x_kg_m2)?;
        check_positive(&name("i_y_kg_m2"), self.i_y_kg_m2)?;
        check_positive(&name("i_z_kg_m2"), self.i_z_kg_m2)?;
        check_finite(&name("i_xz_kg_m2"), self.i_xz_kg_m2)?;
        check_finite(&name("xi_rad"), self.xi_rad)?;
        if self.xi_rad.cos().abs() < 1e-6 {
            return Err(SimError::config(
                name("xi_rad"),
                self.xi_rad,
                "cos(xi) must be non-zero: B is singular for cos(xi) = 0",
            ));
        }
        for (i, &k) in self.k.iter().enumerate() {
            check_finite(&format!("{prefix}.k[{i}]"), k)?;
            if !(0.0..=1.0).contains(&k) {
                return Err(SimError::config(
                    format!("{prefix}.k[{i}]"),
                    k,
                    "added-mass factor must lie in [0, 1]",
                ));
            }
        }
        check_finite(&name("c_l1"), self.c_l1)?;
        for (field, vals) in [
            ("c_m", &self.c_m[..]),
            ("c_n", &self.c_n[..]),
            ("c_x", &self.c_x[..]),
            ("c_y", &self.c_y[..]),
            ("c_z", &self.c_z[..]),
        ] {
            for (i, &c) in vals.iter().enumerate() {
                check_finite(&format!("{prefix}.{field}[{i}]"), c)?;
            }
        }
        check_finite(&name("g_m_s2"), self.g_m_s2)?;
        // The inertia-like block of M must be positive definite (I_x I_z > I_xz^2 etc.).
        let th = self.theta();
        if th[0] * th[2] <= th[3] * th[3] {
            return Err(SimError::config(
                name("i_xz_kg_m2"),
                self.i_xz_kg_m2,
                "|I_xz| too large: I_x (I_z + rho Vol k3) must exceed I_xz^2 for a positive definite mass matrix",
            ));
        }
        crate::dynamics::mass::mass_matrix(&th)
            .cholesky()
            .map(|_| ())
            .ok_or_else(|| {
                SimError::config(
                    prefix,
                    "theta",
                    "mass matrix is not positive definite (check m, x_g, z_g, inertias)",
                )
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn theta_true_of_spec() {
        let th = AirshipParams::default().theta();
        let want = [
            5.0e7,
            290034247.2,
            290034247.2,
            -6.0e4,
            67196.2,
            110663.8,
            2.8e5,
            8.4e5,
        ];
        for i in 0..8 {
            assert!(
                (th[i] - want[i]).abs() <= 1e-9 * want[i].abs(),
                "theta[{i}] = {}",
                th[i]
            );
        }
    }

    #[test]
    fn validation_names_parameter() {
        let p = AirshipParams {
            y_p_m: 0.0,
            ..AirshipParams::default()
        };
        let e = p.validate("plant").unwrap_err().to_string();
        assert!(e.contains("plant.y_p_m") && e.contains("singular"), "{e}");
        let p = AirshipParams {
            rho_kg_m3: f64::NAN,
            ..AirshipParams::default()
        };
        assert!(p
            .validate("model")
            .unwrap_err()
            .to_string()
            .contains("model.rho_kg_m3"));
        assert!(AirshipParams::default().validate("plant").is_ok());
    }
}
