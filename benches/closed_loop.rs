//! Criterion benchmarks of the closed loop (`cargo bench --bench closed_loop`).
//!
//! For the adaptive loop (80 states in the documented layout of docs/model.md section 1.1, integrated as `ADAPTIVE_N`, gain set A),
//! the PID loop in acceleration mode (18 states) and the certainty-equivalence loop (20 states,
//! the tuned preset `CeGains::TUNED`), on the paper's helix scenario:
//! * `rhs_avx2` (`rhs_baseline` on a CPU without AVX2): one right-hand-side evaluation
//!   (`ClosedLoop::rhs`) at a paper state (t = 5 s of the paper run, after the initial
//!   transient, with the reference at that time), in the build the simulator runs;
//! * `rk4_step_avx2` / `rk4_step_baseline`: one RK4 step including the two reference
//!   evaluations it needs (`t + dt/2`, `t + dt`; the `t` evaluation is reused from the previous
//!   step, as in the simulator), compiled for AVX2 and for the baseline x86-64 instruction set
//!   (`simulator::rk4_step_in`; the simulator picks the first where the CPU has it; the results
//!   are bit-identical);
//! * `paper_100s`: the full paper scenario, 100 s at dt = 1e-3 s (1e5 steps), record_every = 100,
//!   through `Simulator::run`. After it, the real-time factor (simulated seconds per wall second)
//!   and the cost per RK4 step are printed from the criterion measurements themselves.
//!
//! Total run time is kept to about a minute (small sample size for the long runs).

use std::cell::Cell;
use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode, Throughput};
use nalgebra::SVector;

use stratotrack::control::{
    AdaptiveController, AdaptiveGains, CeController, CeGains, PidController, PidGains, PidMode,
};
use stratotrack::environment::{DrydenConfig, Turbulence, Wind, WindConfig};
use stratotrack::integrator::Rk4Work;
use stratotrack::reference::{ReferenceGenerator, XRef};
use stratotrack::scenario::{ControllerConfig, Scenario};
use stratotrack::simd::avx2_enabled;
use stratotrack::simd::isa::{Avx2, Baseline, Isa};
use stratotrack::simulator::{
    rk4_step_in, AdaptiveLoop, CeLoop, ClosedLoop, Ideal, Loop, PidLoop, Plant, RunConfig,
    Simulator, StageCtx, StillAir, ADAPTIVE_N, CE_N, PID_N,
};
use stratotrack::Vec3;

/// The stage context of a still-air loop at `t_s`.
fn ctx(t_s: f64, xref: XRef) -> StageCtx<()> {
    StageCtx { t_s, xref, env: () }
}

const DT: f64 = 1e-3;
const T_STATE: f64 = 5.0;
const T_FINAL: f64 = 100.0;

fn adaptive_scenario() -> Scenario {
    Scenario::paper(ControllerConfig::Adaptive(AdaptiveGains::PAPER_A))
}

fn pid_scenario() -> Scenario {
    Scenario::paper(ControllerConfig::Pid(PidGains::paper(
        PidMode::Acceleration,
    )))
}

/// RK4 step of the closed loop from `t` with the reference `d` at `t`, exactly as the simulator
/// does it, in build `isa` (`simulator::rk4_step_in`: the step compiled for the build, the
/// reference evaluated at `t + dt/2` and `t + dt` in one call, psi_c on the branch nearest
/// psi_c(t)); returns the new state and the reference at `t + dt`.
#[inline(always)]
fn step<const N: usize, L: ClosedLoop<N, Env = StillAir>, I: Isa>(
    isa: I,
    l: &L,
    refgen: &ReferenceGenerator,
    t: f64,
    s: &mut SVector<f64, N>,
    d: &XRef,
    work: &mut Rk4Work<N>,
) -> XRef {
    rk4_step_in(isa, l, refgen, t, DT, s, d, work).unwrap()
}

/// The build the simulator runs: AVX2 where the CPU has it, the baseline otherwise.
#[inline(always)]
fn step_dispatch<const N: usize, L: ClosedLoop<N, Env = StillAir>>(
    l: &L,
    refgen: &ReferenceGenerator,
    t: f64,
    s: &mut SVector<f64, N>,
    d: &XRef,
    work: &mut Rk4Work<N>,
) -> XRef {
    match Avx2::detect().filter(|_| avx2_enabled()) {
        Some(isa) => step(isa, l, refgen, t, s, d, work),
        None => step(Baseline, l, refgen, t, s, d, work),
    }
}

/// The integrated closed-loop state and the reference at `T_STATE` of the paper run, obtained
/// through the `ClosedLoop` trait (so the bench does not depend on the internal state layout)
/// and checked against the simulator's own trajectory.
fn paper_state<const N: usize, L: ClosedLoop<N, Env = StillAir>>(
    l: &L,
    scn: &Scenario,
) -> (SVector<f64, N>, XRef, ReferenceGenerator) {
    let sim = Simulator::new(scn.clone()).expect("paper scenario");
    let refgen = sim.reference().clone();
    let (x0, y0) = (scn.initial.x(), scn.initial.y());
    let mut d = refgen.eval_x(0.0, x0[2]).unwrap();
    let mut s = l.initial_state(&x0, &y0, &ctx(0.0, d)).unwrap();
    let n = (T_STATE / DT).round() as usize;
    let mut work = Rk4Work::default();
    for k in 0..n {
        d = step_dispatch(l, &refgen, k as f64 * DT, &mut s, &d, &mut work);
    }
    let st = sim
        .trajectory_states(&RunConfig {
            t_final_s: T_STATE,
            dt_s: DT,
            record_every: 1,
        })
        .expect("paper run");
    let want = st.last().unwrap();
    for i in 0..12 {
        assert!(
            (s[i] - want[i]).abs() <= 1e-9 * want[i].abs().max(1.0),
            "bench loop differs from the simulator at state {i}"
        );
    }
    (s, d, refgen)
}

fn bench_loop<const N: usize, L: ClosedLoop<N, Env = StillAir>>(
    c: &mut Criterion,
    name: &str,
    l: &L,
    scn: Scenario,
) {
    let (s, d, refgen) = paper_state(l, &scn);
    let mut g = c.benchmark_group(name);
    g.warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));

    // The build the simulator runs (AVX2 where available), then the baseline build of the step.
    let build = if avx2_enabled() { "avx2" } else { "baseline" };
    let mut ds = SVector::<f64, N>::zeros();
    g.bench_function(format!("rhs_{build}"), |b| {
        b.iter(|| {
            if avx2_enabled() {
                l.rhs::<Avx2>(black_box(&ctx(T_STATE, d)), black_box(&s), &mut ds)
                    .unwrap();
            } else {
                l.rhs::<Baseline>(black_box(&ctx(T_STATE, d)), black_box(&s), &mut ds)
                    .unwrap();
            }
            black_box(&ds);
        })
    });

    let mut work = Rk4Work::default();
    let mut bench_step = |id: String, f: &dyn Fn(&mut SVector<f64, N>, &mut Rk4Work<N>) -> XRef| {
        g.bench_function(id, |b| {
            b.iter(|| {
                // From the same state every time (the copy of the state is part of the figure).
                let mut s1 = black_box(s);
                let d1 = f(&mut s1, &mut work);
                black_box((&s1, &d1));
            })
        });
    };
    bench_step(format!("rk4_step_{build}"), &|s1, w| {
        step_dispatch(l, &refgen, black_box(T_STATE), s1, black_box(&d), w)
    });
    if build == "avx2" {
        bench_step("rk4_step_baseline".into(), &|s1, w| {
            step(
                Baseline,
                l,
                &refgen,
                black_box(T_STATE),
                s1,
                black_box(&d),
                w,
            )
        });
    }

    // The full run: 10 samples (the minimum criterion accepts), flat sampling (the same number
    // of runs per sample), so the group stays at ~6 s per loop.
    let sim = Simulator::new(scn).expect("paper scenario");
    let cfg = RunConfig {
        t_final_s: T_FINAL,
        dt_s: DT,
        record_every: 100,
    };
    let n_steps = (T_FINAL / DT).round() as u64;
    let total = Cell::new((Duration::ZERO, 0u64));
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(6));
    g.throughput(Throughput::Elements(n_steps));
    g.bench_function("paper_100s", |b| {
        b.iter_custom(|iters| {
            let start = Instant::now();
            for _ in 0..iters {
                let r = sim.run(black_box(&cfg));
                assert!(r.error.is_none(), "{:?}", r.error);
                black_box(r.record.n);
            }
            let el = start.elapsed();
            let (d0, n0) = total.get();
            total.set((d0 + el, n0 + iters));
            el
        })
    });
    g.finish();
    let (dur, iters) = total.get();
    let per_run = dur.as_secs_f64() / iters as f64;
    println!(
        "{name}: paper scenario {T_FINAL} s at dt = {DT} s: {per_run:.4} s wall per run (mean of {iters} runs incl. warm-up), real-time factor {:.0}x, {:.3} us per RK4 step (incl. recording every 100 steps)",
        T_FINAL / per_run,
        per_run / n_steps as f64 * 1e6
    );
}

fn benches(c: &mut Criterion) {
    let scn = adaptive_scenario();
    let ControllerConfig::Adaptive(gains) = scn.controller else {
        unreachable!()
    };
    let plant = Plant::new(scn.plant, scn.model, scn.munk).unwrap();
    let theta_hat0 = scn.theta_hat0;
    let l: AdaptiveLoop = Loop::new(
        plant,
        AdaptiveController { gains, theta_hat0 },
        Ideal,
        StillAir,
    );
    bench_loop::<ADAPTIVE_N, _>(c, "adaptive_A", &l, scn);

    let scn = pid_scenario();
    let ControllerConfig::Pid(gains) = scn.controller else {
        unreachable!()
    };
    let plant = Plant::new(scn.plant, scn.model, scn.munk).unwrap();
    let l: PidLoop = Loop::new(
        plant,
        PidController::new(gains, scn.theta_hat0),
        Ideal,
        StillAir,
    );
    bench_loop::<PID_N, _>(c, "pid_acceleration", &l, scn);

    let scn = Scenario::paper(ControllerConfig::Ce(CeGains::TUNED));
    let plant = Plant::new(scn.plant, scn.model, scn.munk).unwrap();
    let l: CeLoop = Loop::new(
        plant,
        CeController::new(CeGains::TUNED, scn.theta_hat0).unwrap(),
        Ideal,
        StillAir,
    );
    bench_loop::<CE_N, _>(c, "ce_tuned", &l, scn);
}

/// The stratosphere scenario's wind with `n_per_axis` Dryden frequencies per axis (its default
/// is 64; 0: no turbulence).
fn stratosphere_wind(n_per_axis: usize) -> Wind {
    let turbulence = if n_per_axis == 0 {
        Turbulence::None
    } else {
        Turbulence::Dryden(DrydenConfig {
            n_per_axis,
            ..DrydenConfig::stratosphere(8.0)
        })
    };
    Wind::new(&WindConfig {
        mean_m_s: Vec3::new(0.0, 3.0, 0.0),
        shear_per_m: Vec3::new(0.0, 2.0e-3, 0.0),
        h_ref_m: 20_000.0,
        turbulence,
    })
    .unwrap()
}

/// The cost of realism: the "stratosphere" scenario (docs/model.md section 14; I&I, every
/// actuator channel lagged, wind with shear and Dryden turbulence) against the same scenario
/// with ideal actuators in still air, and its parts (the actuators alone, the mean wind and
/// shear alone, the wind with turbulence, the whole with 16 and 32 instead of 64 turbulence
/// frequencies per axis), 60 s simulated at dt = 0.02 s, one after the other in the same run;
/// prints each per-step cost and its ratio to the ideal loop's.
fn realism(c: &mut Criterion) {
    let gains = AdaptiveGains {
        k_p: 0.02,
        k_d: 0.4,
        k_z: 1.0,
        delta: 10.0,
    };
    let full = Scenario::stratosphere(ControllerConfig::Adaptive(gains), 0).unwrap();
    let with = |actuators: bool, n_per_axis: Option<usize>| Scenario {
        actuators: if actuators { full.actuators } else { None },
        wind: n_per_axis.map(stratosphere_wind),
        ..full.clone()
    };
    let cases = [
        ("ideal", with(false, None)),
        ("actuators", with(true, None)),
        ("mean_wind", with(false, Some(0))),
        ("wind_turbulence", with(false, Some(64))),
        ("actuators_wind_turbulence", full.clone()),
        ("actuators_wind_turbulence_n32", with(true, Some(32))),
        ("actuators_wind_turbulence_n16", with(true, Some(16))),
    ];
    let cfg = RunConfig {
        t_final_s: 60.0,
        dt_s: 0.02,
        record_every: 50,
    };
    let n_steps = (cfg.t_final_s / cfg.dt_s).round() as u64;
    let mut g = c.benchmark_group("realism");
    g.sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3))
        .throughput(Throughput::Elements(n_steps));
    let sims: Vec<_> = cases
        .into_iter()
        .map(|(name, scn)| (name, Simulator::new(scn).unwrap()))
        .collect();
    let mut per_step = Vec::new();
    for &(name, ref sim) in &sims {
        let total = Cell::new((Duration::ZERO, 0u64));
        g.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let start = Instant::now();
                for _ in 0..iters {
                    let r = sim.run(black_box(&cfg));
                    assert!(r.error.is_none(), "{:?}", r.error);
                }
                let el = start.elapsed();
                let (d0, n0) = total.get();
                total.set((d0 + el, n0 + iters));
                el
            })
        });
        let (d, it) = total.get();
        per_step.push((name, d.as_secs_f64() / (it * n_steps) as f64));
    }
    g.finish();
    // On a shared machine the load drifts between the groups above; runs alternated between
    // the cases, best of each, compare them under the same conditions.
    let mut best = vec![f64::INFINITY; sims.len()];
    for _ in 0..25 {
        for ((_, sim), b) in sims.iter().zip(&mut best) {
            let start = Instant::now();
            let r = sim.run(black_box(&cfg));
            assert!(r.error.is_none(), "{:?}", r.error);
            *b = b.min(start.elapsed().as_secs_f64() / n_steps as f64);
        }
    }
    println!(
        "realism: stratosphere scenario, cost per RK4 step and ratio to the ideal loop's \
         (mean over the criterion samples | best of 25 alternated runs):"
    );
    for ((name, t), b) in per_step.iter().zip(&best) {
        println!(
            "  {name:30} {:.3} us {:.2}x | {:.3} us {:.2}x",
            t * 1e6,
            t / per_step[0].1,
            b * 1e6,
            b / best[0]
        );
    }
}

criterion_group!(closed_loop, benches, realism);
criterion_main!(closed_loop);
