//! The adaptive Tsitouras 5(4) integrator on the closed loop (rust/integrator/tsit5_driver.rs):
//! convergence order on the known-parameter run (docs/model.md section 9.4), agreement with fine RK4 on the
//! paper scenario (gain sets A and B), the PID modes' behaviour (including divergence times),
//! determinism (reruns, threads, batch vs single), configuration errors and cancellation.
//!
//! Run with `cargo test --release`. Every bound is stated next to the measured value it guards
//! (release build); the bounds are rounded, never copied from the run.

mod common;
use common::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use stratotrack::simulator::{run_batch_adaptive, AdaptiveConfig, AdaptiveRunResult};

fn adaptive_run(scn: Scenario, t_final_s: f64, record_dt_s: f64, rtol: f64) -> AdaptiveRunResult {
    Simulator::new(scn)
        .unwrap()
        .run_adaptive(&AdaptiveConfig::new(t_final_s, record_dt_s, rtol))
}

/// Least-squares slope of log(err) against log(tol).
fn slope(tols: &[f64], errs: &[f64]) -> f64 {
    let xs: Vec<f64> = tols.iter().map(|t| t.ln()).collect();
    let ys: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    sxy / sxx
}

/// docs/model.md section 9.4: with thetahat(0) = theta_true, `zf1'' + k_d zf1' + k_p zf1 = 0` exactly, with
/// `zf1' = zf2` and `z1 = zf1' + k_z zf1 = zf2 + k_z zf1`; zf1(0), zf2(0) follow from the
/// recorded z1(0), z2(0) (equation 16), so every recorded z1 has a closed form. The largest
/// error over 0-20 s (relative to max|z1(0)|) shrinks like rtol^(4/5)..rtol^(5/5) over three
/// decades of rtol. Measured: 5.2e-8, 5.9e-9, 5.9e-11 at rtol 1e-4, 1e-5, 1e-7 (slope
/// 0.99; 107..328 steps); below rtol ~1e-8 the error reaches round-off (~1e-13).
#[test]
fn known_parameter_run_error_scales_with_tolerance() {
    let mut scn = adaptive(A);
    scn.theta_hat0 = theta_true();
    let tols = [1e-4, 1e-5, 1e-6, 1e-7];
    let (kp, kd, kz, d) = (A.k_p, A.k_d, A.k_z, A.d());
    let a = 0.5 * kd;
    let w = (kp - a * a).sqrt();
    let mut errs = Vec::new();
    for &rtol in &tols {
        let r = adaptive_run(scn.clone(), 20.0, 0.05, rtol);
        assert!(r.error.is_none(), "{:?}", r.error);
        let rec = &r.record;
        assert_eq!(rec.n, 401);
        let (z10, z20) = (row(rec.z1(), 6, 0), row(rec.z2(), 6, 0));
        let mag = z10.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut worst = 0.0f64;
        for k in 0..rec.n {
            let t = rec.t()[k];
            assert!((t - 0.05 * k as f64).abs() < 1e-12, "sample grid");
            let (sn, cs) = (w * t).sin_cos();
            let e = (-a * t).exp();
            for i in 0..6 {
                let x0 = ((kz - kd) * z10[i] - z20[i]) / d;
                let v0 = (kp * z10[i] + kz * z20[i]) / d;
                let x = e * (x0 * cs + (v0 + a * x0) / w * sn);
                let v = e * (v0 * cs - (a * v0 + kp * x0) / w * sn);
                worst = worst.max((row(rec.z1(), 6, k)[i] - (v + kz * x)).abs() / mag);
            }
        }
        eprintln!(
            "9.4 adaptive rtol {rtol:e}: max |z1 - closed form| / max|z1(0)| = {worst:.3e}, {:?}",
            r.stats
        );
        errs.push(worst);
    }
    let p = slope(&tols, &errs);
    eprintln!("9.4 adaptive: error ~ rtol^{p:.3}");
    assert!((0.75..=1.1).contains(&p), "error ~ rtol^{p} ({errs:?})");
}

/// Largest differences (position m, attitude rad, estimates relative) between two records of
/// the same grid.
fn record_diff(a: &Record, b: &Record) -> (f64, f64, f64) {
    assert_eq!(a.n, b.n);
    let (mut dpos, mut datt, mut dest) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..a.n {
        assert!((a.t()[k] - b.t()[k]).abs() < 1e-9);
        let (x, y) = (row(a.x(), 6, k), row(b.x(), 6, k));
        for i in 0..3 {
            datt = datt.max((x[i] - y[i]).abs());
            dpos = dpos.max((x[i + 3] - y[i + 3]).abs());
        }
        let (ea, eb) = (row(a.theta_est(), 8, k), row(b.theta_est(), 8, k));
        for j in 0..8 {
            dest = dest.max(((ea[j] - eb[j]) / eb[j]).abs());
        }
    }
    (dpos, datt, dest)
}

/// Paper scenario, gain sets A and B, 0-20 s (the transient and the start of the helix):
/// adaptive runs at rtol 1e-6, 1e-8, 1e-10 agree with RK4 at dt = 2.5e-4 s (itself ~1e-10 m
/// accurate) within the tolerance itself, rtol times the block scale (100 m, 1 rad, relative
/// estimates), plus the reference's own error (5e-9 m). Measured (A / B): position
/// 3.6e-7 / 1.3e-6 m at rtol 1e-6, 3.2e-9 / 1.3e-8 m at 1e-8, 2.8e-9 / 1.9e-10 m at 1e-10
/// (A: the RK4 reference's own error); attitude <= 1.7e-8 rad, estimates <= 2.9e-8.
#[test]
fn paper_scenario_agrees_with_fine_rk4() {
    for g in [A, B] {
        let sim = Simulator::new(adaptive(g)).unwrap();
        let fine = sim.run(&cfg(20.0, 2.5e-4, 400));
        assert!(fine.error.is_none());
        for rtol in [1e-6, 1e-8, 1e-10] {
            let r = sim.run_adaptive(&AdaptiveConfig::new(20.0, 0.1, rtol));
            assert!(r.error.is_none(), "{:?}", r.error);
            let (dpos, datt, dest) = record_diff(&r.record, &fine.record);
            eprintln!(
                "k_z = {}: rtol {rtol:e}: position {dpos:.2e} m, attitude {datt:.2e} rad, estimates {dest:.2e}; {:?}",
                g.k_z, r.stats
            );
            assert!(
                dpos <= rtol * 100.0 + 5e-9 && datt <= rtol + 1e-11 && dest <= rtol + 1e-11,
                "rtol {rtol}: {dpos:e} m {datt:e} rad {dest:e}"
            );
        }
    }
}

/// The PID modes with the adaptive integrator behave as with RK4: the actuator mode diverges
/// on the pitch rate at the same time (RK4 dt = 1e-3: t = 0.31 s; the adaptive run checks
/// every 1e-3 s sample), the force mode diverges at the same time (RK4: 215.5 s; samples
/// every 0.1 s), the acceleration mode converges to the same errors at 100 and 200 s.
/// Measured at rtol 1e-8: actuator 0.3095 s vs 0.310 s (78 steps), force 215.497 s vs
/// 215.483 s (airspeed, 1685 steps), acceleration: records within 2.5e-9 m, 1.1e-12 rad.
#[test]
fn pid_modes_behave_as_with_rk4() {
    let rtol = 1e-8;
    let act_rk4 = run(pid(PidMode::Actuator), &cfg(2.0, 1e-3, 1));
    let act = adaptive_run(pid(PidMode::Actuator), 2.0, 1e-3, rtol);
    let (e0, e1) = (act_rk4.error.unwrap(), act.error.clone().unwrap());
    eprintln!("PID actuator: RK4 {e0}; adaptive {e1}; {:?}", act.stats);
    assert!(
        matches!(&e1, SimError::Diverged { state, .. } if state.contains("q")),
        "{e1:?}"
    );
    assert!((e0.time_s().unwrap() - e1.time_s().unwrap()).abs() <= 2.5e-3);
    assert!(all_finite(&act.record));

    let force_rk4 = run(pid(PidMode::Force), &cfg(300.0, 1e-3, 100));
    let force = adaptive_run(pid(PidMode::Force), 300.0, 0.1, rtol);
    let (e0, e1) = (force_rk4.error.unwrap(), force.error.clone().unwrap());
    eprintln!("PID force: RK4 {e0}; adaptive {e1}; {:?}", force.stats);
    assert_eq!(std::mem::discriminant(&e0), std::mem::discriminant(&e1));
    assert!((e0.time_s().unwrap() - e1.time_s().unwrap()).abs() <= 0.25);

    let acc_rk4 = run(pid(PidMode::Acceleration), &cfg(200.0, 1e-3, 100));
    let acc = adaptive_run(pid(PidMode::Acceleration), 200.0, 0.1, rtol);
    assert!(acc.error.is_none() && acc_rk4.error.is_none());
    let (dpos, datt, _) = record_diff(&acc.record, &acc_rk4.record);
    eprintln!(
        "PID acceleration: position {dpos:.2e} m, attitude {datt:.2e} rad; {:?}",
        acc.stats
    );
    assert!(dpos < 1e-4 && datt < 1e-6, "{dpos:e} {datt:e}");
}

/// Bit-identical: a rerun, batches on 1 and 2 threads, and single runs.
#[test]
fn reruns_threads_and_batch_are_bit_identical() {
    let scns: Vec<Scenario> = [A, B]
        .iter()
        .map(|&g| adaptive(g))
        .chain([pid(PidMode::Acceleration)])
        .collect();
    let sims: Vec<Simulator> = scns
        .into_iter()
        .map(|s| Simulator::new(s).unwrap())
        .collect();
    let refs: Vec<&Simulator> = sims.iter().collect();
    let c = AdaptiveConfig::new(10.0, 0.05, 1e-8);
    let single: Vec<AdaptiveRunResult> = sims.iter().map(|s| s.run_adaptive(&c)).collect();
    let again = sims[0].run_adaptive(&c);
    assert_eq!(again.record, single[0].record);
    assert_eq!(again.stats, single[0].stats);
    for threads in [Some(1), Some(2)] {
        let (cancel, done) = (AtomicBool::new(false), AtomicUsize::new(0));
        let batch = run_batch_adaptive(&refs, &c, threads, &cancel, &done).unwrap();
        assert_eq!(done.load(Ordering::Relaxed), 3);
        for (b, s) in batch.iter().zip(&single) {
            assert!(b.error.is_none());
            assert_eq!(b.record, s.record, "threads {threads:?}");
            assert_eq!(b.stats, s.stats);
        }
    }
}

/// Counters: FSAL (six evaluations per attempted step, plus two at the start) and the record
/// grid; the step history (keep_steps) ends on t_final and sums to it.
#[test]
fn counts_and_step_history() {
    let sim = Simulator::new(adaptive(A)).unwrap();
    let mut c = AdaptiveConfig::new(10.0, 0.5, 1e-8);
    c.keep_steps = true;
    let r = sim.run_adaptive(&c);
    assert!(r.error.is_none());
    let s = r.stats;
    assert_eq!(s.rhs_evals, 6 * (s.accepted + s.rejected) + 2);
    assert_eq!(r.record.n, 21);
    assert_eq!(r.steps.len() as u64, s.accepted);
    assert_eq!(r.steps.last().unwrap().0, 10.0);
    let total: f64 = r.steps.iter().map(|p| p.1).sum();
    assert!((total - 10.0).abs() < 1e-9);
}

/// Bad tolerances and grids are configuration errors naming the parameter.
#[test]
fn bad_tolerances_are_config_errors() {
    let sim = Simulator::new(adaptive(A)).unwrap();
    let base = AdaptiveConfig::new(1.0, 0.1, 1e-8);
    let cases: Vec<(AdaptiveConfig, &str)> = vec![
        (
            AdaptiveConfig {
                rtol: 0.0,
                ..base.clone()
            },
            "rtol",
        ),
        (
            AdaptiveConfig {
                rtol: -1e-6,
                ..base.clone()
            },
            "rtol",
        ),
        (
            AdaptiveConfig {
                rtol: f64::NAN,
                ..base.clone()
            },
            "rtol",
        ),
        (
            AdaptiveConfig {
                atol: Some(vec![1e-6; 68]),
                ..base.clone()
            },
            "atol",
        ),
        (
            AdaptiveConfig {
                atol: Some(vec![-1.0; 80]),
                ..base.clone()
            },
            "atol[0]",
        ),
        (
            AdaptiveConfig {
                record_dt_s: 0.0,
                ..base.clone()
            },
            "record_dt_s",
        ),
        (
            AdaptiveConfig {
                t_final_s: 1.05,
                ..base.clone()
            },
            "t_final_s",
        ),
        (
            AdaptiveConfig {
                h_min_s: 0.0,
                ..base.clone()
            },
            "h_min_s",
        ),
    ];
    for (c, param) in cases {
        let e = sim.run_adaptive(&c).error.expect("must be rejected");
        assert_eq!(config_param(&e), param, "{e}");
    }
    let ok = AdaptiveConfig {
        atol: Some(vec![1e-6; 80]),
        ..base
    };
    assert!(sim.run_adaptive(&ok).error.is_none());
}

/// A hook error stops the run (Ctrl-C path); a set cancel flag stops every batch run.
#[test]
fn hook_and_cancel_stop_the_run() {
    let sim = Simulator::new(adaptive(A)).unwrap();
    let c = AdaptiveConfig::new(50.0, 0.1, 1e-8);
    let mut calls = 0;
    let r = sim.run_adaptive_with(&c, 10, &mut |k, n| {
        calls += 1;
        assert_eq!(n, 500);
        if k >= 20 {
            Err(SimError::Interrupted {
                t_s: k as f64 * 0.1,
            })
        } else {
            Ok(())
        }
    });
    assert!(matches!(r.error, Some(SimError::Interrupted { .. })));
    assert!(calls >= 2 && r.record.n < 500);
    let (cancel, done) = (AtomicBool::new(true), AtomicUsize::new(0));
    let batch = run_batch_adaptive(&[&sim, &sim], &c, Some(2), &cancel, &done).unwrap();
    assert!(batch
        .iter()
        .all(|r| matches!(r.error, Some(SimError::Interrupted { .. }))));
}
