//! The LQR baseline, docs/model.md section 18: a linear state-feedback tracking law
//! `u = u_ff - K e - K_i s`, `ds/dt = e_x`, designed on the plant linearised at a trim
//! (`stratotrack.lqr_design`).
//!
//! The error `e` (12) is taken in the frame in which the linear design holds, the reference's
//! heading frame (the plant is invariant under a rotation about the vertical and a horizontal
//! translation, docs/model.md section 18.1):
//!
//! * `e_gamma = gamma - gamma_c - gamma_0` (rad; `z1`'s attitude rows, the heading error on
//!   the branch of the reference nearest the airship's heading, less the trim attitude
//!   `gamma_0` of the design point: an airship flies level at its trim pitch);
//! * `e_zeta = R_z(psi_c)^T (zeta - zeta_c)` (m; the position error in the reference's
//!   heading frame: along track, cross track, down);
//! * `e_y = y - y_c` (rad/s, m/s; body rates and body velocity minus the reference's in the
//!   trimmed attitude, `y_c = R(gamma_c + gamma_0)^-1 xdot_c`).
//!
//! `e_x = [e_gamma; e_zeta]` (6) is integrated (the controller's states `s`, rad s and m s).
//! The command is the input vector itself (`Command::Actuator`, docs/model.md section 3.6:
//! `[F_1 cos mu_1, F_2 cos mu_2, F_1 sin mu_1, F_2 sin mu_2, delta_R, delta_E]`, N and rad),
//! realised by whichever actuation the scenario has.

use crate::control::controller::{Command, ControlOutputs, Controller};
use crate::control::TrackingContext;
use crate::error::{check_finite, SimError};
use crate::kinematics::Trig;
use crate::simd::Lane4;
use crate::{Mat6, Vec3, Vec6, Vec8};

/// The state-feedback gain: 6 inputs x 12 errors.
pub type Mat6x12 = nalgebra::SMatrix<f64, 6, 12>;
/// The tracking error `e = [e_gamma; e_zeta; e_y]`.
pub type Vec12 = nalgebra::SVector<f64, 12>;

/// The law's constants (docs/model.md section 18.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LqrGains {
    /// `K` (6 x 12) on `e = [e_gamma; e_zeta; e_y]` (N and rad per rad, m, rad/s, m/s).
    pub k: Mat6x12,
    /// `K_i` (6 x 6) on `s = int e_x dt` (zero: no integral action).
    pub k_i: Mat6,
    /// The feed-forward input `u_ff` (the trim input of the design point).
    pub u_ff: Vec6,
    /// The trim attitude `gamma_0 = [phi_0, theta_0, psi_0]` of the design point relative to
    /// the reference's attitude (rad).
    pub gamma_0: Vec3,
}

impl LqrGains {
    /// No feedback, zero feed-forward (the passive airship; the registry's example).
    pub fn zero() -> Self {
        LqrGains {
            k: Mat6x12::zeros(),
            k_i: Mat6::zeros(),
            u_ff: Vec6::zeros(),
            gamma_0: Vec3::zeros(),
        }
    }

    /// Every entry finite (`lqr.k[i][j]`, `lqr.k_i[i][j]`, `lqr.u_ff[i]`).
    pub fn validate(&self) -> Result<(), SimError> {
        for i in 0..6 {
            for j in 0..12 {
                check_finite(&format!("lqr.k[{i}][{j}]"), self.k[(i, j)])?;
            }
            for j in 0..6 {
                check_finite(&format!("lqr.k_i[{i}][{j}]"), self.k_i[(i, j)])?;
            }
            check_finite(&format!("lqr.u_ff[{i}]"), self.u_ff[i])?;
        }
        for i in 0..3 {
            check_finite(&format!("lqr.gamma_0[{i}]"), self.gamma_0[i])?;
        }
        if self.gamma_0[1].abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(SimError::config(
                "lqr.gamma_0[1]",
                self.gamma_0[1],
                "the trim pitch must be within (-pi/2, pi/2)",
            ));
        }
        Ok(())
    }

    /// `u = u_ff - K e - K_i s`.
    #[inline(always)]
    pub fn law(&self, e: &Vec12, s: &Vec6) -> Vec6 {
        self.u_ff - self.k * e - self.k_i * s
    }
}

/// Sines and cosines of `a - b` from those of `a` and `b` (angle-difference identities).
#[inline(always)]
fn trig_sub(a: &Trig, b: &Trig) -> Trig {
    let sub = |sa: f64, ca: f64, sb: f64, cb: f64| (sa * cb - ca * sb, ca * cb + sa * sb);
    let (sphi, cphi) = sub(a.sphi, a.cphi, b.sphi, b.cphi);
    let (sth, cth) = sub(a.sth, a.cth, b.sth, b.cth);
    let (spsi, cpsi) = sub(a.spsi, a.cpsi, b.spsi, b.cpsi);
    Trig {
        sphi,
        cphi,
        sth,
        cth,
        spsi,
        cpsi,
    }
}

/// The tracking error `e` of the module documentation at the context `ctx`
/// (`gamma_c = gamma - z1[0..3]`, `zeta_c = zeta - z1[3..6]`, `xdot_c = xdot - z2`) for the
/// trim attitude `gamma_0` (`sc_psi0 = (sin, cos)(gamma_0[2])`).
#[inline(always)]
pub fn tracking_error<V: Lane4>(
    ctx: &TrackingContext<V>,
    gamma_0: &Vec3,
    sc_psi0: (f64, f64),
) -> Vec12 {
    let z1 = &ctx.z1;
    let eg = Vec3::new(z1[0] - gamma_0[0], z1[1] - gamma_0[1], z1[2] - gamma_0[2]);
    let [(s0, c0), (s1, c1), (s2, c2)] = crate::fastmath::sin_cos3_on::<V>([eg.x, eg.y, eg.z]);
    let dz = Trig {
        sphi: s0,
        cphi: c0,
        sth: s1,
        cth: c1,
        spsi: s2,
        cpsi: c2,
    };
    // The trigonometry of gamma_c + gamma_0 = gamma - e_gamma.
    let tc = trig_sub(&ctx.kin.trig, &dz);
    // psi_c = (psi_c + psi_0) - psi_0.
    let (sp0, cp0) = sc_psi0;
    let (spc, cpc) = (tc.spsi * cp0 - tc.cpsi * sp0, tc.cpsi * cp0 + tc.spsi * sp0);
    let xdot_c = ctx.xdot - ctx.z2;
    let omega_c = tc.r_gamma_inv() * Vec3::new(xdot_c[0], xdot_c[1], xdot_c[2]);
    let v_c = tc.r_g().tr_mul(&Vec3::new(xdot_c[3], xdot_c[4], xdot_c[5]));
    let (dn, de) = (z1[3], z1[4]);
    let mut e = Vec12::zeros();
    e[0] = eg.x;
    e[1] = eg.y;
    e[2] = eg.z;
    e[3] = cpc * dn + spc * de;
    e[4] = -spc * dn + cpc * de;
    e[5] = z1[5];
    for i in 0..3 {
        e[6 + i] = ctx.y[i] - omega_c[i];
        e[9 + i] = ctx.y[3 + i] - v_c[i];
    }
    e
}

/// The LQR baseline as a closed-loop [`Controller`]. States: `s = int e_x dt` (6).
#[derive(Debug, Clone)]
pub struct LqrController {
    pub gains: LqrGains,
    /// Reported as the estimate (there is none): the scenario's `thetahat(0)`.
    pub theta_nom: Vec8,
    /// `(sin, cos)` of the trim heading `gamma_0[2]`.
    sc_psi0: (f64, f64),
}

impl LqrController {
    pub fn new(gains: LqrGains, theta_nom: Vec8) -> Self {
        LqrController {
            gains,
            theta_nom,
            sc_psi0: gains.gamma_0[2].sin_cos(),
        }
    }

    /// The tracking error `e` at `ctx` (module documentation).
    #[inline(always)]
    pub fn error<V: Lane4>(&self, ctx: &TrackingContext<V>) -> Vec12 {
        tracking_error(ctx, &self.gains.gamma_0, self.sc_psi0)
    }

    #[inline(always)]
    fn command<V: Lane4>(&self, ctx: &TrackingContext<V>, s: &[f64]) -> (Vec12, Vec6) {
        let e = self.error(ctx);
        let u = self.gains.law(&e, &Vec6::from_column_slice(&s[..6]));
        (e, u)
    }
}

impl Controller for LqrController {
    const N: usize = 6;

    fn initial_state(&self, _ctx: &TrackingContext, s: &mut [f64]) {
        s.fill(0.0);
    }

    #[inline(always)]
    fn evaluate<V: Lane4>(&self, ctx: &TrackingContext<V>, s: &[f64], ds: &mut [f64]) -> Command {
        let (e, u) = self.command(ctx, s);
        ds[..6].copy_from_slice(&e.as_slice()[..6]);
        Command::Actuator(u)
    }

    fn outputs(&self, ctx: &TrackingContext, s: &[f64]) -> ControlOutputs {
        let u = self.command(ctx, s).1;
        ControlOutputs {
            command: Command::Actuator(u),
            tau: u,
            theta_est: self.theta_nom,
        }
    }

    fn state_label(&self, i: usize) -> String {
        format!("int_e_x[{i}]")
    }

    /// int e_x dt: 1 rad s (attitude rows), 100 m s (position rows), as the PID's.
    fn state_scales(&self, out: &mut [f64]) {
        out[..3].fill(1.0);
        out[3..].fill(100.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::XRef;

    /// A direct evaluation of the law (libm trigonometry, dense rotation matrices).
    fn dense_u(g: &LqrGains, x: &Vec6, y: &Vec6, r: &XRef, s: &Vec6) -> Vec6 {
        let gc = [
            r.x_c[0] + g.gamma_0[0],
            r.x_c[1] + g.gamma_0[1],
            r.x_c[2] + g.gamma_0[2],
        ];
        let (sf, cf, st, ct) = (gc[0].sin(), gc[0].cos(), gc[1].sin(), gc[1].cos());
        let rz = |a: f64| nalgebra::Rotation3::from_axis_angle(&Vec3::z_axis(), a);
        let ry = |a: f64| nalgebra::Rotation3::from_axis_angle(&Vec3::y_axis(), a);
        let rx = |a: f64| nalgebra::Rotation3::from_axis_angle(&Vec3::x_axis(), a);
        let r_g = (rz(gc[2]) * ry(gc[1]) * rx(gc[0])).into_inner();
        let w = crate::Mat3::new(1.0, 0.0, -st, 0.0, cf, sf * ct, 0.0, -sf, cf * ct);
        let xd = r.xdot_c;
        let omega_c = w * Vec3::new(xd[0], xd[1], xd[2]);
        let v_c = r_g.transpose() * Vec3::new(xd[3], xd[4], xd[5]);
        let dp =
            rz(r.x_c[2]).inverse() * Vec3::new(x[3] - r.x_c[3], x[4] - r.x_c[4], x[5] - r.x_c[5]);
        let mut e = Vec12::zeros();
        for i in 0..3 {
            e[i] = x[i] - gc[i];
            e[3 + i] = dp[i];
            e[6 + i] = y[i] - omega_c[i];
            e[9 + i] = y[3 + i] - v_c[i];
        }
        g.u_ff - g.k * e - g.k_i * s
    }

    /// A small deterministic generator (the tests' random states).
    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    }

    #[test]
    fn law_equals_a_dense_evaluation_at_random_states() {
        let mut seed = 7u64;
        for _ in 0..200 {
            let mut r = || lcg(&mut seed);
            let mut g = LqrGains::zero();
            g.k = Mat6x12::from_fn(|_, _| 1e3 * r());
            g.k_i = Mat6::from_fn(|_, _| 1e2 * r());
            g.u_ff = Vec6::from_fn(|_, _| 1e4 * r());
            g.gamma_0 = Vec3::new(0.1 * r(), 0.3 * r(), 0.2 * r());
            let x = Vec6::new(
                0.3 * r(),
                0.3 * r(),
                3.0 * r(),
                500.0 * r(),
                500.0 * r(),
                -2e4 + 100.0 * r(),
            );
            let y = Vec6::new(0.05 * r(), 0.05 * r(), 0.05 * r(), 10.0 + r(), r(), r());
            let xref = XRef {
                x_c: x + Vec6::new(
                    0.2 * r(),
                    0.2 * r(),
                    1.0 * r(),
                    50.0 * r(),
                    50.0 * r(),
                    20.0 * r(),
                ),
                xdot_c: Vec6::new(
                    0.02 * r(),
                    0.02 * r(),
                    0.02 * r(),
                    10.0 * r(),
                    10.0 * r(),
                    r(),
                ),
                xddot_c: Vec6::zeros(),
            };
            let s = Vec6::from_fn(|_, _| 10.0 * r());
            let ctx = TrackingContext::new(&x, &y, &xref, 9.81, false);
            let mut ds = [0.0; 6];
            let c = LqrController::new(g, Vec8::zeros());
            let got = match c.evaluate(&ctx, s.as_slice(), &mut ds) {
                Command::Actuator(u) => u,
                other => panic!("{other:?}"),
            };
            let want = dense_u(&g, &x, &y, &xref, &s);
            let e = c.error(&ctx);
            let scale =
                g.u_ff.norm() + (g.k.abs() * e.abs()).norm() + (g.k_i.abs() * s.abs()).norm();
            assert!((got - want).norm() <= 1e-13 * scale, "{got} vs {want}");
            assert_eq!(&ds[..], &e.as_slice()[..6]);
        }
    }

    #[test]
    fn error_is_zero_on_the_reference() {
        let x = Vec6::new(0.1, -0.2, 2.5, 100.0, -40.0, -2e4);
        let y = Vec6::new(0.01, -0.02, 0.005, 12.0, 0.4, -0.3);
        let kin = crate::kinematics::Kinematics::new(
            &Vec3::new(x[0], x[1], x[2]),
            &Vec3::new(y[0], y[1], y[2]),
        );
        let xref = XRef {
            x_c: x,
            xdot_c: kin.r.mul_vec(&y),
            xddot_c: Vec6::zeros(),
        };
        let ctx = TrackingContext::new(&x, &y, &xref, 9.81, false);
        let e = tracking_error(&ctx, &Vec3::zeros(), (0.0, 1.0));
        assert!(e.norm() <= 1e-14 * 12.0, "{e}");
    }

    #[test]
    fn validate_names_the_entry() {
        let mut g = LqrGains::zero();
        g.k[(2, 7)] = f64::NAN;
        let msg = g.validate().unwrap_err().to_string();
        assert!(msg.contains("lqr.k[2][7]"), "{msg}");
        let mut g = LqrGains::zero();
        g.u_ff[5] = f64::INFINITY;
        assert!(g
            .validate()
            .unwrap_err()
            .to_string()
            .contains("lqr.u_ff[5]"));
    }
}
