//! Validation of the actuator configuration: every bad value is refused with the parameter's
//! name (as in the Python dataclass, prefixed `actuators.`).

use std::f64::consts::PI;

use super::*;
use crate::error::SimError;

fn lag(tau: f64) -> ChannelDynamics {
    ChannelDynamics {
        lag_s: Some(tau),
        rate: None,
    }
}

fn lag_rate(tau: f64, r: f64) -> ChannelDynamics {
    ChannelDynamics {
        lag_s: Some(tau),
        rate: Some(r),
    }
}

fn config_error(cfg: ActuatorConfig) -> (String, String) {
    match Actuators::new(cfg) {
        Err(SimError::Config { param, reason, .. }) => (param, reason),
        other => panic!("expected a configuration error, got {other:?}"),
    }
}

#[test]
fn validation_names_the_parameter() {
    let d = ActuatorConfig::default();
    let cases: Vec<(ActuatorConfig, &str)> = vec![
        (
            ActuatorConfig {
                thrust_max_n: Some(-1.0),
                ..d
            },
            "actuators.thrust_max_n",
        ),
        (
            ActuatorConfig {
                thrust_max_n: Some(f64::NAN),
                ..d
            },
            "actuators.thrust_max_n",
        ),
        (
            ActuatorConfig {
                thrust_max_n: Some(f64::INFINITY),
                ..d
            },
            "actuators.thrust_max_n",
        ),
        (
            ActuatorConfig {
                rudder_max_rad: Some(0.0),
                ..d
            },
            "actuators.rudder_max_rad",
        ),
        (
            ActuatorConfig {
                elevator_max_rad: Some(-0.1),
                ..d
            },
            "actuators.elevator_max_rad",
        ),
        (
            ActuatorConfig {
                thrust: lag(0.0),
                ..d
            },
            "actuators.thrust_lag_s",
        ),
        (
            ActuatorConfig {
                rudder: lag(f64::NAN),
                ..d
            },
            "actuators.rudder_lag_s",
        ),
        (
            ActuatorConfig {
                elevator: lag(-1.0),
                ..d
            },
            "actuators.elevator_lag_s",
        ),
        (
            ActuatorConfig {
                vectoring_dynamics: lag_rate(1.0, 0.0),
                ..d
            },
            "actuators.vectoring_rate_rad_s",
        ),
        (
            ActuatorConfig {
                thrust: lag_rate(1.0, f64::NAN),
                ..d
            },
            "actuators.thrust_rate_n_s",
        ),
        (
            ActuatorConfig {
                rudder: ChannelDynamics {
                    lag_s: None,
                    rate: Some(1.0),
                },
                ..d
            },
            "actuators.rudder_rate_rad_s",
        ),
        (
            ActuatorConfig {
                vectoring: VectoringRange::Arc {
                    min_rad: 1.0,
                    max_rad: 0.0,
                },
                ..d
            },
            "actuators.vectoring_range_rad",
        ),
        (
            ActuatorConfig {
                vectoring: VectoringRange::Arc {
                    min_rad: -4.0,
                    max_rad: 4.0,
                },
                ..d
            },
            "actuators.vectoring_range_rad",
        ),
        (
            ActuatorConfig {
                vectoring: VectoringRange::Arc {
                    min_rad: 5.0,
                    max_rad: 7.0,
                },
                ..d
            },
            "actuators.vectoring_range_rad",
        ),
        (
            ActuatorConfig {
                vectoring: VectoringRange::Arc {
                    min_rad: f64::NAN,
                    max_rad: 1.0,
                },
                ..d
            },
            "actuators.vectoring_range_rad",
        ),
    ];
    for (cfg, name) in cases {
        let (param, reason) = config_error(cfg);
        assert_eq!(param, name, "{reason}");
    }
    let (_, reason) = config_error(ActuatorConfig {
        rudder: ChannelDynamics {
            lag_s: None,
            rate: Some(1.0),
        },
        ..d
    });
    assert!(reason.contains("needs a lag"), "{reason}");
    assert_eq!(
        AdaptWhenSaturated::parse("freeze").unwrap(),
        AdaptWhenSaturated::Freeze
    );
    assert!(matches!(
        AdaptWhenSaturated::parse("stop"),
        Err(SimError::Config { param, .. }) if param == "actuators.adapt_when_saturated"
    ));
    // Valid edge cases.
    for arc in [(-PI, PI), (0.3, 0.3), (-2.0 * PI, 0.0)] {
        let cfg = ActuatorConfig {
            vectoring: VectoringRange::Arc {
                min_rad: arc.0,
                max_rad: arc.1,
            },
            ..d
        };
        assert!(Actuators::new(cfg).is_ok(), "{arc:?}");
    }
}
