//! Tests of the Dryden realisation with a point hull (`hull_length_m = 0`, the first edition
//! of docs/model.md section 11.1: band `[1e-2, 1e2] V/L`, variance `sigma^2`): amplitudes
//! against sigma and the spectrum, per-decade variances against the integral of Phi, seeds,
//! the (u, v, w) frame and its NED replay, and the time-domain standard deviation. The hull's
//! cut is tested in `dryden_hull_tests.rs`.

use super::*;
use crate::{Mat3, Vec3};

fn dryden(seed: u64) -> DrydenConfig {
    DrydenConfig {
        sigma_m_s: [0.9, 1.3, 0.5],
        length_m: [533.0, 400.0, 300.0],
        v_ref_m_s: 10.0,
        seed,
        n_per_axis: 64,
        band_v_per_l: [1e-2, 1e2],
        hull_length_m: 0.0,
    }
}

fn mean() -> Vec3 {
    Vec3::new(3.0, 4.0, 0.5)
}

fn axis_terms(set: &SinusoidSet, axis: usize) -> Vec<Sinusoid> {
    set.terms()
        .iter()
        .copied()
        .filter(|t| t.axis == axis)
        .collect()
}

/// Bin index of `omega` and the bin `[edge, edge e^D]` of `axis`.
fn bin(cfg: &DrydenConfig, axis: usize, omega: f64) -> (usize, f64, f64) {
    let (lo, hi) = cfg.band_rad_s(axis);
    let d = (hi / lo).ln() / cfg.n_per_axis as f64;
    let k = ((omega / lo).ln() / d).floor() as usize;
    let edge = lo * (k as f64 * d).exp();
    (k, edge, edge * d.exp())
}

#[test]
fn dryden_amplitudes_give_sigma_squared_exactly() {
    for seed in 0..6 {
        let cfg = dryden(seed);
        let set = cfg.realise(&mean());
        assert_eq!(set.terms().len(), 3 * 64);
        for (a, var) in set.variance().iter().enumerate() {
            let s2 = cfg.sigma_m_s[a].powi(2);
            assert!((var - s2).abs() <= 1e-14 * s2, "axis {a}: {var} vs {s2}");
        }
    }
}

/// Every bin holds exactly one frequency, and `a_k^2 / (2 Phi(omega_k) d omega_k)` is the
/// same constant for all terms of an axis (the rescaling factor squared).
#[test]
fn dryden_amplitudes_follow_the_spectrum() {
    let cfg = dryden(11);
    let set = cfg.realise(&mean());
    for a in 0..3 {
        let terms = axis_terms(&set, a);
        let mut seen = [false; 64];
        let mut ratios = Vec::new();
        for t in &terms {
            let (k, e0, e1) = bin(&cfg, a, t.omega_rad_s);
            assert!(e0 <= t.omega_rad_s && t.omega_rad_s <= e1);
            assert!(!seen[k], "two frequencies in bin {k}");
            seen[k] = true;
            let phi = cfg.spectrum(a, t.omega_rad_s);
            ratios.push(t.amplitude_m_s.powi(2) / (2.0 * phi * (e1 - e0)));
            assert!((0.0..std::f64::consts::TAU).contains(&t.phase_rad));
        }
        assert!(seen.iter().all(|&s| s));
        let r0 = ratios[0];
        for r in &ratios {
            assert!((r - r0).abs() < 1e-10 * r0, "axis {a}: {r} vs {r0}");
        }
        // The factor puts back the variance outside the band (about 1 %; u: 1.27 %) and
        // corrects one seed's jittered Riemann sum over the band (a few %: 3 % here on v).
        let (lo, hi) = cfg.band_rad_s(a);
        let in_band = cfg.cumulative_variance(a, hi) - cfg.cumulative_variance(a, lo);
        let s2 = cfg.sigma_m_s[a].powi(2);
        assert!(in_band < s2 && in_band > 0.985 * s2, "axis {a}");
        assert!(
            (r0 - s2 / in_band).abs() < 0.06 * r0,
            "axis {a}: factor {r0}"
        );
    }
}

/// `min` and `max` of `Phi` over `[e0, e1]` (dense sampling plus the edges and the maximum of
/// the v/w shape at `x = 1/sqrt 3`).
fn phi_range(cfg: &DrydenConfig, a: usize, e0: f64, e1: f64) -> (f64, f64) {
    let mut pts: Vec<f64> = (0..=200)
        .map(|i| e0 + (e1 - e0) * i as f64 / 200.0)
        .collect();
    let crit = cfg.v_ref_m_s / (cfg.length_m[a] * 3f64.sqrt());
    if e0 < crit && crit < e1 {
        pts.push(crit);
    }
    let vals: Vec<f64> = pts.iter().map(|&w| cfg.spectrum(a, w)).collect();
    let lo = vals.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = vals.iter().cloned().fold(0.0, f64::max);
    (lo * (1.0 - 1e-9), hi * (1.0 + 1e-9))
}

/// Per decade (16 bins each), the realised variance against the integral of `Phi`:
/// * each seed: the Riemann sum `sum Phi(omega_k) d omega_k` lies between the sums of the
///   minimum and of the maximum of `Phi` over each bin (a rigorous bracket; its width, up to
///   30 % where `Phi ~ omega^-2`, is the per-seed tolerance);
/// * over 32 seeds: the mean decade share `sum_decade a_k^2 / 2 / sigma^2` within 1.5 % of
///   `integral_decade Phi / integral_band Phi` (relative jitter error per bin <= 15 %, 16 bins
///   and 32 seeds: standard error <= 0.15 / sqrt(12 * 16 * 32) ~ 0.2 %; the log-uniform
///   jitter's bias `sinh(D)/D - 1` is 0.35 %).
#[test]
fn dryden_decade_variances_match_the_spectrum_integral() {
    let seeds = 32;
    for a in 0..3 {
        let mut share = [0.0; 4];
        let mut want = [0.0; 4];
        let cfg0 = dryden(0);
        let (lo, hi) = cfg0.band_rad_s(a);
        let band = cfg0.cumulative_variance(a, hi) - cfg0.cumulative_variance(a, lo);
        for (j, w) in want.iter_mut().enumerate() {
            let (d0, d1) = (lo * 10f64.powi(j as i32), lo * 10f64.powi(j as i32 + 1));
            *w = (cfg0.cumulative_variance(a, d1) - cfg0.cumulative_variance(a, d0)) / band;
        }
        for seed in 0..seeds {
            let cfg = dryden(seed);
            let set = cfg.realise(&mean());
            let s2 = cfg.sigma_m_s[a].powi(2);
            let terms = axis_terms(&set, a);
            let t0 = terms[0];
            let (_, e0, e1) = bin(&cfg, a, t0.omega_rad_s);
            let factor =
                t0.amplitude_m_s.powi(2) / (2.0 * cfg.spectrum(a, t0.omega_rad_s) * (e1 - e0));
            let mut riemann = [0.0; 4];
            let mut bracket = [(0.0, 0.0); 4];
            for t in &terms {
                let (k, e0, e1) = bin(&cfg, a, t.omega_rad_s);
                let j = k / 16;
                riemann[j] += t.amplitude_m_s.powi(2) / 2.0 / factor;
                share[j] += t.amplitude_m_s.powi(2) / 2.0 / s2 / seeds as f64;
                let (pmin, pmax) = phi_range(&cfg, a, e0, e1);
                bracket[j].0 += pmin * (e1 - e0);
                bracket[j].1 += pmax * (e1 - e0);
            }
            for j in 0..4 {
                let (b0, b1) = bracket[j];
                assert!(
                    b0 <= riemann[j] && riemann[j] <= b1,
                    "axis {a} seed {seed} decade {j}: {} not in [{b0}, {b1}]",
                    riemann[j]
                );
                let d0 = lo * 10f64.powi(j as i32);
                let exact = cfg.cumulative_variance(a, 10.0 * d0) - cfg.cumulative_variance(a, d0);
                assert!(
                    b0 <= exact && exact <= b1,
                    "the integral is in the bracket too"
                );
            }
        }
        for j in 0..4 {
            assert!(
                (share[j] - want[j]).abs() <= 0.015 * want[j],
                "axis {a} decade {j}: share {} vs {}",
                share[j],
                want[j]
            );
        }
    }
}

#[test]
fn seeds_are_reproducible_and_distinct() {
    let a = dryden(42).realise(&mean());
    let b = dryden(42).realise(&mean());
    let bits = |s: &SinusoidSet| -> Vec<[u64; 3]> {
        s.terms()
            .iter()
            .map(|t| [t.amplitude_m_s, t.omega_rad_s, t.phase_rad].map(f64::to_bits))
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    let c = dryden(43).realise(&mean());
    let differ = a
        .terms()
        .iter()
        .zip(c.terms())
        .filter(|(x, y)| x.phase_rad != y.phase_rad)
        .count();
    assert_eq!(differ, a.terms().len());
    let (wa, wc) = (a.eval(100.0).w_m_s, c.eval(100.0).w_m_s);
    assert!((wa - wc).norm() > 1e-3);
    // Evaluated on another thread: the same bits.
    let here = a.eval(123.456);
    let there = std::thread::spawn(move || b.eval(123.456)).join().unwrap();
    assert_eq!(here, there);
}

#[test]
fn dryden_frame_follows_the_mean_wind_and_replays_as_ned_terms() {
    let cfg = dryden(5);
    let set = cfg.realise(&mean());
    let f = set.frame().unwrap();
    let want = Mat3::new(0.6, -0.8, 0.0, 0.8, 0.6, 0.0, 0.0, 0.0, 1.0);
    assert!((f - want).norm() < 1e-15);
    assert!(DrydenConfig::frame(&Vec3::new(0.0, 0.0, 2.0)).is_none());
    let replay = SinusoidSet::ned(set.ned_terms(), "terms").unwrap();
    assert!(replay.frame().is_none());
    assert_eq!(replay.terms().len(), 2 * 64 + 2 * 64 + 64);
    for k in 0..50 {
        let t = 37.3 * k as f64;
        let (x, y) = (set.eval(t), replay.eval(t));
        assert!((x.w_m_s - y.w_m_s).norm() < 1e-13, "t = {t}");
        assert!((x.wdot_m_s2 - y.wdot_m_s2).norm() < 1e-13, "t = {t}");
    }
    // Without a horizontal mean wind, u = north.
    let plain = cfg.realise(&Vec3::zeros());
    assert!(plain.frame().is_none());
    assert_eq!(plain.ned_terms(), plain.terms());
}

/// Time-domain standard deviation of single realisations over 2e4 L/V (V/L = 1 s^-1 here, so
/// the lowest frequency, 1e-2 rad/s, has 32 periods in the window; docs/model.md section 11.1's 1800 s at
/// V/L = 10/533 is only 34 L/V, hence its 0.8 to 1.1 sigma scatter), averaged over 4 seeds
/// (root mean square of the four): within 5 % of sigma on each axis.
#[test]
fn time_domain_standard_deviation_is_sigma() {
    let mut var_sum = [0.0; 3];
    let seeds = 4;
    for seed in 0..seeds {
        let cfg = DrydenConfig {
            length_m: [100.0; 3],
            v_ref_m_s: 100.0,
            ..dryden(100 + seed)
        };
        let set = cfg.realise(&Vec3::zeros());
        let n = 54_000;
        let (mut s1, mut s2) = ([0.0; 3], [0.0; 3]);
        for k in 0..n {
            let w = set.eval(0.37 * k as f64).w_m_s;
            for a in 0..3 {
                s1[a] += w[a];
                s2[a] += w[a] * w[a];
            }
        }
        for a in 0..3 {
            let m = s1[a] / n as f64;
            let v = s2[a] / n as f64 - m * m;
            let sig = cfg.sigma_m_s[a];
            // Each realisation alone is already close (loose bound: 20 %).
            assert!(
                (v.sqrt() / sig - 1.0).abs() < 0.2,
                "seed {seed} axis {a}: {}",
                v.sqrt()
            );
            var_sum[a] += v / (sig * sig) / seeds as f64;
        }
    }
    for (a, v) in var_sum.iter().enumerate() {
        assert!(
            (v.sqrt() - 1.0).abs() < 0.05,
            "axis {a}: rms std / sigma = {}",
            v.sqrt()
        );
    }
}
