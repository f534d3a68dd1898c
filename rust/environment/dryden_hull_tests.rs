//! Tests of the Dryden realisation cut at the hull (docs/model.md section 11.1, amended):
//! the band ends at `omega_hull = 2 pi V_ref / l_hull`, the amplitudes sum to
//! `integral_0^omega_hull Phi` (closed form, checked against quadrature), the per-decade
//! variances follow the integral of `Phi`, and a seed gives the same wind at the step `h` and
//! at `h / 2` (the realisation does not depend on the step; the phasor stepper samples it).

use std::f64::consts::{PI, TAU};

use super::*;
use crate::Vec3;

/// The stratosphere turbulence (V 8 m/s, L 533 m, l_hull 230 m) with unequal sigmas.
fn strato(seed: u64) -> DrydenConfig {
    DrydenConfig {
        sigma_m_s: [0.9, 1.3, 0.5],
        seed,
        ..DrydenConfig::stratosphere(8.0)
    }
}

fn axis_terms(set: &SinusoidSet, axis: usize) -> Vec<Sinusoid> {
    set.terms()
        .iter()
        .copied()
        .filter(|t| t.axis == axis)
        .collect()
}

/// `integral_0^w Phi` by composite Simpson in `s = atan(L omega / V)` (`omega = V tan(s) / L`,
/// `d omega = V sec^2(s) / L ds`, a smooth integrand on `[0, atan(L w / V)]`): an independent
/// check of the closed form.
fn quadrature(cfg: &DrydenConfig, axis: usize, w: f64) -> f64 {
    let (l, v) = (cfg.length_m[axis], cfg.v_ref_m_s);
    let top = (l * w / v).atan();
    let n = 20_000;
    let h = top / n as f64;
    let f = |s: f64| cfg.spectrum(axis, v * s.tan() / l) * v / (l * s.cos().powi(2));
    let mut sum = f(0.0) + f(top);
    for k in 1..n {
        sum += f(k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * h / 3.0
}

/// The amended normalisation: per axis `sum a_k^2 / 2 = integral_0^omega_hi Phi` to 1e-14
/// relative, for the stratosphere turbulence, for unequal lengths, and for a band that ends
/// below the hull's cut (then the variance up to the cut is kept by the common factor).
#[test]
fn amplitudes_sum_to_the_integral_up_to_the_hull_cut() {
    let unequal = |seed| DrydenConfig {
        length_m: [533.0, 400.0, 300.0],
        v_ref_m_s: 10.0,
        hull_length_m: 180.0,
        ..strato(seed)
    };
    let short_band = |seed| DrydenConfig {
        band_v_per_l: [1e-2, 5.0],
        ..strato(seed)
    };
    for seed in 0..6 {
        for cfg in [strato(seed), unequal(seed), short_band(seed)] {
            cfg.validate().unwrap();
            let cut = cfg.hull_cut_rad_s();
            assert_eq!(cut, TAU * cfg.v_ref_m_s / cfg.hull_length_m);
            let set = cfg.realise(&Vec3::new(0.0, 3.0, 0.0));
            assert_eq!(set.terms().len(), 3 * 64);
            for a in 0..3 {
                let target = cfg.cumulative_variance(a, cut);
                assert_eq!(cfg.target_variance(a), target);
                let q = quadrature(&cfg, a, cut);
                assert!(
                    (q - target).abs() <= 1e-12 * target,
                    "axis {a}: {q} vs {target}"
                );
                let var: f64 = axis_terms(&set, a)
                    .iter()
                    .map(|t| t.amplitude_m_s.powi(2) / 2.0)
                    .sum();
                assert!(
                    (var - target).abs() <= 1e-14 * target,
                    "seed {seed} axis {a}: {var} vs {target}"
                );
                assert_eq!(set.variance()[a], var);
                let (lo, hi) = cfg.band_rad_s(a);
                assert!(hi <= cut);
                for t in axis_terms(&set, a) {
                    assert!(lo <= t.omega_rad_s && t.omega_rad_s <= hi * (1.0 + 1e-15));
                }
            }
        }
    }
}

/// The stratosphere band: 1.5e-4 to 0.22 rad/s, keeping about 96 % (u) and 93 % (v, w) of
/// sigma^2 (docs/model.md section 11.1); the first edition's band went to 1.5 rad/s.
#[test]
fn stratosphere_band_and_kept_variance() {
    let cfg = DrydenConfig::stratosphere(8.0);
    let (lo, hi) = cfg.band_rad_s(0);
    assert!((lo - 1e-2 * 8.0 / 533.0).abs() < 1e-18);
    assert_eq!(hi, TAU * 8.0 / 230.0);
    assert!((hi - 0.2185).abs() < 1e-4, "{hi}");
    let kept: Vec<f64> = (0..3)
        .map(|a| cfg.target_variance(a) / cfg.sigma_m_s[a].powi(2))
        .collect();
    // x = L omega_hull / V = 2 pi 533 / 230 = 14.56.
    let x = TAU * 533.0 / 230.0;
    assert!((kept[0] - 2.0 / PI * x.atan()).abs() < 1e-15);
    assert!((kept[0] - 0.956).abs() < 5e-4, "{kept:?}");
    for k in &kept[1..] {
        assert!((k - 0.935).abs() < 5e-4, "{kept:?}");
    }
    let point = DrydenConfig {
        hull_length_m: 0.0,
        ..cfg
    };
    assert_eq!(point.hull_cut_rad_s(), f64::INFINITY);
    assert_eq!(point.band_rad_s(0).1, 1e2 * 8.0 / 533.0);
    assert_eq!(point.target_variance(1), 0.81);
}

/// Per decade, the realised variance against the closed-form integral of `Phi`. The band is
/// set to exactly three decades below the hull's cut (`lo = omega_hull L / (1e3 V)`), 20 bins
/// per decade:
/// * each seed: the decade's Riemann sum `sum Phi(omega_k) d omega_k` (the amplitudes without
///   the common factor) lies in the rigorous bracket of the minimum and maximum of `Phi` over
///   each bin, and the exact integral too;
/// * over 32 seeds: the mean decade variance within 1.5 % of `integral_decade Phi` times the
///   factor `integral_0^omega_hull Phi / integral_band Phi` (standard error about 0.3 %, the
///   log-uniform jitter's bias `sinh(D)/D - 1` is 0.2 %).
#[test]
fn decade_variances_match_the_closed_form() {
    let seeds = 32;
    let n = 60;
    let cfg0 = DrydenConfig {
        n_per_axis: n,
        ..strato(0)
    };
    let lo_v_per_l = TAU * 533.0 / 230.0 / 1e3;
    let cfg0 = DrydenConfig {
        band_v_per_l: [lo_v_per_l, 1e2],
        ..cfg0
    };
    cfg0.validate().unwrap();
    for a in 0..3 {
        let (lo, hi) = cfg0.band_rad_s(a);
        assert!((hi / lo - 1e3).abs() < 1e-9);
        let d = (hi / lo).ln() / n as f64;
        let c = |w: f64| cfg0.cumulative_variance(a, w);
        let factor = cfg0.target_variance(a) / (c(hi) - c(lo));
        let decade = |j: usize| (lo * 10f64.powi(j as i32), lo * 10f64.powi(j as i32 + 1));
        let mut mean = [0.0; 3];
        for seed in 0..seeds {
            let cfg = DrydenConfig { seed, ..cfg0 };
            let terms = axis_terms(&cfg.realise(&Vec3::zeros()), a);
            let mut riemann = [0.0; 3];
            let mut bracket = [(0.0, 0.0); 3];
            for t in &terms {
                let k = ((t.omega_rad_s / lo).ln() / d).floor() as usize;
                let (e0, e1) = (lo * (k as f64 * d).exp(), lo * ((k + 1) as f64 * d).exp());
                assert!(e0 <= t.omega_rad_s && t.omega_rad_s <= e1);
                let j = k / 20;
                let phi = cfg.spectrum(a, t.omega_rad_s);
                // a_k^2 / 2 = scale^2 Phi(omega_k) d omega_k: the scale from this term.
                let scale2 = t.amplitude_m_s.powi(2) / (2.0 * phi * (e1 - e0));
                riemann[j] += t.amplitude_m_s.powi(2) / 2.0 / scale2;
                mean[j] += t.amplitude_m_s.powi(2) / 2.0 / seeds as f64;
                let (mut pmin, mut pmax) = (f64::INFINITY, 0.0f64);
                for i in 0..=200 {
                    let p = cfg.spectrum(a, e0 + (e1 - e0) * i as f64 / 200.0);
                    (pmin, pmax) = (pmin.min(p), pmax.max(p));
                }
                // The v/w shape peaks at x = 1/sqrt 3.
                let crit = cfg.v_ref_m_s / (cfg.length_m[a] * 3f64.sqrt());
                if a > 0 && e0 < crit && crit < e1 {
                    pmax = pmax.max(cfg.spectrum(a, crit));
                }
                bracket[j].0 += pmin * (1.0 - 1e-9) * (e1 - e0);
                bracket[j].1 += pmax * (1.0 + 1e-9) * (e1 - e0);
            }
            for j in 0..3 {
                let (b0, b1) = bracket[j];
                let (d0, d1) = decade(j);
                let exact = c(d1) - c(d0);
                assert!(
                    b0 <= riemann[j] && riemann[j] <= b1,
                    "axis {a} seed {seed} decade {j}"
                );
                assert!(
                    b0 <= exact && exact <= b1,
                    "axis {a} decade {j}: the integral"
                );
            }
        }
        for (j, m) in mean.iter().enumerate() {
            let (d0, d1) = decade(j);
            let want = (c(d1) - c(d0)) * factor;
            assert!(
                (m - want).abs() <= 0.015 * want,
                "axis {a} decade {j}: {m} vs {want}"
            );
        }
    }
}

/// One seed, one wind for every step: the realisation depends on the configuration only, and
/// the phasor stepper of the RK4 loop (stages at `t`, `t + h/2`, `t + h`) at `h = 0.02 s` and at
/// `h / 2` gives the same wind at their common instants over the 1800 s stratosphere run (to
/// the stepper's round-off, 1e-13 of `sum |a|`), both equal to the exact evaluation. The same
/// step twice gives the same bits.
#[test]
fn seeds_are_reproducible_at_h_and_h_over_2() {
    let mean = Vec3::new(0.0, 3.0, 0.0);
    let set = strato(9).realise(&mean);
    let again = strato(9).realise(&mean);
    assert_eq!(set, again);
    assert_ne!(set, strato(10).realise(&mean));
    let scale: (f64, f64) = set.terms().iter().fold((0.0, 0.0), |(s, sd), t| {
        (
            s + t.amplitude_m_s.abs(),
            sd + (t.amplitude_m_s * t.omega_rad_s).abs(),
        )
    });
    let h = 0.02;
    let steps: u64 = if cfg!(debug_assertions) {
        9_000
    } else {
        90_000
    };
    let mut coarse = TurbulenceStepper::new(&set, 0.0, h / 2.0, DEFAULT_RESYNC_EVERY).unwrap();
    let mut twin = coarse.clone();
    let mut fine = TurbulenceStepper::new(&again, 0.0, h / 4.0, DEFAULT_RESYNC_EVERY).unwrap();
    let mut worst: f64 = 0.0;
    for i in 1..=steps {
        let (mid, end) = coarse.advance2();
        assert_eq!((mid, end), twin.advance2());
        let (_, f_mid) = fine.advance2();
        let (_, f_end) = fine.advance2();
        if i % 7 == 0 || i == steps {
            let t = i as f64 * h;
            let exact = set.eval(t);
            for (x, y) in [(end, f_end), (end, exact), (mid, f_mid)] {
                let e = ((x.w_m_s - y.w_m_s).amax() / scale.0)
                    .max((x.wdot_m_s2 - y.wdot_m_s2).amax() / scale.1);
                worst = worst.max(e);
            }
        }
    }
    assert!(worst < 1e-13, "worst relative difference {worst:e}");
    assert_eq!(coarse.time_s(), fine.time_s());
}
