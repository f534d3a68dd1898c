//! Desired states from a position reference (spec section 4).
//!
//! Frames: `zeta_c` in the NED Earth frame (x north, y east, z down), m. The desired body frame
//! (x forward, y right, z down) has the Earth-frame axes `R_g^c = [e_t, sigma e_n, sigma e_b]`
//! (columns) in [`AttitudeMode::Frenet`], with the Frenet frame `e_t = zd/|zd|`,
//! `e_b = (zd x zdd)/|zd x zdd|`, `e_n = e_b x e_t`, and `sigma = sgn(e_b3(0))` fixed at
//! construction (`sigma = -1` for a left turn seen from above, whose binormal points up). In
//! [`AttitudeMode::Level`] the body x axis is `e_t` and the roll is zero.
//!
//! Sign conventions: `gamma_c = [phi_c, theta_c, psi_c]` are Z-Y-X Euler angles (rad), positive
//! pitch = nose up, positive yaw = from north towards east; `phi_c = atan2(r32, r33)`,
//! `theta_c = atan2(-r31, hypot(r11, r21))`, `psi_c = atan2(r21, r11)` with `psi_c` taken on the
//! 2 pi branch nearest a caller-supplied hint (the previous `psi_c`), so it is continuous.
//!
//! Outputs (units rad, rad/s, rad/s^2, m, m/s, m/s^2): `x_c = [gamma_c; zeta_c]`,
//! `y_c = [omega_c; v_c]`, `ydot_c = [omegadot_c; vdot_c]`, `R_c = R(gamma_c)`,
//! `Rdot_c = d/dt R(gamma_c(t))`. `gamma_c(t)` is evaluated on second-order jets
//! ([`super::jet`]) of `zd, zdd` and their derivatives (written out in `eval_x` so that the
//! three atan2 share their sums; the three atan2 values and their jets are computed on four
//! lanes, bit-identical to three scalar [`fastmath::atan2`] and jets), so `gammadot_c`,
//! `gammaddot_c` and everything derived from them are exact (no finite differences):
//!
//! [`ReferenceGenerator::eval_x2`] (in `desired_pair.rs`) gives `eval_x` at two times at once
//! (the two new stages of an RK4 step), on two SIMD lanes, bit-identical to two calls.
//!
//! ```text
//! omega_c    = R_gamma^-1 gammadot_c
//! omegadot_c = R_gamma^-1 [gammaddot_c - Rdot_gamma(gamma_c; phidot_c, thetadot_c) omega_c]
//! v_c        = R_g^T zd,    vdot_c = R_g^T zdd - omega_c x v_c
//! ```

use super::jet::Jet2;
use super::trajectory::{Derivs, Trajectory};
use crate::kinematics::{skew, Blk, Trig};
use crate::simd::F4;
use crate::{fastmath, SimError, Vec3, Vec6};
use std::f64::consts::TAU;
use std::sync::Arc;

/// Below this speed |zeta_c'| (m/s) the desired attitude is undefined.
pub const MIN_SPEED_M_S: f64 = 1e-9;
/// Below this horizontal speed (m/s) the desired pitch reaches +-pi/2 (Euler singularity).
pub const MIN_HORIZONTAL_SPEED_M_S: f64 = 1e-9;
/// Below this curvature (1/m) the Frenet frame is undefined.
pub const MIN_CURVATURE_1_M: f64 = 1e-12;
/// Below this |e_b3| the Frenet-based desired frame is about to flip.
pub const MIN_ABS_EB3: f64 = 1e-6;

/// How the desired attitude is derived from the path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AttitudeMode {
    /// Body axes along the Frenet frame: `[e_t, sigma e_n, sigma e_b]` (needs curvature).
    Frenet,
    /// Body x along the path, zero roll: `phi_c = 0`, `theta_c = -asin(e_t3)`,
    /// `psi_c = atan2(e_t2, e_t1)` (works for straight lines).
    Level,
}

/// The desired states at one time.
#[derive(Debug, Clone, Copy)]
pub struct Desired {
    /// `[phi_c, theta_c, psi_c (unwrapped), zeta_c]` (rad, m).
    pub x_c: Vec6,
    /// `[omega_c; v_c]` (rad/s, m/s), body frame.
    pub y_c: Vec6,
    /// `[omegadot_c; vdot_c]` (rad/s^2, m/s^2).
    pub ydot_c: Vec6,
    /// `R(gamma_c) = blockdiag(R_gamma, R_g)`.
    pub r_c: Blk,
    /// Exact `d/dt R(gamma_c(t))`.
    pub rdot_c: Blk,
    /// `d/dt gamma_c` (rad/s).
    pub gammadot_c: Vec3,
    /// `d^2/dt^2 gamma_c` (rad/s^2).
    pub gammaddot_c: Vec3,
    /// `xdot_c = [gammadot_c; zetadot_c] = R_c y_c`.
    pub xdot_c: Vec6,
    /// `xddot_c = [gammaddot_c; zetaddot_c] = Rdot_c y_c + R_c ydot_c`.
    pub xddot_c: Vec6,
}

/// The reference in the x coordinates of the error dynamics, all the controller needs:
/// `x_c = [gamma_c; zeta_c]`, `xdot_c = [gammadot_c; zetadot_c]`,
/// `xddot_c = [gammaddot_c; zetaddot_c]`. Cheaper than [`Desired`] (no trigonometry of
/// gamma_c, no body-frame quantities).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct XRef {
    pub x_c: Vec6,
    pub xdot_c: Vec6,
    pub xddot_c: Vec6,
}

impl Desired {
    /// The x-coordinate part.
    #[inline]
    pub fn xref(&self) -> XRef {
        XRef {
            x_c: self.x_c,
            xdot_c: self.xdot_c,
            xddot_c: self.xddot_c,
        }
    }
}

/// Turns a [`Trajectory`] into desired states; cheap to clone (the trajectory is shared).
#[derive(Debug, Clone)]
pub struct ReferenceGenerator {
    traj: Arc<dyn Trajectory>,
    mode: AttitudeMode,
    sigma: f64,
}

impl ReferenceGenerator {
    /// Check the reference at `t = 0` (finite, nonzero speed, and in Frenet mode an existing
    /// frame with `|e_b3| >= MIN_ABS_EB3`) and fix `sigma = sgn(e_b3(0))` (`+1` in level mode,
    /// where it is unused).
    pub fn new(traj: Arc<dyn Trajectory>, mode: AttitudeMode) -> Result<Self, SimError> {
        let d = traj.eval(0.0);
        check_derivs(0.0, &d)?;
        let mut sigma = 1.0;
        if mode == AttitudeMode::Frenet {
            let (zd, zdd) = (d.d[1], d.d[2]);
            let speed = check_speed(0.0, &zd)?;
            let c = zd.cross(&zdd);
            let eb3 = frenet_eb3(0.0, &c, speed)?;
            sigma = eb3.signum();
        }
        let gen = ReferenceGenerator { traj, mode, sigma };
        gen.eval(0.0, 0.0)?;
        Ok(gen)
    }

    /// `sgn(e_b3(0))` in Frenet mode, `+1` in level mode.
    #[inline]
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    #[inline]
    pub fn mode(&self) -> AttitudeMode {
        self.mode
    }

    #[inline]
    pub fn trajectory(&self) -> &dyn Trajectory {
        &*self.traj
    }

    /// Desired states at `t_s` (s). `psi_c` is put on the 2 pi branch nearest `psi_hint_rad`
    /// (pass the previous `psi_c`; consecutive calls must be less than pi apart in yaw).
    ///
    /// Errors: `NonFinite` for a non-finite trajectory value or hint; `FrenetDegenerate` for
    /// speed < [`MIN_SPEED_M_S`], horizontal speed < [`MIN_HORIZONTAL_SPEED_M_S`] (pitch
    /// +-pi/2) and, in Frenet mode, curvature < [`MIN_CURVATURE_1_M`] or
    /// `|e_b3| <` [`MIN_ABS_EB3`]; `FrenetFlip` when `sgn(e_b3) != sigma`.
    ///
    /// Runs an AVX2 build of the same code where [`crate::simd::avx2_enabled`] (three-operand
    /// instructions, far fewer register copies; no FMA, so the same bits).
    pub fn eval_x(&self, t_s: f64, psi_hint_rad: f64) -> Result<XRef, SimError> {
        #[cfg(target_arch = "x86_64")]
        if crate::simd::avx2_enabled() {
            // SAFETY: the CPU has AVX2 (checked at run time).
            return unsafe { self.eval_x_avx2(t_s, psi_hint_rad) };
        }
        self.eval_x_sse2(t_s, psi_hint_rad)
    }

    /// [`Self::eval_x`] in the baseline build (out of line, so that `eval_x` itself is only
    /// the dispatch).
    #[inline(never)]
    fn eval_x_sse2(&self, t_s: f64, psi_hint_rad: f64) -> Result<XRef, SimError> {
        self.eval_x_body::<Sse2>(t_s, psi_hint_rad)
    }

    /// [`Self::eval_x`] compiled with AVX2. Safety: the CPU must have AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn eval_x_avx2(&self, t_s: f64, psi_hint_rad: f64) -> Result<XRef, SimError> {
        self.eval_x_body::<Avx2>(t_s, psi_hint_rad)
    }

    /// The body of [`Self::eval_x`], with the four-lane atan2 of `A` (no closures here: they
    /// would not get the AVX2 build's target features).
    #[inline(always)]
    fn eval_x_body<A: Atan4>(&self, t_s: f64, psi_hint_rad: f64) -> Result<XRef, SimError> {
        if !psi_hint_rad.is_finite() {
            return Err(non_finite(
                t_s,
                "psi hint for the reference yaw (rad)".into(),
                psi_hint_rad,
            ));
        }
        let derivs = self.traj.eval(t_s);
        check_derivs(t_s, &derivs)?;
        let d = &derivs.d;
        let speed = check_speed(t_s, &d[1])?;
        let hspeed = fastmath::hypot(d[1].x, d[1].y);
        if !(hspeed >= MIN_HORIZONTAL_SPEED_M_S) {
            return Err(degenerate(
                t_s,
                "horizontal speed (m/s) (vertical path: desired pitch would be +-pi/2)",
                hspeed,
            ));
        }
        // Jets in time, written out to share the pieces (h = hypot(zd_1, zd_2) = hspeed,
        // s = |zd| = speed): h^2 = x^2 + y^2 with (h^2)' = 2 p, (h^2)'' = 2 q, and
        // (s^2)' = 2 (p + z z'), (s^2)'' = 2 (q + z'^2 + z z''), for zd = [x, y, z].
        let (x, y, z) = (d[1].x, d[1].y, d[1].z);
        let (x1, y1, z1) = (d[2].x, d[2].y, d[2].z);
        let (x2, y2, z2) = (d[3].x, d[3].y, d[3].z);
        let h2 = x * x + y * y;
        let p = x * x1 + y * y1;
        let q = x1 * x1 + y1 * y1 + (x * x2 + y * y2);
        let ps = p + z * z1;
        let qs = q + z1 * z1 + z * z2;

        let h1 = p / hspeed;
        let h = Jet2::new(hspeed, h1, (q - h1 * h1) / hspeed);
        // phi = atan2(r32, r33) from the jets n3, r33 below; in level mode phi = 0, which the
        // lane computes exactly from (0, 1): atan2 = +0, derivatives +0.
        let (n3, r33, sigma) = match self.mode {
            AttitudeMode::Level => (Jet2::constant(0.0), Jet2::constant(1.0), 1.0),
            AttitudeMode::Frenet => {
                let c0 = d[1].cross(&d[2]);
                let eb3 = frenet_eb3(t_s, &c0, speed)?;
                // sgn(e_b3) != sigma (e_b3 is not NaN here, sigma is +-1).
                if eb3.is_sign_negative() != self.sigma.is_sign_negative() {
                    return Err(flip(t_s, eb3, self.sigma));
                }
                // r32 = sigma e_n3 = sigma (c x zd)_3 / (|c| |zd|), r33 = sigma e_b3
                // = sigma c_3 / |c|; multiply both by |c| |zd| > 0. For c = zd x zdd,
                // (c x zd)_3 = z' h^2 - z p and c_3 = x y' - y x' (psi's numerator); with p' = q
                // and q' = 3 (x' x'' + y' y'') + x x''' + y y''' their jets need no cross product.
                let (x3, y3, z3) = (d[4].x, d[4].y, d[4].z);
                let q1 = 3.0 * (x1 * x2 + y1 * y2) + (x * x3 + y * y3);
                let n3 = Jet2::new(
                    z1 * h2 - z * p,
                    z2 * h2 + z1 * p - z * q,
                    z3 * h2 + 3.0 * z2 * p - z * q1,
                );
                let c3 = Jet2::new(c0.z, x * y2 - y * x2, x1 * y2 - y1 * x2 + (x * y3 - y * x3));
                let s1 = ps / speed;
                let s = Jet2::new(speed, s1, (qs - s1 * s1) / speed);
                (n3, s * c3, self.sigma)
            }
        };
        // psi = atan2(e_t2, e_t1), theta = atan2(-e_t3, hypot(e_t1, e_t2)) (the positive factor
        // 1/|zd| cancels inside atan2), phi as above; the derivatives of atan2 are even in
        // (y, x) -> (-y, -x), so sigma only enters the value. One four-lane atan2, bit-identical
        // to three scalar ones.
        let [v_psi, v_theta, v_phi, _] =
            A::atan2_4([y, -z, n3.v * sigma, 0.0], [x, hspeed, r33.v * sigma, 1.0]);
        // The jets of atan2(y, x), given m = x^2 + y^2 > 0 and pm = (x^2 + y^2)' / 2:
        // atan2' = (x y' - y x') / m, atan2'' = ((x y'' - y x'') - 2 pm atan2') / m (the x' y'
        // terms cancel); on four lanes (psi, theta, phi, unused).
        // The jets of atan2(y, x), given m = x^2 + y^2 > 0 and pm = (x^2 + y^2)' / 2:
        // atan2' = (x y' - y x') / m, atan2'' = ((x y'' - y x'') - 2 pm atan2') / m (the x' y'
        // terms cancel); on four lanes (psi, theta, phi, unused).
        let yv = F4([y, -z, n3.v, 0.0]);
        let xv = F4([x, hspeed, r33.v, 1.0]);
        let m = F4([h2, h2 + z * z, n3.v * n3.v + r33.v * r33.v, 1.0]);
        let pm = F4([p, ps, n3.v * n3.d1 + r33.v * r33.d1, 0.0]);
        let d1 = (xv * F4([y1, -z1, n3.d1, 0.0]) - yv * F4([x1, h.d1, r33.d1, 0.0])) / m;
        let xy2 = xv * F4([y2, -z2, n3.d2, 0.0]) - yv * F4([x2, h.d2, r33.d2, 0.0]);
        let d2 = (xy2 - d1 * 2.0 * pm) / m;
        let (d1, d2) = (d1.0, d2.0);
        let mut psi = Jet2::new(v_psi, d1[0], d2[0]);
        let theta = Jet2::new(v_theta, d1[1], d2[1]);
        let phi = Jet2::new(v_phi, d1[2], d2[2]);
        psi.v += TAU * fastmath::round((psi_hint_rad - psi.v) / TAU);

        Ok(XRef {
            x_c: Vec6::new(phi.v, theta.v, psi.v, d[0].x, d[0].y, d[0].z),
            xdot_c: Vec6::new(phi.d1, theta.d1, psi.d1, d[1].x, d[1].y, d[1].z),
            xddot_c: Vec6::new(phi.d2, theta.d2, psi.d2, d[2].x, d[2].y, d[2].z),
        })
    }

    /// Desired states at `t_s` (s): [`eval_x`](Self::eval_x) plus the body-frame rates
    /// `y_c`, `ydot_c` of spec (4) and `R_c`, `Rdot_c` (same errors as `eval_x`).
    pub fn eval(&self, t_s: f64, psi_hint_rad: f64) -> Result<Desired, SimError> {
        let xr = self.eval_x(t_s, psi_hint_rad)?;
        let zd = Vec3::new(xr.xdot_c[3], xr.xdot_c[4], xr.xdot_c[5]);
        let zdd = Vec3::new(xr.xddot_c[3], xr.xddot_c[4], xr.xddot_c[5]);
        let gamma = Vec3::new(xr.x_c[0], xr.x_c[1], xr.x_c[2]);
        let gammadot = Vec3::new(xr.xdot_c[0], xr.xdot_c[1], xr.xdot_c[2]);
        let gammaddot = Vec3::new(xr.xddot_c[0], xr.xddot_c[1], xr.xddot_c[2]);

        let trig = Trig::new(&gamma);
        let r_gamma_inv = trig.r_gamma_inv();
        let r_g = trig.r_g();
        let r_gamma_dot = trig.r_gamma_dot(gammadot.x, gammadot.y);
        let omega = r_gamma_inv * gammadot;
        let omegadot = r_gamma_inv * (gammaddot - r_gamma_dot * omega);
        let v = r_g.tr_mul(&zd);
        let vdot = r_g.tr_mul(&zdd) - omega.cross(&v);

        Ok(Desired {
            x_c: xr.x_c,
            y_c: Vec6::new(omega.x, omega.y, omega.z, v.x, v.y, v.z),
            ydot_c: Vec6::new(omegadot.x, omegadot.y, omegadot.z, vdot.x, vdot.y, vdot.z),
            r_c: Blk::new(trig.r_gamma(), r_g),
            rdot_c: Blk::new(r_gamma_dot, r_g * skew(&omega)),
            gammadot_c: gammadot,
            gammaddot_c: gammaddot,
            xdot_c: xr.xdot_c,
            xddot_c: xr.xddot_c,
        })
    }
}

/// The four-lane atan2 for [`ReferenceGenerator::eval_x_body`]: [`fastmath::atan2_4`] (SSE2)
/// or [`fastmath::atan2_4_avx2`] (the same bits).
trait Atan4 {
    fn atan2_4(y: [f64; 4], x: [f64; 4]) -> [f64; 4];
}

struct Sse2;
impl Atan4 for Sse2 {
    #[inline(always)]
    fn atan2_4(y: [f64; 4], x: [f64; 4]) -> [f64; 4] {
        fastmath::atan2_4(y, x)
    }
}

/// Only used by `eval_x_avx2` (AVX2 code, entered after a run-time check).
#[cfg(target_arch = "x86_64")]
struct Avx2;
#[cfg(target_arch = "x86_64")]
impl Atan4 for Avx2 {
    #[inline(always)]
    fn atan2_4(y: [f64; 4], x: [f64; 4]) -> [f64; 4] {
        // SAFETY: only called from `eval_x_avx2`, which runs where the CPU has AVX2.
        unsafe { fastmath::atan2_4_avx2(y, x) }
    }
}

/// All 15 trajectory numbers must be finite.
#[inline]
fn check_derivs(t_s: f64, d: &Derivs) -> Result<(), SimError> {
    // The sum is finite if all are (NaN or infinite otherwise, whatever the association); a
    // finite sum is the fast path, the rest (including an overflowing sum of finite numbers)
    // is sorted out off line. Summed on four lanes.
    let v = &d.d;
    let sum = F4([v[0].x, v[0].y, v[0].z, v[1].x])
        + F4([v[1].y, v[1].z, v[2].x, v[2].y])
        + F4([v[2].z, v[3].x, v[3].y, v[3].z])
        + F4([v[4].x, v[4].y, v[4].z, 0.0]);
    if sum.sum().is_finite() {
        Ok(())
    } else {
        first_non_finite(t_s, d)
    }
}

/// The error for the first non-finite trajectory number, if any.
#[cold]
#[inline(never)]
fn first_non_finite(t_s: f64, d: &Derivs) -> Result<(), SimError> {
    for (k, v) in d.d.iter().enumerate() {
        for i in 0..3 {
            if !v[i].is_finite() {
                let state = format!("reference trajectory d^{k} zeta_c/dt^{k} [{i}]");
                return Err(non_finite(t_s, state, v[i]));
            }
        }
    }
    Ok(())
}

#[inline]
fn check_speed(t_s: f64, zd: &Vec3) -> Result<f64, SimError> {
    let speed = zd.norm();
    if !(speed >= MIN_SPEED_M_S) {
        return Err(degenerate(t_s, "speed |zeta_c'| (m/s)", speed));
    }
    Ok(speed)
}

/// `e_b3 = c_3 / |c|` for `c = zd x zdd`, after the curvature and `|e_b3|` checks.
#[inline]
fn frenet_eb3(t_s: f64, c: &Vec3, speed: f64) -> Result<f64, SimError> {
    let cn = c.norm();
    let kappa = cn / (speed * speed * speed);
    if !(kappa >= MIN_CURVATURE_1_M) {
        return Err(degenerate(t_s, "curvature (1/m)", kappa));
    }
    let eb3 = c.z / cn;
    if !(eb3.abs() >= MIN_ABS_EB3) {
        return Err(degenerate(t_s, "e_b3", eb3));
    }
    Ok(eb3)
}

// The error constructors, out of line (they allocate; keeps the hot path short).
#[cold]
#[inline(never)]
fn non_finite(t_s: f64, state: String, value: f64) -> SimError {
    SimError::NonFinite { t_s, state, value }
}

#[cold]
#[inline(never)]
fn degenerate(t_s: f64, what: &str, value: f64) -> SimError {
    SimError::FrenetDegenerate {
        t_s,
        what: what.into(),
        value,
    }
}

#[cold]
#[inline(never)]
fn flip(t_s: f64, e_b3: f64, sigma: f64) -> SimError {
    SimError::FrenetFlip { t_s, e_b3, sigma }
}

#[path = "desired_pair.rs"]
mod pair;

#[cfg(test)]
#[path = "desired_tests.rs"]
mod tests;

#[cfg(test)]
#[path = "desired_scalar.rs"]
mod scalar;
