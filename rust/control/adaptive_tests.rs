//! Identity and known-answer tests of the I&I adaptive controller (docs/model.md section 6).
use super::*;
use crate::control::tracking::dense;
use crate::dynamics::{coriolis_gravity, mass_matrix};
use crate::kinematics::Trig;
use crate::params::AirshipParams;
use crate::Vec3;

use crate::test_util::lcg;

use crate::test_util::random_desired;

#[test]
fn regressor_identity_at_random_states() {
    let prm = AirshipParams::default();
    let th = prm.theta();
    let m = mass_matrix(&th);
    let mut s = 3u64;
    let mut worst: f64 = 0.0;
    for munk in [false, true] {
        for g in [
            AdaptiveGains::PAPER_A,
            AdaptiveGains::PAPER_B,
            AdaptiveGains {
                k_p: 2.0,
                k_d: 5.0,
                k_z: 1.5,
                delta: 7.0,
            },
        ] {
            for _ in 0..200 {
                let d = random_desired(&mut s);
                let x = Vec6::new(
                    lcg(&mut s) * 0.8,
                    lcg(&mut s) * 1.2,
                    lcg(&mut s) * 3.0,
                    lcg(&mut s) * 300.0,
                    lcg(&mut s) * 300.0,
                    -20000.0 + lcg(&mut s) * 300.0,
                );
                let y = Vec6::from_fn(|i, _| lcg(&mut s) * if i < 3 { 0.3 } else { 10.0 });
                let st = AdaptiveState {
                    zf1: Vec6::from_fn(|_, _| lcg(&mut s) * 30.0),
                    zf2: Vec6::from_fn(|_, _| lcg(&mut s) * 10.0),
                    yf: Reg::ZERO,
                    theta_hat: th,
                };
                let ctx = TrackingContext::new(&x, &y, &d.xref(), prm.g_m_s2, munk);
                let b = b_vec(&ctx, &g, &st.zf1, &st.zf2);
                let lhs = regressor(&ctx, &g, &b).mul_vec(&th);
                let n12 = coriolis_gravity(
                    &Trig::new(&Vec3::new(x[0], x[1], x[2])),
                    &y,
                    prm.g_m_s2,
                    munk,
                ) * th;
                // The compact regressor keeps the sparsity the Reg type assumes.
                let dense_y = regressor(&ctx, &g, &b).to_mat68();
                assert!(dense_y.fixed_view::<3, 4>(3, 0).iter().all(|v| *v == 0.0));
                let dn = dense::build(&x, &y, &d, &m, &n12);
                let rhs =
                    dn.h * (g.k_d * ctx.z2 + g.k_p * ctx.z1) + dn.hdot * b - dn.c1 * ctx.z2 - dn.c2;
                // Scale: the largest single term, so cancellation does not hide errors.
                let scale = (dn.h * (g.k_d * ctx.z2 + g.k_p * ctx.z1))
                    .norm()
                    .max((dn.hdot * b).norm())
                    .max(dn.c2.norm());
                let err = (lhs - rhs).norm() / scale;
                worst = worst.max(err);
                assert!(err < 1e-12, "relative error {err:e}");
            }
        }
    }
    eprintln!("regressor identity: worst relative error {worst:e}");
}

/// The factored evaluation (wrench = inner theta_est + ..., tau = P^T wrench, the merged
/// adaptive law) equals the formulas of docs/model.md section 6.4 written out with dense matrices.
#[test]
fn evaluate_matches_spec_formulas() {
    let prm = AirshipParams::default();
    let th = prm.theta();
    let mut s = 5u64;
    let g = AdaptiveGains::PAPER_A;
    for _ in 0..50 {
        let d = random_desired(&mut s);
        let x = Vec6::new(
            lcg(&mut s) * 0.5,
            lcg(&mut s) * 0.5,
            lcg(&mut s) * 3.0,
            lcg(&mut s) * 300.0,
            lcg(&mut s) * 300.0,
            -20000.0,
        );
        let y = Vec6::from_fn(|i, _| lcg(&mut s) * if i < 3 { 0.3 } else { 10.0 });
        let mut yf = Reg::ZERO;
        for i in 0..3 {
            for j in 0..8 {
                yf.top[i][j] = lcg(&mut s) * 1e-3;
            }
            for j in 0..4 {
                yf.bot[i][j] = lcg(&mut s) * 1e-3;
            }
        }
        let st = AdaptiveState {
            zf1: Vec6::from_fn(|_, _| lcg(&mut s) * 30.0),
            zf2: Vec6::from_fn(|_, _| lcg(&mut s) * 10.0),
            yf,
            theta_hat: th * 1.1,
        };
        let ctx = TrackingContext::new(&x, &y, &d.xref(), prm.g_m_s2, false);
        let out = evaluate(&ctx, &g, &st);
        let b = b_vec(&ctx, &g, &st.zf1, &st.zf2);
        let ym = regressor(&ctx, &g, &b).to_mat68();
        let yfm = yf.to_mat68();
        let kappa = g.delta * yfm.transpose() * st.zf2;
        let est = st.theta_hat + kappa;
        let tau = -(ym * est) - g.delta * yfm * (yfm.transpose() * b);
        let dth = g.delta * (g.k_z * yfm - ym).transpose() * st.zf2
            + g.delta * yfm.transpose() * (g.k_d * st.zf2 + g.k_p * st.zf1);
        assert!((out.tau(&ctx) - tau).norm() <= 1e-12 * tau.norm());
        assert!(
            (ctx.kin.r.to_mat6().transpose() * tau - out.wrench).norm()
                <= 1e-12 * out.wrench.norm()
        );
        assert!((out.theta_est - est).norm() <= 1e-14 * est.norm());
        assert!((out.deriv.theta_hat - dth).norm() <= 1e-12 * dth.norm().max(1e-30));
        assert!(
            (out.deriv.yf.to_mat68() - (ym - g.k_z * yfm)).abs().max() <= 1e-12 * ym.abs().max()
        );
    }
}

#[test]
fn gain_conditions() {
    assert!(AdaptiveGains::PAPER_A.validate().is_ok());
    assert!(AdaptiveGains::PAPER_B.validate().is_ok());
    let e = AdaptiveGains {
        delta: 0.2,
        ..AdaptiveGains::PAPER_A
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(e.contains("gains.delta") && e.contains("1/k_d"), "{e}");
    // k_z^2 - k_z k_d + k_p = 0: k_z = 2, k_d = 3, k_p = 2.
    let e = AdaptiveGains {
        k_p: 2.0,
        k_d: 3.0,
        k_z: 2.0,
        delta: 1.0,
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(e.contains("k_z^2 - k_z k_d + k_p"), "{e}");
    assert!(AdaptiveGains {
        k_p: -1.0,
        ..AdaptiveGains::PAPER_A
    }
    .validate()
    .is_err());
    assert!(AdaptiveGains {
        k_d: f64::NAN,
        ..AdaptiveGains::PAPER_A
    }
    .validate()
    .is_err());
}

#[test]
fn paper_initial_filters() {
    let z1 = Vec6::new(0.0, -0.3805064, 0.0, -300.0, -500.0, 200.0);
    let z2 = Vec6::new(0.0, 0.0, 0.01, 0.0, 0.0, 2.0);
    let g = AdaptiveGains::PAPER_A;
    assert_eq!(g.d(), 73.0);
    let (zf1, _) = g.initial_filters(&z1, &z2);
    let want = Vec6::new(0.0, -0.0364869, -1.36986e-4, -28.76712, -47.94521, 19.15068);
    for i in 0..6 {
        assert!(
            (zf1[i] - want[i]).abs() <= 5e-6 * want[i].abs().max(1e-4),
            "zf1[{i}] = {}",
            zf1[i]
        );
    }
}

/// The compact-to-documented index map is a bijection onto the nonzero entries of Yf.
#[test]
fn compact_to_full_index_is_a_bijection_onto_the_nonzero_entries() {
    use crate::control::controller::Controller;
    let c = AdaptiveController {
        gains: AdaptiveGains::PAPER_A,
        theta_hat0: Vec8::from(crate::scenario::PAPER_THETA_HAT0),
    };
    let full = AdaptiveController::FULL_N;
    let mut seen = vec![false; full];
    for i in 0..AdaptiveController::N {
        let k = c.full_index(i);
        assert!(!seen[k], "index {k} twice");
        seen[k] = true;
    }
    // The 12 zero entries of Yf: rows 3-5, columns 0-3 (documented index 12 + 6 c + r).
    for col in 0..4 {
        for r in 3..6 {
            assert!(!seen[YF + 6 * col + r]);
        }
    }
    assert_eq!(seen.iter().filter(|s| !**s).count(), 12);
    assert_eq!(c.full_index(TH), YF + 48);
    let mut scales = vec![0.0; full];
    c.state_scales(&mut scales);
    assert_eq!(scales[YF + 48], 5e7);
    assert!(scales.iter().all(|s| *s > 0.0));
}
