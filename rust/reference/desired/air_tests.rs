//! Tests of attitude mode `Air` (docs/model.md section 12): the level mode along the
//! air-relative path velocity `zd - w_mean`.

use super::tests::{bot, check_against_finite_differences, gen, top, wavy};
use super::*;
use crate::reference::{Helix, Line};

fn air(w: [f64; 3]) -> AttitudeMode {
    AttitudeMode::Air {
        w_mean_m_s: Vec3::new(w[0], w[1], w[2]),
    }
}

/// With no wind (either sign of zero), air mode is level mode, bit for bit (eval_x, eval_x2
/// and eval).
#[test]
fn zero_wind_is_level_mode_bit_for_bit() {
    let bits = |v: &[Vec6]| -> Vec<u64> {
        v.iter()
            .flat_map(|x| x.map(f64::to_bits).data.0[0])
            .collect()
    };
    for (a, l) in [
        (gen(wavy(), air([0.0; 3])), gen(wavy(), AttitudeMode::Level)),
        (
            gen(Helix::paper(), air([0.0, -0.0, 0.0])),
            gen(Helix::paper(), AttitudeMode::Level),
        ),
    ] {
        for i in 0..400 {
            let t = i as f64 * 0.73;
            let hint = [0.0, 3.0, -40.0][i % 3];
            let (da, dl) = (a.eval(t, hint).unwrap(), l.eval(t, hint).unwrap());
            assert_eq!(
                bits(&[da.x_c, da.y_c, da.ydot_c, da.xdot_c, da.xddot_c]),
                bits(&[dl.x_c, dl.y_c, dl.ydot_c, dl.xdot_c, dl.xddot_c]),
                "t = {t}"
            );
            let (pa, pl) = (
                a.eval_x2(t, t + 0.3, hint).unwrap(),
                l.eval_x2(t, t + 0.3, hint).unwrap(),
            );
            assert_eq!(
                bits(&[pa.0.x_c, pa.0.xdot_c, pa.1.x_c, pa.1.xddot_c]),
                bits(&[pl.0.x_c, pl.0.xdot_c, pl.1.x_c, pl.1.xddot_c])
            );
        }
    }
}

/// The hull points along the air-relative velocity: psi_c, theta_c from `zd - w` by libm,
/// phi_c = 0, and in the desired body frame the air-relative velocity has no lateral or
/// vertical part while the ground velocity `v_c = R_g^T zd` has (a crab angle).
#[test]
fn points_into_the_relative_wind() {
    let w = Vec3::new(1.0, 3.0, -0.2);
    let g = gen(wavy(), air([w.x, w.y, w.z]));
    let mut max_crab: f64 = 0.0;
    for i in 0..300 {
        let t = i as f64;
        let dz = g.eval(t, 0.0).unwrap();
        let zd = bot(&dz.xdot_c);
        let za = zd - w;
        let psi = za.y.atan2(za.x);
        let theta = -(za.z / za.norm()).asin();
        let want = Vec3::new(0.0, theta, psi);
        assert!((top(&dz.x_c) - want).amax() < 4e-15, "t = {t}");
        let body_air = dz.r_c.g.transpose() * za;
        assert!(
            body_air.y.abs().max(body_air.z.abs()) < 1e-14 * za.norm(),
            "t = {t}"
        );
        assert!((dz.r_c.g.transpose() * zd - bot(&dz.y_c)).amax() < 1e-14 * zd.norm());
        max_crab = max_crab.max(bot(&dz.y_c).y.abs() / zd.norm());
    }
    assert!(
        max_crab > 0.05,
        "the wind must give a crab angle: {max_crab}"
    );
}

/// Rates and accelerations (gammadot, gammaddot, omegadot, vdot, Rdot, zetadot) against
/// 8th-order finite differences, with a cross and vertical wind.
#[test]
fn derivatives_match_finite_differences() {
    check_against_finite_differences(air([0.5, 3.0, 0.3]));
    check_against_finite_differences(air([-2.0, 0.0, 0.0]));
}

/// `|zd - w_mean|` (or its horizontal part) too small is an error, as are non-finite winds.
#[test]
fn vanishing_relative_velocity_is_an_error() {
    let v = Vec3::new(2.0, 3.0, 0.0);
    let line = Arc::new(Line::new(Vec3::zeros(), v).unwrap());
    match ReferenceGenerator::new(line.clone(), air([2.0, 3.0, 0.0])) {
        Err(SimError::FrenetDegenerate { t_s, what, value }) => {
            assert_eq!(t_s, 0.0);
            assert_eq!(what, "air-relative speed |zeta_c' - w_mean| (m/s)");
            assert_eq!(value, 0.0);
        }
        other => panic!("expected FrenetDegenerate, got {other:?}"),
    }
    // Relative wind straight down: pitch +-pi/2.
    let err = ReferenceGenerator::new(line.clone(), air([2.0, 3.0, -1.0])).unwrap_err();
    assert!(
        matches!(err, SimError::FrenetDegenerate { ref what, .. } if what.starts_with("horizontal air-relative speed")),
        "{err}"
    );
    // The ground speed may vanish (hovering into the wind) as long as the air speed does not.
    let still = Arc::new(Line {
        start_m: Vec3::zeros(),
        velocity_m_s: Vec3::zeros(),
    });
    let g = ReferenceGenerator::new(still, air([-4.0, 0.0, 0.0])).unwrap();
    let dz = g.eval(5.0, 0.0).unwrap();
    assert_eq!(top(&dz.x_c), Vec3::zeros());
    assert_eq!(bot(&dz.y_c), Vec3::zeros());
    // On a helix the error appears at the time the relative velocity vanishes, in eval_x2 too.
    let h = Helix::paper();
    let zd1 = h.eval(10.0).d[1];
    let g = gen(h, air([zd1.x, zd1.y, zd1.z]));
    let e = g.eval_x(10.0, 0.0).unwrap_err();
    assert!(
        matches!(e, SimError::FrenetDegenerate { t_s, .. } if t_s == 10.0),
        "{e}"
    );
    let e2 = g.eval_x2(9.0, 10.0, 0.0).unwrap_err();
    assert_eq!(format!("{e2:?}"), format!("{e:?}"));
    for bad in [f64::NAN, f64::INFINITY] {
        let err = ReferenceGenerator::new(line.clone(), air([0.0, bad, 0.0])).unwrap_err();
        assert!(
            matches!(err, SimError::Config { ref param, .. } if param == "attitude_mode.w_mean_m_s[1]"),
            "{err}"
        );
    }
}
