//! Tests of the vectoring lag's branch (docs/model.md section 10, "The vectoring angle's
//! branch"): over the whole circle the lag follows the command's representative nearest to
//! it, `mu_lag + wrap(mu_cmd - mu_lag)`, so the lag state crosses +-pi (and any number of
//! turns) with a continuous derivative and RK4 keeps its 4th order there; a full rotation of
//! the command is followed without a 2 pi excursion; the one switch left is the command
//! passing opposite the lag (error +-pi), where a rate-limited lag reverses; a limited arc still
//! clamps to the nearer bound and its lag never crosses the arc's gap.

use std::f64::consts::{PI, TAU};

use super::*;
use crate::Vec6;

fn dynamics(tau: f64, rate: Option<f64>) -> ChannelDynamics {
    ChannelDynamics {
        lag_s: Some(tau),
        rate,
    }
}

/// Every channel lagged over the whole circle (the fast path on x86-64), or only the
/// vectoring angles lagged (the general code), or an arc.
fn model(all: bool, vectoring: VectoringRange, rate: Option<f64>) -> Actuators {
    let other = if all {
        dynamics(1.0, None)
    } else {
        ChannelDynamics::default()
    };
    Actuators::new(ActuatorConfig {
        vectoring,
        vectoring_dynamics: dynamics(2.0, rate),
        thrust: other,
        rudder: other,
        elevator: other,
        ..ActuatorConfig::default()
    })
    .unwrap()
}

/// The command at `t`: thrust 2000 N (both propellers) along `theta(t) = 3.0 + w t` (and
/// `-theta` for the second), rudder and elevator fixed.
fn command(w: f64, t: f64) -> Vec6 {
    let th = 3.0 + w * t;
    input_of(&Vec6::new(2000.0, 2000.0, th, -th, 0.1, -0.1))
}

fn add(x: &[f64; 6], k: &[f64; 6], s: f64) -> [f64; 6] {
    std::array::from_fn(|j| x[j] + s * k[j])
}

/// Classic RK4 of the lag states under the moving command, `n` steps of `h`; returns the
/// states and the derivatives at every step start.
fn run(act: &Actuators, w: f64, x0: [f64; 6], h: f64, n: usize) -> Vec<([f64; 6], [f64; 6])> {
    let f = |t: f64, x: &[f64; 6]| {
        let mut d = [0.0; 6];
        act.lag_derivs(&command(w, t), x, &mut d);
        d
    };
    let mut x = x0;
    let mut out = Vec::with_capacity(n + 1);
    for k in 0..n {
        let t = k as f64 * h;
        let k1 = f(t, &x);
        out.push((x, k1));
        let k2 = f(t + h / 2.0, &add(&x, &k1, h / 2.0));
        let k3 = f(t + h / 2.0, &add(&x, &k2, h / 2.0));
        let k4 = f(t + h, &add(&x, &k3, h));
        x = std::array::from_fn(|j| x[j] + h / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]));
    }
    out.push((x, f(n as f64 * h, &x)));
    out
}

/// The settled start for a command turning at `w`: each angle `w tau` behind its command.
fn settled(act: &Actuators, w: f64) -> [f64; 6] {
    let mut x = act.initial_state(&command(w, 0.0));
    x[MU1] -= w * 2.0;
    x[MU2] += w * 2.0;
    x
}

/// The command turns at 0.2 rad/s (below the 0.5 rad/s rate limit) for two full turns from
/// 3.0 rad: both lag angles cross +-pi (and +-3 pi, ...) and the command crosses `atan2`'s cut
/// twice per turn. The lag follows the unwrapped command `w tau` behind it (no 2 pi
/// excursion, two turns made), its derivative stays continuous (no jump between steps beyond
/// the smooth variation), and RK4 self-converges at 4th order across the crossings.
#[test]
fn lag_crosses_pi_smoothly_and_follows_full_turns() {
    let w = 0.2;
    let t_end = 2.0 * TAU / w;
    for all in [true, false] {
        let act = model(all, VectoringRange::WholeCircle, Some(0.5));
        let x0 = settled(&act, w);
        let h = 0.05;
        let n = (t_end / h).round() as usize;
        let path = run(&act, w, x0, h, n);
        for (k, (x, d)) in path.iter().enumerate() {
            let t = k as f64 * h;
            // Following the unwrapped command w tau behind (the settled ramp response).
            assert!(
                (x[MU1] - (3.0 + w * t - w * 2.0)).abs() < 1e-9,
                "all {all} t {t}"
            );
            assert!(
                (x[MU2] + (3.0 + w * t - w * 2.0)).abs() < 1e-9,
                "all {all} t {t}"
            );
            assert!(
                (d[MU1] - w).abs() < 1e-9 && (d[MU2] + w).abs() < 1e-9,
                "t {t}"
            );
        }
        let (x_end, _) = path[n];
        assert!((x_end[MU1] - (3.0 + w * n as f64 * h - 0.4)).abs() < 1e-9);
        assert!(x_end[MU1] - x0[MU1] > 2.0 * TAU - 0.02, "two turns made");
        // Order 4 across the crossings (the command crosses atan2's cut at 0.7 s, MU1 crosses
        // pi at about 1.2 s), started off the settled ramp: a transient of 0.3 rad, measured at
        // 8 s while it is alive (no limit active: |raw rate| <= 0.35 rad/s).
        let mut x1 = x0;
        x1[MU1] += 0.3;
        x1[MU2] -= 0.3;
        let end = |h: f64| {
            run(&act, w, x1, h, (8.0 / h).round() as usize)
                .pop()
                .unwrap()
                .0
        };
        let (a, b, c) = (end(0.4), end(0.2), end(0.1));
        for j in [MU1, MU2] {
            let ratio = (a[j] - b[j]) / (b[j] - c[j]);
            // Order 4 +- 0.3: 2^3.7 = 13.0 to 2^4.3 = 19.7.
            assert!(
                (13.0..19.7).contains(&ratio),
                "all {all} channel {j}: {ratio}"
            );
        }
    }
}

/// The derivative as a function of the lag state across +-pi (and 5 turns away), for a command
/// just across `atan2`'s cut: continuous to round-off (1e-14), the same on the fast path and the
/// general code.
#[test]
fn derivative_is_continuous_across_the_cut_and_the_turns() {
    let fast = model(true, VectoringRange::WholeCircle, None);
    let general = model(false, VectoringRange::WholeCircle, None);
    for turns in [0.0, 5.0, -7.0] {
        for mu_cmd in [PI - 1e-12, -PI + 1e-12, PI] {
            let u = input_of(&Vec6::new(2000.0, 2000.0, mu_cmd, mu_cmd, 0.0, 0.0));
            let mut prev: Option<f64> = None;
            for i in -200..=200 {
                let lag_mu = PI + turns * TAU + i as f64 * 1e-3;
                let x = [2000.0, 2000.0, lag_mu, lag_mu, 0.0, 0.0];
                let (mut d, mut g) = ([0.0; 6], [0.0; 6]);
                fast.lag_derivs(&u, &x, &mut d);
                general.lag_derivs(&u, &x, &mut g);
                assert_eq!(d[MU1].to_bits(), g[MU1].to_bits());
                // adot = (mu_cmd - mu_lag, wrapped) / 2 s: slope -1/2 per rad of lag.
                if let Some(p) = prev {
                    let step = d[MU1] - p;
                    assert!(
                        (step + 0.5e-3).abs() < 1e-13,
                        "turns {turns} i {i}: {step:e}"
                    );
                }
                prev = Some(d[MU1]);
            }
        }
    }
}

/// The one switch left: a command turning at 1 rad/s outruns the 0.5 rad/s lag; the error
/// grows to pi, and as the command passes the point opposite the lag the lag reverses (its
/// rate jumps from +r to -r: the command is now nearer the other way round). That happens at
/// the error's crossing of pi and only there: between flips the derivative moves by at most
/// `h max|d adot / dt|` per step.
#[test]
fn an_opposite_command_flips_the_branch() {
    let w = 1.0;
    let act = model(false, VectoringRange::WholeCircle, Some(0.5));
    let x0 = act.initial_state(&command(w, 0.0));
    let h = 1e-3;
    let path = run(&act, w, x0, h, 60_000);
    let mut flips = 0;
    for k in 1..path.len() {
        let (x, d) = path[k];
        let (xp, dp) = path[k - 1];
        let jump = d[MU1] - dp[MU1];
        if jump.abs() > 0.5 {
            flips += 1;
            assert_eq!((dp[MU1], d[MU1]), (0.5, -0.5));
            let err = |t: f64, lag_mu: f64| wrap_pi_test(3.0 + w * t - lag_mu);
            let (e0, e1) = (err((k - 1) as f64 * h, xp[MU1]), err(k as f64 * h, x[MU1]));
            assert!(
                e0 > PI - 2e-3 && e1 < -PI + 2e-3,
                "at the error's crossing of pi: {e0} {e1}"
            );
        } else {
            // |d adot / dt| <= (w + r) / tau = 0.75 rad/s^2 where the rate is not clamped.
            assert!(jump.abs() <= 0.75 * h * (1.0 + 1e-9), "step {k}: {jump:e}");
        }
    }
    // The first flip after about 5.5 s, then one every 7.7 s (the error runs from -pi to pi).
    assert!((6..=9).contains(&flips), "{flips} flips");
}

/// A limited arc `[-1, 1]`: the command turning through the arc's gap is clamped to the nearer
/// bound (hi until the gap's middle at pi, then lo), and the lag travels back through the arc
/// and never across the gap.
#[test]
fn arc_clamps_to_the_nearer_bound_and_the_lag_stays_in_the_arc() {
    let act = model(
        false,
        VectoringRange::Arc {
            min_rad: -1.0,
            max_rad: 1.0,
        },
        Some(0.5),
    );
    let w = 0.3;
    let cmd = |t: f64| {
        let th = w * t;
        input_of(&Vec6::new(2000.0, 2000.0, th, th, 0.0, 0.0))
    };
    let mut x = act.initial_state(&cmd(0.0));
    let h = 0.01;
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for k in 0..(TAU / w / h) as usize {
        let t = k as f64 * h;
        let th = wrap_pi_test(w * t);
        let (sat, flags) = act.saturated(&cmd(t));
        if th.abs() <= 1.0 - 1e-9 {
            assert!(!flags.at_position_limit(MU1) && (sat[MU1] - th).abs() < 1e-12);
        } else if (th.abs() - 1.0).abs() > 1e-9 && (th.abs() - PI).abs() > 1e-9 {
            assert!(flags.at_position_limit(MU1));
            assert_eq!(sat[MU1], if th > 0.0 { 1.0 } else { -1.0 }, "t {t}");
        }
        let mut d = [0.0; 6];
        act.lag_derivs(&cmd(t), &x, &mut d);
        x[MU1] += h * d[MU1]; // Euler is enough for the bound
        assert!(
            (-1.0 - 1e-12..=1.0 + 1e-12).contains(&x[MU1]),
            "t {t}: {}",
            x[MU1]
        );
        (lo, hi) = (lo.min(x[MU1]), hi.max(x[MU1]));
    }
    // Out to the upper bound, then back through the arc to the lower one.
    assert!(hi > 0.98 && lo < -0.9, "{lo} {hi}");
}

fn wrap_pi_test(x: f64) -> f64 {
    let y = (x + PI).rem_euclid(TAU) - PI;
    if y == -PI {
        PI
    } else {
        y
    }
}
