//! Closed-loop integration tests: the identities of spec `model.md` section 9 that need a full
//! run (9.4, 9.5, 9.6, 9.8), the paper's scenario (section 8), the PID modes (section 7), the
//! model-mismatch path of the plant, the run-time / configuration errors and the step-size
//! recommendation of `docs/step-size.md`.
//!
//! Run with `cargo test --release --test closed_loop` (the runs are long in debug builds).
//! Every tolerance is stated next to the measured value it guards (measured on the paper
//! scenario with the release build); the bounds are rounded, never copied from the run.

use std::sync::Arc;

use stratotrack::control::{AdaptiveGains, PidGains, PidMode, TrackingContext};
use stratotrack::dynamics::mass_matrix;
use stratotrack::params::AirshipParams;
use stratotrack::reference::{AttitudeMode, Line};
use stratotrack::scenario::{ControllerConfig, Scenario};
use stratotrack::simulator::{Plant, Record, RunConfig, RunResult, Simulator};
use stratotrack::{Mat68, SimError, Vec3, Vec6, Vec8};

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

const A: AdaptiveGains = AdaptiveGains::PAPER_A;
const B: AdaptiveGains = AdaptiveGains::PAPER_B;

fn adaptive(g: AdaptiveGains) -> Scenario {
    Scenario::paper(ControllerConfig::Adaptive(g))
}

fn pid(mode: PidMode) -> Scenario {
    Scenario::paper(ControllerConfig::Pid(PidGains::paper(mode)))
}

fn cfg(t_final_s: f64, dt_s: f64, record_every: usize) -> RunConfig {
    RunConfig {
        t_final_s,
        dt_s,
        record_every,
    }
}

fn run(scn: Scenario, c: &RunConfig) -> RunResult {
    Simulator::new(scn).expect("valid scenario").run(c)
}

fn states(scn: Scenario, c: &RunConfig) -> Vec<Vec<f64>> {
    Simulator::new(scn)
        .expect("valid scenario")
        .trajectory_states(c)
        .expect("run completes")
}

/// Blocks of the 80-number adaptive state: attitude, position, body rates, body velocity,
/// zf1, zf2, Yf, thetahat.
const BLOCKS: [(usize, usize); 8] = [
    (0, 3),
    (3, 6),
    (6, 9),
    (9, 12),
    (12, 18),
    (18, 24),
    (24, 72),
    (72, 80),
];

/// Largest difference of two state histories, block by block relative to the block's largest
/// magnitude in `a` (so positions of ~2e4 m and Yf entries of ~1 are judged on their own scale).
fn max_block_rel_diff(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    assert_eq!(a.len(), b.len());
    let mut worst: f64 = 0.0;
    for &(s, e) in &BLOCKS {
        let scale = a
            .iter()
            .flat_map(|v| v[s..e].iter())
            .fold(0.0f64, |m, x| m.max(x.abs()));
        let d = a
            .iter()
            .zip(b)
            .flat_map(|(x, y)| (s..e).map(move |i| (x[i] - y[i]).abs()))
            .fold(0.0f64, f64::max);
        if scale > 0.0 {
            worst = worst.max(d / scale);
        }
    }
    worst
}

fn row(sig: &[f64], w: usize, k: usize) -> &[f64] {
    Record::row(sig, w, k)
}

fn norm3(v: &[f64]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn max_abs3(v: &[f64]) -> f64 {
    v[0].abs().max(v[1].abs()).max(v[2].abs())
}

fn theta_true() -> Vec8 {
    AirshipParams::default().theta()
}

fn all_finite(rec: &Record) -> bool {
    [
        &rec.t,
        &rec.x,
        &rec.y,
        &rec.x_ref,
        &rec.y_ref,
        &rec.z1,
        &rec.z2,
        &rec.theta_est,
        &rec.u,
        &rec.raw,
    ]
    .iter()
    .all(|s| s.iter().all(|v| v.is_finite()))
}

fn config_param(e: &SimError) -> &str {
    match e {
        SimError::Config { param, .. } => param,
        other => panic!("expected SimError::Config, got {other:?}"),
    }
}

// ---------------------------------------------------------------------------------------------
// Spec 9.4: known parameters
// ---------------------------------------------------------------------------------------------

/// Spec 9.4. With `thetahat(0) = theta_true` the estimation error `z_y` starts at 0 and (by
/// `z_ydot = -delta Yf^T H^-1 Yf z_y`) stays there, so
/// (a) `thetahat + kappa == theta_true` for every recorded t, and
/// (b) `zf1'' + k_d zf1' + k_p zf1 = 0` with `zf1' = zf2`: zf1 and zf2 equal the closed-form
///     solution of that linear ODE (k_p = k_d = 3: roots -1.5 +- i sqrt(3)/2) from zf1(0), zf2(0).
/// This proves that the implemented regressor, adaptive law, control law and plant are mutually
/// consistent with the error dynamics of spec section 5 (any inconsistency makes z_y drift).
/// Measured over 40 s at dt = 1e-3 (every step): estimate 5.5e-10 relative, filters 1.3e-10 of
/// the initial magnitude max|zf(0)| = 47.9 m; the bound 1e-9 is the spec's figure.
#[test]
fn known_parameters_estimate_constant_and_filters_follow_linear_ode() {
    let th = theta_true();
    let mut scn = adaptive(A);
    scn.theta_hat0 = th;
    let sim = Simulator::new(scn).unwrap();
    let (dt, tf) = (1e-3, 40.0);
    let c = cfg(tf, dt, 1);

    // (a) thetahat + kappa, as recorded by the simulator, at every step.
    let r = sim.run(&c);
    assert!(r.error.is_none(), "{:?}", r.error);
    assert_eq!(r.record.n, 40_001);
    let mut worst_est: f64 = 0.0;
    for k in 0..r.record.n {
        let est = row(&r.record.theta_est, 8, k);
        for j in 0..8 {
            worst_est = worst_est.max(((est[j] - th[j]) / th[j]).abs());
        }
    }
    eprintln!("9.4 known parameters: max |thetahat + kappa - theta| / |theta| = {worst_est:.3e}");
    assert!(worst_est < 1e-9, "estimate drifted: {worst_est:e}");

    // (b) zf1, zf2 against the exact solution of x'' + k_d x' + k_p x = 0.
    let st = sim.trajectory_states(&c).unwrap();
    let (kp, kd) = (A.k_p, A.k_d);
    let a = 0.5 * kd;
    let w = (kp - a * a).sqrt(); // complex roots -a +- i w
    assert!(kp - a * a > 0.0);
    let (x0, v0) = (&st[0][12..18], &st[0][18..24]);
    let mag = x0.iter().chain(v0).fold(0.0f64, |m, v| m.max(v.abs()));
    let mut worst_f: f64 = 0.0;
    for (k, s) in st.iter().enumerate() {
        let t = k as f64 * dt;
        let e = (-a * t).exp();
        let (sn, cs) = (w * t).sin_cos();
        for i in 0..6 {
            let x = e * (x0[i] * cs + (v0[i] + a * x0[i]) / w * sn);
            let v = e * (v0[i] * cs - (a * v0[i] + kp * x0[i]) / w * sn);
            worst_f = worst_f
                .max((s[12 + i] - x).abs() / mag)
                .max((s[18 + i] - v).abs() / mag);
        }
    }
    eprintln!("9.4 known parameters: max |zf - closed form| / max|zf(0)| = {worst_f:.3e} (max|zf(0)| = {mag:.3})");
    assert!(worst_f < 1e-9, "filters leave the linear ODE: {worst_f:e}");
    // With z_y = 0 the tracking error is driven to zero exponentially (rate 1.5/s).
    let z1_end = row(&r.record.z1, 6, r.record.n - 1);
    assert!(
        z1_end.iter().all(|v| v.abs() < 1e-8),
        "z1(40 s) = {z1_end:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// Spec 9.5: b == -H^-1 Yf z_y
// ---------------------------------------------------------------------------------------------

/// Worst of `|b + H^-1 Yf z_y| / scale` over a run, with `scale` the largest of |b| and its three
/// terms `(k_d - k_z) zf2`, `k_p zf1`, `z2` (b is a small difference of large terms in the
/// transient, so |b| alone would exaggerate the cancellation error).
fn identity_95_worst(dt: f64, tf: f64) -> (f64, f64) {
    let g = A;
    let th = theta_true();
    let m = mass_matrix(&th);
    let sim = Simulator::new(adaptive(g)).unwrap();
    let st = sim.trajectory_states(&cfg(tf, dt, 1)).unwrap();
    let refgen = sim.reference();
    let g_m_s2 = sim.scenario().plant.g_m_s2;
    let mut psi_hint = st[0][2];
    let (mut worst, mut t_worst) = (0.0f64, 0.0);
    for (k, s) in st.iter().enumerate() {
        let t = k as f64 * dt;
        let d = refgen.eval(t, psi_hint).unwrap();
        psi_hint = d.x_c[2];
        let x = Vec6::from_column_slice(&s[0..6]);
        let y = Vec6::from_column_slice(&s[6..12]);
        let ctx = TrackingContext::new(&x, &y, &d.xref(), g_m_s2, false);
        let zf1 = Vec6::from_column_slice(&s[12..18]);
        let zf2 = Vec6::from_column_slice(&s[18..24]);
        let yf = Mat68::from_column_slice(&s[24..72]);
        let theta_hat = Vec8::from_column_slice(&s[72..80]);
        let b = (g.k_d - g.k_z) * zf2 + g.k_p * zf1 + ctx.z2;
        let z_y = theta_hat + g.delta * yf.tr_mul(&zf2) - th;
        let p = ctx.kin.p.to_mat6();
        let h = p.transpose() * m * p;
        let rhs = -(h.cholesky().expect("H is SPD").solve(&(yf * z_y)));
        let scale = b
            .norm()
            .max(((g.k_d - g.k_z) * zf2).norm())
            .max((g.k_p * zf1).norm())
            .max(ctx.z2.norm());
        let e = (b - rhs).norm() / scale;
        if e > worst {
            worst = e;
            t_worst = t;
        }
    }
    (worst, t_worst)
}

/// Spec 9.5 along a closed-loop run with the paper's uncertain thetahat(0) (the componentwise
/// relative estimation error |z_y ./ theta| is 0.117 at t = 0 and still 0.112 at 20 s): `b = (k_d - k_z) zf2 + k_p zf1 + z2 == -H^-1 Yf z_y` with `H = P^T M P`
/// from the kinematics at the state and the *true* M. The identity holds exactly for the ODE
/// (b = 0 = Yf z_y at t = 0 and both sides obey the same dynamics), so on the RK4 solution it
/// holds up to the integration error: the tolerance is justified by checking that the residual
/// shrinks at 4th order when dt halves. Measured (20 s, worst at t = 0.07 s in the transient):
/// 8.1e-9 at dt = 2e-3, 5.0e-10 at 1e-3 (ratio 16.1). Bounds: 2e-9 at dt = 1e-3, ratio > 10.
/// After the transient the residual is at round-off (~1e-12 relative to |b| ~ 2e-3).
#[test]
fn b_equals_minus_hinv_yf_zy_along_uncertain_run() {
    let (w1, t1) = identity_95_worst(1e-3, 20.0);
    let (w2, t2) = identity_95_worst(2e-3, 20.0);
    eprintln!("9.5: worst residual {w2:.3e} (t = {t2:.3} s) at dt = 2e-3, {w1:.3e} (t = {t1:.3} s) at dt = 1e-3, ratio {:.2}", w2 / w1);
    assert!(w1 < 2e-9, "residual {w1:e} at dt = 1e-3");
    assert!(
        w2 / w1 > 10.0,
        "residual does not converge at 4th order: {w2:e} -> {w1:e}"
    );
}

// ---------------------------------------------------------------------------------------------
// Spec 9.6: the closed loop does not depend on B and N3
// ---------------------------------------------------------------------------------------------

/// Spec 9.6. Changing the propeller offset y_p (10 -> 3 m, plant and model alike) changes B but
/// not the closed-loop states, while the actuator vector u changes. Checked twice:
/// * the matched path (plant == model, the solve is skipped): states identical (measured: 0);
/// * the non-matched path (model y_p = 3 (1 + 1e-15), which forces the plant to realise the
///   wrench through `u = B_model^-1 (F - N3_model)` and `N3_plant + B_plant u`): states equal to
///   the y_p = 10 run to 4.8e-14 block-relative (bound 1e-12).
/// Also: the round trip `N3 + B (B^-1 (F - N3)) == F` at a state of the run, for both y_p.
#[test]
fn states_do_not_depend_on_input_matrix_but_u_does() {
    let c = cfg(20.0, 1e-3, 100);
    let base = adaptive(A);
    let s10 = states(base.clone(), &c);

    let mut s3 = base.clone();
    s3.plant.y_p_m = 3.0;
    s3.model.y_p_m = 3.0;
    let st3 = states(s3.clone(), &c);
    let d_matched = max_block_rel_diff(&s10, &st3);

    let mut s3n = s3.clone();
    s3n.model.y_p_m = 3.0 * (1.0 + 1e-15);
    assert!(
        !Plant::new(s3n.plant, s3n.model, false).unwrap().matched,
        "the model must take the non-matched path"
    );
    let st3n = states(s3n, &c);
    let d_solve = max_block_rel_diff(&s10, &st3n);
    eprintln!("9.6: y_p 10 -> 3 m: state difference {d_matched:.3e} (matched), {d_solve:.3e} (through B^-1 and B)");
    assert!(d_matched < 1e-12, "{d_matched:e}");
    assert!(d_solve < 1e-12, "{d_solve:e}");

    // u changes (by far more than round-off).
    let (r10, r3) = (run(base, &c), run(s3.clone(), &c));
    let u_scale = r10.record.u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let du = r10
        .record
        .u
        .iter()
        .zip(&r3.record.u)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    eprintln!("9.6: max |u(y_p = 10) - u(y_p = 3)| = {du:.3e} (max |u| = {u_scale:.3e})");
    assert!(
        du > 0.1 * u_scale,
        "u should depend on y_p: {du:e} vs {u_scale:e}"
    );

    // Actuation round trip at a state of the run (t = 1 s), both geometries.
    let st = &s10[10];
    let y = Vec6::from_column_slice(&st[6..12]);
    let f = Vec6::new(1.0e5, -2.0e6, 3.0e5, 4.0e3, -5.0e3, 6.0e3);
    for yp in [10.0, 3.0] {
        let mut prm = AirshipParams::default();
        prm.y_p_m = yp;
        let plant = Plant::new(prm, prm, false).unwrap();
        let u = plant.u_for_wrench(&y, &f, 1.0).unwrap();
        let back = plant.wrench_of_u(&y, &u);
        let e = (back - f).norm() / f.norm();
        assert!(e < 1e-12, "y_p = {yp}: round trip error {e:e}");
    }
}

// ---------------------------------------------------------------------------------------------
// Controller model != plant
// ---------------------------------------------------------------------------------------------

/// The controller's model density is 10 % off (0.9 rho and 1.1 rho): the plant then realises
/// `N3_plant + B_plant B_model^-1 (F - N3_model) != F` (the non-matched path of plant.rs, which
/// spec 3.6 says breaks the B/N3 independence). The run must still complete, the states must
/// differ from the matched run (measured 0.42 and 0.38 block-relative over 20 s; bound > 0.05)
/// and the adaptive loop must still track (measured at 100 s: |attitude error| <= 1.1e-3 rad,
/// |position error| <= 0.022 m; bounds 5e-3 rad and 0.1 m).
#[test]
fn model_mismatch_runs_and_changes_states() {
    let c20 = cfg(20.0, 1e-3, 100);
    let matched = states(adaptive(A), &c20);
    for f in [0.9, 1.1] {
        let mut scn = adaptive(A);
        scn.model.rho_kg_m3 *= f;
        assert!(!Plant::new(scn.plant, scn.model, false).unwrap().matched);
        let d = max_block_rel_diff(&matched, &states(scn.clone(), &c20));
        let r = run(scn, &cfg(100.0, 1e-3, 1000));
        assert!(r.error.is_none(), "rho x {f}: {:?}", r.error);
        assert_eq!(r.record.n, 101);
        assert!(all_finite(&r.record));
        let z1 = row(&r.record.z1, 6, 100);
        eprintln!("mismatch rho x {f}: states differ by {d:.3e}; z1(100 s) attitude {:.3e} rad, position {:.3e} m", max_abs3(&z1[0..3]), norm3(&z1[3..6]));
        assert!(
            d > 0.05,
            "rho x {f}: the mismatch should change the closed loop ({d:e})"
        );
        assert!(max_abs3(&z1[0..3]) < 5e-3, "{z1:?}");
        assert!(norm3(&z1[3..6]) < 0.1, "{z1:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// Spec 9.8: RK4 order on the full closed loop
// ---------------------------------------------------------------------------------------------

/// Spec 9.8 on the full 80-state closed loop with the paper's gain set A over the first 2 s
/// (the violent transient, |u| ~ 5e8): the largest block-relative deviation from a dt = 1.25e-4
/// reference, over samples every 0.02 s, falls by ~16 per halving. Measured errors
/// 1.94e-6, 1.20e-7, 7.45e-9, 4.63e-10 for dt = 4e-3 .. 5e-4: orders 4.02, 4.01, 4.01.
/// (The deviation at the final time alone hits a round-off floor of ~1e-10 in thetahat, whose
/// entries are ~3e8 while they change by ~1e5, hence the trajectory-wide measure.)
#[test]
fn rk4_fourth_order_on_closed_loop() {
    let sim = Simulator::new(adaptive(A)).unwrap();
    let tf = 2.0;
    let every = 0.02;
    let traj = |dt: f64| sim.trajectory_states(&cfg(tf, dt, 1)).unwrap();
    let h_ref = 1.25e-4;
    let r = traj(h_ref);
    let mut scale = [0.0f64; 8];
    for s in &r {
        for (b, &(lo, hi)) in BLOCKS.iter().enumerate() {
            for i in lo..hi {
                scale[b] = scale[b].max((s[i] - r[0][i]).abs());
            }
        }
    }
    let n_samples = (tf / every).round() as usize;
    let rs = (every / h_ref).round() as usize;
    let mut errs = Vec::new();
    for dt in [4e-3, 2e-3, 1e-3, 5e-4] {
        let s = traj(dt);
        let stride = (every / dt).round() as usize;
        let mut e: f64 = 0.0;
        for k in 0..=n_samples {
            for (b, &(lo, hi)) in BLOCKS.iter().enumerate() {
                for i in lo..hi {
                    e = e.max((s[k * stride][i] - r[k * rs][i]).abs() / scale[b]);
                }
            }
        }
        errs.push(e);
    }
    let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    eprintln!(
        "9.8: errors {:?}, observed orders {orders:.3?}",
        errs.iter().map(|e| format!("{e:.3e}")).collect::<Vec<_>>()
    );
    for o in &orders {
        assert!(
            (o - 4.0).abs() < 0.3,
            "observed order {o} (errors {errs:?})"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Spec 8: the paper's scenario
// ---------------------------------------------------------------------------------------------

/// Spec section 8 self-check: the derived start values z1(0), z2(0) (both gain sets) and, for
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
        let (z1, z2) = (row(&r.record.z1, 6, 0), row(&r.record.z2, 6, 0));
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
        let z1 = row(&rec.z1, 6, k);
        let est = row(&rec.theta_est, 8, k);
        let u = row(&rec.u, 6, k).iter().map(|v| v * v).sum::<f64>().sqrt();
        let dev = (0..8)
            .map(|j| ((est[j] - th[j]) / th[j]).abs())
            .fold(0.0, f64::max);
        c.est_dev_max = c.est_dev_max.max(dev);
        c.u_max = c.u_max.max(u);
        if rec.t[k] >= t_settle - 1e-9 {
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

/// Spec 8, gain set A over 100 s. From |z1(0)| = 616 m the errors collapse within ~10 s. They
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
    // The transient demands forces of order 1e8 N (spec 7: the paper's energy is not reproducible).
    assert!(c.u_max > 1e8, "{:e}", c.u_max);
}

/// Spec 8, gain set B (softer) over 100 s: same picture with larger offsets. Measured after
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
// Spec 7: the PID baseline's three output modes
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
    assert!((r.record.t[r.record.n - 1] - (t - dt)).abs() < 1e-12);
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
    let pos0 = norm3(&row(&r.record.z1, 6, 0)[3..6]);
    let pos100 = norm3(&row(&r.record.z1, 6, 100)[3..6]);
    assert!((r.record.t[100] - 100.0).abs() < 1e-9);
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
    let z100 = row(&r.record.z1, 6, 100);
    let z200 = row(&r.record.z1, 6, 200);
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
    assert!(r.record.t.windows(2).all(|w| w[1] > w[0]));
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
            assert_eq!(r.record.t[k], rf.record.t[k]);
            let (a, b) = (row(&r.record.z1, 6, k), row(&rf.record.z1, 6, k));
            for i in 0..3 {
                datt = datt.max((a[i] - b[i]).abs());
                dpos = dpos.max((a[i + 3] - b[i + 3]).abs());
            }
            let (ea, eb) = (
                row(&r.record.theta_est, 8, k),
                row(&rf.record.theta_est, 8, k),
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
