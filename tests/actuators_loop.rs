//! Physical actuators in the closed loop (docs/model.md section 10): limits that are never
//! reached change nothing (bit-identical to the ideal loop), limits that are always reached
//! are counted on every step, and `adapt_when_saturated = "freeze"` holds thetahat.

mod common;
use common::*;
use stratotrack::actuation::{
    ActuatorConfig, Actuators, AdaptWhenSaturated, ChannelDynamics, VectoringRange,
};

fn with(scn: Scenario, cfg: ActuatorConfig) -> Scenario {
    Scenario {
        actuators: Some(Actuators::new(cfg).unwrap()),
        ..scn
    }
}

#[test]
fn limits_never_reached_are_bit_identical_to_ideal_actuators() {
    let far = ActuatorConfig {
        thrust_max_n: Some(1e15),
        vectoring: VectoringRange::Arc {
            min_rad: -std::f64::consts::PI,
            max_rad: std::f64::consts::PI,
        },
        rudder_max_rad: Some(1e9),
        elevator_max_rad: Some(1e9),
        ..ActuatorConfig::default()
    };
    for scn in [
        adaptive(A),
        pid(PidMode::Acceleration),
        pid(PidMode::Actuator),
    ] {
        let c = cfg(5.0, 1e-3, 10);
        let ideal = run(scn.clone(), &c);
        let limited = run(with(scn, far), &c);
        // (The PID's actuator mode diverges at 0.31 s, with and without limits alike.)
        assert_eq!(
            ideal.error.as_ref().map(|e| e.to_string()),
            limited.error.as_ref().map(|e| e.to_string())
        );
        let (a, b) = (&ideal.record, &limited.record);
        assert!(a.x() == b.x() && a.y() == b.y(), "states differ");
        assert!(
            a.u() == b.u() && a.theta_est() == b.theta_est(),
            "signals differ"
        );
        assert!(b.u() == b.u_cmd(), "u != u_cmd");
        assert_eq!(b.position_limited_steps, [0; 6]);
        let done = if limited.error.is_none() { 5000 } else { 309 };
        assert_eq!(b.steps, done);
    }
}

#[test]
fn saturation_is_counted_and_changes_the_run() {
    let tight = ActuatorConfig {
        thrust_max_n: Some(1e4),
        rudder_max_rad: Some(0.349),
        elevator_max_rad: Some(0.349),
        ..ActuatorConfig::default()
    };
    let c = cfg(2.0, 1e-3, 100);
    let ideal = run(adaptive(A), &c);
    let r = run(with(adaptive(A), tight), &c);
    let rec = &r.record;
    assert_eq!(rec.steps, 2000, "{:?}", r.error);
    // The paper's controller asks for ~1e8 N from the first step: both thrusts are clipped on
    // every step.
    assert_eq!(rec.position_limited_steps[0], rec.steps);
    assert_eq!(rec.position_limited_steps[1], rec.steps);
    assert_ne!(rec.u(), rec.u_cmd());
    assert_ne!(rec.x(), ideal.record.x());
    for k in 0..rec.n {
        let f = (rec.u()[6 * k].powi(2) + rec.u()[6 * k + 2].powi(2)).sqrt();
        assert!(f <= 1e4 * (1.0 + 1e-12), "thrust 1 = {f} at sample {k}");
        assert!(rec.actuators()[6 * k] <= 1e4 && rec.actuators_cmd()[6 * k] > 1e4);
    }
}

#[test]
fn freeze_holds_thetahat_while_saturated() {
    let tight = ActuatorConfig {
        thrust_max_n: Some(1e4),
        thrust: ChannelDynamics {
            lag_s: Some(2.0),
            rate: Some(2e3),
        },
        adapt_when_saturated: AdaptWhenSaturated::Freeze,
        ..ActuatorConfig::default()
    };
    let c = cfg(0.3, 1e-3, 1);
    let sim = Simulator::new(with(adaptive(A), tight)).unwrap();
    let st = sim.trajectory_states(&c).unwrap();
    // thetahat occupies 72..80 of the documented layout; saturated on every stage here.
    let th0 = &st[0][72..80];
    for s in &st {
        assert_eq!(&s[72..80], th0);
    }
    // ... while the estimate thetahat + kappa still moves through kappa.
    let r = sim.run(&cfg(0.3, 1e-3, 100));
    let est = &r.record.theta_est();
    assert_ne!(&est[0..8], &est[8..16]);
    // And with "continue" thetahat adapts.
    let cont = ActuatorConfig {
        adapt_when_saturated: AdaptWhenSaturated::Continue,
        ..tight
    };
    let st = Simulator::new(with(adaptive(A), cont))
        .unwrap()
        .trajectory_states(&c)
        .unwrap();
    assert_ne!(&st.last().unwrap()[72..80], th0);
}

#[test]
fn lagged_thrust_approaches_a_constant_open_loop_command() {
    // Open loop with the thrust lagged: the actuators start settled on the first command, so
    // a constant command keeps them there exactly (the lag states stay put).
    let u = Vec6::new(2e3, 1.5e3, 500.0, -200.0, 0.05, -0.1);
    let scn = Scenario::paper(ControllerConfig::OpenLoop { u_trim: u });
    let lag = ActuatorConfig {
        thrust: ChannelDynamics {
            lag_s: Some(2.0),
            rate: None,
        },
        ..ActuatorConfig::default()
    };
    let st = Simulator::new(with(scn, lag))
        .unwrap()
        .trajectory_states(&cfg(1.0, 1e-2, 1))
        .unwrap();
    let f1 = (u[0] * u[0] + u[2] * u[2]).sqrt();
    for s in &st {
        // Lag states follow the 12 plant states (the open loop has none of its own).
        assert!((s[12] - f1).abs() <= 1e-9 * f1, "{} vs {f1}", s[12]);
    }
}
