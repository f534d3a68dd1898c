//! The registry covers every configuration. At compile time: the constructor matches the
//! scenario's controller configuration, actuators and wind against the registered patterns
//! only, so a variant without a registry line does not compile. At run time: every registered
//! controller with every registered actuation and environment builds a simulator from its
//! example, runs, and has the state count of its own loop.

use std::collections::HashSet;

use super::registry::{registered_actuations, registered_controllers, registered_environments};
use super::{layout, RunConfig, Simulator};
use crate::scenario::Scenario;

#[test]
fn every_registered_combination_builds_and_runs() {
    let (controllers, actuations, environments) = (
        registered_controllers(),
        registered_actuations(),
        registered_environments(),
    );
    let variants: HashSet<_> = controllers
        .iter()
        .map(|(_, c, _, _)| std::mem::discriminant(c))
        .collect();
    assert_eq!(variants.len(), controllers.len(), "one line per variant");
    assert_eq!(actuations.len(), 2);
    assert_eq!(environments.len(), 2);
    let cfg = RunConfig {
        t_final_s: 0.1,
        dt_s: 0.01,
        record_every: 5,
    };
    for (c_name, c, c_matches, c_full_n) in &controllers {
        assert!(
            c_matches,
            "{c_name}: its pattern does not match its example"
        );
        for (a_name, a, a_matches, a_n) in &actuations {
            assert!(
                a_matches,
                "{a_name}: its pattern does not match its example"
            );
            for (e_name, e, e_matches) in &environments {
                assert!(
                    e_matches,
                    "{e_name}: its pattern does not match its example"
                );
                let what = format!("{c_name} x {a_name} x {e_name}");
                let sim = Simulator::new(Scenario {
                    actuators: *a,
                    wind: e.clone(),
                    ..Scenario::paper(*c)
                })
                .unwrap_or_else(|err| panic!("{what}: {err}"));
                assert_eq!(sim.n_states(), layout::PLANT_N + c_full_n + a_n, "{what}");
                let r = sim.run(&cfg);
                assert!(r.error.is_none(), "{what}: {:?}", r.error);
                assert_eq!(r.record.n, 3, "{what}");
                let states = sim.trajectory_states(&cfg).unwrap();
                assert_eq!(states[0].len(), sim.n_states(), "{what}");
            }
        }
    }
}

#[test]
fn the_paper_loops_have_their_documented_sizes() {
    // docs/model.md section 1.1 (the adaptive loop's Yf as a full 6x8 matrix).
    let documented = [
        ("AdaptiveController", 80),
        ("PidController", 18),
        ("CeController", 20),
        ("LqrController", 18),
    ];
    let registered = registered_controllers();
    for (name, n) in documented {
        let (_, c, _, _) = registered
            .iter()
            .find(|(r, ..)| *r == name)
            .unwrap_or_else(|| panic!("{name} is not registered"));
        assert_eq!(
            Simulator::new(Scenario::paper(*c)).unwrap().n_states(),
            n,
            "{name}"
        );
    }
}
