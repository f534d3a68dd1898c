//! Kinematics of docs/model.md section 2: `xdot = R(gamma) y` with `R = blockdiag(R_gamma, R_g)`.
//!
//! * `gamma = [phi, theta, psi]` are Z-Y-X Euler angles (roll, pitch, yaw) in rad of the body
//!   frame (x forward, y right, z down) relative to the NED Earth frame.
//! * `R_gamma` maps the body angular rate `omega = [p, q, r]` (rad/s) to `gammadot`;
//!   `R_g` rotates body-frame vectors into the Earth frame (so `zetadot = R_g [u, v, w]`).
//! * `P = R^-1 = blockdiag(R_gamma^-1, R_g^T)`; valid while `|theta| < pi/2`.
//! * `Rdot` is the exact time derivative along the motion: `Rdot_g = R_g S(omega)`,
//!   `Rdot_gamma = dR_gamma/dphi phidot + dR_gamma/dtheta thetadot`.
//!
//! All matrices here are block diagonal; [`Blk`] stores the two 3x3 blocks and applies them
//! without forming the 6x6 matrix.

use crate::simd::{Lane4, F4};
use crate::{Mat3, Mat6, Vec3, Vec6};

/// Skew-symmetric matrix with `S(a) b = a x b`.
#[inline(always)]
pub fn skew(a: &Vec3) -> Mat3 {
    Mat3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// `a S(w)`: row `i` is `a_i x w` (18 multiplications instead of the 27 of a dense product,
/// whose multiplications by the zeros of `S(w)` cannot be dropped under IEEE rules).
#[inline(always)]
pub fn mul_skew(a: &Mat3, w: &Vec3) -> Mat3 {
    let row = |i: usize| {
        let (x, y, z) = (a[(i, 0)], a[(i, 1)], a[(i, 2)]);
        [y * w.z - z * w.y, z * w.x - x * w.z, x * w.y - y * w.x]
    };
    let (r0, r1, r2) = (row(0), row(1), row(2));
    Mat3::new(
        r0[0], r0[1], r0[2], r1[0], r1[1], r1[2], r2[0], r2[1], r2[2],
    )
}

/// Sines and cosines of the Euler angles, computed once and shared by every matrix.
#[derive(Debug, Clone, Copy)]
pub struct Trig {
    pub sphi: f64,
    pub cphi: f64,
    pub sth: f64,
    pub cth: f64,
    pub spsi: f64,
    pub cpsi: f64,
}

impl Trig {
    #[inline(always)]
    pub fn new(gamma: &Vec3) -> Self {
        Self::on_lanes::<F4>(gamma)
    }

    /// The same values, computed on lanes `V` (see [`crate::simd::Lane4`]).
    #[inline(always)]
    pub fn on_lanes<V: Lane4>(gamma: &Vec3) -> Self {
        let [(sphi, cphi), (sth, cth), (spsi, cpsi)] =
            crate::fastmath::sin_cos3_on::<V>([gamma.x, gamma.y, gamma.z]);
        Trig {
            sphi,
            cphi,
            sth,
            cth,
            spsi,
            cpsi,
        }
    }

    /// `R_gamma`: body rates -> Euler-angle rates.
    #[inline(always)]
    pub fn r_gamma(&self) -> Mat3 {
        // One division (sec theta) instead of three.
        let sec = 1.0 / self.cth;
        let t = self.sth * sec;
        Mat3::new(
            1.0,
            self.sphi * t,
            self.cphi * t,
            0.0,
            self.cphi,
            -self.sphi,
            0.0,
            self.sphi * sec,
            self.cphi * sec,
        )
    }

    /// `R_gamma^-1`: Euler-angle rates -> body rates.
    #[inline(always)]
    pub fn r_gamma_inv(&self) -> Mat3 {
        Mat3::new(
            1.0,
            0.0,
            -self.sth,
            0.0,
            self.cphi,
            self.sphi * self.cth,
            0.0,
            -self.sphi,
            self.cphi * self.cth,
        )
    }

    /// `Rdot_gamma = dR_gamma/dphi * phidot + dR_gamma/dtheta * thetadot`.
    #[inline(always)]
    pub fn r_gamma_dot(&self, phidot: f64, thetadot: f64) -> Mat3 {
        let (s, c) = (self.sphi, self.cphi);
        let sec = 1.0 / self.cth;
        let t = self.sth * sec;
        let sec2 = sec * sec;
        Mat3::new(
            0.0,
            c * t * phidot + s * sec2 * thetadot,
            -s * t * phidot + c * sec2 * thetadot,
            0.0,
            -s * phidot,
            -c * phidot,
            0.0,
            c * sec * phidot + s * t * sec * thetadot,
            -s * sec * phidot + c * t * sec * thetadot,
        )
    }

    /// `R_g`: body -> Earth (NED) rotation.
    #[inline(always)]
    pub fn r_g(&self) -> Mat3 {
        let Trig {
            sphi,
            cphi,
            sth,
            cth,
            spsi,
            cpsi,
        } = *self;
        Mat3::new(
            cth * cpsi,
            sth * cpsi * sphi - spsi * cphi,
            sth * cpsi * cphi + spsi * sphi,
            cth * spsi,
            sth * spsi * sphi + cpsi * cphi,
            sth * spsi * cphi - cpsi * sphi,
            -sth,
            cth * sphi,
            cth * cphi,
        )
    }
}

/// A block-diagonal 6x6 matrix `blockdiag(a, g)` (angular block first).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blk {
    pub a: Mat3,
    pub g: Mat3,
}

impl Blk {
    #[inline(always)]
    pub fn new(a: Mat3, g: Mat3) -> Self {
        Blk { a, g }
    }

    #[inline(always)]
    pub fn mul_vec(&self, v: &Vec6) -> Vec6 {
        let top = self.a * v.fixed_rows::<3>(0);
        let bot = self.g * v.fixed_rows::<3>(3);
        Vec6::new(top.x, top.y, top.z, bot.x, bot.y, bot.z)
    }

    /// `self^T v`.
    #[inline(always)]
    pub fn tr_mul_vec(&self, v: &Vec6) -> Vec6 {
        let top = self.a.tr_mul(&v.fixed_rows::<3>(0));
        let bot = self.g.tr_mul(&v.fixed_rows::<3>(3));
        Vec6::new(top.x, top.y, top.z, bot.x, bot.y, bot.z)
    }

    /// The dense 6x6 matrix (for tests and diagnostics).
    pub fn to_mat6(&self) -> Mat6 {
        let mut m = Mat6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.a);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.g);
        m
    }
}

/// R, P = R^-1 and Rdot at one attitude and angular rate.
#[derive(Debug, Clone, Copy)]
pub struct Kinematics {
    pub trig: Trig,
    pub r: Blk,
    pub p: Blk,
    pub rdot: Blk,
    /// The body angular rate the matrices were built for (rad/s).
    pub omega: Vec3,
}

impl Kinematics {
    /// Kinematic matrices at attitude `gamma` (rad) and body angular rate `omega` (rad/s).
    #[inline(always)]
    pub fn new(gamma: &Vec3, omega: &Vec3) -> Self {
        Self::on_lanes::<F4>(gamma, omega)
    }

    /// The same values, with the trigonometry on lanes `V`.
    #[inline(always)]
    pub fn on_lanes<V: Lane4>(gamma: &Vec3, omega: &Vec3) -> Self {
        let trig = Trig::on_lanes::<V>(gamma);
        let r_gamma = trig.r_gamma();
        let r_g = trig.r_g();
        let gammadot = r_gamma * omega;
        let rdot = Blk::new(
            trig.r_gamma_dot(gammadot.x, gammadot.y),
            mul_skew(&r_g, omega),
        );
        Kinematics {
            trig,
            r: Blk::new(r_gamma, r_g),
            p: Blk::new(trig.r_gamma_inv(), r_g.transpose()),
            rdot,
            omega: *omega,
        }
    }

    /// `Rdot v`, its linear half as `R_g (omega x v_lin)` (15 multiplications instead of the 18
    /// of forming `R_g S(omega)` plus the 9 of applying it; equal to `rdot.mul_vec(v)` to
    /// round-off).
    #[inline(always)]
    pub fn rdot_mul(&self, v: &Vec6) -> Vec6 {
        let (ang, lin) = halves(v);
        // The first column of Rdot_gamma is zero.
        let d = &self.rdot.a;
        let top = Vec3::new(
            d[(0, 1)] * ang.y + d[(0, 2)] * ang.z,
            d[(1, 1)] * ang.y + d[(1, 2)] * ang.z,
            d[(2, 1)] * ang.y + d[(2, 2)] * ang.z,
        );
        join(&top, &(self.r.g * self.omega.cross(&lin)))
    }

    /// `P v` (the angular block `R_gamma^-1 = [[1, 0, -s_th], [0, c_phi, s_phi c_th], [0, -s_phi,
    /// c_phi c_th]]` applied by its nonzeros).
    #[inline(always)]
    pub fn p_mul(&self, v: &Vec6) -> Vec6 {
        let (ang, lin) = halves(v);
        let a = &self.p.a;
        let top = Vec3::new(
            ang.x + a[(0, 2)] * ang.z,
            a[(1, 1)] * ang.y + a[(1, 2)] * ang.z,
            a[(2, 1)] * ang.y + a[(2, 2)] * ang.z,
        );
        join(&top, &(self.p.g * lin))
    }

    /// `R^T v` (the first column of `R_gamma` is `e_1`).
    #[inline(always)]
    pub fn r_tr_mul(&self, v: &Vec6) -> Vec6 {
        let (ang, lin) = halves(v);
        let a = &self.r.a;
        let top = Vec3::new(
            ang.x,
            a[(0, 1)] * ang.x + a[(1, 1)] * ang.y + a[(2, 1)] * ang.z,
            a[(0, 2)] * ang.x + a[(1, 2)] * ang.y + a[(2, 2)] * ang.z,
        );
        join(&top, &self.r.g.tr_mul(&lin))
    }
}

/// Split a 6-vector into its angular (first) and linear (second) halves.
#[inline(always)]
pub fn halves(v: &Vec6) -> (Vec3, Vec3) {
    (Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5]))
}

/// Join two 3-vectors into a 6-vector.
#[inline(always)]
pub fn join(a: &Vec3, b: &Vec3) -> Vec6 {
    Vec6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> (Vec3, Vec3) {
        (Vec3::new(0.3, -0.7, 2.1), Vec3::new(0.05, -0.02, 0.11))
    }

    #[test]
    fn inverses_hold() {
        let (g, w) = sample();
        let k = Kinematics::new(&g, &w);
        let id = k.r.to_mat6() * k.p.to_mat6();
        assert!((id - Mat6::identity()).abs().max() < 1e-14);
        // R_g is a proper rotation.
        let rg = k.r.g;
        assert!((rg * rg.transpose() - Mat3::identity()).abs().max() < 1e-14);
        assert!((rg.determinant() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn rdot_matches_central_differences() {
        let (g0, w) = sample();
        let k = Kinematics::new(&g0, &w);
        let gammadot = k.r.a * w;
        // R along the path gamma(t) = g0 + t*gammadot with the same body rate: d/dt R(gamma(t)).
        let h = 1e-4;
        let r_at = |t: f64| Kinematics::new(&(g0 + gammadot * t), &w).r.to_mat6();
        let fd = (-r_at(2.0 * h) + 8.0 * r_at(h) - 8.0 * r_at(-h) + r_at(-2.0 * h)) / (12.0 * h);
        let err = (fd - k.rdot.to_mat6()).abs().max();
        assert!(err < 1e-10, "Rdot vs 5-point FD: {err:e}");
    }

    #[test]
    fn structured_products_equal_matrix_products() {
        let (g, w) = sample();
        let k = Kinematics::new(&g, &w);
        let v = Vec6::new(0.3, -1.2, 0.7, 12.0, -3.0, 0.5);
        let want = k.rdot.to_mat6() * v;
        assert!((k.rdot_mul(&v) - want).amax() <= 1e-15 * want.amax());
        let want = k.p.to_mat6() * v;
        assert!((k.p_mul(&v) - want).amax() <= 1e-15 * want.amax());
        let want = k.r.to_mat6().transpose() * v;
        assert!((k.r_tr_mul(&v) - want).amax() <= 1e-15 * want.amax());
    }

    #[test]
    fn mul_skew_equals_dense_product() {
        let (g, w) = sample();
        let a =
            Trig::new(&g).r_g() * 3.0 + Mat3::new(0.1, -0.2, 0.3, 0.0, 1.0, -2.0, 4.0, 0.5, 0.0);
        assert!((mul_skew(&a, &w) - a * skew(&w)).abs().max() <= 1e-15);
    }

    #[test]
    fn rotation_of_known_angles() {
        // Pure yaw of 90 degrees: body x points east.
        let t = Trig::new(&Vec3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
        let ex = t.r_g() * Vec3::x();
        assert!((ex - Vec3::y()).norm() < 1e-15);
        // Pure pitch up: body x points up (negative z in NED).
        let t = Trig::new(&Vec3::new(0.0, 0.3, 0.0));
        let ex = t.r_g() * Vec3::x();
        assert!((ex - Vec3::new(0.3f64.cos(), 0.0, -0.3f64.sin())).norm() < 1e-15);
    }
}
