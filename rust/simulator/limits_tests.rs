//! The run's limits and its last sample, reached in a few steps: the adaptive run's step limit
//! and step-history limit ([`AdaptiveConfig::max_steps`], [`AdaptiveConfig::max_kept_steps`],
//! defaults 1e11 and 1e7, set lower here) stop the run with their documented messages
//! (docs/errors.md), and an RK4 record ends at `t_final_s` whether `record_every` divides the
//! number of steps or not.

use super::{AdaptiveConfig, RunConfig, Simulator, MAX_STEPS};
use crate::control::AdaptiveGains;
use crate::error::SimError;
use crate::integrator::adaptive_config::MAX_KEPT_STEPS;
use crate::scenario::{ControllerConfig, Scenario};

fn paper_sim() -> Simulator {
    Simulator::new(Scenario::paper(ControllerConfig::Adaptive(
        AdaptiveGains::PAPER_A,
    )))
    .unwrap()
}

fn config_error(e: &Option<SimError>) -> (String, String, String) {
    match e {
        Some(SimError::Config {
            param,
            value,
            reason,
        }) => (param.clone(), value.clone(), reason.clone()),
        other => panic!("expected a configuration error, got {other:?}"),
    }
}

#[test]
fn adaptive_defaults_are_the_documented_limits() {
    let cfg = AdaptiveConfig::new(1.0, 0.1, 1e-6);
    assert_eq!(cfg.max_steps, 100_000_000_000);
    assert_eq!(cfg.max_steps, MAX_STEPS);
    assert_eq!(cfg.max_kept_steps, 10_000_000);
    assert_eq!(cfg.max_kept_steps, MAX_KEPT_STEPS);
}

#[test]
fn adaptive_step_limit_stops_the_run_naming_h_min_s() {
    let sim = paper_sim();
    let full = sim.run_adaptive(&AdaptiveConfig::new(20.0, 0.5, 1e-6));
    assert!(full.error.is_none(), "{:?}", full.error);
    let taken = full.stats.accepted + full.stats.rejected;
    assert!(
        taken > 20,
        "the paper run takes more than 20 steps ({taken})"
    );
    let cfg = AdaptiveConfig {
        max_steps: 20,
        ..AdaptiveConfig::new(20.0, 0.5, 1e-6)
    };
    let r = sim.run_adaptive(&cfg);
    let (param, value, reason) = config_error(&r.error);
    assert_eq!(param, "h_min_s");
    assert_eq!(value, format!("{}", cfg.h_min_s));
    assert!(
        reason.starts_with("the adaptive run exceeded 2e1 steps (the RK4 limit) at t = "),
        "{reason}"
    );
    assert!(
        reason.ends_with("raise h_min_s or loosen rtol/atol"),
        "{reason}"
    );
    assert_eq!(
        r.stats.accepted + r.stats.rejected,
        21,
        "stops at the first step over"
    );
    // the samples before the stop are kept, and are those of the full run
    assert!(r.record.n >= 1 && r.record.n < full.record.n);
    let k = r.record.n;
    assert_eq!(r.record.t(), &full.record.t()[..k]);
    assert_eq!(r.record.x(), &full.record.x()[..6 * k]);
}

#[test]
fn adaptive_step_history_limit_stops_the_run_naming_keep_steps() {
    let sim = paper_sim();
    let cfg = AdaptiveConfig {
        keep_steps: true,
        max_kept_steps: 10,
        ..AdaptiveConfig::new(20.0, 0.5, 1e-6)
    };
    let r = sim.run_adaptive(&cfg);
    let (param, value, reason) = config_error(&r.error);
    assert_eq!((param.as_str(), value.as_str()), ("keep_steps", "true"));
    assert!(
        reason.starts_with("the step history reached 10 steps at t = "),
        "{reason}"
    );
    assert!(
        reason.ends_with("use keep_steps=False or a shorter run"),
        "{reason}"
    );
    assert_eq!(r.steps.len(), 10);
    // without the history the same run goes to the end
    let free = sim.run_adaptive(&AdaptiveConfig {
        keep_steps: false,
        ..cfg
    });
    assert!(free.error.is_none(), "{:?}", free.error);
}

#[test]
fn rk4_record_ends_at_t_final_when_record_every_does_not_divide() {
    let sim = paper_sim();
    let cfg = |every| RunConfig {
        t_final_s: 0.1,
        dt_s: 0.01,
        record_every: every,
    };
    let dense = sim.run(&cfg(1));
    assert!(dense.error.is_none());
    assert_eq!(dense.record.n, 11);
    // (record_every, the steps recorded): 10 steps
    let cases: [(usize, &[usize]); 5] = [
        (3, &[0, 3, 6, 9, 10]),
        (4, &[0, 4, 8, 10]),
        (7, &[0, 7, 10]),
        (5, &[0, 5, 10]),
        (10, &[0, 10]),
    ];
    for (every, steps) in cases {
        let r = sim.run(&cfg(every));
        assert!(r.error.is_none(), "{every}: {:?}", r.error);
        assert_eq!(r.record.n, steps.len(), "record_every {every}");
        assert_eq!(r.record.t().last(), Some(&0.1), "ends at t_final_s");
        for (j, &k) in steps.iter().enumerate() {
            // bit for bit the samples of the dense record (same steps, same outputs)
            assert_eq!(r.record.t()[j], dense.record.t()[k]);
            assert_eq!(
                r.record.x()[6 * j..6 * j + 6],
                dense.record.x()[6 * k..6 * k + 6]
            );
            assert_eq!(
                r.record.u()[6 * j..6 * j + 6],
                dense.record.u()[6 * k..6 * k + 6]
            );
            assert_eq!(
                r.record.theta_est()[8 * j..8 * j + 8],
                dense.record.theta_est()[8 * k..8 * k + 8]
            );
        }
        assert_eq!(r.record.steps, 10);
    }
    // the sample count is checked with the final sample included
    let big = RunConfig {
        t_final_s: 1e7,
        dt_s: 1.0,
        record_every: 1,
    };
    let (param, _, reason) = config_error(&big.n_steps().err());
    assert_eq!(param, "record_every");
    assert!(reason.contains("would record 10000001 samples"), "{reason}");
    let odd = RunConfig {
        t_final_s: 19_999_997.0,
        dt_s: 1.0,
        record_every: 2,
    };
    assert_eq!(
        odd.n_steps().unwrap(),
        19_999_997,
        "10^7 samples with the last: at the limit"
    );
    let over = RunConfig {
        t_final_s: 19_999_999.0,
        ..odd
    };
    let (_, _, reason) = config_error(&over.n_steps().err());
    assert!(reason.contains("would record 10000001 samples"), "{reason}");
}
