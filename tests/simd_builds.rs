//! The step loop is compiled twice, for the baseline x86-64 instruction set and for AVX2
//! (chosen at run time, `stratotrack::simd`). Both must give bit-identical results: same
//! operations in the same order, no fused multiply-add. This file is its own test process
//! because `set_baseline_only` is process-wide.

mod common;
use common::*;
use stratotrack::simd::{avx2_enabled, set_baseline_only};

fn bits(states: &[Vec<f64>]) -> Vec<u64> {
    states.iter().flatten().map(|v| v.to_bits()).collect()
}

#[test]
fn avx2_and_baseline_builds_are_bit_identical() {
    set_baseline_only(false);
    if !avx2_enabled() {
        eprintln!("no AVX2 on this CPU: only the baseline build exists, nothing to compare");
        return;
    }
    let mut mismatched = adaptive(A);
    mismatched.model.rho_kg_m3 *= 1.1;
    mismatched.model.c_x[0] *= 0.9;
    let scenarios = [
        ("adaptive A", adaptive(A)),
        ("adaptive B", adaptive(B)),
        ("adaptive A, model mismatch", mismatched),
        ("PID acceleration", pid(PidMode::Acceleration)),
        ("PID force", pid(PidMode::Force)),
        (
            "CE tuned",
            Scenario::paper(ControllerConfig::Ce(stratotrack::control::CeGains::TUNED)),
        ),
        (
            "CE diagonal K",
            Scenario::paper(ControllerConfig::Ce(stratotrack::control::CeGains {
                damping: stratotrack::control::CeDamping::Diagonal,
                gamma_per_j: 1e-10,
                ..stratotrack::control::CeGains::TUNED
            })),
        ),
    ];
    // 3 s at dt = 1e-3: through the paper's violent transient, every step compared.
    let c = cfg(3.0, 1e-3, 1);
    for (name, scn) in scenarios {
        let fast = states(scn.clone(), &c);
        set_baseline_only(true);
        assert!(!avx2_enabled());
        let base = states(scn.clone(), &c);
        let rec_base = run(scn.clone(), &c).record;
        set_baseline_only(false);
        let rec_fast = run(scn, &c).record;
        assert_eq!(fast.len(), 3001, "{name}");
        assert!(bits(&fast) == bits(&base), "{name}: the two builds differ");
        assert!(
            rec_fast.u() == rec_base.u() && rec_fast.z1() == rec_base.z1(),
            "{name}: recorded signals differ"
        );
    }
}
