//! The adaptive integrator's step loop is compiled for the baseline instruction set and for
//! AVX2 like the RK4 loop (rust/integrator/tsit5_driver.rs): both builds must give
//! bit-identical records and step counts. Its own test process because `set_baseline_only`
//! is process-wide.

mod common;
use common::*;
use stratotrack::simd::{avx2_enabled, set_baseline_only};
use stratotrack::simulator::AdaptiveConfig;

#[test]
fn adaptive_avx2_and_baseline_builds_are_bit_identical() {
    set_baseline_only(false);
    if !avx2_enabled() {
        eprintln!("no AVX2 on this CPU: only the baseline build exists, nothing to compare");
        return;
    }
    let c = AdaptiveConfig::new(5.0, 0.01, 1e-8);
    for (name, scn) in [
        ("adaptive A", adaptive(A)),
        ("adaptive B", adaptive(B)),
        ("PID acceleration", pid(PidMode::Acceleration)),
    ] {
        let sim = Simulator::new(scn).unwrap();
        let fast = sim.run_adaptive(&c);
        set_baseline_only(true);
        assert!(!avx2_enabled());
        let base = sim.run_adaptive(&c);
        set_baseline_only(false);
        assert!(fast.error.is_none() && base.error.is_none(), "{name}");
        assert_eq!(fast.record.n, 501, "{name}");
        assert_eq!(fast.stats, base.stats, "{name}: step counts differ");
        assert!(fast.record == base.record, "{name}: the two builds differ");
    }
}
