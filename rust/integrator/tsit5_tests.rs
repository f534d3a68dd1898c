//! Tests of the Tsitouras 5(4) pair: the order conditions of the published coefficients, the
//! convergence of the global error with the tolerance, the interpolant's order, a saturating
//! right-hand side and the minimum-step error.

use super::*;
use crate::integrator::Rhs;
use nalgebra::{SVector, Vector1, Vector2};

// -------------------------------------------------------------------------------------------
// Order conditions (Butcher trees up to order 5)
// -------------------------------------------------------------------------------------------

fn a_full() -> [[f64; 7]; 7] {
    let mut a = [[0.0; 7]; 7];
    for i in 0..7 {
        a[i][..6].copy_from_slice(&A[i]);
    }
    a
}

fn matvec(a: &[[f64; 7]; 7], v: &[f64; 7]) -> [f64; 7] {
    let mut out = [0.0; 7];
    for i in 0..7 {
        out[i] = (0..7).map(|j| a[i][j] * v[j]).sum();
    }
    out
}

fn mul(u: &[f64; 7], v: &[f64; 7]) -> [f64; 7] {
    let mut out = [0.0; 7];
    for i in 0..7 {
        out[i] = u[i] * v[i];
    }
    out
}

fn dot(b: &[f64; 7], v: &[f64; 7]) -> f64 {
    (0..7).map(|i| b[i] * v[i]).sum()
}

/// `(sum_i b_i Phi_i(tree), 1 / gamma(tree))` for the trees of order 1..=`order`.
fn conditions(b: &[f64; 7], order: usize) -> Vec<(f64, f64)> {
    let a = a_full();
    let one = [1.0; 7];
    let c = C;
    let c2 = mul(&c, &c);
    let c3 = mul(&c2, &c);
    let ac = matvec(&a, &c);
    let ac2 = matvec(&a, &c2);
    let aac = matvec(&a, &ac);
    let mut v = vec![(dot(b, &one), 1.0)];
    if order >= 2 {
        v.push((dot(b, &c), 1.0 / 2.0));
    }
    if order >= 3 {
        v.push((dot(b, &c2), 1.0 / 3.0));
        v.push((dot(b, &ac), 1.0 / 6.0));
    }
    if order >= 4 {
        v.push((dot(b, &c3), 1.0 / 4.0));
        v.push((dot(b, &mul(&c, &ac)), 1.0 / 8.0));
        v.push((dot(b, &ac2), 1.0 / 12.0));
        v.push((dot(b, &aac), 1.0 / 24.0));
    }
    if order >= 5 {
        v.push((dot(b, &mul(&c3, &c)), 1.0 / 5.0));
        v.push((dot(b, &mul(&c2, &ac)), 1.0 / 10.0));
        v.push((dot(b, &mul(&c, &ac2)), 1.0 / 15.0));
        v.push((dot(b, &mul(&c, &aac)), 1.0 / 30.0));
        v.push((dot(b, &mul(&ac, &ac)), 1.0 / 20.0));
        v.push((dot(b, &matvec(&a, &c3)), 1.0 / 20.0));
        v.push((dot(b, &matvec(&a, &mul(&c, &ac))), 1.0 / 40.0));
        v.push((dot(b, &matvec(&a, &ac2)), 1.0 / 60.0));
        v.push((dot(b, &matvec(&a, &aac)), 1.0 / 120.0));
    }
    v
}

#[test]
fn nodes_are_row_sums() {
    for i in 0..7 {
        let s: f64 = A[i].iter().sum();
        assert!((s - C[i]).abs() < 1e-14, "row {i}: {s} vs c = {}", C[i]);
    }
}

#[test]
fn fifth_order_conditions_hold() {
    for (k, (got, want)) in conditions(&B, 5).into_iter().enumerate() {
        assert!((got - want).abs() < 1e-14, "tree {k}: {got} vs {want}");
    }
}

#[test]
fn embedded_solution_is_order_four_not_five() {
    let mut bhat = [0.0; 7];
    for i in 0..7 {
        bhat[i] = B[i] - BTILDE[i];
    }
    let conds = conditions(&bhat, 5);
    for (k, (got, want)) in conds[..8].iter().enumerate() {
        assert!((got - want).abs() < 1e-14, "tree {k}: {got} vs {want}");
    }
    // At least one fifth-order condition fails clearly (else the estimate would be zero).
    let worst = conds[8..]
        .iter()
        .map(|(g, w)| (g - w).abs())
        .fold(0.0, f64::max);
    assert!(worst > 1e-4, "largest order-5 defect of bhat: {worst}");
}

#[test]
fn interpolant_matches_weights_and_is_order_four() {
    let w1 = dense_weights(1.0);
    for i in 0..7 {
        assert!(
            (w1[i] - B[i]).abs() < 1e-14,
            "b_{i}(1) = {} vs {}",
            w1[i],
            B[i]
        );
    }
    // Continuous order conditions: sum_i b_i(theta) Phi_i = theta^order / gamma.
    let a = a_full();
    let c = C;
    let c2 = mul(&c, &c);
    let ac = matvec(&a, &c);
    for theta in [0.1, 0.35, 0.5, 0.77] {
        let b = dense_weights(theta);
        let checks = [
            (dot(&b, &[1.0; 7]), theta),
            (dot(&b, &c), theta.powi(2) / 2.0),
            (dot(&b, &c2), theta.powi(3) / 3.0),
            (dot(&b, &ac), theta.powi(3) / 6.0),
            (dot(&b, &mul(&c2, &c)), theta.powi(4) / 4.0),
            (dot(&b, &mul(&c, &ac)), theta.powi(4) / 8.0),
            (dot(&b, &matvec(&a, &c2)), theta.powi(4) / 12.0),
            (dot(&b, &matvec(&a, &ac)), theta.powi(4) / 24.0),
        ];
        for (k, (got, want)) in checks.into_iter().enumerate() {
            assert!(
                (got - want).abs() < 1e-14,
                "theta {theta} tree {k}: {got} vs {want}"
            );
        }
    }
}

// -------------------------------------------------------------------------------------------
// Convergence on problems with a closed form
// -------------------------------------------------------------------------------------------

/// x1' = x2, x2' = -x1 + cos t, x(0) = (1, 0): x1 = cos t + t sin t / 2,
/// x2 = -sin t + (sin t + t cos t) / 2. Context: the stage time.
struct Resonant;
impl Rhs<2> for Resonant {
    type Ctx = f64;
    type Error = ();
    fn eval(&self, t: &f64, x: &Vector2<f64>, out: &mut Vector2<f64>) -> Result<(), ()> {
        *out = Vector2::new(x[1], -x[0] + t.cos());
        Ok(())
    }
}
impl StageRhs<2> for Resonant {
    fn context_at(&self, t_s: f64, _near: &f64) -> Result<f64, ()> {
        Ok(t_s)
    }
}

fn resonant_exact(t: f64) -> Vector2<f64> {
    Vector2::new(
        t.cos() + t * t.sin() / 2.0,
        -t.sin() + (t.sin() + t * t.cos()) / 2.0,
    )
}

fn tol2(rtol: f64) -> Tolerances<2> {
    Tolerances {
        rtol,
        atol: Vector2::repeat(rtol),
    }
}

/// Integrate to `t_end`, returning the largest error at the step ends, the largest error of
/// the dense output at 7 points inside every step, and the counters.
fn run_resonant(rtol: f64, t_end: f64) -> (f64, f64, StepStats) {
    let f = Resonant;
    let ctl = StepControl::default();
    let mut it = Tsit5::new(&f, 0.0, Vector2::new(1.0, 0.0), 0.0, tol2(rtol), ctl, t_end).unwrap();
    let (mut e_end, mut e_dense) = (0.0f64, 0.0f64);
    let mut buf = Vector2::zeros();
    while it.t() < t_end {
        it.step(&f, t_end).unwrap();
        e_end = e_end.max((it.y() - resonant_exact(it.t())).amax());
        let (t0, h) = (it.last_step_start_s(), it.last_step_s());
        for j in 1..8 {
            let t = t0 + h * j as f64 / 8.0;
            it.dense_into(t, &mut buf);
            e_dense = e_dense.max((buf - resonant_exact(t)).amax());
        }
    }
    assert_eq!(it.t(), t_end, "ends exactly on t_end");
    (e_end, e_dense, it.stats())
}

/// Slope of log(err) against log(tol) over the points (least squares).
fn slope(tols: &[f64], errs: &[f64]) -> f64 {
    let xs: Vec<f64> = tols.iter().map(|t| t.ln()).collect();
    let ys: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    sxy / sxx
}

/// Global error ~ tol^(4/5)..tol^(5/5) over three decades of rtol, steps ~ tol^(-1/5), and
/// the dense output between steps as accurate as the step ends (a few times at most).
#[test]
fn global_error_scales_with_tolerance() {
    let tols = [1e-6, 1e-7, 1e-8, 1e-9];
    let runs: Vec<_> = tols.iter().map(|&r| run_resonant(r, 20.0)).collect();
    let errs: Vec<f64> = runs.iter().map(|r| r.0).collect();
    let p = slope(&tols, &errs);
    // Measured: slope 1.07 (errors 1.5-2.4 x rtol): the 5th-order solution's error shrinks
    // slightly faster than the 4th-order estimate that controls it.
    assert!((0.8..=1.1).contains(&p), "error ~ tol^{p} ({errs:?})");
    let steps: Vec<f64> = runs.iter().map(|r| r.2.accepted as f64).collect();
    let q = slope(&tols, &steps);
    assert!((-0.25..=-0.15).contains(&q), "steps ~ tol^{q} ({steps:?})");
    for (r, rtol) in runs.iter().zip(tols) {
        assert!(
            r.1 <= 3.0 * r.0.max(rtol),
            "dense {:e} vs ends {:e}",
            r.1,
            r.0
        );
        // FSAL: six evaluations per attempted step, plus the first f and the heuristic's.
        let s = r.2;
        assert_eq!(s.rhs_evals, 6 * (s.accepted + s.rejected) + 2);
    }
}

/// One step of size h from the exact state at t = 1: the interpolant's error at
/// theta = 0.3, 0.6 is O(h^5) (order 4), the step end's O(h^6) (order 5).
#[test]
fn interpolant_local_error_order() {
    let f = Resonant;
    let loose = Tolerances {
        rtol: 1e3,
        atol: Vector2::repeat(1e3),
    };
    let local = |h: f64| -> (f64, f64) {
        let ctl = StepControl {
            h0_s: Some(h),
            ..StepControl::default()
        };
        let t0 = 1.0;
        let mut it = Tsit5::new(&f, t0, resonant_exact(t0), t0, loose, ctl, 10.0).unwrap();
        it.step(&f, 10.0).unwrap();
        assert_eq!(it.last_step_s(), h);
        let mut buf = Vector2::zeros();
        let mut e_dense = 0.0f64;
        for theta in [0.3, 0.6] {
            it.dense_into(t0 + theta * h, &mut buf);
            e_dense = e_dense.max((buf - resonant_exact(t0 + theta * h)).amax());
        }
        (e_dense, (it.y() - resonant_exact(t0 + h)).amax())
    };
    let (d1, e1) = local(0.2);
    let (d2, e2) = local(0.1);
    let (pd, pe) = ((d1 / d2).log2(), (e1 / e2).log2());
    assert!(
        (4.5..=5.6).contains(&pd),
        "dense local order {pd} ({d1:e}, {d2:e})"
    );
    assert!(
        (5.5..=6.6).contains(&pe),
        "step local order {pe} ({e1:e}, {e2:e})"
    );
}

// -------------------------------------------------------------------------------------------
// Non-smooth right-hand side, minimum step
// -------------------------------------------------------------------------------------------

/// y' = clamp(-k (y - 1), -u_max, u_max), y(0) = 0: rate-limited approach to 1. Saturated
/// (y = u_max t) until y = 1 - u_max / k at t_c = 1 / u_max - 1 / k, then
/// y = 1 - (u_max / k) exp(-k (t - t_c)). The derivative is continuous, its derivative jumps
/// at t_c (the corner of an actuator limit).
struct Clamped {
    k: f64,
    u_max: f64,
}
impl Rhs<1> for Clamped {
    type Ctx = f64;
    type Error = ();
    fn eval(&self, _t: &f64, x: &Vector1<f64>, out: &mut Vector1<f64>) -> Result<(), ()> {
        out[0] = (-self.k * (x[0] - 1.0)).clamp(-self.u_max, self.u_max);
        Ok(())
    }
}
impl StageRhs<1> for Clamped {
    fn context_at(&self, t_s: f64, _near: &f64) -> Result<f64, ()> {
        Ok(t_s)
    }
}

/// Across the saturation corner (t_c = 2 s) the controller rejects a few steps and then
/// steps over it. Measured: rtol 1e-6: 33 accepted, 6 rejected (two per attempt to cross the
/// corner), largest error 2.5e-5 = 25 rtol; rtol 1e-9: 86 accepted, 10 rejected, error
/// 4.8e-8 = 48 rtol. The error estimate assumes a smooth solution, so the step that contains
/// the corner is accepted with an error above the tolerance (an order drop, as for any
/// Runge-Kutta step across a kink); after it the error decays with the stable dynamics.
/// Bounds: <= 12 rejections, error <= 50 rtol, accepted steps as below.
#[test]
fn saturation_corner_stays_efficient() {
    let f = Clamped { k: 2.0, u_max: 0.4 };
    let t_c = 1.0 / f.u_max - 1.0 / f.k;
    let exact = |t: f64| {
        if t <= t_c {
            f.u_max * t
        } else {
            1.0 - f.u_max / f.k * (-f.k * (t - t_c)).exp()
        }
    };
    for rtol in [1e-6, 1e-9] {
        let tol = Tolerances {
            rtol,
            atol: Vector1::repeat(rtol),
        };
        let t_end = 10.0;
        let mut it = Tsit5::new(
            &f,
            0.0,
            Vector1::zeros(),
            0.0,
            tol,
            StepControl::default(),
            t_end,
        )
        .unwrap();
        let mut e_max = 0.0f64;
        while it.t() < t_end {
            it.step(&f, t_end).unwrap();
            e_max = e_max.max((it.y()[0] - exact(it.t())).abs());
        }
        let s = it.stats();
        assert!(s.rejected <= 12, "rtol {rtol}: {s:?}");
        assert!(e_max <= 50.0 * rtol, "rtol {rtol}: error {e_max:e}");
        // The smooth exponential part alone needs ~ (steps of a smooth run); the corner
        // costs a handful of extra ones.
        assert!(s.accepted <= if rtol > 1e-7 { 40 } else { 120 }, "{s:?}");
    }
}

/// y' = 1 / sqrt(1 - t) is singular at t = 1 (NaN beyond): the step shrinks below the
/// minimum just before, with a clear error instead of a hang or a NaN.
#[test]
fn blow_up_stops_with_step_too_small() {
    struct Blow;
    impl Rhs<1> for Blow {
        type Ctx = f64;
        type Error = ();
        fn eval(&self, t: &f64, _x: &Vector1<f64>, out: &mut Vector1<f64>) -> Result<(), ()> {
            out[0] = (1.0 - t).sqrt().recip();
            Ok(())
        }
    }
    impl StageRhs<1> for Blow {
        fn context_at(&self, t_s: f64, _near: &f64) -> Result<f64, ()> {
            Ok(t_s)
        }
    }
    let tol = Tolerances {
        rtol: 1e-8,
        atol: SVector::<f64, 1>::repeat(1e-8),
    };
    let mut it = Tsit5::new(
        &Blow,
        0.0,
        Vector1::new(1.0),
        0.0,
        tol,
        StepControl::default(),
        2.0,
    )
    .unwrap();
    let err = loop {
        if let Err(e) = it.step(&Blow, 2.0) {
            break e;
        }
        assert!(it.t() < 1.0);
    };
    match err {
        StepError::StepTooSmall { t_s, h_s, h_min_s } => {
            assert!(t_s > 0.99 && t_s < 1.0, "stopped at {t_s}");
            assert!(h_s < h_min_s);
        }
        e => panic!("unexpected {e:?}"),
    }
}

// -------------------------------------------------------------------------------------------
// Time events: steps cut to land on them, a jump of the state, the restart
// -------------------------------------------------------------------------------------------

/// y' = -y (context: the stage time).
struct Decay;
impl Rhs<1> for Decay {
    type Ctx = f64;
    type Error = ();
    fn eval(&self, _: &f64, x: &Vector1<f64>, out: &mut Vector1<f64>) -> Result<(), ()> {
        *out = -x;
        Ok(())
    }
}
impl StageRhs<1> for Decay {
    fn context_at(&self, t_s: f64, _near: &f64) -> Result<f64, ()> {
        Ok(t_s)
    }
}

#[test]
fn time_events_are_landed_on_and_jumps_restart_exactly() {
    // A jump y += 1 at t_j = 0.25 j: the exact solution restarts from y(t_j-) + 1.
    let (ts, t_end) = (0.25, 5.0);
    for rtol in [1e-6, 1e-9] {
        let tol = Tolerances {
            rtol,
            atol: Vector1::repeat(rtol),
        };
        let ctl = StepControl::default();
        let mut it = Tsit5::new(&Decay, 0.0, Vector1::new(1.0), 0.0, tol, ctl, t_end).unwrap();
        let (mut j, mut exact, mut worst) = (1u32, 1.0f64, 0.0f64);
        let mut t_prev = 0.0;
        while it.t() < t_end {
            let t_ev = f64::from(j) * ts;
            it.step(&Decay, t_ev.min(t_end)).unwrap();
            let t = it.t();
            let want = exact * (-(t - t_prev)).exp();
            worst = worst.max((it.y()[0] - want).abs() / want);
            if t == t_ev {
                exact = want + 1.0;
                t_prev = t;
                it.restart(&Decay, it.y() + Vector1::new(1.0)).unwrap();
                j += 1;
                // the dense output of the step before the jump is gone: it gives the state
                let mut buf = Vector1::zeros();
                it.dense_into(t - 0.1, &mut buf);
                assert_eq!(buf, *it.y());
            }
            assert!(t <= t_ev, "a step crossed the event at {t_ev}: {t}");
        }
        assert_eq!(j, 21, "every event landed on");
        assert!(worst < 20.0 * rtol, "rtol {rtol}: relative error {worst:e}");
        // Each restart costs one evaluation, and the step proposed before a cut is kept:
        // no more than a few steps per period after the start.
        let st = it.stats();
        assert_eq!(st.rhs_evals, 2 + 6 * (st.accepted + st.rejected) + 20);
        assert!(
            st.accepted <= 20 * (if rtol > 1e-8 { 5 } else { 12 }),
            "{st:?}"
        );
    }
}

#[test]
fn a_restart_without_a_jump_continues_bit_for_bit() {
    // FSAL re-evaluated at the same state is the same stage: a restart with the state
    // unchanged (a time event without a jump) continues exactly as a step cut there does.
    let f = Resonant;
    let run = |restart: bool| {
        let ctl = StepControl::default();
        let y0 = Vector2::new(1.0, 0.0);
        let mut it = Tsit5::new(&f, 0.0, y0, 0.0, tol2(1e-8), ctl, 3.0).unwrap();
        while it.t() < 1.0 {
            it.step(&f, 1.0).unwrap();
        }
        if restart {
            it.restart(&f, *it.y()).unwrap();
        }
        while it.t() < 3.0 {
            it.step(&f, 3.0).unwrap();
        }
        (*it.y(), it.stats().accepted)
    };
    assert_eq!(run(false), run(true));
}
