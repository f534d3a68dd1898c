//! Tests of [`super`]: `atan2`, `hypot` and `round` against libm / std.

use super::*;
use crate::fastmath::atan4::{atan2_4, atan2_kernel, atan2_lanes};
use crate::simd::isa::{Avx2, Isa, IsaLanes, Kernel};
use crate::simd::{Lane4, F4};

/// `atan2_lanes` on the four-lane type of an instruction-set build.
struct Atan4([f64; 4], [f64; 4]);
impl Kernel for Atan4 {
    type Output = [f64; 4];
    #[inline(always)]
    fn run<I: Isa>(self, _: I) -> [f64; 4] {
        atan2_lanes(I::L4::from_array(self.0), I::L4::from_array(self.1)).to_array()
    }
}

/// Distance in units in the last place (0 for equal values, including `0 == -0`).
fn ulps(a: f64, b: f64) -> u64 {
    if a == b {
        return 0;
    }
    let key = |v: f64| {
        let i = v.to_bits() as i64;
        if i < 0 {
            i64::MIN - i
        } else {
            i
        }
    };
    key(a).abs_diff(key(b))
}

/// splitmix64 as a uniform f64 in [0, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    fn sign(&mut self) -> f64 {
        if self.next() < 0.5 {
            -1.0
        } else {
            1.0
        }
    }
}

/// Same bits, or both NaN.
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

#[test]
fn atan2_matches_libm() {
    let mut worst = 0;
    let mut n = 0u64;
    let mut ones = 0u64;
    let mut check = |y: f64, x: f64| {
        let (got, want) = (atan2(y, x), y.atan2(x));
        let e = ulps(got, want);
        assert!(
            e <= 2,
            "atan2({y:e}, {x:e}) = {got:e}, libm {want:e} ({e} ulp)"
        );
        assert_eq!(
            got.is_sign_negative(),
            want.is_sign_negative(),
            "sign at ({y}, {x})"
        );
        ones += (e == 1) as u64;
        worst = worst.max(e);
        n += 1;
    };
    let mut rng = Rng(1);
    // Random angles and radii.
    for _ in 0..1_000_000 {
        let a = (2.0 * rng.next() - 1.0) * PI;
        let r = 10f64.powf(20.0 * rng.next() - 10.0);
        check(r * a.sin(), r * a.cos());
    }
    // Independent components over a wide exponent range (tiny and huge ratios).
    for _ in 0..1_000_000 {
        let y = rng.sign() * (1.0 + rng.next()) * 2f64.powi((1200.0 * rng.next()) as i32 - 600);
        let x = rng.sign() * (1.0 + rng.next()) * 2f64.powi((1200.0 * rng.next()) as i32 - 600);
        check(y, x);
    }
    // Ratios at the branch points 0.66, 1 and tan(3 pi / 8), in every quadrant.
    for r0 in [0.66, 1.0, TAN_3PI_8, 0.0, 1e-8, 1e8] {
        for _ in 0..20_000 {
            let r = r0 * (1.0 + 1e-6 * (2.0 * rng.next() - 1.0)) + 1e-300;
            let x = rng.sign() * 10f64.powf(10.0 * rng.next() - 5.0);
            check(rng.sign() * r * x.abs(), x);
            check(x, rng.sign() * r * x.abs());
        }
        let mut r = r0;
        for _ in 0..64 {
            check(r, 1.0);
            check(-r, -1.0);
            r = f64::from_bits(r.to_bits() + 1);
        }
    }
    // Subnormal and near-limit finite inputs on the fast path.
    let tiny = [
        5e-324,
        1e-310,
        f64::MIN_POSITIVE,
        1e-200,
        1.0,
        1e200,
        9.9e299,
    ];
    for &a in &tiny {
        for &b in &tiny {
            for (sy, sx) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                check(sy * a, sx * b);
            }
        }
    }
    println!("atan2: worst {worst} ulp over {n} inputs ({ones} off by 1 ulp)");
    assert!(worst <= 2, "worst {worst} ulp over {n} inputs");
    // Special values: bit-identical to libm (signed zeros, +-pi, +-pi/2, NaN, infinities).
    let specials = [
        0.0,
        -0.0,
        5e-324,
        -5e-324,
        1.0,
        -1.0,
        1e300,
        -1e300,
        f64::MAX,
        -f64::MAX,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];
    for &y in &specials {
        for &x in &specials {
            let (got, want) = (atan2(y, x), y.atan2(x));
            assert!(same(got, want), "atan2({y}, {x}) = {got}, libm {want}");
        }
    }
    assert_eq!(atan2(0.0, 5.0).to_bits(), 0.0f64.to_bits());
    assert_eq!(atan2(-0.0, 5.0).to_bits(), (-0.0f64).to_bits());
    assert_eq!(atan2(0.0, -5.0), PI);
    assert_eq!(atan2(-0.0, -5.0), -PI);
    assert_eq!(atan2(3.0, 0.0), FRAC_PI_2);
    assert_eq!(atan2(3.0, -0.0), FRAC_PI_2);
    assert_eq!(atan2(-3.0, -0.0), -FRAC_PI_2);
}

#[test]
fn hypot_matches_libm() {
    let mut rng = Rng(2);
    let mut worst = 0;
    for _ in 0..1_000_000 {
        let x = rng.sign() * rng.next() * 10f64.powf(640.0 * rng.next() - 320.0);
        let y = rng.sign() * rng.next() * 10f64.powf(640.0 * rng.next() - 320.0);
        let e = ulps(hypot(x, y), x.hypot(y));
        worst = worst.max(e);
    }
    assert!(worst <= 1, "hypot: worst {worst} ulp");
    let specials = [
        0.0,
        -0.0,
        5e-324,
        1e-160,
        1e-150,
        3.0,
        -4.0,
        1e150,
        1e154,
        1e160,
        9e307,
        f64::MAX,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];
    for &x in &specials {
        for &y in &specials {
            let (got, want) = (hypot(x, y), x.hypot(y));
            assert!(
                same(got, want) || ulps(got, want) <= 1,
                "hypot({x}, {y}) = {got}, libm {want}"
            );
            if !(got.is_finite() && got > 0.0) {
                assert!(same(got, want), "hypot({x}, {y}) = {got}, libm {want}");
            }
        }
    }
    assert_eq!(hypot(3.0, -4.0), 5.0);
}

#[test]
fn round_matches_std() {
    let mut rng = Rng(3);
    let check = |x: f64| assert!(same(round(x), x.round()), "round({x})");
    for _ in 0..200_000 {
        let x = rng.sign() * rng.next() * 10f64.powf(20.0 * rng.next() - 3.0);
        check(x);
        check(x.trunc() + 0.5);
        check(x.trunc() - 0.5);
    }
    let two52 = 4_503_599_627_370_496.0;
    for x in [
        0.0,
        -0.0,
        0.5,
        -0.5,
        0.499_999_999_999_999_94,
        -0.499_999_999_999_999_94,
        1.5,
        -2.5,
        5e-324,
        -5e-324,
        two52 - 0.5,
        -(two52 - 0.5),
        two52,
        two52 + 1.0,
        1e300,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ] {
        check(x);
    }
}

/// `f64::from_bits(v.to_bits() + k)` for a signed step `k` (the next doubles of the same sign).
fn step_ulps(v: f64, k: i64) -> f64 {
    f64::from_bits((v.to_bits() as i64 + k) as u64)
}

/// `(y, x)` inputs for the lane tests: every octant and sign, zeros of both signs, ratios at
/// and around the branch points (0.66, 1, tan(3 pi/8)), tiny, huge, subnormal, infinite and
/// NaN components.
fn lane_inputs() -> Vec<(f64, f64)> {
    let mut rng = Rng(4);
    let mut v = Vec::new();
    for _ in 0..200_000 {
        let a = (2.0 * rng.next() - 1.0) * PI;
        let r = 10f64.powf(20.0 * rng.next() - 10.0);
        v.push((r * a.sin(), r * a.cos()));
    }
    for _ in 0..200_000 {
        let y = rng.sign() * (1.0 + rng.next()) * 2f64.powi((1300.0 * rng.next()) as i32 - 650);
        let x = rng.sign() * (1.0 + rng.next()) * 2f64.powi((1300.0 * rng.next()) as i32 - 650);
        v.push((y, x));
    }
    for r0 in [0.66, 1.0, TAN_3PI_8, 1e-8, 1e8] {
        for _ in 0..5_000 {
            let x = rng.sign() * 10f64.powf(10.0 * rng.next() - 5.0);
            // |y| = fl(r0 |x|) and its neighbours: both sides of each branch test.
            let y0 = r0 * x.abs();
            for k in -3..=3 {
                let y = rng.sign() * step_ulps(y0, k);
                v.push((y, x));
                v.push((x, y));
            }
        }
    }
    let specials = [
        0.0,
        -0.0,
        5e-324,
        -5e-324,
        1e-310,
        1e-300,
        -1e-300,
        1e-150,
        0.66,
        -1.0,
        TAN_3PI_8,
        3.0,
        1e150,
        -1e300,
        9.9e299,
        f64::MAX,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];
    for &y in &specials {
        for &x in &specials {
            v.push((y, x));
        }
    }
    v
}

#[test]
fn atan2_lanes_bit_identical_to_atan2() {
    let inputs = lane_inputs();
    // The generic kernel on f64, for in-range inputs.
    let mut in_range = 0;
    for &(y, x) in &inputs {
        if (ATAN2_MIN..ATAN2_MAX).contains(&(x.abs() + y.abs())) {
            let (got, want) = (atan2_kernel(y, x), atan2(y, x));
            assert_eq!(got.to_bits(), want.to_bits(), "kernel atan2({y:e}, {x:e})");
            in_range += 1;
        }
    }
    assert!(in_range > inputs.len() * 9 / 10);
    // Four lanes: consecutive inputs (mostly all in range), and each input in every lane
    // position next to in-range ones (so one out-of-range lane takes the scalar path).
    let avx2 = Avx2::detect();
    let check = |y: [f64; 4], x: [f64; 4]| {
        let got = atan2_4(y, x);
        if let Some(isa) = avx2 {
            let got_avx = isa.run(Atan4(y, x));
            for i in 0..4 {
                assert!(
                    same(got_avx[i], got[i]),
                    "AVX2 lane {i}: atan2({:e}, {:e})",
                    y[i],
                    x[i]
                );
            }
        }
        for i in 0..4 {
            let want = atan2(y[i], x[i]);
            assert!(
                same(got[i], want),
                "lane {i}: atan2({:e}, {:e}) = {:e}, scalar {want:e}",
                y[i],
                x[i],
                got[i]
            );
        }
    };
    for c in inputs.chunks_exact(4) {
        let (y, x) = (
            [c[0].0, c[1].0, c[2].0, c[3].0],
            [c[0].1, c[1].1, c[2].1, c[3].1],
        );
        check(y, x);
        // The portable F4 kernel (the fallback off x86-64) on in-range lanes.
        let in_range = (0..4).all(|i| (ATAN2_MIN..ATAN2_MAX).contains(&(x[i].abs() + y[i].abs())));
        if in_range {
            let got = atan2_kernel(F4(y), F4(x)).to_array();
            for i in 0..4 {
                assert_eq!(got[i].to_bits(), atan2(y[i], x[i]).to_bits(), "F4 lane {i}");
            }
        }
    }
    for (n, &(y, x)) in inputs.iter().enumerate().step_by(7) {
        let lane = n % 4;
        let mut ys = [0.3, -2.0, 1e-3, 0.0];
        let mut xs = [1.0, 0.5, -7.0, 1.0];
        ys[lane] = y;
        xs[lane] = x;
        check(ys, xs);
    }
}
