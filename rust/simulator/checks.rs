//! The run-time checks of the step loop: after every step the state (finite, Euler
//! singularity, airspeed, divergence bounds against the reference), and every recorded
//! sample (finite outputs and reference). Each failure is a [`SimError`] saying when and which
//! state; a non-finite state caused by a non-finite (or absurdly fast) wind names the wind.

use nalgebra::SVector;

use crate::environment::Environment;
use crate::error::SimError;
use crate::reference::{Desired, XRef};
use crate::scenario::Limits;
use crate::simulator::closed_loop::{ClosedLoop, Outputs};
use crate::simulator::layout::{OMEGA, THETA, UPSILON, X, ZETA};
use crate::Vec6;

/// Checks after every step: finite states, Euler singularity, airspeed, divergence bounds.
#[inline(always)]
pub(crate) fn check_state<const N: usize, L: ClosedLoop<N>>(
    l: &L,
    t_s: f64,
    s: &SVector<f64, N>,
    d: &XRef,
    lim: &Limits,
) -> Result<(), SimError> {
    // inf * 0 and NaN * 0 are NaN, so a sum of `v * 0` is NaN iff some `v` is not finite, in
    // any order: eight independent accumulators (two vector registers) instead of one chain
    // of N dependent additions; the search only on failure.
    let sl = s.as_slice();
    let mut acc = [0.0f64; 8];
    let chunks = sl.chunks_exact(8);
    for v in chunks.remainder() {
        acc[0] += v * 0.0;
    }
    for c in chunks {
        for j in 0..8 {
            acc[j] += c[j] * 0.0;
        }
    }
    if !acc.iter().sum::<f64>().is_finite() {
        return Err(non_finite_state(l, t_s, s, lim));
    }
    if s[THETA].abs() >= lim.max_pitch_rad {
        return Err(SimError::EulerSingularity {
            t_s,
            theta_rad: s[THETA],
            limit_rad: lim.max_pitch_rad,
        });
    }
    let (u, v, w) = (s[UPSILON], s[UPSILON + 1], s[UPSILON + 2]);
    let speed = (u * u + v * v + w * w).sqrt();
    if speed < lim.min_airspeed_m_s {
        return Err(SimError::AirspeedTooLow {
            t_s,
            speed_m_s: speed,
            min_m_s: lim.min_airspeed_m_s,
        });
    }
    if speed > lim.max_speed_m_s {
        return Err(SimError::Diverged {
            t_s,
            state: "airspeed |[u, v, w]| (m/s)".into(),
            value: speed,
            limit: lim.max_speed_m_s,
        });
    }
    for i in OMEGA..OMEGA + 3 {
        if s[i].abs() > lim.max_rate_rad_s {
            return Err(SimError::Diverged {
                t_s,
                state: l.state_label(i),
                value: s[i],
                limit: lim.max_rate_rad_s,
            });
        }
    }
    for i in ZETA..ZETA + 3 {
        let e = s[i] - d.x_c[i];
        if e.abs() > lim.max_position_error_m {
            return Err(SimError::Diverged {
                t_s,
                state: format!("position error z1[{i}] ({})", l.state_label(i)),
                value: e,
                limit: lim.max_position_error_m,
            });
        }
    }
    Ok(())
}

/// The error for a non-finite state: the wind's when the wind at the (finite) plant pose is
/// itself non-finite or faster than `lim.max_speed_m_s` (a huge shear, a vanishing turbulence
/// length: the state is non-finite because the wind is, docs/errors.md), else the first
/// non-finite state's. Off the hot path.
#[cold]
#[inline(never)]
fn non_finite_state<const N: usize, L: ClosedLoop<N>>(
    l: &L,
    t_s: f64,
    s: &SVector<f64, N>,
    lim: &Limits,
) -> SimError {
    if let Some(e) = wind_cause(l, t_s, s, lim) {
        return e;
    }
    let i = s.iter().position(|v| !v.is_finite()).unwrap_or(0);
    SimError::NonFinite {
        t_s,
        state: l.state_label(i),
        value: s[i],
    }
}

/// The wind at time `t_s` and the plant pose of `s` as the cause of a failure there: a
/// `NonFinite` error naming the non-finite wind component, or `Diverged` for a finite wind
/// faster than `lim.max_speed_m_s`; `None` when the wind is sane or the pose itself is not
/// finite (then the wind says nothing).
pub(crate) fn wind_cause<const N: usize, L: ClosedLoop<N>>(
    l: &L,
    t_s: f64,
    s: &SVector<f64, N>,
    lim: &Limits,
) -> Option<SimError> {
    let x: Vec6 = s.fixed_rows::<6>(X).into_owned();
    if !x.iter().all(|v| v.is_finite()) {
        return None;
    }
    let env = l.environment();
    let stage = env.stage_at(t_s);
    let w = env.wind_m_s(&stage, &x);
    if let Some(i) = w.iter().position(|v| !v.is_finite()) {
        return Some(SimError::NonFinite {
            t_s,
            state: format!("wind w[{i}] (NED, m/s) at the airship"),
            value: w[i],
        });
    }
    let speed = w.norm();
    if speed > lim.max_speed_m_s {
        return Some(SimError::Diverged {
            t_s,
            state: "wind |w| (m/s) at the airship".into(),
            value: speed,
            limit: lim.max_speed_m_s,
        });
    }
    // a turbulence so fast (a vanishing length) that the wind would change by more than the
    // speed limit within a microsecond
    let rate = env.wind_rate_m_s2(&stage).norm();
    if !rate.is_finite() || rate > lim.max_speed_m_s * 1e6 {
        return Some(SimError::Diverged {
            t_s,
            state: "wind rate |dw/dt| (m/s^2) of the turbulence at the airship".into(),
            value: rate,
            limit: lim.max_speed_m_s * 1e6,
        });
    }
    // a shear so large that one metre of altitude (zeta_D = x[5]) changes the wind by more
    // than the speed limit: the air-relative dynamics are then absurdly stiff (the adaptive
    // steps shrink to nothing) long before the wind itself overflows
    let mut up = x;
    up[5] -= 1.0;
    let dw = (env.wind_m_s(&env.stage_at(t_s), &up) - w).norm();
    if !dw.is_finite() || dw > lim.max_speed_m_s {
        return Some(SimError::Diverged {
            t_s,
            state: "wind change over 1 m of altitude |dw| (m/s) at the airship".into(),
            value: dw,
            limit: lim.max_speed_m_s,
        });
    }
    None
}

/// Largest change of the desired heading `psi_c` between two consecutive steps (rad): a
/// larger one is a flip (by about pi: the path reverses, or its horizontal speed passes near
/// zero between two steps), not a turn.
pub(crate) const MAX_HEADING_STEP_RAD: f64 = std::f64::consts::FRAC_PI_2;

/// The desired heading must not flip between two steps (`psi_0` at the start, `psi_1` at the
/// end, on the branch nearest `psi_0`).
#[inline(always)]
pub(crate) fn check_heading(t_s: f64, psi_0: f64, psi_1: f64) -> Result<(), SimError> {
    let d = psi_1 - psi_0;
    if d.abs() > MAX_HEADING_STEP_RAD {
        return Err(heading_flip(t_s, d));
    }
    Ok(())
}

#[cold]
#[inline(never)]
fn heading_flip(t_s: f64, d: f64) -> SimError {
    SimError::FrenetDegenerate {
        t_s,
        what: "desired heading change psi_c(t) - psi_c(t - step)".into(),
        value: d,
    }
}

/// No NaN or infinity may be recorded: the outputs and the reference of a sample must be finite
/// (a non-finite wind is named as the cause of any non-finite output).
pub(crate) fn check_outputs(t_s: f64, o: &Outputs, d: &Desired) -> Result<(), SimError> {
    let air = [o.airspeed_m_s, o.alpha_rad, o.beta_rad];
    let signals: [(&str, &[f64]); 10] = [
        ("u", o.u.as_slice()),
        ("u_cmd", o.u_cmd.as_slice()),
        ("tau", o.tau.as_slice()),
        ("z1", o.z1.as_slice()),
        ("z2", o.z2.as_slice()),
        ("theta_est", o.theta_est.as_slice()),
        ("wind", o.wind_m_s.as_slice()),
        ("air", &air),
        ("x_ref", d.x_c.as_slice()),
        ("y_ref", d.y_c.as_slice()),
    ];
    for (name, v) in signals {
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            if let Some(j) = o.wind_m_s.iter().position(|w| !w.is_finite()) {
                // the outputs are not finite because the wind is not
                return Err(SimError::NonFinite {
                    t_s,
                    state: format!("wind w[{j}] (NED, m/s) at the airship"),
                    value: o.wind_m_s[j],
                });
            }
            return Err(SimError::NonFinite {
                t_s,
                state: format!("recorded {name}[{i}]"),
                value: v[i],
            });
        }
    }
    Ok(())
}
