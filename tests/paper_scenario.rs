//! The paper's scenario (docs/model.md section 8): start values, convergence of gain sets A and B, the
//! PID baseline's three output modes, configuration errors, and the documented step size.
//!
//! Run with `cargo test --release` (the runs are long in debug builds). Every tolerance is stated
//! next to the measured value it guards (release build); the bounds are rounded, never copied
//! from the run.

mod common;
use common::*;

// ---------------------------------------------------------------------------------------------
// docs/model.md section 8: the paper's scenario
// ---------------------------------------------------------------------------------------------

/// docs/model.md section 8 self-check: the derived start values z1(0), z2(0) (both gain sets) and, for
/// gain set A (D = 73), zf1(0) to the printed precision; zf2(0) and Yf(0) = 0, thetahat(0) from
/// equation (16). Read from the simulator's own initial state and t = 0 record.
#[test]
fn paper_derived_start_values() {
    let z1_want: [f64; 6] = [0.0, -0.3805064, 0.0, -300.0, -500.0, 200.0];
    let z2_want: [f64; 6] = [0.0, 0.0, 0.01, 0.0, 0.0, 2.0];
    let zf1_want: [f64; 6] = [0.0, -0.0364869, -1.36986e-4, -28.76712, -47.94521, 19.15068];
    for g in [A, B] {
        let r = run(adaptive(g), &cfg(0.0, 1e-3, 1));
        assert!(r.error.is_none());
        assert_eq!(r.record.n, 1);
        let (z1, z2) = (row(r.record.z1(), 6, 0), row(r.record.z2(), 6, 0));
        for i in 0..6 {
            // Printed to 7 significant digits (the zeros to round-off).
            assert!(
                (z1[i] - z1_want[i]).abs() <= 5e-8 * z1_want[i].abs().max(1.0),
                "z1(0)[{i}] = {}",
                z1[i]
            );
            assert!(
                (z2[i] - z2_want[i]).abs() <= 1e-12,
                "z2(0)[{i}] = {}",
                z2[i]
            );
        }
        let s0 = &states(adaptive(g), &cfg(0.0, 1e-3, 1))[0];
        let d = g.d();
        for i in 0..6 {
            let zf1 = ((g.k_z - g.k_d) * z1[i] - z2[i]) / d;
            let zf2 = (g.k_p * z1[i] + g.k_z * z2[i]) / d;
            assert!((s0[12 + i] - zf1).abs() <= 1e-12 * zf1.abs().max(1.0));
            assert!((s0[18 + i] - zf2).abs() <= 1e-12 * zf2.abs().max(1.0));
        }
        assert!(s0[24..72].iter().all(|&v| v == 0.0), "Yf(0) = 0");
        assert_eq!(&s0[72..80], &stratotrack::scenario::PAPER_THETA_HAT0[..]);
        if g == A {
            assert_eq!(d, 73.0);
            for i in 0..6 {
                // Printed to 6-7 significant digits: relative 2e-6 (or 1e-9 absolute for 0).
                let tol = (2e-6 * zf1_want[i].abs()).max(1e-9);
                assert!(
                    (s0[12 + i] - zf1_want[i]).abs() <= tol,
                    "zf1(0)[{i}] = {} vs {}",
                    s0[12 + i],
                    zf1_want[i]
                );
            }
        }
    }
}

struct Convergence {
    /// Largest attitude error (rad) and position error norm (m) over [t_settle, t_final].
    att_after: f64,
    pos_after: f64,
    /// Same at t_final.
    att_end: f64,
    pos_end: f64,
    /// Largest |thetahat + kappa - theta| / |theta| over the whole run, and at t_final.
    est_dev_max: f64,
    est_dev_end: f64,
    /// Largest |u| over the run (N, N m) and over [t_settle, t_final].
    u_max: f64,
    u_after: f64,
}

fn convergence(g: AdaptiveGains, tf: f64, t_settle: f64) -> Convergence {
    let dt = 1e-3;
    let r = run(adaptive(g), &cfg(tf, dt, 100));
    assert!(r.error.is_none(), "{:?}", r.error);
    let rec = &r.record;
    assert_eq!(rec.n, (tf / 0.1).round() as usize + 1);
    assert!(all_finite(rec));
    let th = theta_true();
    let mut c = Convergence {
        att_after: 0.0,
        pos_after: 0.0,
        att_end: 0.0,
        pos_end: 0.0,
        est_dev_max: 0.0,
        est_dev_end: 0.0,
        u_max: 0.0,
        u_after: 0.0,
    };
    for k in 0..rec.n {
        let z1 = row(rec.z1(), 6, k);
        let est = row(rec.theta_est(), 8, k);
        let u = row(rec.u(), 6, k).iter().map(|v| v * v).sum::<f64>().sqrt();
        let dev = (0..8)
            .map(|j| ((est[j] - th[j]) / th[j]).abs())
            .fold(0.0, f64::max);
        c.est_dev_max = c.est_dev_max.max(dev);
        c.u_max = c.u_max.max(u);
        if rec.t()[k] >= t_settle - 1e-9 {
            c.att_after = c.att_after.max(max_abs3(&z1[0..3]));
            c.pos_after = c.pos_after.max(norm3(&z1[3..6]));
            c.u_after = c.u_after.max(u);
        }
        if k == rec.n - 1 {
            c.att_end = max_abs3(&z1[0..3]);
            c.pos_end = norm3(&z1[3..6]);
            c.est_dev_end = dev;
        }
    }
    c
}

/// docs/model.md section 8, gain set A over 100 s. From |z1(0)| = 616 m the errors collapse within ~10 s. They
/// then settle on a small constant offset (in the body frame) rather than decaying to zero:
/// the estimate keeps its error (the I&I law only guarantees `Yf z_y -> 0`, and with
/// H ~ 3e8 kg m^2 the remaining mode `z_ydot = -delta Yf^T H^-1 Yf z_y` decays extremely slowly;
/// the estimates move by < 1e-4 relative after t = 10 s).
/// Measured after t = 20 s: attitude error <= 4.64e-4 rad (pitch), position error <= 6.37e-3 m
/// (constant in the body frame); estimates within 7.14 % of theta (the initial error of
/// m z_g; no overshoot); |u| peaks at 5.2e8 at t = 0 and is 3.4e4 after the transient.
/// Bounds: 1e-3 rad, 0.02 m, 10 %, |u| < 1e5 after 20 s.
#[test]
fn paper_gain_set_a_converges() {
    let c = convergence(A, 100.0, 20.0);
    eprintln!(
        "gain set A: after 20 s att <= {:.3e} rad, pos <= {:.3e} m; at 100 s att {:.3e} rad, pos {:.3e} m; est dev max {:.3e}, end {:.3e}; |u| max {:.3e}, after 20 s {:.3e}",
        c.att_after, c.pos_after, c.att_end, c.pos_end, c.est_dev_max, c.est_dev_end, c.u_max, c.u_after
    );
    assert!(c.att_after < 1e-3, "attitude error {:e} rad", c.att_after);
    assert!(c.pos_after < 0.02, "position error {:e} m", c.pos_after);
    assert!(c.pos_end < 0.02 && c.att_end < 1e-3);
    assert!(
        c.est_dev_max < 0.10,
        "estimates unbounded/overshooting: {:e}",
        c.est_dev_max
    );
    assert!(
        c.u_after < 1e5,
        "control after the transient {:e}",
        c.u_after
    );
    // The transient demands forces of order 1e8 N (docs/model.md section 7: the paper's energy is not reproducible).
    assert!(c.u_max > 1e8, "{:e}", c.u_max);
}

/// docs/model.md section 8, gain set B (softer) over 100 s: same picture with larger offsets. Measured after
/// 30 s: attitude error <= 1.40e-3 rad, position error <= 0.0196 m (0.0195 at 100 s), estimates
/// within 7.14 % of theta. Bounds: 3e-3 rad, 0.05 m, 10 %. At 10 s the position error is still
/// 1.21 m (gain set A: 6.4e-3 m): set B is the slower one, as in the paper's Figs. 8-9.
#[test]
fn paper_gain_set_b_converges() {
    let c = convergence(B, 100.0, 30.0);
    eprintln!(
        "gain set B: after 30 s att <= {:.3e} rad, pos <= {:.3e} m; at 100 s att {:.3e} rad, pos {:.3e} m; est dev max {:.3e}, end {:.3e}; |u| max {:.3e}, after 30 s {:.3e}",
        c.att_after, c.pos_after, c.att_end, c.pos_end, c.est_dev_max, c.est_dev_end, c.u_max, c.u_after
    );
    assert!(c.att_after < 3e-3, "attitude error {:e} rad", c.att_after);
    assert!(c.pos_after < 0.05, "position error {:e} m", c.pos_after);
    assert!(c.est_dev_max < 0.10, "{:e}", c.est_dev_max);
    let slow = convergence(B, 10.0, 10.0);
    let fast = convergence(A, 10.0, 10.0);
    eprintln!(
        "at 10 s: position error {:.3e} m (B) vs {:.3e} m (A)",
        slow.pos_end, fast.pos_end
    );
    assert!(slow.pos_end > 10.0 * fast.pos_end);
}

// ---------------------------------------------------------------------------------------------
// docs/model.md section 7: the PID baseline's three output modes
// ---------------------------------------------------------------------------------------------

/// `actuator` mode (u = u_pid, the paper read literally): diverges almost at once. Measured:
/// stops at t = 0.31 s with the pitch rate q = 23.6 rad/s above the 10 rad/s limit. The record
/// keeps every sample before the failing step (t = 0 .. 0.309 s, 310 samples), all finite.
#[test]
fn pid_actuator_mode_diverges_immediately() {
    let dt = 1e-3;
    let r = run(pid(PidMode::Actuator), &cfg(100.0, dt, 1));
    let e = r.error.clone().expect("the actuator mode must diverge");
    let t = e.time_s().expect("a run-time error carries its time");
    eprintln!("PID actuator: {e}");
    assert!(t > 0.1 && t < 1.0, "diverged at t = {t}");
    assert!(
        matches!(&e, SimError::Diverged { state, .. } if state.contains("q")),
        "{e:?}"
    );
    let k_fail = (t / dt).round() as usize;
    assert_eq!(r.record.n, k_fail, "samples 0 .. k_fail - 1 are kept");
    assert!((r.record.t()[r.record.n - 1] - (t - dt)).abs() < 1e-12);
    assert!(all_finite(&r.record));
}

/// `force` mode (body wrench R^T u_pid): no stop within 100 s but the errors grow (measured:
/// |position error| 2.8 km at 100 s from 616 m at 0; bound > 1 km), and the run diverges at
/// t = 215.5 s (airspeed above 1000 m/s). Bounds: diverges between 150 and 300 s.
#[test]
fn pid_force_mode_diverges_slowly() {
    let r = run(pid(PidMode::Force), &cfg(300.0, 1e-3, 1000));
    let e = r
        .error
        .clone()
        .expect("the force mode must diverge within 300 s");
    let t = e.time_s().unwrap();
    eprintln!("PID force: {e}");
    assert!(t > 150.0 && t < 300.0, "diverged at t = {t}");
    assert!(r.record.n > 100 && all_finite(&r.record));
    let pos0 = norm3(&row(r.record.z1(), 6, 0)[3..6]);
    let pos100 = norm3(&row(r.record.z1(), 6, 100)[3..6]);
    assert!((r.record.t()[100] - 100.0).abs() < 1e-9);
    eprintln!("PID force: position error {pos0:.1} m at 0 s, {pos100:.1} m at 100 s");
    assert!(pos100 > 1000.0 && pos100 > pos0);
}

/// `acceleration` mode (computed torque with the nominal thetahat(0)): converges, slowly and
/// with oscillation. Measured position error 0.87 m at 100 s and 6.5e-4 m at 200 s; attitude
/// error 9.6e-3 rad at 100 s and 8.1e-5 rad at 200 s. Bounds: < 2 m and < 0.03 rad at 100 s,
/// < 5e-3 m and < 1e-3 rad at 200 s.
#[test]
fn pid_acceleration_mode_converges() {
    let r = run(pid(PidMode::Acceleration), &cfg(200.0, 1e-3, 1000));
    assert!(r.error.is_none(), "{:?}", r.error);
    assert_eq!(r.record.n, 201);
    assert!(all_finite(&r.record));
    let z100 = row(r.record.z1(), 6, 100);
    let z200 = row(r.record.z1(), 6, 200);
    eprintln!(
        "PID acceleration: at 100 s att {:.3e} rad, pos {:.3e} m; at 200 s att {:.3e} rad, pos {:.3e} m",
        max_abs3(&z100[0..3]),
        norm3(&z100[3..6]),
        max_abs3(&z200[0..3]),
        norm3(&z200[3..6])
    );
    assert!(norm3(&z100[3..6]) < 2.0 && max_abs3(&z100[0..3]) < 0.03);
    assert!(norm3(&z200[3..6]) < 5e-3 && max_abs3(&z200[0..3]) < 1e-3);
}

// ---------------------------------------------------------------------------------------------
// Error cases
// ---------------------------------------------------------------------------------------------

/// Invalid run configurations are rejected with `SimError::Config` naming the parameter, both by
/// `run` (empty record) and by `trajectory_states`; the scenario itself stays usable.
#[test]
fn bad_run_config_names_parameter() {
    let sim = Simulator::new(adaptive(A)).unwrap();
    let cases = [
        (cfg(1.0, 0.0, 1), "dt_s"),
        (cfg(1.0, -1e-3, 1), "dt_s"),
        (cfg(1.0, f64::NAN, 1), "dt_s"),
        (cfg(1.0, 1e-3, 0), "record_every"),
        (cfg(1.0005, 1e-3, 1), "t_final_s"),
        (cfg(0.25, 0.1, 1), "t_final_s"),
        (cfg(-1.0, 1e-3, 1), "t_final_s"),
    ];
    for (c, want) in cases {
        let r = sim.run(&c);
        let e = r.error.expect("must be rejected");
        assert_eq!(config_param(&e), want, "{c:?}: {e}");
        assert!(e.time_s().is_none());
        assert_eq!(r.record.n, 0);
        let e2 = sim.trajectory_states(&c).unwrap_err();
        assert_eq!(config_param(&e2), want);
    }
    assert!(sim.run(&cfg(0.01, 1e-3, 1)).error.is_none());
}

/// A straight line has no curvature: Frenet mode fails at construction with FrenetDegenerate
/// (t = 0, curvature); the level attitude mode accepts the same line and runs.
#[test]
fn line_in_frenet_mode_is_degenerate() {
    let line = Line::new(Vec3::new(-300.0, 0.0, -19800.0), Vec3::new(5.0, 0.0, -2.0)).unwrap();
    let mut scn = adaptive(A);
    scn.trajectory = Arc::new(line);
    scn.attitude_mode = AttitudeMode::Frenet;
    match Simulator::new(scn.clone()) {
        Err(SimError::FrenetDegenerate { t_s, what, .. }) => {
            assert_eq!(t_s, 0.0);
            assert!(what.contains("curvature"), "{what}");
        }
        other => panic!("expected FrenetDegenerate, got {other:?}"),
    }
    scn.attitude_mode = AttitudeMode::Level;
    let r = Simulator::new(scn).unwrap().run(&cfg(5.0, 1e-3, 100));
    assert!(r.error.is_none(), "{:?}", r.error);
}

/// Initial states the model cannot start from are configuration errors: pitch at/near the Euler
/// singularity (pi/2 - 1e-3 and beyond the 1.5 rad limit) -> "initial.theta"; zero (or below
/// limits.min_airspeed_m_s) airspeed, where B is singular -> "initial.upsilon"; a non-finite
/// state -> its name.
#[test]
fn bad_initial_state_is_config_error() {
    for pitch in [std::f64::consts::FRAC_PI_2 - 1e-3, 1.5, -1.55] {
        let mut scn = adaptive(A);
        scn.initial.gamma_rad.y = pitch;
        let e = Simulator::new(scn).unwrap_err();
        assert_eq!(config_param(&e), "initial.theta", "{e}");
    }
    for v in [Vec3::zeros(), Vec3::new(0.05, 0.0, 0.0)] {
        let mut scn = adaptive(A);
        scn.initial.upsilon_m_s = v;
        let e = Simulator::new(scn).unwrap_err();
        assert_eq!(config_param(&e), "initial.upsilon", "{e}");
        assert!(e.to_string().contains("singular"), "{e}");
    }
    let mut scn = pid(PidMode::Acceleration);
    scn.initial.zeta_m.z = f64::INFINITY;
    assert_eq!(
        config_param(&Simulator::new(scn).unwrap_err()),
        "initial.z_d"
    );
}

/// A diverging adaptive run stops with a run-time error at t > 0 and keeps the finite samples
/// recorded before the failing step: gain set A at dt = 0.2 s (beyond the RK4 stability limit of
/// docs/step-size.md; measured: airspeed 9.0e3 m/s at t = 0.2 s, 1 sample) and an absurd
/// adaptation gain delta = 1e6 at dt = 1e-3 (measured: airspeed 1.3e4 m/s at t = 0.016 s,
/// 16 samples).
#[test]
fn diverging_adaptive_run_keeps_finite_record() {
    let r = run(adaptive(A), &cfg(10.0, 0.2, 1));
    let e = r.error.expect("dt = 0.2 s is unstable for gain set A");
    eprintln!("gain set A at dt = 0.2 s: {e}");
    let t = e.time_s().unwrap();
    assert!(t > 0.0);
    assert_eq!(r.record.n, (t / 0.2).round() as usize);
    assert!(all_finite(&r.record));

    let absurd = AdaptiveGains { delta: 1e6, ..A };
    let r = run(adaptive(absurd), &cfg(20.0, 1e-3, 1));
    let e = r.error.expect("absurd gains must blow up");
    eprintln!("absurd gains: {e}");
    let t = e.time_s().unwrap();
    assert!(
        t > 0.005 && r.record.n > 5,
        "t = {t}, {} samples",
        r.record.n
    );
    assert_eq!(r.record.n, (t / 1e-3).round() as usize);
    assert!(all_finite(&r.record));
    assert!(r.record.t().windows(2).all(|w| w[1] > w[0]));
}

// ---------------------------------------------------------------------------------------------
// Step size (docs/step-size.md)
// ---------------------------------------------------------------------------------------------

/// The documented default dt = 1e-3 s is accurate against a 4x finer step (2.5e-4 s) for both
/// gain sets over the first 10 s (which contain the worst deviation of the 100 s sweep, at
/// t = 0.6 s for A and 1.4 s for B). Criterion of docs/step-size.md: position and attitude
/// errors agree to 1e-6 m / 1e-6 rad and the estimates to 1e-6 relative. Measured: A 2.3e-8 m,
/// 4.2e-10 rad, 3.9e-10 relative; B 2.3e-10 m, 4.4e-12 rad, 8.1e-13. Bound here 1e-7 (10x
/// tighter than the criterion, ~4x above the measurement).
#[test]
fn recommended_step_is_accurate() {
    let dt = 1e-3;
    for g in [A, B] {
        let sim = Simulator::new(adaptive(g)).unwrap();
        let c = |h: f64| cfg(10.0, h, (0.1 / h).round() as usize);
        let (r, rf) = (sim.run(&c(dt)), sim.run(&c(dt / 4.0)));
        assert!(r.error.is_none() && rf.error.is_none());
        assert_eq!(r.record.n, rf.record.n);
        let (mut dpos, mut datt, mut dest) = (0.0f64, 0.0f64, 0.0f64);
        for k in 0..r.record.n {
            assert_eq!(r.record.t()[k], rf.record.t()[k]);
            let (a, b) = (row(r.record.z1(), 6, k), row(rf.record.z1(), 6, k));
            for i in 0..3 {
                datt = datt.max((a[i] - b[i]).abs());
                dpos = dpos.max((a[i + 3] - b[i + 3]).abs());
            }
            let (ea, eb) = (
                row(r.record.theta_est(), 8, k),
                row(rf.record.theta_est(), 8, k),
            );
            for j in 0..8 {
                dest = dest.max(((ea[j] - eb[j]) / eb[j]).abs());
            }
        }
        eprintln!("dt = {dt} vs {}: k_z = {}: position {dpos:.3e} m, attitude {datt:.3e} rad, estimates {dest:.3e}", dt / 4.0, g.k_z);
        assert!(
            dpos < 1e-7 && datt < 1e-7 && dest < 1e-7,
            "{dpos:e} {datt:e} {dest:e}"
        );
    }
}

/// The stability edges of docs/step-size.md, cheap to check: gain set A runs 100 s at
/// dt = 0.125 s (stable, though inaccurate) and diverges at dt = 0.16 s; gain set B runs at
/// dt = 0.5 s and diverges at dt = 0.625 s.
#[test]
fn documented_stability_limits() {
    let ok = |g: AdaptiveGains, dt: f64| run(adaptive(g), &cfg(100.0, dt, 1)).error;
    assert!(ok(A, 0.125).is_none());
    assert!(ok(A, 0.16).is_some());
    assert!(ok(B, 0.5).is_none());
    assert!(ok(B, 0.625).is_some());
}
