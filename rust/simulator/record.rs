//! Time-major recorded signals of one run, stored flat (row k of a signal of width w is
//! `[k * w .. (k + 1) * w]`). Memory grows with the number of recorded samples only.

use crate::actuation::Flags;
use crate::error::SimError;
use crate::reference::Desired;
use crate::simulator::closed_loop::Outputs;

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Record {
    /// Samples recorded.
    pub n: usize,
    pub t: Vec<f64>,
    /// Plant attitude/position x (width 6) and body rates/velocities y (width 6; ground-relative:
    /// with wind the integrated state holds the air-relative velocity).
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Reference x_c and y_c (width 6 each).
    pub x_ref: Vec<f64>,
    pub y_ref: Vec<f64>,
    pub z1: Vec<f64>,
    pub z2: Vec<f64>,
    /// thetahat + kappa (width 8).
    pub theta_est: Vec<f64>,
    /// Applied and commanded input vectors u, u_cmd and the controller's own output (width 6).
    pub u: Vec<f64>,
    pub u_cmd: Vec<f64>,
    pub raw: Vec<f64>,
    /// Commanded and applied physical actuators `[F_1, F_2, mu_1, mu_2, delta_R, delta_E]`
    /// (N, rad; width 6).
    pub a_cmd: Vec<f64>,
    pub a: Vec<f64>,
    /// Accepted steps, and per channel those that started with the command clipped by a
    /// position limit / the lag's rate clipped (docs/model.md section 10).
    pub steps: u64,
    pub position_limited_steps: [u64; 6],
    pub rate_limited_steps: [u64; 6],
    /// Wind at the airship (NED, m/s; width 3).
    pub wind: Vec<f64>,
    /// Airspeed (m/s), angle of attack and sideslip (rad) of the air-relative velocity (width 3).
    pub air: Vec<f64>,
}

fn try_vec(n: usize) -> Result<Vec<f64>, SimError> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| {
        SimError::config(
            "record_every",
            format!("{n} values"),
            "not enough memory for the record: record less often or shorten t_final_s",
        )
    })?;
    Ok(v)
}

impl Record {
    /// Count one accepted step that started with the actuators `flags` at a limit.
    #[inline(always)]
    pub(crate) fn count_limits(&mut self, flags: Flags) {
        self.steps += 1;
        if flags.any() {
            for j in 0..6 {
                self.position_limited_steps[j] += u64::from(flags.at_position_limit(j));
                self.rate_limited_steps[j] += u64::from(flags.rate_limited(j));
            }
        }
    }

    /// Room for `n` samples, or a configuration error if that much memory is not available.
    pub fn try_with_capacity(n: usize) -> Result<Self, SimError> {
        Ok(Record {
            n: 0,
            t: try_vec(n)?,
            x: try_vec(6 * n)?,
            y: try_vec(6 * n)?,
            x_ref: try_vec(6 * n)?,
            y_ref: try_vec(6 * n)?,
            z1: try_vec(6 * n)?,
            z2: try_vec(6 * n)?,
            theta_est: try_vec(8 * n)?,
            u: try_vec(6 * n)?,
            u_cmd: try_vec(6 * n)?,
            raw: try_vec(6 * n)?,
            a_cmd: try_vec(6 * n)?,
            a: try_vec(6 * n)?,
            steps: 0,
            position_limited_steps: [0; 6],
            rate_limited_steps: [0; 6],
            wind: try_vec(3 * n)?,
            air: try_vec(3 * n)?,
        })
    }

    pub(crate) fn push(&mut self, t: f64, s: &[f64], d: &Desired, o: &Outputs) {
        self.n += 1;
        self.t.push(t);
        self.x.extend_from_slice(&s[0..6]);
        self.y.extend_from_slice(o.y.as_slice());
        self.x_ref.extend_from_slice(d.x_c.as_slice());
        self.y_ref.extend_from_slice(d.y_c.as_slice());
        self.z1.extend_from_slice(o.z1.as_slice());
        self.z2.extend_from_slice(o.z2.as_slice());
        self.theta_est.extend_from_slice(o.theta_est.as_slice());
        self.u.extend_from_slice(o.u.as_slice());
        self.u_cmd.extend_from_slice(o.u_cmd.as_slice());
        self.raw.extend_from_slice(o.raw.as_slice());
        self.a_cmd.extend_from_slice(o.a_cmd.as_slice());
        self.a.extend_from_slice(o.a.as_slice());
        self.wind.extend_from_slice(o.wind_m_s.as_slice());
        self.air
            .extend_from_slice(&[o.airspeed_m_s, o.alpha_rad, o.beta_rad]);
    }
}
