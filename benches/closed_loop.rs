//! Criterion benchmarks of the closed loop (`cargo bench --bench closed_loop`).
//!
//! For the adaptive loop (80 states, gain set A) and the PID loop in acceleration mode
//! (18 states), on the paper's helix scenario:
//! * `rhs`: one right-hand-side evaluation (`ClosedLoop::rhs`) at a paper state (t = 5 s of the
//!   paper run, after the initial transient, with the desired state at that time);
//! * `rk4_step`: one RK4 step including the two reference evaluations it needs
//!   (`t + dt/2`, `t + dt`; the `t` evaluation is reused from the previous step, as in the
//!   simulator);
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

use stratotrack::control::{AdaptiveGains, PidGains, PidMode};
use stratotrack::dynamics::mass_matrix;
use stratotrack::integrator::rk4_step;
use stratotrack::reference::{Desired, ReferenceGenerator};
use stratotrack::scenario::{ControllerConfig, Scenario};
use stratotrack::simulator::{
    AdaptiveLoop, ClosedLoop, PidLoop, Plant, RunConfig, Simulator, ADAPTIVE_N, PID_N,
};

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

/// The closed-loop state and desired state at `T_STATE` of the paper run.
fn paper_state<const N: usize>(scn: &Scenario) -> (SVector<f64, N>, Desired, ReferenceGenerator) {
    let sim = Simulator::new(scn.clone()).expect("paper scenario");
    let st = sim
        .trajectory_states(&RunConfig {
            t_final_s: T_STATE,
            dt_s: DT,
            record_every: 1,
        })
        .expect("paper run");
    let s = SVector::<f64, N>::from_column_slice(st.last().unwrap());
    // Desired state at T_STATE with psi_c on the branch nearest the plant's yaw (continuous run).
    let refgen = sim.reference().clone();
    let d = refgen.eval(T_STATE, s[2]).expect("reference");
    (s, d, refgen)
}

fn bench_loop<const N: usize, L: ClosedLoop<N>>(
    c: &mut Criterion,
    name: &str,
    l: &L,
    scn: Scenario,
) {
    let (s, d, refgen) = paper_state::<N>(&scn);
    let mut g = c.benchmark_group(name);
    g.warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));

    g.bench_function("rhs", |b| {
        b.iter(|| {
            l.rhs(black_box(T_STATE), black_box(&s), black_box(&d))
                .unwrap()
        })
    });

    g.bench_function("rk4_step", |b| {
        let f = |ctx: &(f64, Desired), x: &SVector<f64, N>| l.rhs(ctx.0, x, &ctx.1);
        b.iter(|| {
            let (t, x) = (black_box(T_STATE), black_box(&s));
            let psi = d.x_c[2];
            let c0 = (t, d);
            let c_half = (t + 0.5 * DT, refgen.eval(t + 0.5 * DT, psi).unwrap());
            let c1 = (t + DT, refgen.eval(t + DT, psi).unwrap());
            rk4_step(&f, x, DT, &c0, &c_half, &c1).unwrap()
        })
    });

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
    let l = AdaptiveLoop {
        plant,
        gains,
        theta_hat0: scn.theta_hat0,
    };
    bench_loop::<ADAPTIVE_N, _>(c, "adaptive_A", &l, scn);

    let scn = pid_scenario();
    let ControllerConfig::Pid(gains) = scn.controller else {
        unreachable!()
    };
    let plant = Plant::new(scn.plant, scn.model, scn.munk).unwrap();
    let l = PidLoop {
        plant,
        gains,
        theta_nom: scn.theta_hat0,
        m_nom: mass_matrix(&scn.theta_hat0),
    };
    bench_loop::<PID_N, _>(c, "pid_acceleration", &l, scn);
}

criterion_group!(closed_loop, benches);
criterion_main!(closed_loop);
