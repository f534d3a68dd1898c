//! Criterion benchmarks of the realism building blocks per RK4 step
//! (`cargo bench --bench wind`), in the baseline build and compiled for AVX2 (as the
//! simulator's AVX2 step loop would inline them):
//!
//! * `turbulence_step`: the Dryden turbulence (stratosphere defaults, N = 64 per axis, 192
//!   sinusoids) advanced by the phasor stepper to `t + h/2` and `t + h` (two half steps);
//! * `wind_stages`: four stages of `Wind::velocity`, `Wind::rate` and `gust_moment`;
//! * `actuator_stages`: four stages of `Actuators::eval` with every limit set and every channel
//!   lagged and rate limited (the most expensive configuration: `hypot`, `atan2`, `sin_cos`);
//! * `all`: the three together, the whole cost these blocks add to one RK4 step;
//! * `turbulence_exact`: one exact evaluation (192 `sin_cos`), for comparison.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};

use stratotrack::actuation::{ActuatorConfig, Actuators, ChannelDynamics, VectoringRange};
use stratotrack::environment::{
    gust_moment, DrydenConfig, TurbSample, Turbulence, TurbulenceStepper, Wind, WindConfig,
};
use stratotrack::simd::avx2_enabled;
use stratotrack::{Mat3, Vec3, Vec6};

const DT: f64 = 0.01;

fn wind() -> Wind {
    Wind::new(&WindConfig {
        mean_m_s: Vec3::new(3.0, 4.0, 0.0),
        shear_per_m: Vec3::new(1e-3, 0.0, 0.0),
        h_ref_m: 20_000.0,
        turbulence: Turbulence::Dryden(DrydenConfig::stratosphere(12.0)),
    })
    .unwrap()
}

fn actuators() -> Actuators {
    let lag = |tau: f64, r: f64| ChannelDynamics {
        lag_s: Some(tau),
        rate: Some(r),
    };
    Actuators::new(ActuatorConfig {
        thrust_max_n: Some(2000.0),
        vectoring: VectoringRange::Arc {
            min_rad: -1.6,
            max_rad: 1.6,
        },
        rudder_max_rad: Some(0.44),
        elevator_max_rad: Some(0.44),
        thrust: lag(2.0, 500.0),
        vectoring_dynamics: lag(1.0, 0.5),
        rudder: lag(0.5, 0.35),
        elevator: lag(0.5, 0.35),
        ..ActuatorConfig::default()
    })
    .unwrap()
}

struct Blocks {
    wind: Wind,
    act: Actuators,
    r_g: Mat3,
}

#[inline(always)]
fn turbulence_step(st: &mut TurbulenceStepper) -> (TurbSample, TurbSample) {
    st.advance2()
}

#[inline(always)]
fn wind_stages(b: &Blocks, turb: &[TurbSample; 3], zeta: &Vec3, zetadot: &Vec3) -> Vec6 {
    let mut acc = Vec6::zeros();
    for (k, tb) in [turb[0], turb[1], turb[1], turb[2]].iter().enumerate() {
        let z = zeta + zetadot * (k as f64 * 1e-3);
        let w = b.wind.velocity(tb, &z);
        let wdot = b.wind.rate(tb, zetadot);
        acc += gust_moment(2.8e5, 8.4e5, &b.r_g, &wdot);
        acc[3] += w.x;
    }
    acc
}

#[inline(always)]
fn actuator_stages(b: &Blocks, u: &Vec6, lag: &[f64; 6]) -> (Vec6, [f64; 6]) {
    let mut acc = Vec6::zeros();
    let mut d = [0.0; 6];
    let mut dsum = [0.0; 6];
    for k in 0..4 {
        let uk = u * (1.0 + 1e-3 * k as f64);
        let (ua, _) = b.act.eval(&uk, lag, &mut d);
        acc += ua;
        for j in 0..6 {
            dsum[j] += d[j];
        }
    }
    (acc, dsum)
}

#[inline(always)]
fn all(
    b: &Blocks,
    st: &mut TurbulenceStepper,
    zeta: &Vec3,
    zetadot: &Vec3,
    u: &Vec6,
    lag: &[f64; 6],
) -> (Vec6, Vec6, [f64; 6]) {
    let t0 = st.current();
    let (h, f) = turbulence_step(st);
    let g = wind_stages(b, &[t0, h, f], zeta, zetadot);
    let (ua, d) = actuator_stages(b, u, lag);
    (g, ua, d)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn turbulence_step_avx2(st: &mut TurbulenceStepper) -> (TurbSample, TurbSample) {
    turbulence_step(st)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn wind_stages_avx2(b: &Blocks, turb: &[TurbSample; 3], zeta: &Vec3, zetadot: &Vec3) -> Vec6 {
    wind_stages(b, turb, zeta, zetadot)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn actuator_stages_avx2(b: &Blocks, u: &Vec6, lag: &[f64; 6]) -> (Vec6, [f64; 6]) {
    actuator_stages(b, u, lag)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn all_avx2(
    b: &Blocks,
    st: &mut TurbulenceStepper,
    zeta: &Vec3,
    zetadot: &Vec3,
    u: &Vec6,
    lag: &[f64; 6],
) -> (Vec6, Vec6, [f64; 6]) {
    all(b, st, zeta, zetadot, u, lag)
}

fn bench(c: &mut Criterion) {
    let b = Blocks {
        wind: wind(),
        act: actuators(),
        r_g: *nalgebra::Rotation3::from_euler_angles(0.02, -0.05, 0.7).matrix(),
    };
    let mut st = b.wind.stepper(0.0, 0.5 * DT).unwrap().unwrap();
    let zeta = Vec3::new(100.0, -50.0, -20_010.0);
    let zetadot = Vec3::new(8.0, 6.0, -0.5);
    // A command that saturates some channels, and lag states near it.
    let u = Vec6::new(1500.0, 2500.0, 300.0, -900.0, 0.3, -0.6);
    let lag = [1400.0, 1900.0, 0.25, -0.4, 0.28, -0.42];
    let turb = [st.current(), st.current(), st.current()];

    let mut g = c.benchmark_group("realism_per_rk4_step");
    g.warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    let avx = avx2_enabled();
    for build in ["baseline", "avx2"] {
        if build == "avx2" && !avx {
            continue;
        }
        let use_avx = build == "avx2";
        g.bench_function(format!("turbulence_step_{build}"), |bch| {
            bch.iter(|| {
                #[cfg(target_arch = "x86_64")]
                if use_avx {
                    // SAFETY: the CPU has AVX2.
                    return black_box(unsafe { turbulence_step_avx2(&mut st) });
                }
                black_box(turbulence_step(&mut st))
            })
        });
        g.bench_function(format!("wind_stages_{build}"), |bch| {
            bch.iter(|| {
                let (t, z, zd) = (black_box(&turb), black_box(&zeta), black_box(&zetadot));
                #[cfg(target_arch = "x86_64")]
                if use_avx {
                    // SAFETY: the CPU has AVX2.
                    return black_box(unsafe { wind_stages_avx2(&b, t, z, zd) });
                }
                black_box(wind_stages(&b, t, z, zd))
            })
        });
        g.bench_function(format!("actuator_stages_{build}"), |bch| {
            bch.iter(|| {
                let (uu, l) = (black_box(&u), black_box(&lag));
                #[cfg(target_arch = "x86_64")]
                if use_avx {
                    // SAFETY: the CPU has AVX2.
                    return black_box(unsafe { actuator_stages_avx2(&b, uu, l) });
                }
                black_box(actuator_stages(&b, uu, l))
            })
        });
        g.bench_function(format!("all_{build}"), |bch| {
            bch.iter(|| {
                let (z, zd, uu, l) = (
                    black_box(&zeta),
                    black_box(&zetadot),
                    black_box(&u),
                    black_box(&lag),
                );
                #[cfg(target_arch = "x86_64")]
                if use_avx {
                    // SAFETY: the CPU has AVX2.
                    return black_box(unsafe { all_avx2(&b, &mut st, z, zd, uu, l) });
                }
                black_box(all(&b, &mut st, z, zd, uu, l))
            })
        });
    }
    let set = b.wind.turbulence().unwrap().clone();
    g.bench_function("turbulence_exact", |bch| {
        bch.iter(|| black_box(set.eval(black_box(1234.5))))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
