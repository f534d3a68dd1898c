//! Tests of the wind: the Dryden realisation's amplitudes and spectrum, seeds, the phasor
//! stepper against exact evaluation, the time-domain standard deviation, zero wind, the
//! along-path rate, the gust moment and validation.

use super::*;
use crate::error::SimError;
use crate::{Mat3, Vec3};

fn dryden(seed: u64) -> DrydenConfig {
    DrydenConfig {
        sigma_m_s: [0.9, 1.3, 0.5],
        length_m: [533.0, 400.0, 300.0],
        v_ref_m_s: 10.0,
        seed,
        n_per_axis: 64,
        band_v_per_l: [1e-2, 1e2],
        hull_length_m: HULL_LENGTH_M,
    }
}

fn mean() -> Vec3 {
    Vec3::new(3.0, 4.0, 0.5)
}

/// Scales for relative errors: `sum |a|` and `sum |a omega|` (bounds of |w| and |wdot|).
fn scales(set: &SinusoidSet) -> (f64, f64) {
    set.terms().iter().fold((0.0, 0.0), |(s, sd), t| {
        (
            s + t.amplitude_m_s.abs(),
            sd + (t.amplitude_m_s * t.omega_rad_s).abs(),
        )
    })
}

fn close(a: &TurbSample, b: &TurbSample, scale: (f64, f64), tol: f64) -> bool {
    (a.w_m_s - b.w_m_s).amax() <= tol * scale.0
        && (a.wdot_m_s2 - b.wdot_m_s2).amax() <= tol * scale.1
}

#[test]
fn stepper_agrees_with_exact_evaluation_over_a_long_run() {
    let cfg = DrydenConfig {
        n_per_axis: 16,
        ..dryden(3)
    };
    let set = cfg.realise(&mean());
    let sc = scales(&set);
    let hh = 5e-4;
    let n: u64 = if cfg!(debug_assertions) {
        200_000
    } else {
        1_000_000
    };
    let mut st = TurbulenceStepper::new(&set, 2.0, hh, DEFAULT_RESYNC_EVERY).unwrap();
    assert!(close(&st.current(), &set.eval(2.0), sc, 1e-15));
    let mut worst: f64 = 0.0;
    for i in 1..=n {
        let s = st.advance();
        if i % 997 == 0 || i == n || i % 1024 == 1023 {
            let t = 2.0 + i as f64 * hh;
            assert_eq!(st.time_s(), t);
            let e = set.eval(t);
            worst = worst.max((s.w_m_s - e.w_m_s).amax() / sc.0);
            worst = worst.max((s.wdot_m_s2 - e.wdot_m_s2).amax() / sc.1);
        }
    }
    eprintln!("stepper vs exact over {n} half steps: worst relative difference {worst:e}");
    assert!(worst < 1e-12, "worst relative difference {worst:e}");
    // Without re-synchronisation the rotation's round-off accumulates (still small here).
    let mut free = TurbulenceStepper::new(&set, 2.0, hh, u64::MAX).unwrap();
    for _ in 0..n {
        free.advance();
    }
    assert!(close(&free.current(), &set.eval(free.time_s()), sc, 1e-9));
    // advance2 and reset.
    let mut a = TurbulenceStepper::new(&set, 0.0, hh, DEFAULT_RESYNC_EVERY).unwrap();
    let (h1, f1) = a.advance2();
    assert!(close(&h1, &set.eval(hh), sc, 1e-15) && close(&f1, &set.eval(2.0 * hh), sc, 1e-15));
    a.reset(10.0);
    assert_eq!(a.index(), 0);
    assert!(close(&a.current(), &set.eval(10.0), sc, 1e-15));
}

#[test]
fn same_wind_at_dt_and_dt_over_two() {
    let set = dryden(9).realise(&mean());
    let sc = scales(&set);
    let hh = 1e-3;
    let mut coarse = TurbulenceStepper::new(&set, 0.0, hh, DEFAULT_RESYNC_EVERY).unwrap();
    let mut fine = TurbulenceStepper::new(&set, 0.0, hh / 2.0, DEFAULT_RESYNC_EVERY).unwrap();
    for i in 1..=20_000u64 {
        let c = coarse.advance();
        fine.advance();
        let f = fine.advance();
        if i % 101 == 0 {
            assert!(close(&c, &f, sc, 1e-12), "half step {i}");
        }
    }
}

#[test]
fn zero_wind_is_exactly_zero() {
    let still = Wind::new(&WindConfig::default()).unwrap();
    assert!(still.is_still_air() && still.turbulence().is_none());
    assert!(still.stepper(0.0, 1e-3).unwrap().is_none());
    let zero_turb = Wind::new(&WindConfig {
        turbulence: Turbulence::Dryden(DrydenConfig {
            sigma_m_s: [0.0; 3],
            ..dryden(1)
        }),
        ..WindConfig::default()
    })
    .unwrap();
    let no_terms = Wind::new(&WindConfig {
        turbulence: Turbulence::Sinusoids(vec![]),
        ..WindConfig::default()
    })
    .unwrap();
    for w in [&still, &zero_turb, &no_terms] {
        assert!(w.is_still_air());
        for t in [0.0, 1.5, 1e4] {
            let turb = w.turbulence_at(t);
            for zeta in [
                Vec3::new(1.0, 2.0, -20000.0),
                Vec3::new(-5.0, 3.0, -19000.0),
            ] {
                assert_eq!(w.velocity(&turb, &zeta), Vec3::zeros());
                assert_eq!(w.rate(&turb, &Vec3::new(3.0, -1.0, -2.0)), Vec3::zeros());
            }
        }
    }
}

/// `wdot` against a 4th-order central difference of `w(t, zeta(t))` along a climbing path.
#[test]
fn rate_is_the_derivative_along_the_path() {
    let terms = vec![
        Sinusoid {
            axis: 0,
            amplitude_m_s: 1.2,
            omega_rad_s: 0.3,
            phase_rad: 0.1,
        },
        Sinusoid {
            axis: 2,
            amplitude_m_s: -0.4,
            omega_rad_s: 1.7,
            phase_rad: 2.0,
        },
    ];
    for turbulence in [Turbulence::Sinusoids(terms), Turbulence::Dryden(dryden(2))] {
        let wind = Wind::new(&WindConfig {
            mean_m_s: mean(),
            shear_per_m: Vec3::new(2e-3, -1e-3, 5e-4),
            h_ref_m: 19_990.0,
            turbulence,
        })
        .unwrap();
        let (z0, v) = (Vec3::new(10.0, -3.0, -20_000.0), Vec3::new(4.0, 1.0, -2.0));
        let w_at = |t: f64| wind.velocity(&wind.turbulence_at(t), &(z0 + v * t));
        for t in [0.0, 3.3, 47.0] {
            let h = 1e-3;
            let fd = (w_at(t - 2.0 * h) - w_at(t + 2.0 * h) + (w_at(t + h) - w_at(t - h)) * 8.0)
                / (12.0 * h);
            let rate = wind.rate(&wind.turbulence_at(t), &v);
            assert!((rate - fd).norm() < 1e-9, "t = {t}: {rate} vs {fd}");
        }
        // Shear: 10 m above h_ref plus the mean.
        let w = wind.velocity(&TurbSample::default(), &Vec3::new(0.0, 0.0, -20_000.0));
        assert!((w - (mean() + Vec3::new(2e-3, -1e-3, 5e-4) * 10.0)).norm() < 1e-12);
    }
}

#[test]
fn gust_moment_is_minus_m_r_g_cross_a_w() {
    let (mx, mz) = (2.8e5, 8.4e5);
    // Wind accelerating downwards, body level: G_w = [0, m x_g a, 0; 0, 0, 0].
    let g = gust_moment(mx, mz, &Mat3::identity(), &Vec3::new(0.0, 0.0, 0.5));
    assert_eq!(g.as_slice(), &[0.0, mx * 0.5, 0.0, 0.0, 0.0, 0.0]);
    let r_g = *nalgebra::Rotation3::from_euler_angles(0.1, -0.2, 0.7).matrix();
    let wdot = Vec3::new(0.3, -0.7, 0.2);
    let g = gust_moment(mx, mz, &r_g, &wdot);
    let a_w = r_g.transpose() * wdot;
    let want = -Vec3::new(mx, 0.0, mz).cross(&a_w);
    assert!((g.fixed_rows::<3>(0) - want).norm() < 1e-9 * want.norm());
    assert_eq!(g.fixed_rows::<3>(3), Vec3::zeros());
    assert_eq!(
        gust_moment(mx, mz, &r_g, &Vec3::zeros()),
        crate::Vec6::zeros()
    );
}

fn param_of(r: Result<Wind, SimError>) -> String {
    match r {
        Err(SimError::Config { param, .. }) => param,
        other => panic!("expected a configuration error, got {other:?}"),
    }
}

#[test]
fn validation_names_the_parameter() {
    let with = |d: DrydenConfig| WindConfig {
        turbulence: Turbulence::Dryden(d),
        ..WindConfig::default()
    };
    let d = dryden(0);
    let cases: Vec<(WindConfig, &str)> = vec![
        (
            with(DrydenConfig {
                sigma_m_s: [0.9, -0.1, 0.9],
                ..d
            }),
            "wind.turbulence.sigma_m_s[1]",
        ),
        (
            with(DrydenConfig {
                sigma_m_s: [f64::NAN, 0.9, 0.9],
                ..d
            }),
            "wind.turbulence.sigma_m_s[0]",
        ),
        (
            with(DrydenConfig {
                length_m: [533.0, 533.0, 0.0],
                ..d
            }),
            "wind.turbulence.length_m[2]",
        ),
        (
            with(DrydenConfig {
                v_ref_m_s: -1.0,
                ..d
            }),
            "wind.turbulence.v_ref_m_s",
        ),
        (
            with(DrydenConfig { n_per_axis: 0, ..d }),
            "wind.turbulence.n_per_axis",
        ),
        (
            with(DrydenConfig {
                band_v_per_l: [1.0, 0.5],
                ..d
            }),
            "wind.turbulence.band_v_per_l",
        ),
        (
            with(DrydenConfig {
                band_v_per_l: [0.0, 0.5],
                ..d
            }),
            "wind.turbulence.band_v_per_l",
        ),
        (
            with(DrydenConfig {
                hull_length_m: -1.0,
                ..d
            }),
            "wind.turbulence.hull_length_m",
        ),
        (
            with(DrydenConfig {
                hull_length_m: f64::INFINITY,
                ..d
            }),
            "wind.turbulence.hull_length_m",
        ),
        (
            // The hull's cut, 2 pi 10 / 1e6 = 6.3e-5 rad/s, below the band's lower end on the
            // w axis (1e-2 10 / 300 = 3.3e-4 rad/s).
            with(DrydenConfig {
                hull_length_m: 1e6,
                ..d
            }),
            "wind.turbulence.hull_length_m",
        ),
        (
            WindConfig {
                mean_m_s: Vec3::new(0.0, f64::NAN, 0.0),
                ..WindConfig::default()
            },
            "wind.mean_m_s[1]",
        ),
        (
            WindConfig {
                shear_per_m: Vec3::new(0.0, 0.0, f64::INFINITY),
                ..WindConfig::default()
            },
            "wind.shear_per_m[2]",
        ),
        (
            WindConfig {
                h_ref_m: f64::NAN,
                ..WindConfig::default()
            },
            "wind.h_ref_m",
        ),
        (
            WindConfig {
                turbulence: Turbulence::Sinusoids(vec![Sinusoid {
                    axis: 3,
                    amplitude_m_s: 1.0,
                    omega_rad_s: 1.0,
                    phase_rad: 0.0,
                }]),
                ..WindConfig::default()
            },
            "wind.turbulence.terms[0].axis",
        ),
        (
            WindConfig {
                turbulence: Turbulence::Sinusoids(vec![
                    Sinusoid {
                        axis: 0,
                        amplitude_m_s: 1.0,
                        omega_rad_s: 1.0,
                        phase_rad: 0.0,
                    },
                    Sinusoid {
                        axis: 1,
                        amplitude_m_s: f64::NAN,
                        omega_rad_s: 1.0,
                        phase_rad: 0.0,
                    },
                ]),
                ..WindConfig::default()
            },
            "wind.turbulence.terms[1].amplitude_m_s",
        ),
    ];
    for (cfg, name) in cases {
        assert_eq!(param_of(Wind::new(&cfg)), name);
    }
    let set = dryden(0).realise(&mean());
    assert!(TurbulenceStepper::new(&set, 0.0, 0.0, 8).is_err());
    assert!(TurbulenceStepper::new(&set, 0.0, 1e-3, 0).is_err());
}
