//! Tests of the actuator model: pass-through, the lag's exponential to RK4 accuracy, exact
//! rate limiting, angle wrapping, nearer-bound clamping, near-zero-thrust weighting, flags and
//! validation.

use std::f64::consts::PI;

use nalgebra::SVector;

use super::*;
use crate::integrator::{rk4_step, Rhs, Rk4Work};
use crate::Vec6;

type V6 = SVector<f64, 6>;

fn lag(tau: f64) -> ChannelDynamics {
    ChannelDynamics {
        lag_s: Some(tau),
        rate: None,
    }
}

fn lag_rate(tau: f64, r: f64) -> ChannelDynamics {
    ChannelDynamics {
        lag_s: Some(tau),
        rate: Some(r),
    }
}

/// Every limit set, none lagged.
fn limited() -> ActuatorConfig {
    ActuatorConfig {
        thrust_max_n: Some(5000.0),
        vectoring: VectoringRange::Arc {
            min_rad: -1.0,
            max_rad: 2.0,
        },
        rudder_max_rad: Some(0.4),
        elevator_max_rad: Some(0.3),
        ..ActuatorConfig::default()
    }
}

fn u_of(f1: f64, f2: f64, mu1: f64, mu2: f64, dr: f64, de: f64) -> Vec6 {
    input_of(&Vec6::new(f1, f2, mu1, mu2, dr, de))
}

fn bits(v: &Vec6) -> [u64; 6] {
    std::array::from_fn(|j| v[j].to_bits())
}

/// Lag states integrated with a fixed command: the right-hand side is `lag_derivs`.
struct LagRhs<'a> {
    act: &'a Actuators,
    u_cmd: Vec6,
}

impl Rhs<6> for LagRhs<'_> {
    type Ctx = ();
    type Error = ();
    fn eval(&self, _: &(), x: &V6, out: &mut V6) -> Result<(), ()> {
        let mut d = [0.0; 6];
        self.act.lag_derivs(&self.u_cmd, &(*x).into(), &mut d);
        *out = V6::from(d);
        Ok(())
    }
}

fn integrate(act: &Actuators, u_cmd: Vec6, x0: [f64; 6], h: f64, n: usize) -> Vec<[f64; 6]> {
    let f = LagRhs { act, u_cmd };
    let mut x = V6::from(x0);
    let mut w = Rk4Work::default();
    let mut out = vec![x0];
    for _ in 0..n {
        rk4_step(&f, &mut x, h, &(), &(), &(), &mut w).unwrap();
        out.push(x.into());
    }
    out
}

#[test]
fn limits_never_reached_pass_the_command_bit_for_bit() {
    let act = Actuators::new(limited()).unwrap();
    assert!(!act.any_lagged() && !act.is_ideal());
    let junk = [1e9, -3.0, 7.0, 1e-300, -5.0, 2.0];
    for k in 0..200 {
        let x = k as f64;
        let u = u_of(
            4999.0 * (0.37 * x).sin().abs(),
            1.0 + 3000.0 * (0.11 * x).cos().abs(),
            -0.99 + 2.98 * (0.5 + 0.5 * (1.3 * x).sin()),
            -0.99 + 2.98 * (0.5 + 0.5 * (0.7 * x).cos()),
            0.399 * (0.3 * x).sin(),
            -0.299 * (0.9 * x).cos(),
        );
        let (applied, flags) = act.applied_u(&u, &junk);
        assert_eq!(bits(&applied), bits(&u), "case {k}");
        assert_eq!(flags, Flags::default(), "case {k}");
        let mut d = [1.0; 6];
        let (applied2, flags2) = act.eval(&u, &junk, &mut d);
        assert_eq!(bits(&applied2), bits(&u));
        assert_eq!(flags2, Flags::default());
        assert_eq!(d, [0.0; 6], "channels without lag have derivative 0");
    }
    let ideal = Actuators::new(ActuatorConfig::default()).unwrap();
    assert!(ideal.is_ideal());
    let u = Vec6::new(3.6e8, -1e4, 2.0, -7.0, 1e4, 27.0);
    assert_eq!(bits(&ideal.applied_u(&u, &junk).0), bits(&u));
}

#[test]
fn clipping_each_component() {
    let act = Actuators::new(limited()).unwrap();
    // Thrust only: scaled to F_max along the commanded direction.
    let u = u_of(8000.0, 100.0, 0.5, 0.0, 0.0, 0.0);
    let (a, fl) = act.applied_u(&u, &[0.0; 6]);
    assert!(fl.at_position_limit(F1) && !fl.at_position_limit(F2));
    assert_eq!(fl.position, 1 << F1);
    assert!((a[0].hypot(a[2]) - 5000.0).abs() < 1e-9);
    assert!((a[2].atan2(a[0]) - 0.5).abs() < 1e-14);
    assert_eq!(bits(&Vec6::new(a[1], a[3], a[4], a[5], 0.0, 0.0))[..4], {
        let b = bits(&u);
        [b[1], b[3], b[4], b[5]]
    });
    // Angle outside the arc [-1, 2]: to the nearer bound, thrust kept.
    let u = u_of(300.0, 200.0, -1.5, 2.9, 0.0, 0.0);
    let (a, fl) = act.applied_u(&u, &[0.0; 6]);
    assert_eq!(fl.position, (1 << MU1) | (1 << MU2));
    let want = u_of(300.0, 200.0, -1.0, 2.0, 0.0, 0.0);
    assert!((a - want).norm() < 1e-12, "{a} vs {want}");
    // Both: F_max along the bound.
    let u = u_of(9000.0, 0.0, -2.0, 0.0, 0.0, 0.0);
    let (a, fl) = act.applied_u(&u, &[0.0; 6]);
    assert_eq!(fl.position, (1 << F1) | (1 << MU1));
    assert!((a - u_of(5000.0, 0.0, -1.0, 0.0, 0.0, 0.0)).norm() < 1e-9);
    // Surfaces.
    let u = Vec6::new(0.0, 0.0, 0.0, 0.0, -0.7, 0.31);
    let (a, fl) = act.applied_u(&u, &[0.0; 6]);
    assert_eq!(fl.position, (1 << RUDDER) | (1 << ELEVATOR));
    assert_eq!((a[4], a[5]), (-0.4, 0.3));
    let (sat, fl2) = act.saturated(&u_of(9000.0, 10.0, -2.0, 2.9, -0.7, 0.31));
    assert_eq!(fl2.position, 0b11_1101);
    assert!((sat - Vec6::new(5000.0, 10.0, -1.0, 2.0, -0.4, 0.3)).norm() < 1e-9);
}

/// The lagged channel `j` driven by a constant command follows `c + (a0 - c) exp(-t/tau)`,
/// with RK4's global error `~ (t/tau) (h/tau)^4 / 120 |a0 - c|` and order 4.
fn check_exponential(cfg: ActuatorConfig, j: usize, u_cmd: Vec6, a0: f64, c: f64, tau: f64) {
    let act = Actuators::new(cfg).unwrap();
    assert!(act.lagged(j) && act.any_lagged());
    let mut x0 = act.initial_state(&u_cmd);
    x0[j] = a0;
    let t_end = 3.0 * tau;
    let mut errs = Vec::new();
    for n in [30usize, 60, 120] {
        let h = t_end / n as f64;
        let xs = integrate(&act, u_cmd, x0, h, n);
        let mut worst: f64 = 0.0;
        for (k, x) in xs.iter().enumerate() {
            let t = k as f64 * h;
            let want = c + (a0 - c) * (-t / tau).exp();
            worst = worst.max((x[j] - want).abs());
        }
        let bound = 3.0 * (h / tau).powi(4) / 120.0 * (a0 - c).abs();
        assert!(
            worst <= bound,
            "channel {j}, h {h}: error {worst:e} > {bound:e}"
        );
        errs.push(worst);
    }
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (order - 4.0).abs() < 0.2,
            "channel {j}: order {order} ({errs:?})"
        );
    }
}

#[test]
fn lagged_channels_follow_the_exponential() {
    let tau = 0.8;
    let cfg = ActuatorConfig {
        thrust: lag(tau),
        vectoring_dynamics: lag(tau),
        rudder: lag(tau),
        elevator: lag(tau),
        ..ActuatorConfig::default()
    };
    // Thrust 1000 N at mu 0.3; the vectoring angle far above F_eps (weight 1).
    let u = u_of(1000.0, 2500.0, 0.3, -2.0, 0.1, -0.2);
    check_exponential(cfg, F1, u, 200.0, 1000.0, tau);
    check_exponential(cfg, F2, u, 4000.0, 2500.0, tau);
    check_exponential(cfg, MU1, u, -0.5, 0.3, tau);
    check_exponential(cfg, MU2, u, -1.0, -2.0, tau);
    check_exponential(cfg, RUDDER, u, -0.3, 0.1, tau);
    check_exponential(cfg, ELEVATOR, u, 0.5, -0.2, tau);
    // Lag towards the saturated command.
    let sat = ActuatorConfig {
        rudder_max_rad: Some(0.05),
        ..cfg
    };
    check_exponential(sat, RUDDER, u, -0.3, 0.05, tau);
}

#[test]
fn lagged_channels_drive_the_applied_input() {
    let cfg = ActuatorConfig {
        thrust: lag(1.0),
        vectoring_dynamics: lag(1.0),
        rudder: lag(1.0),
        ..ActuatorConfig::default()
    };
    let act = Actuators::new(cfg).unwrap();
    let u = u_of(1000.0, 2500.0, 0.3, -2.0, 0.1, -0.2);
    let state = [800.0, 2600.0, 0.2, -2.1, 0.05, 99.0];
    let (a, _) = act.applied_u(&u, &state);
    let want = u_of(800.0, 2600.0, 0.2, -2.1, 0.05, -0.2);
    assert!((a - want).norm() < 1e-12, "{a} vs {want}");
    assert_eq!(
        a[5].to_bits(),
        u[5].to_bits(),
        "the unlagged elevator passes"
    );
    // Only the thrust lagged: the commanded direction.
    let only_f = Actuators::new(ActuatorConfig {
        thrust: lag(1.0),
        ..ActuatorConfig::default()
    })
    .unwrap();
    let (a, _) = only_f.applied_u(&u, &state);
    assert!((a - u_of(800.0, 2600.0, 0.3, -2.0, 0.1, -0.2)).norm() < 1e-12);
    let a_rec = act.applied_actuators(&u, &state);
    assert!((a_rec - Vec6::new(800.0, 2600.0, 0.2, -2.1, 0.05, -0.2)).norm() < 1e-15);
    let c = act.commanded(&u);
    assert!((c - Vec6::new(1000.0, 2500.0, 0.3, -2.0, 0.1, -0.2)).norm() < 1e-12);
}

#[test]
fn rate_limited_channel_moves_at_exactly_its_rate() {
    let (tau, r) = (0.5, 0.2);
    let act = Actuators::new(ActuatorConfig {
        rudder: lag_rate(tau, r),
        thrust: lag_rate(2.0, 300.0),
        ..ActuatorConfig::default()
    })
    .unwrap();
    let u = u_of(1000.0, 0.0, 0.0, 0.0, 0.4, 0.0);
    let x0 = [0.0, 0.0, 0.0, 0.0, -0.4, 0.0];
    let h = 0.01;
    // Rudder: the raw rate (0.4 - a)/0.5 exceeds 0.2 while a < 0.3, i.e. for t < 3.5 s;
    // thrust: (1000 - F)/2 > 300 while F < 400, i.e. for t < 4/3 s.
    let xs = integrate(&act, u, x0, h, 500);
    for (k, x) in xs.iter().enumerate() {
        let t = k as f64 * h;
        if t <= 3.49 {
            assert!((x[4] - (-0.4 + r * t)).abs() < 1e-13, "rudder at t = {t}");
            let mut d = [0.0; 6];
            let fl = act.lag_derivs(&u, x, &mut d);
            assert!(fl.rate_limited(RUDDER) && d[4] == r);
        }
        if t <= 1.33 {
            assert!((x[0] - 300.0 * t).abs() < 1e-9, "thrust at t = {t}");
        }
    }
    // Afterwards the plain lag: monotone approach, no overshoot, flag off.
    let last = xs.last().unwrap();
    assert!(last[4] > 0.3 && last[4] < 0.4);
    let mut d = [0.0; 6];
    let fl = act.lag_derivs(&u, last, &mut d);
    assert!(!fl.rate_limited(RUDDER) && !fl.rate_limited(F1) && fl.rate == 0);
    assert!((d[4] - (0.4 - last[4]) / tau).abs() < 1e-15);
    // Negative direction too.
    let fl = act.lag_derivs(&-u, &[1000.0, 0.0, 0.0, 0.0, 0.4, 0.0], &mut d);
    assert_eq!(d[4], -r);
    assert!(fl.rate_limited(RUDDER));
}

#[test]
fn vectoring_lag_wraps_the_angle_difference() {
    let act = Actuators::new(ActuatorConfig {
        vectoring_dynamics: lag(1.0),
        ..ActuatorConfig::default()
    })
    .unwrap();
    // Commanded pi - 0.1, state -pi + 0.1: the short way is through pi, -0.2 rad.
    let u = u_of(1000.0, 1000.0, PI - 0.1, -(PI - 0.1), 0.0, 0.0);
    let mut d = [0.0; 6];
    act.lag_derivs(
        &u,
        &[0.0, 0.0, -PI + 0.1, PI - 0.1 + 4.0 * PI, 0.0, 0.0],
        &mut d,
    );
    assert!((d[MU1] + 0.2).abs() < 1e-12, "{}", d[MU1]);
    assert!((d[MU2] - 0.2).abs() < 1e-12, "{}", d[MU2]);
    // With a limited arc the difference is plain (the state stays in the arc).
    let arc = Actuators::new(ActuatorConfig {
        vectoring: VectoringRange::Arc {
            min_rad: -PI,
            max_rad: PI,
        },
        vectoring_dynamics: lag(1.0),
        ..ActuatorConfig::default()
    })
    .unwrap();
    arc.lag_derivs(&u, &[0.0, 0.0, -PI + 0.1, 0.0, 0.0, 0.0], &mut d);
    assert!((d[MU1] - (2.0 * PI - 0.2)).abs() < 1e-12, "{}", d[MU1]);
    // Lag towards the nearer bound of a narrow arc.
    let narrow = Actuators::new(ActuatorConfig {
        vectoring: VectoringRange::Arc {
            min_rad: -0.5,
            max_rad: 0.5,
        },
        vectoring_dynamics: lag(2.0),
        ..ActuatorConfig::default()
    })
    .unwrap();
    let fl = narrow.lag_derivs(
        &u_of(1000.0, 1000.0, 2.0, -3.0, 0.0, 0.0),
        &[0.0; 6],
        &mut d,
    );
    assert_eq!((d[MU1], d[MU2]), (0.25, -0.25));
    assert_eq!(fl.position, (1 << MU1) | (1 << MU2));
}

#[test]
fn near_zero_thrust_weights_the_vectoring_lag() {
    let cfg = ActuatorConfig {
        thrust_max_n: Some(1000.0),
        vectoring_dynamics: lag(0.5),
        ..ActuatorConfig::default()
    };
    let act = Actuators::new(cfg).unwrap();
    assert_eq!(act.f_eps_n(), 10.0);
    let mut d = [0.0; 6];
    // F_cmd = 2.5 N = F_eps / 4: a quarter of the unweighted rate (1.0 - 0.0) / 0.5 = 2.
    act.lag_derivs(&u_of(2.5, 20.0, 1.0, 1.0, 0.0, 0.0), &[0.0; 6], &mut d);
    assert!((d[MU1] - 0.5).abs() < 1e-12, "{}", d[MU1]);
    assert!((d[MU2] - 2.0).abs() < 1e-12, "above F_eps: weight 1");
    act.lag_derivs(&Vec6::zeros(), &[0.0, 0.0, 1.0, -1.0, 0.0, 0.0], &mut d);
    assert_eq!((d[MU1], d[MU2]), (0.0, 0.0), "no thrust, no slew");
    let free = Actuators::new(ActuatorConfig {
        thrust_max_n: None,
        ..cfg
    })
    .unwrap();
    assert_eq!(free.f_eps_n(), 100.0);
    free.lag_derivs(&u_of(25.0, 100.0, 1.0, 1.0, 0.0, 0.0), &[0.0; 6], &mut d);
    assert!((d[MU1] - 0.5).abs() < 1e-12 && (d[MU2] - 2.0).abs() < 1e-12);
}

#[test]
fn initial_state_is_the_saturated_first_command() {
    let act = Actuators::new(ActuatorConfig {
        thrust: lag(1.0),
        rudder: lag(1.0),
        ..limited()
    })
    .unwrap();
    let u = u_of(9000.0, 10.0, 0.5, 2.5, -3.0, 0.1);
    let x0 = act.initial_state(&u);
    assert!((Vec6::from(x0) - Vec6::new(5000.0, 10.0, 0.5, 2.0, -0.4, 0.1)).norm() < 1e-9);
    let mut d = [0.0; 6];
    act.lag_derivs(&u, &x0, &mut d);
    assert_eq!(d, [0.0; 6], "settled: nothing moves");
}

/// The two-lane `atan2` / `sin_cos` of the propellers give the bits of the scalar functions.
#[test]
fn paired_transcendentals_match_the_scalar_ones() {
    let plain = Actuators::new(ActuatorConfig {
        thrust: lag(1.0),
        vectoring_dynamics: lag(1.0),
        ..ActuatorConfig::default()
    })
    .unwrap();
    for k in 0..500 {
        let x = k as f64 * 0.731;
        let u = Vec6::new(
            3e3 * x.sin(),
            -2e3 * (1.3 * x).cos(),
            1e3 * (0.7 * x).cos(),
            5e2 * (2.1 * x).sin(),
            0.0,
            0.0,
        );
        let (sat, _) = plain.saturated(&u);
        assert_eq!(bits(&sat), bits(&plain.commanded(&u)), "case {k}");
        let state = [1e3 + x, 2e3 - x, 7.0 * x.sin(), -30.0 * x.cos(), 0.0, 0.0];
        let (a, _) = plain.applied_u(&u, &state);
        assert_eq!(bits(&a), bits(&input_of(&Vec6::from(state))), "case {k}");
    }
}

/// With every channel lagged, `lagged_input` is the applied `u` of `eval` bit for bit (for
/// any command), and `lag_derivs` gives `eval`'s derivatives and flags, at and away
/// from every limit (thrust, arc, surfaces, rates).
#[test]
fn all_lagged_split_equals_eval() {
    let cfg = ActuatorConfig {
        thrust: lag_rate(2.0, 2.0e3),
        vectoring_dynamics: lag_rate(2.0, 0.5),
        rudder: lag_rate(0.5, 0.2),
        elevator: lag_rate(0.5, 0.2),
        ..limited()
    };
    let whole = ActuatorConfig {
        vectoring: VectoringRange::WholeCircle,
        ..cfg
    };
    for c in [cfg, whole] {
        let act = Actuators::new(c).unwrap();
        assert!(act.all_lagged());
        let (mut saw_pos, mut saw_rate) = (0u8, 0u8);
        for k in 0..400 {
            let x = k as f64;
            let u = u_of(
                9000.0 * (0.37 * x).sin().abs(),
                10.0 + 8000.0 * (0.11 * x).cos().abs(),
                -3.0 + 6.0 * (0.5 + 0.5 * (1.3 * x).sin()),
                -3.0 + 6.0 * (0.5 + 0.5 * (0.7 * x).cos()),
                0.8 * (0.3 * x).sin(),
                -0.6 * (0.9 * x).cos(),
            );
            let lag = [
                6000.0 * (0.21 * x).cos().abs(),
                7000.0 * (0.17 * x).sin().abs(),
                2.9 * (0.13 * x).sin(),
                -2.9 * (0.19 * x).cos(),
                0.39 * (0.23 * x).cos(),
                -0.29 * (0.29 * x).sin(),
            ];
            let mut d_eval = [7.0; 6];
            let (u_eval, fl_eval) = act.eval(&u, &lag, &mut d_eval);
            assert_eq!(bits(&act.lagged_input(&lag)), bits(&u_eval), "case {k}");
            let mut d = [-7.0; 6];
            let fl = act.lag_derivs(&u, &lag, &mut d);
            assert_eq!(fl, fl_eval, "case {k}");
            assert_eq!(d.map(f64::to_bits), d_eval.map(f64::to_bits), "case {k}");
            saw_pos |= fl.position;
            saw_rate |= fl.rate;
        }
        // The cases reach every limit (the comparison is not vacuous).
        assert_eq!(saw_pos | (0b1100 * u8::from(c == whole)), 0b11_1111);
        assert_eq!(saw_rate, 0b11_1111);
    }
}

/// The two-lane fast path of `lag_derivs` (every channel lagged, whole circle; x86-64)
/// gives the general code's derivatives and flags bit for bit, also where it hands over to it
/// (zero and tiny commands, NaN, angles many turns away, beyond 2^31 turns) and exactly at the
/// limits (thrust at F_max, surfaces at their bound, rates at r).
#[test]
fn fast_lag_derivatives_equal_the_general_code() {
    let act = Actuators::new(ActuatorConfig {
        thrust_max_n: Some(1.0e4),
        rudder_max_rad: Some(0.35),
        elevator_max_rad: Some(0.35),
        thrust: lag_rate(2.0, 2.0e3),
        vectoring_dynamics: lag_rate(2.0, 0.5),
        rudder: lag_rate(0.5, 0.2),
        elevator: lag_rate(0.5, 0.2),
        ..ActuatorConfig::default()
    })
    .unwrap();
    let mut seed = 11u64;
    let mut r = || crate::test_util::lcg(&mut seed);
    let mut cases: Vec<(Vec6, [f64; 6])> = Vec::new();
    for k in 0..3000 {
        let turns = [1.0, 3.0, 40.0, 1e6][k % 4];
        let u = Vec6::from_fn(|i, _| r() * if i < 4 { 1.2e4 } else { 0.5 });
        let lag = [
            1.0e4 * r().abs(),
            1.0e4 * r().abs(),
            turns * PI * r(),
            turns * PI * r(),
            0.4 * r(),
            0.4 * r(),
        ];
        cases.push((u, lag));
    }
    let edge = [
        Vec6::zeros(),
        Vec6::new(1e-160, 0.0, 0.0, 1e-170, 0.0, 0.0),
        Vec6::new(f64::NAN, 1.0, 0.0, 1.0, 0.0, 0.0),
        Vec6::new(1.0e4, 6.0e3, 0.0, 8.0e3, 0.35, -0.35),
        Vec6::new(-1.0e4, 0.0, 0.0, -1.0e4, 0.7, -0.7),
    ];
    for u in edge {
        for lag in [
            [0.0; 6],
            [1.0e4, 1.0e4, PI, -PI, 0.35, -0.35],
            [5.0e3, 0.0, 7.0 * PI, -9.5 * PI, 0.0, 0.0],
            [5.0e3, 0.0, 1e16, -1e10, 0.0, 0.0],
            [0.0, 0.0, f64::NAN, 0.0, f64::NAN, 0.0],
        ] {
            cases.push((u, lag));
        }
    }
    // Differences that wrap onto the bound -pi itself (mu_cmd = pi, lag pi - 3 pi, ...).
    for lag_mu in [-2.0 * PI, -4.0 * PI, 2.0 * PI, -6.0 * PI, -PI, 3.0 * PI] {
        cases.push((
            Vec6::new(-5.0e3, -5.0e3, 0.0, 0.0, 0.0, 0.0),
            [5.0e3, 5.0e3, lag_mu, -lag_mu, 0.0, 0.0],
        ));
    }
    // Raw rates exactly at the limit: (sat - a) / tau = +-r.
    cases.push((
        Vec6::new(5.0e3, 5.0e3, 0.0, 0.0, 0.2, -0.2),
        [1.0e3, 9.0e3, 0.0, 0.0, 0.1, -0.1],
    ));
    let (mut saw_pos, mut saw_rate) = (0u8, 0u8);
    for (k, (u, lag)) in cases.iter().enumerate() {
        let (mut d_fast, mut d_gen) = ([7.0; 6], [-7.0; 6]);
        let fl = act.lag_derivs(u, lag, &mut d_fast);
        let fl_gen = act.lag_derivs_general(&super::held::Auto, u, lag, &mut d_gen);
        assert_eq!(fl, fl_gen, "case {k}: {u:?} {lag:?}");
        assert_eq!(
            d_fast.map(f64::to_bits),
            d_gen.map(f64::to_bits),
            "case {k}: {u:?} {lag:?}"
        );
        saw_pos |= fl.position;
        saw_rate |= fl.rate;
    }
    assert_eq!(saw_pos, 0b11_0011, "thrust and surface limits reached");
    assert_eq!(saw_rate, 0b11_1111, "every rate limit reached");
}
