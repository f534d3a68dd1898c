//! State events under the adaptive integrator (docs/model.md section 19,
//! `rust/integrator/tsit5_events.rs`): on the stratosphere scenario (physical actuators with
//! position and rate limits, wind), the switches are located on the dense output and the
//! error against a tight-tolerance reference falls in proportion to `rtol`.

use stratotrack::actuation::EventKind;
use stratotrack::control::AdaptiveGains;
use stratotrack::scenario::{ControllerConfig, Scenario};
use stratotrack::simulator::{AdaptiveConfig, AdaptiveRunResult, Record, Simulator};

/// The stratosphere preset's I&I gains (python/stratotrack/config/presets.py).
const STRATO_II: AdaptiveGains = AdaptiveGains {
    k_p: 0.02,
    k_d: 0.8,
    k_z: 1.0,
    delta: 10.0,
};

fn strato() -> Simulator {
    let scn = Scenario::stratosphere(ControllerConfig::Adaptive(STRATO_II), 3).unwrap();
    Simulator::new(scn).unwrap()
}

fn run(sim: &Simulator, t_final_s: f64, rtol: f64) -> AdaptiveRunResult {
    let cfg = AdaptiveConfig {
        keep_events: true,
        ..AdaptiveConfig::new(t_final_s, 0.5, rtol)
    };
    let r = sim.run_adaptive(&cfg);
    assert!(r.error.is_none(), "rtol {rtol}: {:?}", r.error);
    r
}

/// Run-max position difference (m).
fn max_pos_m(a: &Record, b: &Record) -> f64 {
    assert_eq!(a.n, b.n);
    (0..a.n)
        .map(|k| {
            (3..6)
                .map(|i| (a.x()[6 * k + i] - b.x()[6 * k + i]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .fold(0.0, f64::max)
}

#[test]
fn switches_are_located_and_the_error_falls_with_rtol() {
    let sim = strato();
    let t_final = 60.0;
    let reference = run(&sim, t_final, 1e-12);
    let n_ev = reference.events.total();
    println!("reference: {:?}, {n_ev} events", reference.stats);
    for k in EventKind::ALL {
        println!("  {:>16}: {}", k.name(), reference.events.count(k));
    }
    assert!(n_ev > 0, "the scenario switches");
    // the events are in time order and inside the run
    let list = reference.events.list.as_ref().unwrap();
    assert!(list.windows(2).all(|w| w[0].t_s <= w[1].t_s));
    assert!(list.iter().all(|e| e.t_s >= 0.0 && e.t_s <= t_final));
    let tols = [1e-4, 1e-6, 1e-8, 1e-10];
    let mut errs = Vec::new();
    for rtol in tols {
        let r = run(&sim, t_final, rtol);
        let e = max_pos_m(&r.record, &reference.record);
        println!(
            "rtol {rtol:e}: run-max position error {e:.3e} m, {:?}, {} events",
            r.stats,
            r.events.total()
        );
        errs.push(e);
    }
    // proportional to rtol: the log-log slope between the ends, and each decade falls
    let slope = (errs[3] / errs[0]).ln() / (tols[3] / tols[0]).ln();
    println!("slope {slope:.3}");
    assert!((0.75..=1.3).contains(&slope), "slope {slope}: {errs:?}");
    for w in errs.windows(2) {
        assert!(w[1] < w[0] * 0.1, "{errs:?}");
    }
    assert!(errs[3] <= 1e-7, "{errs:?}");
}
