//! The wind environment (docs/model.md section 11): zero wind is bit-identical to still air,
//! a constant uniform wind translates the passive airship's motion by `w t` (Galilean
//! invariance of the relative-velocity plant), and a smooth (sheared) wind keeps RK4's fourth
//! order.

mod common;
use common::*;
use stratotrack::simulator::wind::{AnyWindTime, Wind};

fn wind(mean: Vec3, shear: Vec3) -> Option<Wind<AnyWindTime>> {
    Some(Wind {
        mean_m_s: mean,
        shear_per_m: shear,
        h_ref_m: 19800.0,
        time: AnyWindTime::Steady,
    })
}

fn open_loop() -> Scenario {
    Scenario::paper(ControllerConfig::OpenLoop {
        u_trim: Vec6::zeros(),
    })
}

#[test]
fn zero_wind_is_bit_identical_to_still_air() {
    for scn in [
        adaptive(A),
        adaptive(B),
        pid(PidMode::Acceleration),
        open_loop(),
    ] {
        let c = cfg(5.0, 1e-3, 10);
        let still = run(scn.clone(), &c);
        let windy = run(
            Scenario {
                wind: wind(Vec3::zeros(), Vec3::zeros()),
                ..scn
            },
            &c,
        );
        assert!(still.error.is_none() && windy.error.is_none());
        let (a, b) = (&still.record, &windy.record);
        for (name, x, y) in [
            ("x", &a.x, &b.x),
            ("y", &a.y, &b.y),
            ("u", &a.u, &b.u),
            ("z1", &a.z1, &b.z1),
            ("theta_est", &a.theta_est, &b.theta_est),
        ] {
            // Values equal (an exact zero may change its sign: -0 + 0 = +0).
            assert_eq!(x, y, "{name}");
        }
    }
}

#[test]
fn constant_uniform_wind_translates_the_passive_motion() {
    let w = Vec3::new(1.5, -3.0, 0.4);
    let c = cfg(20.0, 1e-2, 1);
    let still = states(open_loop(), &c);
    let windy = states(
        Scenario {
            wind: wind(w, Vec3::zeros()),
            ..open_loop()
        },
        &c,
    );
    let mut worst = [0.0f64; 3];
    for (k, (a, b)) in still.iter().zip(&windy).enumerate() {
        let t = k as f64 * c.dt_s;
        for i in 0..3 {
            // Attitude and air-relative velocity: the same motion.
            worst[0] = worst[0].max((a[i] - b[i]).abs());
            worst[1] = worst[1].max((a[6 + i] - b[6 + i]).abs() + (a[9 + i] - b[9 + i]).abs());
            // Position: translated by w t.
            worst[2] = worst[2].max((a[3 + i] + w[i] * t - b[3 + i]).abs());
        }
    }
    assert!(worst[0] <= 1e-12 && worst[1] <= 1e-12, "{worst:?}");
    // Positions of order 2e4 m: round-off of the sums.
    assert!(worst[2] <= 1e-8, "{worst:?}");
    // And the wind did move it: the passive airship drifts ~60 m.
    let last = (windy.last().unwrap()[3] - still.last().unwrap()[3]).abs();
    assert!((last - 1.5 * 20.0).abs() < 1e-6, "{last}");
}

#[test]
fn sheared_wind_keeps_fourth_order() {
    let scn = Scenario {
        wind: wind(Vec3::new(0.0, 2.0, 0.0), Vec3::new(0.0, 2e-3, 0.0)),
        ..adaptive(A)
    };
    let fin = |dt: f64| states(scn.clone(), &cfg(4.0, dt, 1)).pop().unwrap();
    let (a, b, c) = (fin(0.02), fin(0.01), fin(0.005));
    let e1: f64 = (0..12).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max);
    let e2: f64 = (0..12).map(|i| (b[i] - c[i]).abs()).fold(0.0, f64::max);
    let order = (e1 / e2).log2();
    assert!(
        (3.6..4.4).contains(&order),
        "observed order {order} ({e1:e}, {e2:e})"
    );
}
