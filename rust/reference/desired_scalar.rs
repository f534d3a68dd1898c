//! The scalar `eval_x` as it was before the four-lane `atan2` (three scalar `fastmath::atan2`
//! calls): the reference the tests compare the production code with, bit for bit.

use super::*;

/// `ReferenceGenerator::eval_x` computed with three scalar `atan2` (the former code).
pub(super) fn eval_x_scalar(
    gen: &ReferenceGenerator,
    t_s: f64,
    psi_hint_rad: f64,
) -> Result<XRef, SimError> {
    if !psi_hint_rad.is_finite() {
        return Err(non_finite(
            t_s,
            "psi hint for the reference yaw (rad)".into(),
            psi_hint_rad,
        ));
    }
    let derivs = gen.traj.eval(t_s);
    check_derivs_scalar(t_s, &derivs)?;
    let d = &derivs.d;
    let speed = check_speed(t_s, &d[1])?;
    let hspeed = fastmath::hypot(d[1].x, d[1].y);
    if !(hspeed >= MIN_HORIZONTAL_SPEED_M_S) {
        return Err(degenerate(
            t_s,
            "horizontal speed (m/s) (vertical path: desired pitch would be +-pi/2)",
            hspeed,
        ));
    }
    // Jets in time, written out to share the pieces (h = hypot(zd_1, zd_2) = hspeed,
    // s = |zd| = speed): h^2 = x^2 + y^2 with (h^2)' = 2 p, (h^2)'' = 2 q, and
    // (s^2)' = 2 (p + z z'), (s^2)'' = 2 (q + z'^2 + z z''), for zd = [x, y, z].
    let (x, y, z) = (d[1].x, d[1].y, d[1].z);
    let (x1, y1, z1) = (d[2].x, d[2].y, d[2].z);
    let (x2, y2, z2) = (d[3].x, d[3].y, d[3].z);
    let h2 = x * x + y * y;
    let p = x * x1 + y * y1;
    let q = x1 * x1 + y1 * y1 + (x * x2 + y * y2);
    let ps = p + z * z1;
    let qs = q + z1 * z1 + z * z2;

    // psi = atan2(e_t2, e_t1), theta = atan2(-e_t3, hypot(e_t1, e_t2)); the positive factor
    // 1/|zd| cancels inside atan2.
    let mut psi = atan2_jet(
        fastmath::atan2(y, x),
        Jet2::new(y, y1, y2),
        Jet2::new(x, x1, x2),
        h2,
        p,
    );
    let h1 = p / hspeed;
    let h = Jet2::new(hspeed, h1, (q - h1 * h1) / hspeed);
    let theta = atan2_jet(
        fastmath::atan2(-z, hspeed),
        Jet2::new(-z, -z1, -z2),
        h,
        h2 + z * z,
        ps,
    );
    let phi = match gen.mode {
        AttitudeMode::Level => Jet2::constant(0.0),
        AttitudeMode::Frenet => {
            let c0 = d[1].cross(&d[2]);
            let eb3 = frenet_eb3(t_s, &c0, speed)?;
            if eb3.signum() != gen.sigma {
                return Err(flip(t_s, eb3, gen.sigma));
            }
            // r32 = sigma e_n3 = sigma (c x zd)_3 / (|c| |zd|), r33 = sigma e_b3
            // = sigma c_3 / |c|; multiply both by |c| |zd| > 0. For c = zd x zdd,
            // (c x zd)_3 = z' h^2 - z p and c_3 = x y' - y x' (psi's numerator); with p' = q
            // and q' = 3 (x' x'' + y' y'') + x x''' + y y''' their jets need no cross product.
            let (x3, y3, z3) = (d[4].x, d[4].y, d[4].z);
            let q1 = 3.0 * (x1 * x2 + y1 * y2) + (x * x3 + y * y3);
            let n3 = Jet2::new(
                z1 * h2 - z * p,
                z2 * h2 + z1 * p - z * q,
                z3 * h2 + 3.0 * z2 * p - z * q1,
            );
            let c3 = Jet2::new(c0.z, x * y2 - y * x2, x1 * y2 - y1 * x2 + (x * y3 - y * x3));
            let s1 = ps / speed;
            let s = Jet2::new(speed, s1, (qs - s1 * s1) / speed);
            let r33 = s * c3;
            // The derivatives of atan2 are even in (y, x) -> (-y, -x): sigma only enters
            // the value.
            atan2_jet(
                fastmath::atan2(n3.v * gen.sigma, r33.v * gen.sigma),
                n3,
                r33,
                n3.v * n3.v + r33.v * r33.v,
                n3.v * n3.d1 + r33.v * r33.d1,
            )
        }
    };
    psi.v += TAU * fastmath::round((psi_hint_rad - psi.v) / TAU);

    Ok(XRef {
        x_c: Vec6::new(phi.v, theta.v, psi.v, d[0].x, d[0].y, d[0].z),
        xdot_c: Vec6::new(phi.d1, theta.d1, psi.d1, d[1].x, d[1].y, d[1].z),
        xddot_c: Vec6::new(phi.d2, theta.d2, psi.d2, d[2].x, d[2].y, d[2].z),
    })
}

/// The former `check_derivs` (one scalar sum).
fn check_derivs_scalar(t_s: f64, d: &Derivs) -> Result<(), SimError> {
    let mut sum = 0.0;
    for v in &d.d {
        sum += v.x + v.y + v.z;
    }
    if sum.is_finite() {
        Ok(())
    } else {
        first_non_finite(t_s, d)
    }
}

/// The former `atan2_jet`.
fn atan2_jet(v: f64, y: Jet2, x: Jet2, m: f64, p: f64) -> Jet2 {
    let d1 = (x.v * y.d1 - y.v * x.d1) / m;
    Jet2::new(v, d1, ((x.v * y.d2 - y.v * x.d2) - 2.0 * d1 * p) / m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::{Fourier, Helix, Line, Term};

    fn term(axis: usize, amplitude_m: f64, omega_rad_s: f64, phase_rad: f64) -> Term {
        Term {
            axis,
            amplitude_m,
            omega_rad_s,
            phase_rad,
        }
    }

    /// Same bits in every output (or the same error) at `n` times over `[0, t_end]`, with hints
    /// that put psi on several branches.
    fn check_same(traj: Arc<dyn Trajectory>, mode: AttitudeMode, t_end: f64, n: usize) {
        let gen = ReferenceGenerator::new(traj, mode).unwrap();
        let mut compared = 0;
        for i in 0..=n {
            let t = t_end * i as f64 / n as f64;
            let hint = [0.0, 3.0, -2.5, 40.0, -1e3][i % 5];
            let old = eval_x_scalar(&gen, t, hint);
            // eval_x (whichever build it picks) and both builds explicitly.
            let mut builds = vec![gen.eval_x(t, hint), gen.eval_x_body::<Sse2>(t, hint)];
            #[cfg(target_arch = "x86_64")]
            if crate::simd::cpu_has_avx2() {
                // SAFETY: the CPU has AVX2.
                builds.push(unsafe { gen.eval_x_avx2(t, hint) });
            }
            for new in builds {
                match (new, &old) {
                    (Ok(a), Ok(b)) => {
                        for (va, vb) in
                            [(a.x_c, b.x_c), (a.xdot_c, b.xdot_c), (a.xddot_c, b.xddot_c)]
                        {
                            for k in 0..6 {
                                assert_eq!(
                                    va[k].to_bits(),
                                    vb[k].to_bits(),
                                    "{mode:?} t = {t} [{k}]"
                                );
                            }
                        }
                        compared += 1;
                    }
                    (a, b) => assert_eq!(format!("{a:?}"), format!("{b:?}"), "t = {t}"),
                }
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
    }

    /// `eval_x2` (the dispatch, both builds and the sequential path) against two scalar-code
    /// `eval_x`: the same bits in all 36 outputs, or the same (first) error. Whether both
    /// were `Ok`.
    fn check_pair(gen: &ReferenceGenerator, ta: f64, tb: f64, hint: f64) -> bool {
        let want =
            eval_x_scalar(gen, ta, hint).and_then(|a| Ok((a, eval_x_scalar(gen, tb, hint)?)));
        let mut builds = vec![
            gen.eval_x2(ta, tb, hint),
            gen.eval_x2_sequential(ta, tb, hint),
        ];
        #[cfg(target_arch = "x86_64")]
        {
            builds.push(gen.eval_x2_sse2(ta, tb, hint));
            if crate::simd::cpu_has_avx2() {
                // SAFETY: the CPU has AVX2.
                builds.push(unsafe { gen.eval_x2_avx2(ta, tb, hint) });
            }
        }
        for got in builds {
            match (got, &want) {
                (Ok(a), Ok(b)) => {
                    for (xa, xb) in [(a.0, b.0), (a.1, b.1)] {
                        let va = [xa.x_c, xa.xdot_c, xa.xddot_c];
                        let vb = [xb.x_c, xb.xdot_c, xb.xddot_c];
                        for j in 0..3 {
                            for k in 0..6 {
                                assert_eq!(
                                    va[j][k].to_bits(),
                                    vb[j][k].to_bits(),
                                    "{:?} ({ta}, {tb}) hint {hint}: [{j}][{k}]",
                                    gen.mode
                                );
                            }
                        }
                    }
                }
                (a, b) => assert_eq!(
                    format!("{a:?}"),
                    format!("{b:?}"),
                    "({ta}, {tb}) hint {hint}"
                ),
            }
        }
        want.is_ok()
    }

    #[test]
    fn eval_x_bit_identical_to_scalar_code() {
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
        check_same(wavy, AttitudeMode::Level, 300.0, 3000);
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
    }
}
