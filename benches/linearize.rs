//! Criterion benchmark of the plant's exact Jacobian (`cargo bench --bench linearize`):
//! one plant right-hand side (`environment::plant_rhs::plant_rhs`, the hot loop's f64/lane
//! composition), the generic plant's f64 instantiation (`linearize::rhs_f64`) and one
//! dual-number Jacobian (`linearize::plant_jacobian`: `f`, `A` 12 x 12 and `B` 12 x 6 in one
//! evaluation with 18 partials), in still air and in the stratosphere's wind (mean, shear,
//! Dryden turbulence), at a state of steady flight at 8 m/s; the Jacobian in the machine's
//! build (AVX2 where the CPU has it, as `plant_jacobian` picks) and in the baseline (SSE2)
//! build. The ratios Jacobian / right-hand side are printed at the end (target <= 10x,
//! docs/performance.md).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};

use stratotrack::dynamics::Plant;
use stratotrack::environment::plant_rhs::plant_rhs;
use stratotrack::environment::{DrydenConfig, Environment, StillAir, Turbulence, Wind, WindConfig};
use stratotrack::linearize::{plant_jacobian, plant_jacobian_in, rhs_f64, GenericPlant};
use stratotrack::params::AirshipParams;
use stratotrack::simd::isa::Baseline;
use stratotrack::{Vec3, Vec6};

fn mean_ns(c: &mut Criterion, name: &str, mut f: impl FnMut()) -> f64 {
    let mut ns = 0.0;
    c.bench_function(name, |b| {
        b.iter_custom(|iters| {
            let t0 = std::time::Instant::now();
            for _ in 0..iters {
                f();
            }
            let d = t0.elapsed();
            ns = d.as_nanos() as f64 / iters as f64;
            d
        })
    });
    ns
}

fn bench(c: &mut Criterion) {
    let prm = AirshipParams {
        x_g_m: 0.0,
        ..AirshipParams::default()
    };
    let plant = Plant::new(prm, prm, false).unwrap();
    let wind = Wind::new(&WindConfig {
        mean_m_s: Vec3::new(0.0, 3.0, 0.0),
        shear_per_m: Vec3::new(0.0, 2e-3, 0.0),
        h_ref_m: 20_000.0,
        turbulence: Turbulence::Dryden(DrydenConfig::stratosphere(8.0)),
    })
    .unwrap();
    let x = Vec6::new(0.01, 0.02, 0.3, 100.0, -50.0, -20_000.0);
    let y = Vec6::new(0.001, -0.002, 0.003, 8.0, 0.2, 0.1);
    let u = Vec6::new(2.1e3, 3.8e3, 100.0, -50.0, 0.05, 0.165);
    let t = 12.5;
    let still = GenericPlant::new(&plant, None, t);
    let windy = GenericPlant::new(&plant, Some(&wind), t);
    let stage = wind.stage_at(t);
    let mut out = [0.0; 4];
    out[0] = mean_ns(c, "plant_rhs_still_air", || {
        black_box(plant_rhs(
            &plant,
            &StillAir,
            &(),
            black_box(&x),
            black_box(&y),
            black_box(&u),
        ));
    });
    out[1] = mean_ns(c, "plant_jacobian_still_air", || {
        black_box(plant_jacobian(
            &still,
            black_box(&x),
            black_box(&y),
            black_box(&u),
        ));
    });
    out[2] = mean_ns(c, "plant_rhs_wind", || {
        black_box(plant_rhs(
            &plant,
            &wind,
            &stage,
            black_box(&x),
            black_box(&y),
            black_box(&u),
        ));
    });
    out[3] = mean_ns(c, "plant_jacobian_wind", || {
        black_box(plant_jacobian(
            &windy,
            black_box(&x),
            black_box(&y),
            black_box(&u),
        ));
    });
    let baseline = mean_ns(c, "plant_jacobian_still_air_baseline_build", || {
        black_box(plant_jacobian_in(
            Baseline,
            &still,
            black_box(&x),
            black_box(&y),
            black_box(&u),
        ));
    });
    let generic = mean_ns(c, "generic_rhs_f64_still_air", || {
        black_box(rhs_f64(&still, black_box(&x), black_box(&y), black_box(&u)));
    });
    println!(
        "criterion (one after the other): still air rhs {:.1} ns, generic f64 rhs {:.1} ns, jacobian {:.1} ns, baseline-build jacobian {:.1} ns; wind rhs {:.1} ns, jacobian {:.1} ns",
        out[0], generic, out[1], baseline, out[2], out[3]
    );
    // The ratios, alternated: on a shared machine the load changes between criterion's
    // benchmarks (and within them), so each short round times every function back to back;
    // reported: the ratio of the best times over the rounds (the least disturbed) and the
    // median of the per-round ratios.
    let rounds = 301;
    let mut best = [f64::INFINITY; 5];
    let mut ratios: Vec<Vec<f64>> = (0..3).map(|_| Vec::with_capacity(rounds)).collect();
    let time = |f: &mut dyn FnMut(), n: usize| {
        let t0 = std::time::Instant::now();
        for _ in 0..n {
            f();
        }
        t0.elapsed().as_secs_f64() * 1e9 / n as f64
    };
    for _ in 0..rounds {
        let t = [
            time(
                &mut || {
                    black_box(plant_rhs(
                        &plant,
                        &StillAir,
                        &(),
                        black_box(&x),
                        black_box(&y),
                        black_box(&u),
                    ));
                },
                2_000,
            ),
            time(
                &mut || {
                    black_box(plant_jacobian(
                        &still,
                        black_box(&x),
                        black_box(&y),
                        black_box(&u),
                    ));
                },
                200,
            ),
            time(
                &mut || {
                    black_box(plant_jacobian_in(
                        Baseline,
                        &still,
                        black_box(&x),
                        black_box(&y),
                        black_box(&u),
                    ));
                },
                200,
            ),
            time(
                &mut || {
                    black_box(plant_rhs(
                        &plant,
                        &wind,
                        &stage,
                        black_box(&x),
                        black_box(&y),
                        black_box(&u),
                    ));
                },
                2_000,
            ),
            time(
                &mut || {
                    black_box(plant_jacobian(
                        &windy,
                        black_box(&x),
                        black_box(&y),
                        black_box(&u),
                    ));
                },
                200,
            ),
        ];
        for (b, v) in best.iter_mut().zip(t) {
            *b = b.min(v);
        }
        ratios[0].push(t[1] / t[0]);
        ratios[1].push(t[2] / t[0]);
        ratios[2].push(t[4] / t[3]);
    }
    for r in ratios.iter_mut() {
        r.sort_by(|a, b| a.partial_cmp(b).unwrap());
    }
    println!(
        "alternated, {rounds} rounds, best times: still-air rhs {:.1} ns, jacobian {:.1} ns (baseline build {:.1} ns); wind rhs {:.1} ns, jacobian {:.1} ns",
        best[0], best[1], best[2], best[3], best[4]
    );
    let names = [
        "still air (machine build)",
        "still air (baseline build)",
        "wind (machine build)",
    ];
    let pairs = [(1, 0), (2, 0), (4, 3)];
    for ((name, (j, r)), rs) in names.iter().zip(pairs).zip(&ratios) {
        println!(
            "  jacobian / rhs, {name}: {:.2}x of the best times; per-round median {:.2}x (quartiles {:.2}-{:.2}x)",
            best[j] / best[r],
            rs[rounds / 2],
            rs[rounds / 4],
            rs[3 * rounds / 4]
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
