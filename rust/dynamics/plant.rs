//! The plant (true airship): `ydot = M^-1 (T theta + wrench)` (docs/model.md section 3), and the
//! conversions between a body wrench and the input vector `u` that the actuation models use.
//!
//! A model-based controller commands a body wrench `F = N3 + B u` (N m, N, body frame)
//! computed with its *model* parameters; the input vector is `u = B_model^-1 (F - N3_model)`.
//! The plant then feels `N3_plant + B_plant u`. When the plant's and the model's aerodynamic
//! and propeller data are identical ("matched"), that is exactly `F`, and the ideal actuation
//! skips the solve in the hot loop (u is still computed for the record).

use crate::dynamics::rows::{self, Rows};
use crate::dynamics::{aero_forces, input_matrix, mass_matrix, AirData};
use crate::error::SimError;
use crate::params::AirshipParams;
use crate::simd::Lane4;
use crate::{Mat3, Mat6, Vec3, Vec6, Vec8};

#[cold]
fn singular_input(t_s: f64, q: f64, speed_m_s: f64) -> SimError {
    if !speed_m_s.is_finite() {
        // The states are finite (checked after every step): the air-relative velocity is not
        // because the wind is not (a vanishing turbulence length, a huge shear, ...).
        return SimError::NonFinite {
            t_s,
            state: "wind (non-finite, so is the airspeed of the air-relative velocity)".into(),
            value: speed_m_s,
        };
    }
    SimError::SingularInput {
        t_s,
        matrix: "B".into(),
        detail: format!("dynamic pressure Q = {q:e} Pa at airspeed {speed_m_s:e} m/s"),
    }
}

/// The two index sets on which the mass matrix is block diagonal.
const M_BLOCKS: [[usize; 3]; 2] = [[0, 2, 4], [1, 3, 5]];

#[derive(Debug, Clone)]
pub struct Plant {
    pub prm: AirshipParams,
    pub model: AirshipParams,
    /// True parameter vector theta of the plant.
    pub theta: Vec8,
    /// `M^-1` as its two 3x3 blocks: `M` couples only (p, r, v) = y[0, 2, 4] among themselves
    /// and (q, u, w) = y[1, 3, 5] among themselves (the sparsity of `L(a)`), and so does its
    /// inverse (18 multiply-adds instead of 36 per stage).
    m_inv_blocks: [Mat3; 2],
    /// Plant and model share aerodynamics and propeller geometry.
    pub matched: bool,
    /// `B_model(Q = 1)^-1` and `B_plant(Q = 1)`: B depends on Q only through its last two
    /// columns, `B(Q) = B(1) diag(1, 1, 1, 1, Q, Q)`, so `B(Q)^-1 = diag(1, 1, 1, 1, 1/Q, 1/Q)
    /// B(1)^-1` needs no factorization in the hot loop.
    b1_inv_model: Mat6,
    b1_plant: Mat6,
    /// `B_plant(Q_p) B_model(Q_m)^-1 = B_plant(1) diag(1, 1, 1, 1, r, r) B_model(1)^-1` with
    /// `r = Q_p / Q_m = rho_plant / rho_model` (both feel the same airspeed): the wrench a
    /// model-based command produces on the plant is `N3_plant + K (F - N3_model)`, one constant
    /// matrix and no division in the hot loop.
    k_cmd: Mat6,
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
        let m = mass_matrix(&theta);
        let block_inv = |idx: [usize; 3]| {
            Mat3::from_fn(|i, j| m[(idx[i], idx[j])])
                .try_inverse()
                .ok_or_else(|| SimError::config("plant", "theta", "mass matrix is singular"))
        };
        let m_inv_blocks = [block_inv(M_BLOCKS[0])?, block_inv(M_BLOCKS[1])?];
        let b1_inv_model = input_matrix(&model, 1.0).try_inverse().ok_or_else(|| {
            SimError::config(
                "model",
                "input matrix",
                "B is singular for these propeller positions and control-surface coefficients (C_m4 + x_p C_z4 or C_n4 sin(xi) + C_y4 (x_p sin(xi) - y_p cos(xi)) is zero)",
            )
        })?;
        let b1_plant = input_matrix(&prm, 1.0);
        let r = prm.rho_kg_m3 / model.rho_kg_m3;
        let scale = Mat6::from_diagonal(&Vec6::new(1.0, 1.0, 1.0, 1.0, r, r));
        Ok(Plant {
            k_cmd: b1_plant * scale * b1_inv_model,
            prm,
            model,
            theta,
            m_inv_blocks,
            matched: aero_matched(&prm, &model),
            munk,
            b1_inv_model,
            b1_plant,
        })
    }

    /// B is singular without dynamic pressure (the control surfaces do nothing).
    #[inline(always)]
    pub fn check_dynamic_pressure(&self, ad: &AirData, t_s: f64) -> Result<f64, SimError> {
        let q = ad.q_pa(self.model.rho_kg_m3);
        if !(q > 0.0) {
            return Err(singular_input(t_s, q, ad.speed_m_s));
        }
        Ok(q)
    }

    /// `u = B_model^-1 (F - N3_model)`.
    #[inline(always)]
    pub fn u_for_wrench_at(&self, ad: &AirData, wrench: &Vec6, t_s: f64) -> Result<Vec6, SimError> {
        self.u_for_wrench_with(ad, &aero_forces(&self.model, ad), wrench, t_s)
    }

    /// [`Self::u_for_wrench_at`] with `N3_model` at `ad` given (`n3_model`).
    #[inline(always)]
    pub fn u_for_wrench_with(
        &self,
        ad: &AirData,
        n3_model: &Vec6,
        wrench: &Vec6,
        t_s: f64,
    ) -> Result<Vec6, SimError> {
        let q = self.check_dynamic_pressure(ad, t_s)?;
        let mut u = self.b1_inv_model * (wrench - n3_model);
        u[4] /= q;
        u[5] /= q;
        Ok(u)
    }

    /// `N3_plant` at `ad` from `N3_model` at `ad`: the same bits when [`Plant::matched`] (the
    /// same coefficients and density), else evaluated.
    #[inline(always)]
    pub fn n3_plant_from_model(&self, ad: &AirData, n3_model: &Vec6) -> Vec6 {
        if self.matched {
            *n3_model
        } else {
            aero_forces(&self.prm, ad)
        }
    }

    /// `N3_plant + B_plant u`.
    #[inline(always)]
    pub fn wrench_of_u_at(&self, ad: &AirData, u: &Vec6) -> Vec6 {
        self.wrench_of_u_with(ad, &aero_forces(&self.prm, ad), u)
    }

    /// [`Self::wrench_of_u_at`] with `N3_plant` at `ad` given (`n3_plant`).
    #[inline(always)]
    pub fn wrench_of_u_with(&self, ad: &AirData, n3_plant: &Vec6, u: &Vec6) -> Vec6 {
        let q = ad.q_pa(self.prm.rho_kg_m3);
        let scaled = Vec6::new(u[0], u[1], u[2], u[3], q * u[4], q * u[5]);
        n3_plant + self.b1_plant * scaled
    }

    /// `B_plant(Q) du` at air data `ad` (the change of the wrench when the input changes by
    /// `du`).
    #[inline(always)]
    pub fn b_mul_at(&self, ad: &AirData, du: &Vec6) -> Vec6 {
        let q = ad.q_pa(self.prm.rho_kg_m3);
        self.b1_plant * Vec6::new(du[0], du[1], du[2], du[3], q * du[4], q * du[5])
    }

    /// `u = B_model^-1 (F - N3_model)` at body velocity `y`.
    pub fn u_for_wrench(&self, y: &Vec6, wrench: &Vec6, t_s: f64) -> Result<Vec6, SimError> {
        self.u_for_wrench_at(&AirData::new(y), wrench, t_s)
    }

    /// `N3_plant + B_plant u` at body velocity `y`.
    pub fn wrench_of_u(&self, y: &Vec6, u: &Vec6) -> Vec6 {
        self.wrench_of_u_at(&AirData::new(y), u)
    }

    /// The wrench the plant feels for a model-based wrench command `F` at air data `ad`:
    /// `N3_plant + B_plant B_model^-1 (F - N3_model) = N3_plant + K (F - N3_model)` (one
    /// constant matrix, no solve; `F` itself when [`Plant::matched`]).
    #[inline(always)]
    pub fn wrench_of_model_command(
        &self,
        ad: &AirData,
        f: &Vec6,
        t_s: f64,
    ) -> Result<Vec6, SimError> {
        if self.matched {
            return Ok(*f);
        }
        self.check_dynamic_pressure(ad, t_s)?;
        Ok(aero_forces(&self.prm, ad) + self.k_cmd * (f - aero_forces(&self.model, ad)))
    }

    /// `ydot = M^-1 (T theta + wrench)`.
    #[inline(always)]
    pub fn ydot<V: Lane4>(&self, t_rows: &Rows<V>, wrench: &Vec6) -> Vec6 {
        let f = rows::mul_vec(t_rows, &self.theta) + wrench;
        let mut out = Vec6::zeros();
        for (blk, idx) in self.m_inv_blocks.iter().zip(M_BLOCKS) {
            let o = blk * Vec3::new(f[idx[0]], f[idx[1]], f[idx[2]]);
            for k in 0..3 {
                out[idx[k]] = o[k];
            }
        }
        out
    }

    /// `M^-1` (dense, from its blocks).
    pub fn m_inv(&self) -> Mat6 {
        let mut m = Mat6::zeros();
        for (blk, idx) in self.m_inv_blocks.iter().zip(M_BLOCKS) {
            for i in 0..3 {
                for j in 0..3 {
                    m[(idx[i], idx[j])] = blk[(i, j)];
                }
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The block inverse equals the dense inverse of M (whose other entries are exact zeros),
    /// and `ydot` equals the dense `M^-1 (T theta + wrench)`.
    #[test]
    fn block_inverse_equals_dense_inverse() {
        let prm = AirshipParams::default();
        let plant = Plant::new(prm, prm, true).unwrap();
        let m = mass_matrix(&plant.theta);
        for (i, j) in (0..6).flat_map(|i| (0..6).map(move |j| (i, j))) {
            if (i % 2) != (j % 2) {
                assert_eq!(m[(i, j)], 0.0, "M[{i}, {j}]");
            }
        }
        let dense = m.try_inverse().unwrap();
        assert!((plant.m_inv() - dense).amax() <= 1e-15 * dense.amax());
        let trig = crate::kinematics::Trig::new(&Vec3::new(0.1, -0.2, 0.3));
        let y = Vec6::new(0.01, -0.02, 0.03, 5.0, 0.3, -0.2);
        let t = rows::coriolis::<crate::simd::F4>(&trig, &y, prm.g_m_s2, true);
        let w = Vec6::new(1e5, -2e5, 3e4, 4e3, -5e3, 6e3);
        let want = dense * (rows::reg_of(&t).to_mat68() * plant.theta + w);
        assert!((plant.ydot(&t, &w) - want).amax() <= 1e-14 * want.amax());
    }

    /// The factorization-free `B(Q)^-1 = diag(1, 1, 1, 1, 1/Q, 1/Q) B(1)^-1` and
    /// `B(Q) = B(1) diag(1, 1, 1, 1, Q, Q)` equal a direct solve with `B(Q)`.
    #[test]
    fn scaled_input_matrix_equals_direct_solve() {
        let model = AirshipParams {
            rho_kg_m3: 0.08,
            ..AirshipParams::default()
        };
        let prm = AirshipParams::default();
        let plant = Plant::new(prm, model, false).unwrap();
        assert!(!plant.matched);
        for (k, speed) in [0.5, 5.0, 30.0].iter().enumerate() {
            let y = Vec6::new(0.01, -0.02, 0.03, *speed, 0.1 * k as f64, -0.2);
            let f = Vec6::new(1e5, -2e6, 3e5, 4e4, -5e3, 6e4);
            let ad = AirData::new(&y);
            let b = input_matrix(&model, ad.q_pa(model.rho_kg_m3));
            let want = b.lu().solve(&(f - aero_forces(&model, &ad))).unwrap();
            let got = plant.u_for_wrench(&y, &f, 0.0).unwrap();
            assert!(
                (got - want).norm() <= 1e-11 * want.norm(),
                "{got} vs {want}"
            );
            let bp = input_matrix(&prm, ad.q_pa(prm.rho_kg_m3));
            let want_w = aero_forces(&prm, &ad) + bp * got;
            assert!((plant.wrench_of_u(&y, &got) - want_w).norm() <= 1e-12 * want_w.norm());
        }
        for speed in [0.5, 5.0, 30.0] {
            let y = Vec6::new(0.01, -0.02, 0.03, speed, 0.4, -0.2);
            let f = Vec6::new(1e5, -2e6, 3e5, 4e4, -5e3, 6e4);
            let two_step = plant.wrench_of_u(&y, &plant.u_for_wrench(&y, &f, 0.0).unwrap());
            let got = plant
                .wrench_of_model_command(&AirData::new(&y), &f, 0.0)
                .unwrap();
            assert!(
                (got - two_step).amax() <= 1e-9 * two_step.amax(),
                "{got} vs {two_step}"
            );
        }
        let still = Vec6::zeros();
        assert!(matches!(
            plant.wrench_of_model_command(&AirData::new(&still), &Vec6::zeros(), 1.5),
            Err(SimError::SingularInput { .. })
        ));
        assert!(matches!(
            plant.u_for_wrench(&still, &Vec6::zeros(), 1.5),
            Err(SimError::SingularInput { .. })
        ));
    }
}
