//! `sin_cos` without a libm call: Cody-Waite reduction by pi/2 (three-part constant) and the
//! Cephes minimax polynomials on [-pi/4, pi/4]. Accurate to about 1 ulp for |x| < 1e5 rad
//! (tested against libm to 4e-16 absolute), falls back to libm beyond. Used for the attitude
//! trigonometry of the hot loop, where it is about 3x cheaper than glibc's `sincos`.
//!
//! Also for the hot loop (the reference attitude): [`atan2`] (Cephes `atan` reduction and
//! rational approximation, within 2 ulp of libm), [`hypot`] (the plain formula for moderate
//! inputs) and [`round`] (no libcall); each falls back to libm, or is exact, outside its fast
//! range (see their docs).

use std::f64::consts::{FRAC_2_PI, FRAC_PI_2, FRAC_PI_4, PI};
use std::ops::{Add, Mul, Sub};

use crate::simd::{Lane4, F4};

// pi/2 = P1 + P2 + P3, P1 and P2 with trailing zero bits so that k * P1, k * P2 are exact.
const P1: f64 = 1.570_796_251_296_997_070_31;
const P2: f64 = 7.549_789_415_861_596_353_35e-8;
const P3: f64 = 5.390_302_858_158_119_052_90e-15;

const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

const S: [f64; 6] = [
    1.589_623_015_765_465_680_60e-10,
    -2.505_074_776_285_780_728_66e-8,
    2.755_731_362_138_572_452_13e-6,
    -1.984_126_982_958_953_859_96e-4,
    8.333_333_333_322_118_588_78e-3,
    -1.666_666_666_666_663_072_95e-1,
];
const C: [f64; 6] = [
    -1.135_853_652_138_768_173_00e-11,
    2.087_570_084_197_473_167_78e-9,
    -2.755_731_417_929_673_881_12e-7,
    2.480_158_728_885_170_453_48e-5,
    -1.388_888_888_887_305_641_16e-3,
    4.166_666_666_666_659_292_18e-2,
];

/// Arithmetic the kernel needs; implemented by `f64` and by the four-lane [`F4`].
trait Lane:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
{
}
impl Lane for f64 {}
impl<V: Lane4> Lane for V {}

/// `(k, sin r, cos r)` with `x = k pi/2 + r`, `|r| <= pi/4` (for `|x| < 1e5`).
#[inline(always)]
fn kernel<T: Lane>(x: T) -> (T, T, T) {
    // Round to nearest by the 1.5 * 2^52 trick: exact for |x * 2/pi| < 2^51, and a single
    // add/sub pair where `f64::round` is a library call on the baseline x86-64 target (no
    // SSE4.1 `roundsd`). Ties go to even instead of away from zero; either keeps |r| <= pi/4.
    let k = (x * FRAC_2_PI + ROUND_MAGIC) - ROUND_MAGIC;
    let r = ((x - k * P1) - k * P2) - k * P3;
    let z = r * r;
    let ps = ((((z * S[0] + S[1]) * z + S[2]) * z + S[3]) * z + S[4]) * z + S[5];
    let pc = ((((z * C[0] + C[1]) * z + C[2]) * z + C[3]) * z + C[4]) * z + C[5];
    // 1 - z/2 + z^2 pc, written with the constant on the right (the same IEEE operations).
    (k, r + r * z * ps, (z * -0.5 + 1.0) + z * z * pc)
}

/// `(sin x, cos x)` from the kernel's `sin r`, `cos r` and the quadrant `k`.
#[inline(always)]
fn quadrant(k: f64, s: f64, c: f64) -> (f64, f64) {
    // Branch-free form of: 0 => (s, c), 1 => (c, -s), 2 => (-s, -c), 3 => (-c, s).
    let k = k as i64;
    let (s1, c1) = if k & 1 == 0 { (s, c) } else { (c, s) };
    let s2 = if k & 2 == 0 { s1 } else { -s1 };
    let c2 = if (k + 1) & 2 == 0 { c1 } else { -c1 };
    (s2, c2)
}

/// `(sin x, cos x)`.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if !(x.abs() < 1.0e5) {
        return x.sin_cos();
    }
    let (k, s, c) = kernel(x);
    quadrant(k, s, c)
}

/// `(sin, cos)` of three angles at once, on four lanes: bit-identical to three [`sin_cos`]
/// calls (the same operations per lane).
#[inline(always)]
pub fn sin_cos3(x: [f64; 3]) -> [(f64, f64); 3] {
    sin_cos3_on::<F4>(x)
}

/// [`sin_cos3`] on lanes `V`, the quadrant chosen by lanewise selects (the same values as
/// [`quadrant`]'s).
#[inline(always)]
pub fn sin_cos3_on<V: Lane4>(x: [f64; 3]) -> [(f64, f64); 3] {
    if !(x[0].abs() < 1.0e5 && x[1].abs() < 1.0e5 && x[2].abs() < 1.0e5) {
        return [sin_cos(x[0]), sin_cos(x[1]), sin_cos(x[2])];
    }
    let (k, s, c) = kernel(V::from_array([x[0], x[1], x[2], 0.0]));
    // m = k mod 4 in {0, 1, 2, 3}: floor(k / 4) = round((k - 1.5) / 4) for integer k (never a
    // tie), all exact for |k| < 2^51.
    let m = k - ((((k - 1.5) * 0.25 + ROUND_MAGIC) - ROUND_MAGIC) * 4.0);
    let (ns, nc) = (s * -1.0, c * -1.0);
    let (m0, m1, m2) = (V::splat(0.0), V::splat(1.0), V::splat(2.0));
    // 0 => (s, c), 1 => (c, -s), 2 => (-s, -c), 3 => (-c, s).
    let sin = m.eq_select(m0, s, m.eq_select(m1, c, m.eq_select(m2, ns, nc)));
    let cos = m.eq_select(m0, c, m.eq_select(m1, ns, m.eq_select(m2, nc, s)));
    let (sn, cs) = (sin.to_array(), cos.to_array());
    [(sn[0], cs[0]), (sn[1], cs[1]), (sn[2], cs[2])]
}

// Cephes `atan` (Moshier): atan(z) = z + z * z^2 P(z^2) / Q(z^2) on |z| <= 0.66 (Q monic); the
// coefficients written with the shortest digits that give the same doubles.
const ATAN_P: [f64; 5] = [
    -8.750_608_600_031_904e-1,
    -1.615_753_718_733_365_2e1,
    -7.500_855_792_314_705e1,
    -1.228_866_684_490_136_1e2,
    -6.485_021_904_942_025e1,
];
const ATAN_Q: [f64; 5] = [
    2.485_846_490_142_306_2e1,
    1.650_270_098_316_988_5e2,
    4.328_810_604_912_902_7e2,
    4.853_903_996_359_137e2,
    1.945_506_571_482_614e2,
];
/// tan(3 pi / 8) = 1 + sqrt(2).
const TAN_3PI_8: f64 = 2.414213562373095;
// Multiples of pi as `HI + LO` (HI the nearest double, LO the rest, the Cephes "MOREBITS").
const PI_LO: f64 = 1.2246467991473532e-16;
const FRAC_PI_2_LO: f64 = 6.123233995736766e-17;
const FRAC_PI_4_LO: f64 = 3.061616997868383e-17;
const FRAC_3PI_4_HI: f64 = 2.356194490192345;
const FRAC_3PI_4_LO: f64 = 9.184850993605148e-17;
/// `atan2`'s fast path: `ATAN2_MIN <= |x| + |y| < ATAN2_MAX` (the upper bound so that
/// `TAN_3PI_8 |x|` cannot overflow, the lower one so that the branch tests `r > tan(3 pi/8)`,
/// `r <= 0.66` are not distorted by subnormal rounding of `TAN_3PI_8 |x|`, `0.66 |x|`).
const ATAN2_MAX: f64 = 1.0e300;
const ATAN2_MIN: f64 = 1.0e-300;

/// Four-quadrant `atan2(y, x)` in `[-pi, pi]` without a libm call, for the reference
/// attitude of the hot loop (about 60 instructions inlined, against about 120 for glibc's).
///
/// Method: the Cephes `atan` reduction of `r = |y| / |x|` (`r > tan(3 pi/8)`: `pi/2 +
/// atan(-|x|/|y|)`; `r <= 0.66`: `atan(|y|/|x|)`; otherwise `pi/4 + atan((|y| - |x|) / (|y| +
/// |x|))`, the ratios formed from `x`, `y` directly), its rational approximation on `[0, 0.66]`,
/// the quadrant offset `pi - ...` for `x < 0` (or `x = -0`), with each offset `pi/4, pi/2, 3 pi/4,
/// pi` carried as two doubles, and the sign of `y` copied onto the result.
///
/// Accuracy: within 2 ulp of `f64::atan2` (glibc's, itself within 1 ulp) on 2.2 M tested
/// inputs (random angles and magnitudes, independent components over 2^-600..2^600, ratios
/// near the branch points, tiny and subnormal ratios): 96.7 % equal, 3.3 % 1 ulp off, one 2 ulp
/// (a ratio near 0.66, where the rounding of `|y| / |x|` and the polynomial error add up).
/// Special values behave like libm: `atan2(+-0, x) = +-0` for `x > 0` or `x = +0`, `+-pi`
/// for `x < 0` or `x = -0`; `atan2(y, +-0) = +-pi/2` for `y != 0`.
/// Range: the fast path needs `1e-300 <= |x| + |y| < 1e300` (finite, and not both zero or
/// tiny); otherwise (infinities, NaN, `(+-0, +-0)`, huge or tiny inputs) it calls
/// `f64::atan2`, so those results are libm's exactly.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let sum = ax + ay; // bounds both; NaN if either is
    if !(ATAN2_MIN..ATAN2_MAX).contains(&sum) {
        return atan2_libm(y, x);
    }
    // atan(ay / ax) = base + atan(z), |z| <= 0.66.
    let (z, (hi, lo)) = if ay > TAN_3PI_8 * ax {
        (-ax / ay, (FRAC_PI_2, FRAC_PI_2_LO))
    } else if ay <= 0.66 * ax {
        (ay / ax, (0.0, 0.0))
    } else {
        ((ay - ax) / sum, (FRAC_PI_4, FRAC_PI_4_LO))
    };
    // For x < 0 the angle is pi - base - atan(z) = (pi - base) + atan(-z).
    let (z, hi, lo) = if x.is_sign_negative() {
        let (h, l) = if hi == 0.0 {
            (PI, PI_LO)
        } else if hi == FRAC_PI_4 {
            (FRAC_3PI_4_HI, FRAC_3PI_4_LO)
        } else {
            (hi, lo)
        };
        (-z, h, l)
    } else {
        (z, hi, lo)
    };
    let zz = z * z;
    let p = (((ATAN_P[0] * zz + ATAN_P[1]) * zz + ATAN_P[2]) * zz + ATAN_P[3]) * zz + ATAN_P[4];
    let q =
        ((((zz + ATAN_Q[0]) * zz + ATAN_Q[1]) * zz + ATAN_Q[2]) * zz + ATAN_Q[3]) * zz + ATAN_Q[4];
    let a = hi + (z + (z * (zz * p / q) + lo));
    a.copysign(y)
}

#[cold]
#[inline(never)]
fn atan2_libm(y: f64, x: f64) -> f64 {
    y.atan2(x)
}

/// [`hypot`]'s fast path: `x^2 + y^2` (as computed) in `[HYPOT_MIN_SQ, f64::MAX]`.
const HYPOT_MIN_SQ: f64 = 1.0e-300;

/// `sqrt(x^2 + y^2)` without a libm call.
///
/// Fast path: when the computed `s = x * x + y * y` is finite (so nothing overflowed) and at
/// least 1e-300, `sqrt(s)` is accurate to about 1 ulp (tested: within 1 ulp of `f64::hypot`):
/// the larger square is then at least 5e-301, a normal number with full precision, and an
/// underflowing smaller one changes the sum by less than 1e-23 relative. Everything else (an
/// overflowing or tiny sum, zeros on both sides, infinite or NaN inputs) goes to `f64::hypot`,
/// so those results, including `hypot(inf, NaN) = inf`, are libm's exactly.
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    let s = x * x + y * y;
    if (HYPOT_MIN_SQ..=f64::MAX).contains(&s) {
        s.sqrt()
    } else {
        hypot_libm(x, y)
    }
}

#[cold]
#[inline(never)]
fn hypot_libm(x: f64, y: f64) -> f64 {
    x.hypot(y)
}

/// `f64::round` (half away from zero) without the `round` libcall that baseline x86-64 (no
/// SSE4.1) makes: below 2^52, `trunc(x + copysign(0.5 - 2^-54, x))` through `i64` (the sum
/// rounds up to the next integer exactly when the fraction is at least 0.5, also at the top
/// of the range, where the ulp is 0.5), with the sign of `x` put back (`-0.3 -> -0`); the input
/// itself above (already an integer, infinite or NaN). Equal to `f64::round` for every input,
/// signed zeros included.
#[inline]
pub fn round(x: f64) -> f64 {
    const TWO_52: f64 = 4_503_599_627_370_496.0;
    const HALF_BELOW: f64 = 0.49999999999999994; // 0.5 - 2^-54
    if x.abs() < TWO_52 {
        (((x + HALF_BELOW.copysign(x)) as i64) as f64).copysign(x)
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_libm() {
        let mut worst: f64 = 0.0;
        let mut check = |x: f64| {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
        };
        for i in -400_000..=400_000 {
            check(i as f64 * 1e-5); // dense on [-4, 4]
        }
        for i in 0..200_000 {
            check(-1.0e5 + i as f64 * 0.999_993_7); // wide range, many quadrants
        }
        for x in [
            0.0,
            -0.0,
            1e-300,
            std::f64::consts::FRAC_PI_2,
            std::f64::consts::PI,
            1e5,
            -3e5,
            1e20,
        ] {
            check(x);
        }
        assert!(worst <= 4.5e-16, "worst absolute error {worst:e}");
        let triples = (0..100_000).map(|i| {
            let x = -4.0e4 + i as f64 * 0.812_345;
            (x, -0.37 * x, 1e-3 * x)
        });
        let specials = [
            (0.3, -1.2, 7.5),
            (1e4, -3.0, 0.0),
            (-0.0, 1.0, -2.5),
            (-0.0, 2e5, f64::NAN),
        ];
        for (a, b, c) in triples.chain(specials) {
            let mut all = vec![sin_cos3([a, b, c])];
            #[cfg(target_arch = "x86_64")]
            {
                all.push(sin_cos3_on::<crate::simd::Sse4>([a, b, c]));
                if crate::simd::cpu_has_avx2() {
                    // SAFETY: the CPU has AVX2.
                    all.push(unsafe { sin_cos3_avx2([a, b, c]) });
                }
            }
            for got in all {
                for (g, x) in got.iter().zip([a, b, c]) {
                    let want = sin_cos(x);
                    assert!(
                        g.0.to_bits() == want.0.to_bits() && g.1.to_bits() == want.1.to_bits(),
                        "{x}: {g:?} vs {want:?}"
                    );
                }
            }
        }
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn sin_cos3_avx2(x: [f64; 3]) -> [(f64, f64); 3] {
        sin_cos3_on::<crate::simd::Avx4>(x)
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
}
