//! `sin_cos` without a libm call: Cody-Waite reduction by pi/2 (three-part constant) and the
//! Cephes minimax polynomials on [-pi/4, pi/4]. Accurate to about 1 ulp for |x| < 1e5 rad
//! (tested against libm to 4e-16 absolute), falls back to libm beyond. Used for the attitude
//! trigonometry of the hot loop, where it is about 3x cheaper than glibc's `sincos`.
//!
//! Also for the hot loop (the reference attitude), in [`atan`]: [`atan2`] (Cephes `atan`
//! reduction and rational approximation, within 2 ulp of libm), [`hypot`] (the plain formula
//! for moderate inputs) and [`round`] (no libcall); each falls back to libm, or is exact,
//! outside its fast range (see their docs).
//!
//! Each fast function also exists on lanes of any [`Lane4`] type, every lane bit-identical to
//! the scalar function for every input: [`sin_cos_lanes`], [`round_lanes`] and, in [`atan4`],
//! [`atan2_lanes`] (and [`atan2_4`] on arrays), [`sin_cos3_on`].

use std::f64::consts::FRAC_2_PI;

use crate::simd::{Lane4, F4};

pub mod atan;
pub mod atan4;
pub use atan::{atan2, hypot, round};
pub use atan4::{atan2_4, atan2_lanes};

// pi/2 = P1 + P2 + P3, P1 and P2 with trailing zero bits so that k * P1, k * P2 are exact.
// (The constants here are written with the digits Cephes publishes.)
#[allow(clippy::excessive_precision)]
const P1: f64 = 1.570_796_251_296_997_070_31;
#[allow(clippy::excessive_precision)]
const P2: f64 = 7.549_789_415_861_596_353_35e-8;
#[allow(clippy::excessive_precision)]
const P3: f64 = 5.390_302_858_158_119_052_90e-15;

const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

#[allow(clippy::excessive_precision)]
const S: [f64; 6] = [
    1.589_623_015_765_465_680_60e-10,
    -2.505_074_776_285_780_728_66e-8,
    2.755_731_362_138_572_452_13e-6,
    -1.984_126_982_958_953_859_96e-4,
    8.333_333_333_322_118_588_78e-3,
    -1.666_666_666_666_663_072_95e-1,
];
#[allow(clippy::excessive_precision)]
const C: [f64; 6] = [
    -1.135_853_652_138_768_173_00e-11,
    2.087_570_084_197_473_167_78e-9,
    -2.755_731_417_929_673_881_12e-7,
    2.480_158_728_885_170_453_48e-5,
    -1.388_888_888_887_305_641_16e-3,
    4.166_666_666_666_659_292_18e-2,
];

/// `(k, sin r, cos r)` with `x = k pi/2 + r`, `|r| <= pi/4` (for `|x| < 1e5`).
#[inline(always)]
fn kernel<T: Lane4>(x: T) -> (T, T, T) {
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

/// `(sin x, cos x)` from the kernel's `sin r`, `cos r` and the quadrant `k`: the plain form
/// the two fast ones (bit operations in [`sin_cos`], lane selects in [`sin_cos3_on`]) are
/// tested against.
#[cfg(test)]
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
    let (_, s, c) = kernel(x);
    // The quadrant from the bits of the rounding sum `x 2/pi + 1.5 2^52` (the same expression
    // as in the kernel, computed once): its mantissa is `2^51 + k`, so its low two bits are
    // `k mod 4`. Then `quadrant` on integer bit operations: no float-to-int conversion and no
    // masks built from flags.
    let u = (x * FRAC_2_PI + ROUND_MAGIC).to_bits();
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let swap = (sb ^ cb) & (u & 1).wrapping_neg(); // all of s ^ c for odd k
    let (s1, c1) = (sb ^ swap, cb ^ swap);
    (
        f64::from_bits(s1 ^ ((u & 2) << 62)),
        f64::from_bits(c1 ^ ((u.wrapping_add(1) & 2) << 62)),
    )
}

/// `(sin, cos)` of three angles at once, on four lanes: bit-identical to three [`sin_cos`]
/// calls (the same operations per lane).
#[inline(always)]
pub fn sin_cos3(x: [f64; 3]) -> [(f64, f64); 3] {
    sin_cos3_on::<F4>(x)
}

/// [`sin_cos3`] on lanes `V`, the quadrant chosen by lanewise selects (bit-identical to
/// [`sin_cos`] per lane).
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

/// `(sin, cos)` of every lane: each lane bit-identical to [`sin_cos`], for every input.
///
/// The quadrant as in `sin_cos`, on the bits of the rounding sum `u = x 2/pi + 1.5 2^52`
/// (whose low mantissa bits are `k mod 4`), with lane masks instead of integer operations:
/// odd `k` swaps sin and cos (by xor with `s ^ c`), then the sign bits `k & 2` and
/// `(k + 1) & 2` (the latter is `k & 2` xor `k & 1`).
#[inline(always)]
pub fn sin_cos_lanes<V: Lane4>(x: V) -> (V, V) {
    if !x.abs().all_in(0.0, 1.0e5) {
        return sin_cos_lanes_scalar(x);
    }
    let (_, s, c) = kernel(x);
    let u = x * FRAC_2_PI + ROUND_MAGIC;
    let (bit0, bit1) = (V::splat(f64::from_bits(1)), V::splat(f64::from_bits(2)));
    // All ones where the bit is set (the masked values are 0 or a subnormal, compared exactly).
    let odd = u.and(bit0).eq_mask(bit0);
    let two = u.and(bit1).eq_mask(bit1);
    let sign = V::splat(-0.0);
    let swap = s.xor(c).and(odd);
    let (s1, c1) = (s.xor(swap), c.xor(swap));
    (s1.xor(two.and(sign)), c1.xor(two.xor(odd).and(sign)))
}

#[cold]
#[inline(never)]
fn sin_cos_lanes_scalar<V: Lane4>(x: V) -> (V, V) {
    let a = x.to_array();
    let (mut s, mut c) = ([0.0; 4], [0.0; 4]);
    for i in 0..V::LANES {
        (s[i], c[i]) = sin_cos(a[i]);
    }
    (V::from_array(s), V::from_array(c))
}

/// [`round`] of every lane (half away from zero), each lane equal to `round` for every
/// input. Below 2^30 the truncation of `x + copysign(0.5 - 2^-54, x)` by
/// [`Lane4::trunc_small`] (exact there, as `round`'s `as i64`), with the sign of `x` put back;
/// beyond, the scalar function.
#[inline(always)]
pub fn round_lanes<V: Lane4>(x: V) -> V {
    const TWO_30: f64 = 1_073_741_824.0;
    const HALF_BELOW: f64 = 0.49999999999999994; // 0.5 - 2^-54
    if !x.abs().all_in(0.0, TWO_30) {
        return round_lanes_scalar(x);
    }
    let sign = V::splat(-0.0);
    let xs = sign.and(x);
    let t = (x + V::splat(HALF_BELOW).or(xs)).trunc_small();
    sign.andnot(t).or(xs)
}

#[cold]
#[inline(never)]
fn round_lanes_scalar<V: Lane4>(x: V) -> V {
    let mut a = x.to_array();
    for v in a.iter_mut().take(V::LANES) {
        *v = round(*v);
    }
    V::from_array(a)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "x86_64")]
    use crate::simd::isa::{Isa, IsaLanes};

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
        // The bit-operation quadrant of `sin_cos` against the plain `quadrant`.
        for i in -2_000_000..=2_000_000 {
            let x = i as f64 * 0.049_999_7;
            let (k, s, c) = kernel(x);
            let (want, got) = (quadrant(k, s, c), sin_cos(x));
            assert!(got.0.to_bits() == want.0.to_bits() && got.1.to_bits() == want.1.to_bits());
        }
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
                if let Some(isa) = crate::simd::isa::Avx2::detect() {
                    all.push(isa.run(SinCos3([a, b, c])));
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

    /// `sin_cos3_on` in an instruction-set build.
    struct SinCos3([f64; 3]);
    impl crate::simd::isa::Kernel for SinCos3 {
        type Output = [(f64, f64); 3];
        #[inline(always)]
        fn run<I: crate::simd::isa::Isa>(self, _: I) -> Self::Output {
            sin_cos3_on::<I::L4>(self.0)
        }
    }
}

#[cfg(test)]
#[path = "fastmath/lanes_tests.rs"]
mod lanes_tests;
