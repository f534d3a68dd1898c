//! Desired states from a position reference (docs/model.md section 4).
//!
//! Frames: `zeta_c` in the NED Earth frame (x north, y east, z down), m. The desired body frame
//! (x forward, y right, z down) has the Earth-frame axes `R_g^c = [e_t, sigma e_n, sigma e_b]`
//! (columns) in [`AttitudeMode::Frenet`], with the Frenet frame `e_t = zd/|zd|`,
//! `e_b = (zd x zdd)/|zd x zdd|`, `e_n = e_b x e_t`, and `sigma = sgn(e_b3(0))` fixed at
//! construction (`sigma = -1` for a left turn seen from above, whose binormal points up). In
//! [`AttitudeMode::Level`] the body x axis is `e_t` and the roll is zero. [`AttitudeMode::Air`]
//! is the level mode applied to the air-relative path velocity `zd_air = zd - w_mean` (a
//! constant NED wind, m/s; docs/model.md section 12): `e_t = zd_air/|zd_air|`, while
//! `v_c = R_g^T zd` stays the ground velocity (with a lateral component in a cross wind).
//!
//! Sign conventions: `gamma_c = [phi_c, theta_c, psi_c]` are Z-Y-X Euler angles (rad), positive
//! pitch = nose up, positive yaw = from north towards east; `phi_c = atan2(r32, r33)`,
//! `theta_c = atan2(-r31, hypot(r11, r21))`, `psi_c = atan2(r21, r11)` with `psi_c` taken on the
//! 2 pi branch nearest a caller-supplied hint (the previous `psi_c`), so it is continuous.
//!
//! Outputs (units rad, rad/s, rad/s^2, m, m/s, m/s^2): `x_c = [gamma_c; zeta_c]`,
//! `y_c = [omega_c; v_c]`, `ydot_c = [omegadot_c; vdot_c]`, `R_c = R(gamma_c)`,
//! `Rdot_c = d/dt R(gamma_c(t))`. `gamma_c(t)` is evaluated on second-order jets of `zd, zdd`
//! and their derivatives, written out so that the three atan2 share their sums, so
//! `gammadot_c`, `gammaddot_c` and everything derived from them are exact (no finite
//! differences). The formula is written once (`lanes.rs`), generic over lanes:
//! [`ReferenceGenerator::eval_x`] is its one-time instance (the three atan2 on four lanes),
//! [`ReferenceGenerator::eval_x2`] its two-time instance (the two new stages of an RK4 step,
//! on two SIMD lanes, bit-identical to two `eval_x` calls).
//!
//! ```text
//! omega_c    = R_gamma^-1 gammadot_c
//! omegadot_c = R_gamma^-1 [gammaddot_c - Rdot_gamma(gamma_c; phidot_c, thetadot_c) omega_c]
//! v_c        = R_g^T zd,    vdot_c = R_g^T zdd - omega_c x v_c
//! ```

use super::trajectory::{Derivs, Trajectory};
use crate::kinematics::{skew, Blk, Trig};
use crate::simd::isa::{self, Isa};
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
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AttitudeMode {
    /// Body axes along the Frenet frame: `[e_t, sigma e_n, sigma e_b]` (needs curvature).
    Frenet,
    /// Body x along the path, zero roll: `phi_c = 0`, `theta_c = -asin(e_t3)`,
    /// `psi_c = atan2(e_t2, e_t1)` (works for straight lines).
    Level,
    /// Level mode along the air-relative path velocity `zd - w_mean_m_s` (`w_mean_m_s`: the
    /// known mean wind, constant, NED, m/s): the hull points into the relative wind, so a
    /// cross wind gives a crab angle instead of sideslip. Needs `|zd - w_mean_m_s|` (and its
    /// horizontal part) away from zero.
    Air { w_mean_m_s: Vec3 },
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
    /// frame with `|e_b3| >= MIN_ABS_EB3`) and fix `sigma = sgn(e_b3(0))` (`+1` in level and
    /// air modes, where it is unused). Errors also for a non-finite wind in air mode.
    pub fn new(traj: Arc<dyn Trajectory>, mode: AttitudeMode) -> Result<Self, SimError> {
        let mut mode = mode;
        if let AttitudeMode::Air { w_mean_m_s: w } = &mut mode {
            // +0 for a zero of either sign, so that `zd - w` is `zd` bit for bit (x - (-0) is
            // +0 for x = -0).
            *w = w.map(|v| v + 0.0);
            for (i, v) in w.iter().enumerate() {
                if !v.is_finite() {
                    return Err(SimError::config(
                        format!("attitude_mode.w_mean_m_s[{i}]"),
                        format!("{v}"),
                        "must be finite",
                    ));
                }
            }
        }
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

    /// `sgn(e_b3(0))` in Frenet mode, `+1` in level and air modes.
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
    /// +-pi/2; both of the air-relative velocity in air mode) and, in Frenet mode, curvature < [`MIN_CURVATURE_1_M`] or
    /// `|e_b3| <` [`MIN_ABS_EB3`]; `FrenetFlip` when `sgn(e_b3) != sigma`.
    ///
    /// Runs in the instruction-set build of `crate::simd::isa::select` (the AVX2 build has
    /// three-operand instructions, far fewer register copies; no FMA, so the same bits).
    pub fn eval_x(&self, t_s: f64, psi_hint_rad: f64) -> Result<XRef, SimError> {
        isa::select(self.eval_x_kernel(t_s, psi_hint_rad))
    }

    /// [`Self::eval_x`] in build `isa` (a token: no check of the CPU).
    #[inline(always)]
    pub fn eval_x_on<I: Isa>(&self, isa: I, t_s: f64, psi_hint_rad: f64) -> Result<XRef, SimError> {
        isa.run(self.eval_x_kernel(t_s, psi_hint_rad))
    }

    #[inline(always)]
    fn eval_x_kernel(&self, t_s: f64, psi_hint_rad: f64) -> lanes::EvalX<'_> {
        lanes::EvalX {
            gen: self,
            t_s,
            psi_hint_rad,
        }
    }

    /// `(eval_x(t_a_s, psi_hint_rad)?, eval_x(t_b_s, psi_hint_rad)?)`, bit for bit and error
    /// for error, evaluated on two lanes (cheaper than two calls; in `lanes.rs`).
    pub fn eval_x2(
        &self,
        t_a_s: f64,
        t_b_s: f64,
        psi_hint_rad: f64,
    ) -> Result<(XRef, XRef), SimError> {
        isa::select(self.eval_x2_kernel(t_a_s, t_b_s, psi_hint_rad))
    }

    /// [`Self::eval_x2`] in build `isa` (the step loop's: no check of the CPU).
    #[inline(always)]
    pub fn eval_x2_on<I: Isa>(
        &self,
        isa: I,
        t_a_s: f64,
        t_b_s: f64,
        psi_hint_rad: f64,
    ) -> Result<(XRef, XRef), SimError> {
        isa.run(self.eval_x2_kernel(t_a_s, t_b_s, psi_hint_rad))
    }

    #[inline(always)]
    fn eval_x2_kernel(&self, t_a_s: f64, t_b_s: f64, psi_hint_rad: f64) -> lanes::EvalX2<'_> {
        lanes::EvalX2 {
            gen: self,
            t_s: [t_a_s, t_b_s],
            psi_hint_rad,
        }
    }

    /// Desired states at `t_s` (s): [`eval_x`](Self::eval_x) plus the body-frame rates
    /// `y_c`, `ydot_c` of docs/model.md (4) and `R_c`, `Rdot_c` (same errors as `eval_x`).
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

/// All 15 trajectory numbers must be finite.
#[inline]
fn check_derivs(t_s: f64, d: &Derivs) -> Result<(), SimError> {
    // The sum is finite if all are (NaN or infinite otherwise, whatever the association); a
    // finite sum is the fast path, the rest (including an overflowing sum of finite numbers)
    // is sorted out off line. Summed on four lanes.
    if derivs_sum(d).sum().is_finite() {
        Ok(())
    } else {
        first_non_finite(t_s, d)
    }
}

/// The 15 trajectory numbers summed on four lanes.
#[inline(always)]
fn derivs_sum(d: &Derivs) -> F4 {
    let v = &d.d;
    F4([v[0].x, v[0].y, v[0].z, v[1].x])
        + F4([v[1].y, v[1].z, v[2].x, v[2].y])
        + F4([v[2].z, v[3].x, v[3].y, v[3].z])
        + F4([v[4].x, v[4].y, v[4].z, 0.0])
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

mod lanes;

#[cfg(test)]
mod tests;

#[cfg(test)]
mod instances;

#[cfg(test)]
mod air_tests;
