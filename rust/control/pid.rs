//! PID baseline, docs/model.md section 7: `u_pid = -K_p x_e - K_i int(x_e) dt - K_d xdot_e` with
//! `x_e = z1`, `xdot_e = z2` (attitude block first). The paper does not say how u_pid drives
//! the airship (read literally it is unstable on this model), so the output is selectable:
//!
//! * [`PidMode::Actuator`]: `u = u_pid` (the paper read literally);
//! * [`PidMode::Force`]: the body wrench is `N3 + B u = R^T u_pid`;
//! * [`PidMode::Acceleration`]: computed torque with the nominal parameter vector
//!   `thetahat(0)`: `tau = H u_pid + C1 z2 + C2`, body wrench `R^T tau` (default).

use crate::control::controller::{Command, ControlOutputs, Controller};
use crate::control::tracking::TrackingContext;
use crate::dynamics::rows;
use crate::error::{check_finite, SimError};
use crate::simd::Lane4;
use crate::{Mat6, Vec6, Vec8};

/// How the PID output drives the airship.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PidMode {
    Actuator,
    Force,
    Acceleration,
}

impl PidMode {
    pub fn parse(s: &str) -> Result<Self, SimError> {
        match s {
            "actuator" => Ok(PidMode::Actuator),
            "force" => Ok(PidMode::Force),
            "acceleration" => Ok(PidMode::Acceleration),
            other => Err(SimError::config(
                "pid.mode",
                format!("{other:?}"),
                "must be one of \"actuator\", \"force\", \"acceleration\"",
            )),
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            PidMode::Actuator => "actuator",
            PidMode::Force => "force",
            PidMode::Acceleration => "acceleration",
        }
    }
}

/// Diagonal PID gains (6 entries each, attitude block first) and the output mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidGains {
    pub k_p: Vec6,
    pub k_i: Vec6,
    pub k_d: Vec6,
    pub mode: PidMode,
}

impl PidGains {
    /// The paper's gains: `K_p = diag(15 I3, 2.4 I3)`, `K_i = diag(7.2 I3, 5.6 I3)`,
    /// `K_d = diag(212 I3, 16 I3)`.
    pub fn paper(mode: PidMode) -> Self {
        PidGains {
            k_p: Vec6::new(15.0, 15.0, 15.0, 2.4, 2.4, 2.4),
            k_i: Vec6::new(7.2, 7.2, 7.2, 5.6, 5.6, 5.6),
            k_d: Vec6::new(212.0, 212.0, 212.0, 16.0, 16.0, 16.0),
            mode,
        }
    }

    /// Gains must be finite and non-negative.
    pub fn validate(&self) -> Result<(), SimError> {
        for (name, v) in [
            ("pid.k_p", &self.k_p),
            ("pid.k_i", &self.k_i),
            ("pid.k_d", &self.k_d),
        ] {
            for i in 0..6 {
                let p = format!("{name}[{i}]");
                check_finite(&p, v[i])?;
                if v[i] < 0.0 {
                    return Err(SimError::config(p, v[i], "PID gains must be >= 0"));
                }
            }
        }
        Ok(())
    }

    /// `u_pid` from the errors and the integral of z1.
    #[inline(always)]
    pub fn output(&self, z1: &Vec6, z1_int: &Vec6, z2: &Vec6) -> Vec6 {
        -(self.k_p.component_mul(z1) + self.k_i.component_mul(z1_int) + self.k_d.component_mul(z2))
    }
}

/// Computed torque `tau = H a + C1 z2 + C2 = P^T (M (P a - w) - T theta)` for the desired
/// error acceleration `a`, with the model mass matrix `m` of parameters `theta`.
#[inline(always)]
pub fn computed_torque<V: Lane4>(
    ctx: &TrackingContext<V>,
    m: &Mat6,
    theta: &Vec8,
    accel: &Vec6,
) -> Vec6 {
    let p = &ctx.kin.p;
    p.tr_mul_vec(&(m * (p.mul_vec(accel) - ctx.w()) - rows::mul_vec(&ctx.t_rows, theta)))
}

/// The PID baseline as a closed-loop [`Controller`]: its gains and, for the acceleration
/// mode, the nominal parameters `thetahat(0)` and their mass matrix. State: `int z1 dt` (6).
#[derive(Debug, Clone)]
pub struct PidController {
    pub gains: PidGains,
    pub theta_nom: Vec8,
    pub m_nom: Mat6,
}

impl PidController {
    pub fn new(gains: PidGains, theta_nom: Vec8) -> Self {
        PidController {
            gains,
            theta_nom,
            m_nom: crate::dynamics::mass_matrix(&theta_nom),
        }
    }

    #[inline(always)]
    fn command<V: Lane4>(&self, ctx: &TrackingContext<V>, s: &[f64]) -> (Vec6, Command) {
        let z1_int = Vec6::from_column_slice(&s[..6]);
        let u_pid = self.gains.output(&ctx.z1, &z1_int, &ctx.z2);
        let cmd = match self.gains.mode {
            PidMode::Actuator => Command::Actuator(u_pid),
            PidMode::Force => Command::Wrench(ctx.kin.r.tr_mul_vec(&u_pid)),
            PidMode::Acceleration => {
                let tau = computed_torque(ctx, &self.m_nom, &self.theta_nom, &u_pid);
                Command::Wrench(ctx.kin.r.tr_mul_vec(&tau))
            }
        };
        (u_pid, cmd)
    }
}

impl Controller for PidController {
    const N: usize = 6;

    fn initial_state(&self, _ctx: &TrackingContext, s: &mut [f64]) {
        s.fill(0.0);
    }

    #[inline(always)]
    fn evaluate<V: Lane4>(&self, ctx: &TrackingContext<V>, s: &[f64], ds: &mut [f64]) -> Command {
        ds[..6].copy_from_slice(ctx.z1.as_slice());
        self.command(ctx, s).1
    }

    fn outputs(&self, ctx: &TrackingContext, s: &[f64]) -> ControlOutputs {
        let (u_pid, command) = self.command(ctx, s);
        ControlOutputs {
            command,
            tau: u_pid,
            theta_est: self.theta_nom,
        }
    }

    fn state_label(&self, i: usize) -> String {
        format!("int_z1[{i}]")
    }

    /// int z1 dt: 1 rad s (attitude rows), 100 m s (position rows).
    fn state_scales(&self, out: &mut [f64]) {
        out[..3].fill(1.0);
        out[3..].fill(100.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::tracking::dense;
    use crate::dynamics::mass_matrix;
    use crate::kinematics::Kinematics;
    use crate::params::AirshipParams;
    use crate::reference::Desired;
    use crate::Vec3;

    #[test]
    fn computed_torque_matches_dense_error_dynamics() {
        let prm = AirshipParams::default();
        let th = prm.theta();
        let m = mass_matrix(&th);
        let gc = Vec3::new(0.1, 0.3805, -0.4);
        let wc = Vec3::new(0.0037, 0.001, -0.0093);
        let kc = Kinematics::new(&gc, &wc);
        let d = Desired {
            x_c: Vec6::new(gc.x, gc.y, gc.z, 10.0, 480.0, -20010.0),
            y_c: Vec6::new(wc.x, wc.y, wc.z, 5.4, 0.1, -0.2),
            ydot_c: Vec6::new(1e-4, -2e-4, 3e-4, 0.01, 0.02, -0.03),
            r_c: kc.r,
            rdot_c: kc.rdot,
            gammadot_c: kc.r.a * wc,
            gammaddot_c: Vec3::zeros(),
            xdot_c: Vec6::zeros(),
            xddot_c: Vec6::zeros(),
        };
        let d = Desired {
            xdot_c: d.r_c.mul_vec(&d.y_c),
            xddot_c: d.rdot_c.mul_vec(&d.y_c) + d.r_c.mul_vec(&d.ydot_c),
            ..d
        };
        let x = Vec6::new(0.05, 0.1, -0.2, -300.0, 0.0, -19800.0);
        let y = Vec6::new(0.01, -0.02, 0.03, 5.0, 0.3, -0.4);
        let ctx = TrackingContext::new(&x, &y, &d.xref(), prm.g_m_s2, false);
        let n12 = rows::mul_vec(&ctx.t_rows, &th);
        let dn = dense::build(&x, &y, &d, &m, &n12);
        let a = Vec6::new(0.1, -0.2, 0.3, 1.0, -2.0, 3.0);
        let want = dn.h * a + dn.c1 * ctx.z2 + dn.c2;
        let got = computed_torque(&ctx, &m, &th, &a);
        assert!((got - want).norm() < 1e-12 * want.norm(), "{got} vs {want}");
    }

    #[test]
    fn mode_parse_names_bad_value() {
        assert_eq!(PidMode::parse("force").unwrap(), PidMode::Force);
        let e = PidMode::parse("torque").unwrap_err().to_string();
        assert!(e.contains("pid.mode") && e.contains("torque"), "{e}");
    }
}
