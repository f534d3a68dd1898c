//! The certainty-equivalence (Slotine-Li) closed loop of `docs/model.md` section 13 on the
//! paper scenario (ideal: matched model, no limits active, no wind).
//!
//! Run with `cargo test --release` (long in debug builds). Tolerances are stated next to the
//! measured values they guard (release build); the bounds are rounded, never copied.

mod common;
use common::*;
use stratotrack::control::{CeDamping, CeGains};
use stratotrack::kinematics::Kinematics;

fn ce(g: CeGains) -> Scenario {
    Scenario::paper(ControllerConfig::Ce(g))
}

/// `s^T H s / 2` and `z_theta^T Gamma^-1 z_theta / 2` at every recorded sample (H with the
/// true theta, `Gamma = gamma diag(thetahat(0))^2`), and `s^T K s`.
struct Energies {
    kinetic: Vec<f64>,
    estimate: Vec<f64>,
    dissipation: Vec<f64>,
}

fn energies(r: &Record, scn: &Scenario, g: &CeGains) -> Energies {
    let m = mass_matrix(&theta_true());
    let sc = g.scaled(&scn.theta_hat0).unwrap();
    let th = theta_true();
    let mut out = Energies {
        kinetic: vec![],
        estimate: vec![],
        dissipation: vec![],
    };
    for k in 0..r.n {
        let x = row(r.x(), 6, k);
        let y = row(r.y(), 6, k);
        let z1 = Vec6::from_column_slice(row(r.z1(), 6, k));
        let z2 = Vec6::from_column_slice(row(r.z2(), 6, k));
        let s = z2 + g.lambda_per_s * z1;
        let kin = Kinematics::new(&Vec3::new(x[0], x[1], x[2]), &Vec3::new(y[0], y[1], y[2]));
        let p = kin.p.to_mat6();
        let h = p.transpose() * m * p;
        out.kinetic.push(0.5 * s.dot(&(h * s)));
        let est = row(r.theta_est(), 8, k);
        let mut e = 0.0;
        for j in 0..8 {
            if sc.gamma[j] > 0.0 {
                e += 0.5 * (est[j] - th[j]).powi(2) / sc.gamma[j];
            }
        }
        out.estimate.push(e);
        out.dissipation.push(match sc.damping {
            CeDamping::Diagonal => s.dot(&sc.k.component_mul(&s)),
            CeDamping::Inertial => {
                let ps = p * s;
                ps.dot(&(sc.k_m0 * ps))
            }
        });
    }
    out
}

/// Along the ideal paper run, `V = s^T H s / 2 + z_theta^T Gamma^-1 z_theta / 2` never
/// increases (to integration error), and more sharply the balance
/// `V(t) + int_0^t s^T K s dt = V(0)` holds (trapezoidal quadrature over every step): this is
/// `Vdot = -s^T K s`, which fails for any error in W, the control law or the adaptive law.
/// Measured over 20 s, dt = 1e-3, for the tuned gains, gamma = 1e-9 (1000x theirs) and the
/// the diagonal K of docs/model.md section 13: largest step-to-step increase 0 (V strictly decreasing), balance residual
/// 1.6e-12, 3.5e-10 and 9.2e-12 V(0) (bound 1e-9; RK4 error, larger with fast adaptation), the
/// sliding part at 20 s 1.4e-9, 7.5e-9, 1.3e-9 V(0) (bound 1e-6).
#[test]
fn lyapunov_function_never_increases_on_ideal_run() {
    for g in [
        CeGains::TUNED,
        CeGains {
            gamma_per_j: 1e-9,
            ..CeGains::TUNED
        },
        CeGains {
            damping: CeDamping::Diagonal,
            ..CeGains::TUNED
        },
    ] {
        let scn = ce(g);
        let (dt, tf) = (1e-3, 20.0);
        let r = run(scn.clone(), &cfg(tf, dt, 1));
        assert!(r.error.is_none(), "{:?}", r.error);
        let e = energies(&r.record, &scn, &g);
        let v: Vec<f64> = e
            .kinetic
            .iter()
            .zip(&e.estimate)
            .map(|(a, b)| a + b)
            .collect();
        let v0 = v[0];
        let mut worst_rise: f64 = 0.0;
        for k in 1..v.len() {
            worst_rise = worst_rise.max((v[k] - v[k - 1]) / v0);
        }
        // Composite Simpson over pairs of steps (quadrature error O(dt^4), far below the
        // O(dt^2) of the trapezoid, which measures 1.4e-6 V(0) here).
        let mut worst_balance: f64 = 0.0;
        let mut dissipated = 0.0;
        let d = &e.dissipation;
        for k in (2..v.len()).step_by(2) {
            dissipated += dt / 3.0 * (d[k - 2] + 4.0 * d[k - 1] + d[k]);
            worst_balance = worst_balance.max((v[k] + dissipated - v0).abs() / v0);
        }
        eprintln!(
            "CE Lyapunov (gamma = {:e}): V(0) = {v0:.4e} J, V(end) = {:.4e} J, estimate part at end {:.3e} J, worst rise {worst_rise:.2e} V(0), balance {worst_balance:.2e} V(0)",
            g.gamma_per_j,
            v[v.len() - 1],
            e.estimate[v.len() - 1]
        );
        assert!(worst_rise <= 1e-10, "V increased by {worst_rise:e} V(0)");
        assert!(
            worst_balance <= 1e-9,
            "Vdot != -s^T K s: {worst_balance:e} V(0)"
        );
        // The estimate term matters: it grows from its initial value (the test is not only
        // about s^T H s).
        assert!(e.estimate.iter().cloned().fold(0.0, f64::max) > 1.01 * e.estimate[0]);
        // s converges; the estimate error need not (no persistent excitation on a helix).
        let kin_end = e.kinetic[v.len() - 1] / v0;
        eprintln!("  s^T H s / 2 at 20 s: {kin_end:.2e} V(0)");
        assert!(kin_end < 1e-6, "{kin_end:e}");
    }
}

/// Known parameters, no adaptation (`thetahat(0) = theta`, `gamma = 0`): the estimate stays at
/// theta exactly and `s^T H s` decays monotonically (`d/dt s^T H s / 2 = -s^T K s`).
/// With adaptation (`gamma > 0`) the Slotine-Li law moves the estimate even from the true
/// value (`thetahat_dot = Gamma W^T s` does not vanish with `z_theta`); the Lyapunov
/// function bounds how far: `z_theta^T Gamma^-1 z_theta <= s(0)^T H s(0)`.
/// Measured over 20 s: `s^T H s` falls by 4e-26 (gamma = 0; bound 1e-8), never rises; the
/// estimate bound is used at 0.3 % (tuned gamma = 1e-12).
#[test]
fn known_parameters_estimate_stays_and_sliding_energy_decays() {
    let th = theta_true();
    let g0 = CeGains {
        gamma_per_j: 0.0,
        ..CeGains::TUNED
    };
    let mut scn = ce(g0);
    scn.theta_hat0 = th;
    let r = run(scn.clone(), &cfg(20.0, 1e-3, 10));
    assert!(r.error.is_none(), "{:?}", r.error);
    for k in 0..r.record.n {
        assert_eq!(row(r.record.theta_est(), 8, k), th.as_slice());
    }
    let e = energies(&r.record, &scn, &g0);
    // Rises are judged against s(0)^T H s(0): once s is ~1e-5 of its start, recomputing it from
    // the recorded z1, z2 (positions of 2e4 m) carries round-off of that relative size.
    let k0 = e.kinetic[0];
    for k in 1..e.kinetic.len() {
        assert!(
            e.kinetic[k] <= e.kinetic[k - 1] + 1e-12 * k0,
            "s^T H s rose at sample {k}"
        );
    }
    let ratio = e.kinetic[e.kinetic.len() - 1] / e.kinetic[0];
    eprintln!("CE known parameters: s^T H s(20 s) / s^T H s(0) = {ratio:.3e}");
    assert!(ratio < 1e-8, "s^T H s decayed only by {ratio:e}");

    let g = CeGains::TUNED;
    let mut scn = ce(g);
    scn.theta_hat0 = th;
    let r = run(scn.clone(), &cfg(20.0, 1e-3, 10));
    assert!(r.error.is_none(), "{:?}", r.error);
    let e = energies(&r.record, &scn, &g);
    let bound = e.kinetic[0];
    let worst = e.estimate.iter().cloned().fold(0.0, f64::max);
    eprintln!("CE known parameters, gamma > 0: max z^T Gamma^-1 z / 2 = {worst:.3e} J, bound s0^T H s0 / 2 = {bound:.3e} J");
    assert!(worst > 0.0 && worst <= bound);
}

/// Bad gains are configuration errors naming the gain (lambda <= 0, k_s <= 0, gamma < 0,
/// NaN), and so is a thetahat(0) that makes K singular.
#[test]
fn bad_gains_are_configuration_errors() {
    for (g, name) in [
        (
            CeGains {
                lambda_per_s: -1.0,
                ..CeGains::TUNED
            },
            "gains.lambda_per_s",
        ),
        (
            CeGains {
                k_s_per_s: 0.0,
                ..CeGains::TUNED
            },
            "gains.k_s_per_s",
        ),
        (
            CeGains {
                gamma_per_j: -1.0,
                ..CeGains::TUNED
            },
            "gains.gamma_per_j",
        ),
        (
            CeGains {
                gamma_per_j: f64::NAN,
                ..CeGains::TUNED
            },
            "gains.gamma_per_j",
        ),
    ] {
        match Simulator::new(ce(g)) {
            Err(SimError::Config { param, .. }) => assert_eq!(param, name),
            other => panic!("expected a configuration error for {name}, got {other:?}"),
        }
    }
    let mut scn = ce(CeGains::TUNED);
    scn.theta_hat0[0] = 0.0;
    match Simulator::new(scn) {
        Err(SimError::Config { param, .. }) => assert_eq!(param, "theta_hat0[0]"),
        other => panic!("expected a configuration error, got {other:?}"),
    }
}

/// The tuned CE loop tracks the paper helix: the errors enter the 1 m / 0.01 rad band and the
/// 20-state layout is reported.
#[test]
fn tuned_gains_track_the_helix() {
    let sim = Simulator::new(ce(CeGains::TUNED)).unwrap();
    assert_eq!(sim.n_states(), 20);
    let r = sim.run(&cfg(30.0, 1e-3, 100));
    assert!(r.error.is_none(), "{:?}", r.error);
    let k = r.record.n - 1;
    let z1 = row(r.record.z1(), 6, k);
    let pos = (z1[3] * z1[3] + z1[4] * z1[4] + z1[5] * z1[5]).sqrt();
    let att = z1[..3].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    eprintln!("CE tuned at 30 s: position error {pos:.3e} m, attitude error {att:.3e} rad");
    assert!(pos < 1.0 && att < 0.01);
}
