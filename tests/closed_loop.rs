//! Closed-loop identities of docs/model.md section 9 (9.4, 9.5, 9.6, 9.8) and the model-mismatch path.
//!
//! Run with `cargo test --release` (the runs are long in debug builds). Every tolerance is stated
//! next to the measured value it guards (release build); the bounds are rounded, never copied
//! from the run.

mod common;
use common::*;

// ---------------------------------------------------------------------------------------------
// docs/model.md section 9.4: known parameters
// ---------------------------------------------------------------------------------------------

/// docs/model.md section 9.4. With `thetahat(0) = theta_true` the estimation error `z_y` starts at 0 and (by
/// `z_ydot = -delta Yf^T H^-1 Yf z_y`) stays there, so
/// (a) `thetahat + kappa == theta_true` for every recorded t, and
/// (b) `zf1'' + k_d zf1' + k_p zf1 = 0` with `zf1' = zf2`: zf1 and zf2 equal the closed-form
///     solution of that linear ODE (k_p = k_d = 3: roots -1.5 +- i sqrt(3)/2) from zf1(0), zf2(0).
/// This proves that the implemented regressor, adaptive law, control law and plant are mutually
/// consistent with the error dynamics of docs/model.md section 5 (any inconsistency makes z_y drift).
/// Measured over 40 s at dt = 1e-3 (every step): estimate 5.5e-10 relative, filters 1.3e-10 of
/// the initial magnitude max|zf(0)| = 47.9 m; the bound 1e-9 is the figure of docs/model.md section 9.4.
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
        let est = row(r.record.theta_est(), 8, k);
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
    let z1_end = row(r.record.z1(), 6, r.record.n - 1);
    assert!(
        z1_end.iter().all(|v| v.abs() < 1e-8),
        "z1(40 s) = {z1_end:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// docs/model.md section 9.5: b == -H^-1 Yf z_y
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

/// docs/model.md section 9.5 along a closed-loop run with the paper's uncertain thetahat(0) (the componentwise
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
// docs/model.md section 9.6: the closed loop does not depend on B and N3
// ---------------------------------------------------------------------------------------------

/// docs/model.md section 9.6. Changing the propeller offset y_p (10 -> 3 m, plant and model alike) changes B but
/// not the closed-loop states, while the actuator vector u changes. Checked twice:
/// * the matched path (plant == model, the solve is skipped): states identical (measured: 0);
/// * the non-matched path (model y_p = 3 (1 + 1e-15), which forces the plant to realise the
///   wrench through `u = B_model^-1 (F - N3_model)` and `N3_plant + B_plant u`): states equal to
///   the y_p = 10 run to 4.8e-14 block-relative (bound 1e-12).
///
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
    let u_scale = r10.record.u().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let du = r10
        .record
        .u()
        .iter()
        .zip(r3.record.u())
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
        let prm = AirshipParams {
            y_p_m: yp,
            ..AirshipParams::default()
        };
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
/// docs/model.md section 3.6 says breaks the B/N3 independence). The run must still complete, the states must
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
        let z1 = row(r.record.z1(), 6, 100);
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
// docs/model.md section 9.8: RK4 order on the full closed loop
// ---------------------------------------------------------------------------------------------

/// docs/model.md section 9.8 on the full 80-state closed loop with the paper's gain set A over the first 2 s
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
