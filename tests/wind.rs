//! The wind environment (docs/model.md section 11): zero wind is bit-identical to still air,
//! a constant uniform wind translates the passive airship's motion by `w t` (Galilean
//! invariance of the relative-velocity plant), and a smooth (sheared) wind keeps RK4's fourth
//! order.

mod common;
use common::*;
use stratotrack::environment::{DrydenConfig, Sinusoid, Turbulence, Wind, WindConfig};

fn wind_with(mean: Vec3, shear: Vec3, turbulence: Turbulence) -> Option<Wind> {
    Some(
        Wind::new(&WindConfig {
            mean_m_s: mean,
            shear_per_m: shear,
            h_ref_m: 19800.0,
            turbulence,
        })
        .unwrap(),
    )
}

fn wind(mean: Vec3, shear: Vec3) -> Option<Wind> {
    wind_with(mean, shear, Turbulence::None)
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
            ("x", &a.x(), &b.x()),
            ("y", &a.y(), &b.y()),
            ("u", &a.u(), &b.u()),
            ("z1", &a.z1(), &b.z1()),
            ("theta_est", &a.theta_est(), &b.theta_est()),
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

/// A smooth gust (explicit sinusoids on the three NED axes) keeps RK4's fourth order, and the
/// phasor stepper gives the same run as the exact evaluation would to round-off (checked
/// through the order: a stepper error would show as a floor).
#[test]
fn sinusoidal_gust_keeps_fourth_order() {
    let terms = vec![
        Sinusoid {
            axis: 0,
            amplitude_m_s: 1.0,
            omega_rad_s: 0.7,
            phase_rad: 0.3,
        },
        Sinusoid {
            axis: 1,
            amplitude_m_s: 0.5,
            omega_rad_s: 1.3,
            phase_rad: -1.0,
        },
        Sinusoid {
            axis: 2,
            amplitude_m_s: 0.2,
            omega_rad_s: 0.4,
            phase_rad: 2.0,
        },
    ];
    let scn = Scenario {
        wind: wind_with(
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::zeros(),
            Turbulence::Sinusoids(terms),
        ),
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

/// The gust moment acts: a time-varying uniform wind on the passive airship (x_g, z_g != 0)
/// changes the attitude motion, a constant one does not (Galilean invariance above).
#[test]
fn time_varying_wind_excites_the_attitude_through_the_gust_moment() {
    let gust = Turbulence::Sinusoids(vec![Sinusoid {
        axis: 0,
        amplitude_m_s: 1.0,
        omega_rad_s: 0.5,
        phase_rad: 0.0,
    }]);
    let c = cfg(10.0, 1e-2, 1);
    let still = states(open_loop(), &c);
    let gusty = states(
        Scenario {
            wind: wind_with(Vec3::zeros(), Vec3::zeros(), gust),
            ..open_loop()
        },
        &c,
    );
    let dq = (still.last().unwrap()[7] - gusty.last().unwrap()[7]).abs();
    assert!(dq > 1e-6, "pitch rate unchanged by the gust: {dq:e}");
}

/// A seeded Dryden wind: the same seed gives the same run twice, bit for bit, and runs.
#[test]
fn dryden_runs_are_reproducible() {
    let dryden = |seed| {
        Turbulence::Dryden(DrydenConfig {
            seed,
            ..DrydenConfig::stratosphere(8.0)
        })
    };
    let scn = |seed| Scenario {
        wind: wind_with(
            Vec3::new(0.0, 3.0, 0.0),
            Vec3::new(0.0, 2e-3, 0.0),
            dryden(seed),
        ),
        ..adaptive(A)
    };
    let c = cfg(5.0, 1e-2, 10);
    let (r1, r2, r3) = (run(scn(1), &c), run(scn(1), &c), run(scn(2), &c));
    assert!(r1.error.is_none(), "{:?}", r1.error);
    assert_eq!(r1.record, r2.record);
    assert_ne!(r1.record.wind(), r3.record.wind());
}
