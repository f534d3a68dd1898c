//! Time to accuracy on the paper scenario (gain set A): wall time and right-hand-side
//! evaluations to keep the position within 1e-6 m of a fine reference over the whole run
//! (run-max over samples every 0.1 s), adaptive Tsitouras 5(4) vs RK4 at its largest step
//! meeting the same criterion, for 0-100 s and 0-1000 s, measured in one run.
//!
//! `cargo bench --bench time_to_accuracy` (fat-LTO release). Times are CPU time per run
//! (mean over repeats of >= 0.5 s; the machine is shared, and wall time would count other
//! processes' turns on the cores, more for long runs than for short ones). Writes the adaptive run's step
//! history (t, h) to `target/step_history_<T>s.csv` for docs/img/step_size_history.png.
//! The reference is RK4 at dt = 1.25e-4 s (error ~1e-11 m, 160x below the criterion's RK4).

use std::io::Write;
use std::time::Instant;

use stratotrack::control::AdaptiveGains;
use stratotrack::scenario::{ControllerConfig, Scenario};
use stratotrack::simulator::{AdaptiveConfig, Record, RunConfig, Simulator};

const RECORD_DT_S: f64 = 0.1;
const CRITERION_M: f64 = 1e-6;

fn max_pos_err(a: &Record, b: &Record) -> f64 {
    assert_eq!(a.n, b.n);
    let mut worst = 0.0f64;
    for k in 0..a.n {
        let d: f64 = (3..6)
            .map(|i| (a.x()[6 * k + i] - b.x()[6 * k + i]).powi(2))
            .sum();
        worst = worst.max(d.sqrt());
    }
    worst
}

/// CPU time of this thread (ns, Linux `/proc/thread-self/schedstat`): unlike wall time it
/// does not count the time the shared machine's other processes hold the cores.
fn cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

/// Mean CPU time (s) of one call over repeats totalling >= 0.5 s of CPU time (at least `n`),
/// falling back to the best wall time where schedstat is not available.
fn best_of<F: FnMut()>(n: usize, mut f: F) -> f64 {
    let mut best = f64::INFINITY;
    let c0 = cpu_ns();
    let mut k = 0u64;
    loop {
        let t0 = Instant::now();
        f();
        best = best.min(t0.elapsed().as_secs_f64());
        k += 1;
        let used = match (c0, cpu_ns()) {
            (Some(a), Some(b)) => Some((b - a) as f64 * 1e-9),
            _ => None,
        };
        match used {
            Some(cpu) if k as usize >= n && cpu >= 0.5 => return cpu / k as f64,
            None if k as usize >= n => return best,
            _ => {}
        }
    }
}

fn rk4_cfg(t: f64, dt: f64) -> RunConfig {
    RunConfig {
        t_final_s: t,
        dt_s: dt,
        record_every: (RECORD_DT_S / dt).round() as usize,
    }
}

fn main() {
    let sim = Simulator::new(Scenario::paper(ControllerConfig::Adaptive(
        AdaptiveGains::PAPER_A,
    )))
    .unwrap();
    // `--callgrind none|rk4|tsit5`: one run only, baseline build (valgrind 3.19 cannot decode
    // the AVX2 build), for instruction counts: 0-100 s, RK4 at dt = 2e-3 s or Tsit5 at
    // rtol = 2e-6, both recording every 0.1 s.
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--callgrind") {
        stratotrack::simd::set_baseline_only(true);
        match args.get(i + 1).map(String::as_str) {
            Some("rk4") => {
                std::hint::black_box(sim.run(&rk4_cfg(100.0, 2e-3)));
            }
            Some("tsit5") => {
                std::hint::black_box(sim.run_adaptive(&AdaptiveConfig::new(
                    100.0,
                    RECORD_DT_S,
                    2e-6,
                )));
            }
            _ => {}
        }
        return;
    }
    // `--cost [rounds]`: the cost per right-hand-side evaluation of both integrators on the
    // 0-100 s paper run recording every 0.1 s (RK4 at dt = 2e-3 s, Tsit5 at rtol = 2e-6),
    // alternated, best CPU time of each (docs/performance.md, "cost per evaluation").
    if let Some(i) = args.iter().position(|a| a == "--cost") {
        let rounds: usize = args.get(i + 1).and_then(|s| s.parse().ok()).unwrap_or(5);
        let ad = AdaptiveConfig::new(100.0, RECORD_DT_S, 2e-6);
        let evals = sim.run_adaptive(&ad).stats.rhs_evals as f64;
        let (mut rk, mut ts) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..rounds {
            rk = rk.min(best_of(3, || {
                std::hint::black_box(sim.run(&rk4_cfg(100.0, 2e-3)));
            }));
            ts = ts.min(best_of(15, || {
                std::hint::black_box(sim.run_adaptive(&ad));
            }));
        }
        let (rk_e, ts_e) = (rk / 200_000.0 * 1e9, ts / evals * 1e9);
        println!(
            "per rhs evaluation: RK4 {rk_e:.1} ns ({:.2} ms), Tsit5 {ts_e:.1} ns ({:.3} ms, {evals} evals): {:.2}x",
            rk * 1e3,
            ts * 1e3,
            ts_e / rk_e
        );
        return;
    }
    // `--loop tsit5 N`: N adaptive runs (for `perf record`).
    if let Some(i) = args.iter().position(|a| a == "--loop") {
        let n: usize = args.get(i + 1).and_then(|s| s.parse().ok()).unwrap_or(200);
        let ad = AdaptiveConfig::new(100.0, RECORD_DT_S, 2e-6);
        for _ in 0..n {
            std::hint::black_box(sim.run_adaptive(&ad));
        }
        return;
    }
    println!(
        "simd build: {}",
        if stratotrack::simd::avx2_enabled() {
            "avx2"
        } else {
            "baseline"
        }
    );
    for t_final in [100.0, 1000.0] {
        let t0 = Instant::now();
        let reference = sim.run(&rk4_cfg(t_final, 1.25e-4));
        assert!(reference.error.is_none());
        println!(
            "\n== 0-{t_final} s (reference RK4 dt = 1.25e-4 s in {:.2} s)",
            t0.elapsed().as_secs_f64()
        );
        // RK4: the largest step (dividing 0.1 s) that meets the criterion.
        let mut rk4_best = None;
        for dt in [1e-2, 5e-3, 4e-3, 2.5e-3, 2e-3, 1.25e-3, 1e-3, 5e-4] {
            let r = sim.run(&rk4_cfg(t_final, dt));
            let e = if r.error.is_none() {
                max_pos_err(&r.record, &reference.record)
            } else {
                f64::INFINITY
            };
            println!("rk4 dt = {dt:e} s: run-max position error {e:.2e} m");
            if e <= CRITERION_M {
                let wall = best_of(3, || {
                    std::hint::black_box(sim.run(&rk4_cfg(t_final, dt)));
                });
                let steps = (t_final / dt).round() as u64;
                rk4_best = Some((dt, wall, steps, 4 * steps, e));
                break;
            }
        }
        let (dt, rk4_wall, rk4_steps, rk4_evals, rk4_err) =
            rk4_best.expect("some RK4 step meets it");
        // The step the issue names (2.5e-3 s, at the criterion's edge: docs/step-size.md).
        let rk4_25_wall = best_of(3, || {
            std::hint::black_box(sim.run(&rk4_cfg(t_final, 2.5e-3)));
        });
        // Adaptive: the loosest rtol that meets the criterion.
        let mut ad_best = None;
        for rtol in [
            1e-4, 5e-5, 2e-5, 1e-5, 5e-6, 2e-6, 1e-6, 5e-7, 2e-7, 1e-7, 5e-8, 2e-8, 1e-8, 1e-9,
        ] {
            let c = AdaptiveConfig::new(t_final, RECORD_DT_S, rtol);
            let r = sim.run_adaptive(&c);
            let e = if r.error.is_none() {
                max_pos_err(&r.record, &reference.record)
            } else {
                f64::INFINITY
            };
            println!(
                "adaptive rtol = {rtol:e}: run-max position error {e:.2e} m, {:?}",
                r.stats
            );
            if e <= CRITERION_M {
                // Best of 15: a run takes milliseconds, so single load spikes of the shared
                // machine would dominate fewer repeats.
                let wall = best_of(15, || {
                    std::hint::black_box(sim.run_adaptive(&c));
                });
                ad_best = Some((rtol, wall, r.stats, e));
                let mut ck = c.clone();
                ck.keep_steps = true;
                let steps = sim.run_adaptive(&ck).steps;
                let path = format!("target/step_history_{}s.csv", t_final as u64);
                let mut f = std::fs::File::create(&path).unwrap();
                writeln!(f, "t_s,h_s").unwrap();
                for (t, h) in steps {
                    writeln!(f, "{t:.9e},{h:.9e}").unwrap();
                }
                println!("wrote {path}");
                break;
            }
        }
        let (rtol, ad_wall, st, ad_err) = ad_best.expect("some rtol meets it");
        // The part of the wall time spent on the 0.1 s samples (dense output, reference,
        // outputs, checks): the same run recording every 10 s.
        let sparse = AdaptiveConfig::new(t_final, 10.0, rtol);
        let sparse_wall = best_of(15, || {
            std::hint::black_box(sim.run_adaptive(&sparse));
        });
        let sparse_rk4 = RunConfig {
            t_final_s: t_final,
            dt_s: dt,
            record_every: (10.0 / dt).round() as usize,
        };
        let sparse_rk4_wall = best_of(3, || {
            std::hint::black_box(sim.run(&sparse_rk4));
        });
        println!("RESULT 0-{t_final} s, criterion {CRITERION_M:e} m run-max position error:");
        println!(
            "  RK4 dt = {dt:e} s: {rk4_steps} steps, {rk4_evals} rhs evals, {:.2} ms, error {rk4_err:.2e} m",
            rk4_wall * 1e3
        );
        println!(
            "  Tsit5 rtol = {rtol:e}: {} accepted + {} rejected steps, {} rhs evals, {:.2} ms, error {ad_err:.2e} m",
            st.accepted,
            st.rejected,
            st.rhs_evals,
            ad_wall * 1e3
        );
        println!(
            "  speed-up: {:.1}x wall time, {:.1}x rhs evals",
            rk4_wall / ad_wall,
            rk4_evals as f64 / st.rhs_evals as f64
        );
        let n25 = (t_final / 2.5e-3).round();
        println!(
            "  vs RK4 dt = 2.5e-3 s ({n25} steps, {} rhs evals, {:.2} ms): {:.1}x wall time, {:.1}x rhs evals",
            4.0 * n25,
            rk4_25_wall * 1e3,
            rk4_25_wall / ad_wall,
            4.0 * n25 / st.rhs_evals as f64
        );
        println!(
            "  recording every 10 s instead of 0.1 s: RK4 {:.2} ms, Tsit5 {:.2} ms ({:.1}x)",
            sparse_rk4_wall * 1e3,
            sparse_wall * 1e3,
            sparse_rk4_wall / sparse_wall
        );
    }
}
