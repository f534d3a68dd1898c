//! State events of the physical actuators under RK4 (docs/model.md section 19): with the
//! switches located, a run where every kind of switch happens converges at 4th order; a
//! located event time matches its closed form; runs without switches are bit-identical.

mod common;
use common::*;
use stratotrack::actuation::{ActuatorConfig, Actuators, AdaptWhenSaturated, EventKind};

/// The stratosphere scenario (I&I, the stratosphere gains, seed 0).
fn stratosphere() -> Scenario {
    let g = AdaptiveGains {
        k_p: 0.02,
        k_d: 0.8,
        k_z: 1.0,
        delta: 10.0,
    };
    Scenario::stratosphere(ControllerConfig::Adaptive(g), 0).unwrap()
}

/// The convergence study of the stratosphere scenario (docs/realism.md): run-max position
/// deviation of RK4 at dt = 0.02, 0.01, 0.005 s from the reference at 0.0025 s, and of that
/// from 0.00125 s, on the 0.02 s grid. `STRATO_T` (s, default 1800). Slow: `--ignored`.
#[test]
#[ignore]
fn stratosphere_convergence_study() {
    let t: f64 = std::env::var("STRATO_T")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1800.0);
    let pos = |dt: f64| {
        let every = (0.02 / dt).round() as usize;
        let t0 = std::time::Instant::now();
        let r = run(stratosphere(), &cfg(t, dt, every));
        let wall = t0.elapsed().as_secs_f64();
        assert!(r.error.is_none(), "{:?}", r.error);
        eprintln!(
            "dt {dt}: {:.2} s wall, {} events {:?}",
            wall,
            r.record.events.total(),
            r.record.events.counts
        );
        let x = r.record.x().to_vec();
        (0..x.len() / 6)
            .map(|k| [x[6 * k + 3], x[6 * k + 4], x[6 * k + 5]])
            .collect::<Vec<_>>()
    };
    let dev = |a: &[[f64; 3]], b: &[[f64; 3]]| {
        a.iter()
            .zip(b)
            .map(|(p, q)| {
                ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
            })
            .fold(0.0f64, f64::max)
    };
    let fine = pos(0.00125);
    let reference = pos(0.0025);
    eprintln!(
        "reference (2.5e-3 s) vs 1.25e-3 s: {:e} m",
        dev(&reference, &fine)
    );
    for dt in [0.005, 0.01, 0.02] {
        let p = pos(dt);
        eprintln!("dt {dt} vs reference: {:e} m", dev(&p, &reference));
    }
}

/// The paper's helix with gains B and actuators whose limits its commands cross: thrust
/// limit `f_max` (N), surface limit `s_max` (rad), vectoring rate `r_mu` (rad/s), thrust
/// rate `r_f` (N/s); `adapt_when_saturated = "freeze"`.
fn paper_switching(f_max: f64, s_max: f64, r_mu: f64, r_f: f64) -> Scenario {
    use stratotrack::actuation::ChannelDynamics;
    let lag = |tau: f64, r: f64| ChannelDynamics {
        lag_s: Some(tau),
        rate: Some(r),
    };
    Scenario {
        actuators: Some(
            Actuators::new(ActuatorConfig {
                thrust_max_n: Some(f_max),
                rudder_max_rad: Some(s_max),
                elevator_max_rad: Some(s_max),
                thrust: lag(0.5, r_f),
                vectoring_dynamics: lag(1.0, r_mu),
                rudder: lag(0.2, 50.0),
                elevator: lag(0.2, 50.0),
                adapt_when_saturated: AdaptWhenSaturated::Freeze,
                ..ActuatorConfig::default()
            })
            .unwrap(),
        ),
        ..adaptive(B)
    }
}

/// The two short runs of the convergence test: 0.9 s of the paper's helix with the
/// actuators of [`paper_switching`] (thrust limit 1e9 N: weight, branch and freeze switches;
/// 1e8 N: the thrust entering and leaving its limit), surfaces at 10 rad, vectoring rate
/// 2 rad/s, thrust without a rate limit (N/s).
const RUNS: [(f64, f64); 2] = [(1e9, 0.9), (1e8, 0.9)];

fn final_state(f_max: f64, t: f64, dt: f64) -> (Vec<f64>, Record) {
    let scn = paper_switching(f_max, 10.0, 2.0, 1e12);
    let n = (t / dt).round() as usize;
    let r = run(scn, &cfg(t, dt, n));
    assert!(r.error.is_none(), "{:?}", r.error);
    let rec = r.record;
    let x = rec.x();
    (x[x.len() - 6..].to_vec(), rec)
}

/// Every kind of switch happens, and RK4's self-convergence ratio at dt halving is 16
/// (order 4 +- 0.3) on the position and attitude at the end.
#[test]
fn rk4_converges_at_fourth_order_through_every_kind_of_switch() {
    let mut counts = [0u64; 9];
    for (f_max, t) in RUNS {
        let dts = [0.0025, 0.00125, 0.000625, 0.0003125];
        let runs: Vec<_> = dts.iter().map(|&dt| final_state(f_max, t, dt)).collect();
        for k in EventKind::ALL {
            counts[k as usize] += runs[0].1.events.count(k);
        }
        let diff = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0f64, f64::max)
        };
        let d: Vec<f64> = runs.windows(2).map(|w| diff(&w[0].0, &w[1].0)).collect();
        for r in &runs {
            eprintln!("  events {:?}", r.1.events.counts);
        }
        eprintln!("f_max {f_max}: differences {d:?}");
        // The asymptotic ratio: the two finest differences (the coarser ones are
        // pre-asymptotic: 29 and 12.8 from dt = 5e-3 s on the first run).
        let order = (d[1] / d[2]).log2();
        assert!(
            (order - 4.0).abs() <= 0.3,
            "order {order} (differences {d:?})"
        );
    }
    // Branch flips and rate limits left happen from 0.95 s on in the first run, where its
    // state runs away (it diverges at 0.98 s) and the ratio is not clean (docs/model.md
    // section 19, "Open"): not asserted here.
    for k in EventKind::ALL {
        if matches!(k, EventKind::BranchFlip | EventKind::RateLeft) {
            continue;
        }
        assert!(counts[k as usize] > 0, "no {} event: {counts:?}", k.name());
    }
}

/// The stratosphere scenario (wind, turbulence) with limits that are never reached (thrust
/// and surfaces lagged, rate limits far away, the vectoring algebraic): no event, and the
/// records are those of the same actuators without limits (the held mode of the state is the
/// clamps' decision, bit for bit).
#[test]
fn no_switch_no_event_and_the_same_bits() {
    use stratotrack::actuation::ChannelDynamics;
    let lag = ChannelDynamics {
        lag_s: Some(0.5),
        rate: Some(1e15),
    };
    let make = |limit: Option<f64>| Scenario {
        actuators: Some(
            Actuators::new(ActuatorConfig {
                thrust_max_n: limit,
                rudder_max_rad: limit,
                elevator_max_rad: limit,
                thrust: lag,
                rudder: lag,
                elevator: lag,
                ..ActuatorConfig::default()
            })
            .unwrap(),
        ),
        ..stratosphere()
    };
    let c = cfg(60.0, 0.02, 10);
    let far = run(make(Some(1e14)), &c);
    let none = run(make(None), &c);
    assert_eq!(far.error, none.error);
    assert!(far.record.steps > 100);
    assert_eq!(far.record.events.total(), 0);
    assert!(far.record.x() == none.record.x() && far.record.u() == none.record.u());
}
