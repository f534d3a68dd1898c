//! Tests of the reference's instances: `eval_x` and `eval_x2` in both instruction-set builds
//! (instances of the one lane-generic formula, `desired/lanes.rs`) against each other, bit for
//! bit and error for error, and against an independent dense formulation on the jets of
//! [`super::super::jet`] (the Frenet frame and the Euler angles as jets), to round-off.

use super::lanes::EvalX2;
use super::*;
use crate::reference::jet::{Jet2, Jet3v};
use crate::simd::isa::{Avx2, Baseline, Isa};

/// `v k` component-wise.
fn scale(v: Jet3v, k: Jet2) -> Jet3v {
    Jet3v {
        x: v.x * k,
        y: v.y * k,
        z: v.z * k,
    }
}

/// The reference in x coordinates from the definitions (docs/model.md section 4), on jets:
/// `e_t = zd / |zd|`, `e_b = (zd x zdd) / |zd x zdd|`, `e_n = e_b x e_t`,
/// `psi = atan2(e_t2, e_t1)`, `theta = atan2(-e_t3, hypot(e_t1, e_t2))`,
/// `phi = atan2(sigma e_n3, sigma e_b3)` (Frenet) or 0 (level; air: `zd - w_mean` for `zd`).
/// No checks.
fn dense(gen: &ReferenceGenerator, t_s: f64, psi_hint_rad: f64) -> XRef {
    let d = gen.trajectory().eval(t_s).d;
    let zdd = Jet3v::new(&d[2], &d[3], &d[4]);
    // Air mode: the level mode of the air-relative velocity (the wind is constant).
    let w = match gen.mode() {
        AttitudeMode::Air { w_mean_m_s } => w_mean_m_s,
        _ => Vec3::zeros(),
    };
    let zd = Jet3v::new(&(d[1] - w), &d[2], &d[3]);
    let one = Jet2::constant(1.0);
    let et = scale(zd, one / zd.norm());
    let psi = Jet2::atan2(et.y, et.x);
    let theta = Jet2::atan2(-et.z, Jet2::hypot(et.x, et.y));
    let phi = match gen.mode() {
        AttitudeMode::Level | AttitudeMode::Air { .. } => Jet2::constant(0.0),
        AttitudeMode::Frenet => {
            let c = zd.cross(&zdd);
            let eb = scale(c, one / c.norm());
            let en = eb.cross(&et);
            Jet2::atan2(en.z * gen.sigma(), eb.z * gen.sigma())
        }
    };
    let psi_v = psi.v + TAU * ((psi_hint_rad - psi.v) / TAU).round();
    XRef {
        x_c: Vec6::new(phi.v, theta.v, psi_v, d[0].x, d[0].y, d[0].z),
        xdot_c: Vec6::new(phi.d1, theta.d1, psi.d1, d[1].x, d[1].y, d[1].z),
        xddot_c: Vec6::new(phi.d2, theta.d2, psi.d2, d[2].x, d[2].y, d[2].z),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Round-off between two formulations of the same exact jets, relative to the output's
    /// scale over the run.
    const TOL_DENSE: f64 = 4e-10;
    /// The least scale of an angle output (rad, rad/s, rad/s^2).
    const SCALE_FLOOR: f64 = 1e-6;
    use crate::reference::{Fourier, Helix, Line, Term};

    fn term(axis: usize, amplitude_m: f64, omega_rad_s: f64, phase_rad: f64) -> Term {
        Term {
            axis,
            amplitude_m,
            omega_rad_s,
            phase_rad,
        }
    }

    /// The builds of this CPU.
    fn builds() -> (Baseline, Option<Avx2>) {
        (Baseline, Avx2::detect())
    }

    /// The same bits in all 18 outputs, or the same error.
    fn same(a: &Result<XRef, SimError>, b: &Result<XRef, SimError>, what: &str) -> bool {
        match (a, b) {
            (Ok(a), Ok(b)) => {
                for (va, vb) in [(a.x_c, b.x_c), (a.xdot_c, b.xdot_c), (a.xddot_c, b.xddot_c)] {
                    for k in 0..6 {
                        assert_eq!(va[k].to_bits(), vb[k].to_bits(), "{what} [{k}]");
                    }
                }
                true
            }
            (a, b) => {
                assert_eq!(format!("{a:?}"), format!("{b:?}"), "{what}");
                false
            }
        }
    }

    /// At `n` times over `[0, t_end]`, with hints that put psi on several branches: `eval_x`
    /// the same in every build (bits or error) and, where it succeeds, within round-off of
    /// the dense formulation; `eval_x2` on pairs of these times the same as two `eval_x`.
    /// Returns the worst error against the dense formulation, relative to each output's
    /// scale over the run.
    fn check_same(traj: Arc<dyn Trajectory>, mode: AttitudeMode, t_end: f64, n: usize) -> f64 {
        let gen = ReferenceGenerator::new(traj, mode).unwrap();
        let (base, avx2) = builds();
        let mut compared = 0;
        let mut pairs = Vec::new();
        for i in 0..=n {
            let t = t_end * i as f64 / n as f64;
            let hint = [0.0, 3.0, -2.5, 40.0, -1e3][i % 5];
            let want = gen.eval_x_on(base, t, hint);
            let what = format!("{mode:?} t = {t}");
            same(&gen.eval_x(t, hint), &want, &what);
            if let Some(isa) = avx2 {
                same(&gen.eval_x_on(isa, t, hint), &want, &what);
            }
            if let Ok(x) = want {
                compared += 1;
                pairs.push((x, dense(&gen, t, hint)));
            }
        }
        assert!(compared > n / 2, "{compared} of {n} compared");
        // eval_x2 on pairs of these times (forwards, backwards, an RK4 half step, the same
        // time twice), so that either or both may be errors.
        let mut pairs_ok = 0;
        for i in 0..=n {
            let t = t_end * i as f64 / n as f64;
            let t1 = t_end * (i + 1) as f64 / n as f64;
            let hint = [0.0, 3.0, -2.5, 40.0, -1e3][i % 5];
            for (ta, tb) in [(t, t1), (t1, t), (t, t + 0.5 * (t1 - t)), (t, t)] {
                pairs_ok += check_pair(&gen, ta, tb, hint) as usize;
            }
        }
        assert!(pairs_ok > 2 * n, "{pairs_ok} of {} pairs compared", 4 * n);
        for (ta, tb, hint) in [
            (f64::NAN, 1.0, 0.0),
            (1.0, f64::NAN, 0.0),
            (1.0, 2.0, f64::NAN),
            (1.0, f64::INFINITY, 0.0),
            (1.0e9, 2.0, 0.0),
            (3.0, -1.0e7, 0.0),
            (0.5, 1.0, 1.0e12),
        ] {
            check_pair(&gen, ta, tb, hint);
        }
        // Against the dense formulation: each of the 9 angle outputs relative to its largest
        // magnitude over the run, at least SCALE_FLOOR (outputs that are zero up to
        // round-off, such as the roll on a helix, are compared absolutely); the position part
        // is copied, compared exactly.
        let mut scale = [[0.0f64; 3]; 3];
        for (_, b) in &pairs {
            for (j, v) in [b.x_c, b.xdot_c, b.xddot_c].iter().enumerate() {
                for k in 0..3 {
                    scale[j][k] = scale[j][k].max(v[k].abs());
                }
            }
        }
        let mut worst: f64 = 0.0;
        for (a, b) in &pairs {
            let (va, vb) = ([a.x_c, a.xdot_c, a.xddot_c], [b.x_c, b.xdot_c, b.xddot_c]);
            for j in 0..3 {
                for k in 0..3 {
                    let e = (va[j][k] - vb[j][k]).abs() / scale[j][k].max(SCALE_FLOOR);
                    worst = worst.max(e);
                }
                for k in 3..6 {
                    assert_eq!(va[j][k].to_bits(), vb[j][k].to_bits());
                }
            }
        }
        worst
    }

    /// `eval_x2` (the dispatch, both builds and the sequential path) against two `eval_x` in
    /// the baseline build: the same bits in all 36 outputs, or the same (first) error.
    /// Whether both were `Ok`.
    fn check_pair(gen: &ReferenceGenerator, ta: f64, tb: f64, hint: f64) -> bool {
        let (base, avx2) = builds();
        let want = gen
            .eval_x_on(base, ta, hint)
            .and_then(|a| Ok((a, gen.eval_x_on(base, tb, hint)?)));
        let kernel = || EvalX2 {
            gen,
            t_s: [ta, tb],
            psi_hint_rad: hint,
        };
        let mut got = vec![
            gen.eval_x2(ta, tb, hint),
            gen.eval_x2_on(base, ta, tb, hint),
            kernel().sequential(base),
        ];
        if let Some(isa) = avx2 {
            got.push(gen.eval_x2_on(isa, ta, tb, hint));
            got.push(kernel().sequential(isa));
        }
        let what = format!("{:?} ({ta}, {tb}) hint {hint}", gen.mode);
        for g in got {
            match (g, &want) {
                (Ok(a), Ok(b)) => {
                    same(&Ok(a.0), &Ok(b.0), &what);
                    same(&Ok(a.1), &Ok(b.1), &what);
                }
                (a, b) => assert_eq!(format!("{a:?}"), format!("{b:?}"), "{what}"),
            }
        }
        want.is_ok()
    }

    #[test]
    fn instances_agree_and_match_dense_formulation() {
        let mut worst: f64 = 0.0;
        let mut check_same =
            |traj, mode, t_end, n| worst = worst.max(check_same(traj, mode, t_end, n));
        let paper: Arc<dyn Trajectory> = Arc::new(Helix::paper());
        check_same(paper.clone(), AttitudeMode::Frenet, 2000.0, 4000);
        check_same(paper, AttitudeMode::Level, 2000.0, 2000);
        // A right turn (sigma = +1), descending, with a phase; and the same in level mode.
        let right: Arc<dyn Trajectory> =
            Arc::new(Helix::new(80.0, -0.07, -1.5, Vec3::new(10.0, -3.0, -500.0), 2.0).unwrap());
        check_same(right.clone(), AttitudeMode::Frenet, 300.0, 3000);
        check_same(right, AttitudeMode::Level, 300.0, 1000);
        // Wavy paths (time-varying curvature and torsion, every heading quadrant).
        let wavy = Fourier::new(
            Vec3::new(0.0, 0.0, -20000.0),
            Vec3::new(0.0, 0.0, -3.0),
            vec![
                term(0, 300.0, 0.02, 0.0),
                term(0, 50.0, 0.05, 0.0),
                term(1, 300.0, 0.02, std::f64::consts::FRAC_PI_2),
                term(1, 40.0, 0.045, 0.3 + std::f64::consts::FRAC_PI_2),
                term(2, 20.0, 0.03, 0.0),
            ],
        )
        .unwrap();
        let wavy: Arc<dyn Trajectory> = Arc::new(wavy);
        check_same(wavy.clone(), AttitudeMode::Frenet, 300.0, 3000);
        check_same(wavy.clone(), AttitudeMode::Level, 300.0, 3000);
        let cross_wind = AttitudeMode::Air {
            w_mean_m_s: Vec3::new(1.0, 3.0, -0.2),
        };
        check_same(wavy, cross_wind, 300.0, 3000);
        // An S-curve whose e_b3 changes sign (flip errors after t* = 100 (pi - 1)).
        let s_curve = Fourier::new(
            Vec3::zeros(),
            Vec3::new(10.0, 0.0, -1.0),
            vec![
                term(1, 100.0, 0.01, 1.0),
                term(2, 50.0, 0.02, std::f64::consts::FRAC_PI_2),
            ],
        )
        .unwrap();
        let s_curve: Arc<dyn Trajectory> = Arc::new(s_curve);
        check_same(s_curve.clone(), AttitudeMode::Frenet, 300.0, 3000);
        check_same(s_curve, AttitudeMode::Level, 300.0, 3000);
        // Straight lines (level mode), heading into every quadrant, climbing and diving.
        for v in [
            [3.0, 4.0, -1.0],
            [-3.0, 0.5, 2.0],
            [-1.0, -7.0, 0.0],
            [2.0, -1e-3, 30.0],
        ] {
            let line = Line::new(Vec3::zeros(), Vec3::new(v[0], v[1], v[2])).unwrap();
            check_same(Arc::new(line), AttitudeMode::Level, 100.0, 100);
        }
        eprintln!("worst error against the dense formulation: {worst:e}");
        assert!(
            worst <= TOL_DENSE,
            "worst error against the dense formulation {worst:e}"
        );
    }
}
