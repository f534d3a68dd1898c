//! The plant's right-hand side generic over the scalar ([`Scalar`]): `f64`, dual numbers
//! (exact Jacobians) and complex numbers (complex-step oracle).
//!
//! At plant state `x = [gamma; zeta]` (rad, m NED), body velocity `y = [omega; v]` (rad/s,
//! m/s; air-relative `y_r` when there is wind, as the closed loop integrates it) and input
//! vector `u` (docs/model.md section 3.6):
//!
//! ```text
//! still air (docs/model.md sections 2, 3):
//!   xdot = R(gamma) y,     M ydot = T(gamma, y) theta + N3(y) + B(Q) u
//! wind w(t, zeta) = w_mean + w_shear (h - h_ref) + w_turb(t), h = -zeta_D (section 11):
//!   gammadot = R_gamma omega,   zetadot = R_g (v_r + R_g^T w)
//!   M ydot_r = T(gamma, y_r) theta + N3(y_r) + B(Q_r) u + G_w
//!   G_w = [-(m r_G) x R_g^T wdot; 0],   wdot = dw_turb/dt - w_shear zetadot_D
//! ```
//!
//! **A second code path, on purpose.** The hot loop's f64 and four-lane code
//! ([`crate::environment::plant_rhs`], the closed loop) is left exactly as it is (no change and
//! no slow-down); this file repeats its composition with the scalar as a type parameter, in
//! the same order of operations where it matters (the air data of `rust/dynamics/aero.rs`
//! without atan2, the sines and cosines of [`crate::fastmath`], `M^-1` as its two 3x3 blocks).
//! The test `f64_instantiation_equals_plant_rhs` (`rust/linearize/tests.rs`) holds the two
//! together: the `f64` instantiation equals `plant_rhs` to 1e-14 relative at random states,
//! with and without wind (shear and turbulence included).
//!
//! The turbulence is a function of time only, so at a given `t` it enters as a constant
//! ([`TurbSample`]): its partials with respect to the state and input are zero; the shear
//! makes the wind depend on the state through the altitude.

use super::scalar::Scalar;
use crate::dynamics::{input_matrix, Plant};
use crate::environment::{TurbSample, Wind};
use crate::params::AirshipParams;
use crate::{Vec3, Vec6};

/// The two index sets on which `M` (and `M^-1`) is block diagonal (docs/model.md section 3.3).
const M_BLOCKS: [[usize; 3]; 2] = [[0, 2, 4], [1, 3, 5]];

/// The wind at one time: `w(t, zeta) = mean + shear (h - h_ref) + turb.w`, and the turbulence's
/// time derivative `turb.wdot` (NED, m/s, m/s^2).
#[derive(Debug, Clone, Copy)]
pub struct WindAt {
    pub mean_m_s: Vec3,
    pub shear_per_m: Vec3,
    pub h_ref_m: f64,
    pub turb: TurbSample,
}

impl WindAt {
    /// `wind` at time `t_s` (the turbulence exactly evaluated, as `Environment::stage_at`).
    pub fn new(wind: &Wind, t_s: f64) -> Self {
        WindAt {
            mean_m_s: wind.mean_m_s(),
            shear_per_m: wind.shear_per_m(),
            h_ref_m: wind.h_ref_m(),
            turb: wind.turbulence_at(t_s),
        }
    }
}

/// The constants of the plant (f64) for the generic evaluation.
#[derive(Debug, Clone)]
pub struct GenericPlant {
    prm: AirshipParams,
    theta: [f64; 8],
    /// `M^-1` blocks on [`M_BLOCKS`].
    m_inv: [[[f64; 3]; 3]; 2],
    /// `B(Q = 1)` of the plant, row-major.
    b1: [[f64; 6]; 6],
    munk: bool,
    wind: Option<WindAt>,
}

/// `a0 b0 + a1 b1 + a2 b2`, summed left to right (the order of nalgebra's 3x3 products).
#[inline(always)]
fn dot3<S: Scalar>(a: [S; 3], b: [S; 3]) -> S {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `(sin, cos)` of `atan2(y, x)` (`(0, 1)` at the origin), as `AirData`.
#[inline(always)]
fn atan2_sin_cos<S: Scalar>(y: S, x: S) -> (S, S) {
    let r = x.hypot(y);
    if r.re() > 0.0 {
        let inv = r.recip();
        (y * inv, x * inv)
    } else {
        (S::cst(0.0), S::cst(1.0))
    }
}

/// `(sin(a/2), cos(a/2))` from `sin a`, `cos a`, as `AirData`.
#[inline(always)]
fn half_angle<S: Scalar>(s: S, c: S) -> (S, S) {
    if c.re() >= 0.0 {
        let ch = ((c + 1.0) * 0.5).sqrt();
        (s / (ch * 2.0), ch)
    } else {
        let sh = ((-c + 1.0) * 0.5).sqrt().copysign(s);
        (sh, s / (sh * 2.0))
    }
}

impl GenericPlant {
    /// The plant of `plant` (its own parameters, `theta` and Munk option) in still air
    /// (`wind = None`) or in `wind` at time `t_s`.
    pub fn new(plant: &Plant, wind: Option<&Wind>, t_s: f64) -> Self {
        let m_inv_dense = plant.m_inv();
        let m_inv = M_BLOCKS.map(|idx| idx.map(|i| idx.map(|j| m_inv_dense[(i, j)])));
        let b = input_matrix(&plant.prm, 1.0);
        GenericPlant {
            prm: plant.prm,
            theta: std::array::from_fn(|i| plant.theta[i]),
            m_inv,
            b1: std::array::from_fn(|i| std::array::from_fn(|j| b[(i, j)])),
            munk: plant.munk,
            wind: wind
                .filter(|w| !w.is_still_air())
                .map(|w| WindAt::new(w, t_s)),
        }
    }

    /// `(xdot, ydot)` at `x`, `y` (air-relative with wind) and `u` (see the module docs).
    #[inline(always)]
    pub fn rhs<S: Scalar>(&self, x: &[S; 6], y: &[S; 6], u: &[S; 6]) -> ([S; 6], [S; 6]) {
        let (sphi, cphi) = x[0].sin_cos();
        let (sth, cth) = x[1].sin_cos();
        let (spsi, cpsi) = x[2].sin_cos();
        // R_gamma and R_g (docs/model.md section 2).
        let sec = cth.recip();
        let tth = sth * sec;
        let r_g = [
            [
                cth * cpsi,
                sth * cpsi * sphi - spsi * cphi,
                sth * cpsi * cphi + spsi * sphi,
            ],
            [
                cth * spsi,
                sth * spsi * sphi + cpsi * cphi,
                sth * spsi * cphi - cpsi * sphi,
            ],
            [-sth, cth * sphi, cth * cphi],
        ];
        let col = |j: usize| [r_g[0][j], r_g[1][j], r_g[2][j]];
        let r_g_tr = [col(0), col(1), col(2)];
        let omega = [y[0], y[1], y[2]];
        // The ground-relative velocity (section 11): v_r + R_g^T w.
        let mut v = [y[3], y[4], y[5]];
        if let Some(w) = &self.wind {
            let dh = -x[5] - w.h_ref_m;
            let wv: [S; 3] =
                std::array::from_fn(|i| dh * w.shear_per_m[i] + w.mean_m_s[i] + w.turb.w_m_s[i]);
            for i in 0..3 {
                v[i] = v[i] + dot3(r_g_tr[i], wv);
            }
        }
        // R_gamma omega, its constant entries (1 and the zeros of the first column) written out
        let [p, q, r] = omega;
        let mut xdot = [
            p + sphi * tth * q + cphi * tth * r,
            cphi * q - sphi * r,
            sphi * sec * q + cphi * sec * r,
            S::cst(0.0),
            S::cst(0.0),
            S::cst(0.0),
        ];
        for i in 0..3 {
            xdot[3 + i] = dot3(r_g[i], v);
        }
        // M ydot = T(gamma, y) theta + N3 + B u (+ G_w).
        let mut f = self.t_theta(&(sphi, cphi, sth, cth), y);
        let n3_q = self.aero(y);
        let wrench = self.wrench(&n3_q, u);
        if let Some(w) = &self.wind {
            let wdot: [S; 3] =
                std::array::from_fn(|i| -(xdot[5] * w.shear_per_m[i]) + w.turb.wdot_m_s2[i]);
            let a = [
                dot3(r_g_tr[0], wdot),
                dot3(r_g_tr[1], wdot),
                dot3(r_g_tr[2], wdot),
            ];
            let (mxg, mzg) = (self.theta[6], self.theta[7]);
            let g_w = [a[1] * mzg, a[2] * mxg - a[0] * mzg, -(a[1] * mxg)];
            for i in 0..3 {
                f[i] = f[i] + (wrench[i] + g_w[i]);
            }
            for i in 3..6 {
                f[i] = f[i] + wrench[i];
            }
        } else {
            for i in 0..6 {
                f[i] = f[i] + wrench[i];
            }
        }
        let mut ydot = [S::cst(0.0); 6];
        for (blk, idx) in self.m_inv.iter().zip(M_BLOCKS) {
            let fb = [f[idx[0]], f[idx[1]], f[idx[2]]];
            for k in 0..3 {
                // constants on the right: a scalar times a constant is the cheap product
                ydot[idx[k]] = fb[0] * blk[k][0] + fb[1] * blk[k][1] + fb[2] * blk[k][2];
            }
        }
        (xdot, ydot)
    }

    /// `T(gamma, y) theta` (docs/model.md section 3.4), from the attitude's
    /// `(sin phi, cos phi, sin theta, cos theta)`.
    #[inline(always)]
    fn t_theta<S: Scalar>(&self, trig: &(S, S, S, S), y: &[S; 6]) -> [S; 6] {
        let (sphi, cphi, sth, cth) = *trig;
        let th = &self.theta;
        let g = self.prm.g_m_s2;
        let [p, q, r, u, v, w] = *y;
        let gcs = cth * sphi * g;
        let gcc = cth * cphi * g;
        let gs = sth * g;
        let (qr, pr, pq) = (q * r, p * r, p * q);
        let (mut t14, mut t15, mut t24, mut t25) =
            (S::cst(0.0), S::cst(0.0), S::cst(0.0), S::cst(0.0));
        if self.munk {
            let (uw, uv) = (u * w, u * v);
            t14 = -uw;
            t15 = uw;
            t24 = uv;
            t25 = -uv;
        }
        [
            qr * th[1] - qr * th[2] + pq * th[3] + (u * r - w * p - gcs) * th[7],
            -(pr * th[0])
                + pr * th[2]
                + (r * r - p * p) * th[3]
                + t14 * th[4]
                + t15 * th[5]
                + (v * p - u * q - gcc) * th[6]
                + (v * r - w * q - gs) * th[7],
            pq * th[0] - pq * th[1] - qr * th[3]
                + t24 * th[4]
                + t25 * th[5]
                + (w * p - u * r + gcs) * th[6],
            (v * r - w * q) * th[5] + (q * q + r * r) * th[6] - pr * th[7],
            -(u * r * th[4]) + w * p * th[5] - pq * th[6] - qr * th[7],
            u * q * th[4] - v * p * th[5] - pr * th[6] + (p * p + q * q) * th[7],
        ]
    }

    /// `(N3, Q)` at the air-relative velocity `y` (docs/model.md section 3.5), the air data of
    /// `AirData::new` (no atan2: sines and cosines by algebra).
    #[inline(always)]
    fn aero<S: Scalar>(&self, y: &[S; 6]) -> ([S; 6], S) {
        let prm = &self.prm;
        let (u, v, w) = (y[3], y[4], y[5]);
        let v2 = u * u + v * v + w * w;
        let (sa, ca) = atan2_sin_cos(w, u);
        let (sb, cb) = atan2_sin_cos(v * ca, u);
        let (sa2, ca2) = half_angle(sa, ca);
        let (_, cb2) = half_angle(sb, cb);
        let q = v2 * (0.5 * prm.rho_kg_m3);
        let s2a = sa * 2.0 * ca;
        let s2b = sb * 2.0 * cb;
        let sbb = sb * sb.abs();
        let saa = sa * sa.abs();
        let (cm, cn, cx, cy, cz) = (&prm.c_m, &prm.c_n, &prm.c_x, &prm.c_y, &prm.c_z);
        let n3 = [
            q * prm.c_l1 * sbb,
            -q * (ca2 * cm[0] * s2a + s2a * cm[1] + saa * cm[2]),
            q * (cb2 * cn[0] * s2b + s2b * cn[1] + sbb * cn[2]),
            -q * (ca * cx[0] * ca * cb * cb + s2a * cx[1] * sa2),
            -q * (cb2 * cy[0] * s2b + s2b * cy[1] + sbb * cy[2]),
            -q * (ca2 * cz[0] * s2a + s2a * cz[1] + saa * cz[2]),
        ];
        (n3, q)
    }

    /// `N3 + B(Q) u = N3 + B(1) [u_1, u_2, u_3, u_4, Q u_5, Q u_6]` (docs/model.md section 3.6).
    #[inline(always)]
    fn wrench<S: Scalar>(&self, n3_q: &([S; 6], S), u: &[S; 6]) -> [S; 6] {
        let (n3, q) = n3_q;
        let scaled = [u[0], u[1], u[2], u[3], *q * u[4], *q * u[5]];
        std::array::from_fn(|i| {
            let mut acc: Option<S> = None;
            for (j, s) in scaled.iter().enumerate() {
                let b = self.b1[i][j];
                if b != 0.0 {
                    let t = *s * b;
                    acc = Some(acc.map_or(t, |a| a + t));
                }
            }
            acc.map_or(n3[i], |a| n3[i] + a)
        })
    }
}

/// `(xdot, ydot)` of [`GenericPlant::rhs`] for nalgebra vectors of f64.
pub fn rhs_f64(g: &GenericPlant, x: &Vec6, y: &Vec6, u: &Vec6) -> (Vec6, Vec6) {
    let arr = |v: &Vec6| std::array::from_fn::<f64, 6, _>(|i| v[i]);
    let (xd, yd) = g.rhs(&arr(x), &arr(y), &arr(u));
    (Vec6::from_column_slice(&xd), Vec6::from_column_slice(&yd))
}
