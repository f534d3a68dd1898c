//! Helpers shared by the closed-loop integration tests.
#![allow(dead_code, unused_imports)]

pub use std::sync::Arc;
pub use stratotrack::control::{AdaptiveGains, PidGains, PidMode, TrackingContext};
pub use stratotrack::dynamics::mass_matrix;
pub use stratotrack::params::AirshipParams;
pub use stratotrack::reference::{AttitudeMode, Line};
pub use stratotrack::scenario::{ControllerConfig, Scenario};
pub use stratotrack::simulator::{Plant, Record, RunConfig, RunResult, Simulator};
pub use stratotrack::{Mat68, SimError, Vec3, Vec6, Vec8};

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

pub const A: AdaptiveGains = AdaptiveGains::PAPER_A;
pub const B: AdaptiveGains = AdaptiveGains::PAPER_B;

pub fn adaptive(g: AdaptiveGains) -> Scenario {
    Scenario::paper(ControllerConfig::Adaptive(g))
}

pub fn pid(mode: PidMode) -> Scenario {
    Scenario::paper(ControllerConfig::Pid(PidGains::paper(mode)))
}

pub fn cfg(t_final_s: f64, dt_s: f64, record_every: usize) -> RunConfig {
    RunConfig {
        t_final_s,
        dt_s,
        record_every,
    }
}

pub fn run(scn: Scenario, c: &RunConfig) -> RunResult {
    Simulator::new(scn).expect("valid scenario").run(c)
}

pub fn states(scn: Scenario, c: &RunConfig) -> Vec<Vec<f64>> {
    Simulator::new(scn)
        .expect("valid scenario")
        .trajectory_states(c)
        .expect("run completes")
}

/// Blocks of the 80-number adaptive state: attitude, position, body rates, body velocity,
/// zf1, zf2, Yf, thetahat.
pub const BLOCKS: [(usize, usize); 8] = [
    (0, 3),
    (3, 6),
    (6, 9),
    (9, 12),
    (12, 18),
    (18, 24),
    (24, 72),
    (72, 80),
];

/// Largest difference of two state histories, block by block relative to the block's largest
/// magnitude in `a` (so positions of ~2e4 m and Yf entries of ~1 are judged on their own scale).
pub fn max_block_rel_diff(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    assert_eq!(a.len(), b.len());
    let mut worst: f64 = 0.0;
    for &(s, e) in &BLOCKS {
        let scale = a
            .iter()
            .flat_map(|v| v[s..e].iter())
            .fold(0.0f64, |m, x| m.max(x.abs()));
        let d = a
            .iter()
            .zip(b)
            .flat_map(|(x, y)| (s..e).map(move |i| (x[i] - y[i]).abs()))
            .fold(0.0f64, f64::max);
        if scale > 0.0 {
            worst = worst.max(d / scale);
        }
    }
    worst
}

pub fn row(sig: &[f64], w: usize, k: usize) -> &[f64] {
    &sig[k * w..(k + 1) * w]
}

pub fn norm3(v: &[f64]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

pub fn max_abs3(v: &[f64]) -> f64 {
    v[0].abs().max(v[1].abs()).max(v[2].abs())
}

pub fn theta_true() -> Vec8 {
    AirshipParams::default().theta()
}

pub fn all_finite(rec: &Record) -> bool {
    [
        rec.t(),
        rec.x(),
        rec.y(),
        rec.x_ref(),
        rec.y_ref(),
        rec.z1(),
        rec.z2(),
        rec.theta_est(),
        rec.u(),
        rec.tau(),
    ]
    .iter()
    .all(|s| s.iter().all(|v| v.is_finite()))
}

pub fn config_param(e: &SimError) -> &str {
    match e {
        SimError::Config { param, .. } => param,
        other => panic!("expected SimError::Config, got {other:?}"),
    }
}
