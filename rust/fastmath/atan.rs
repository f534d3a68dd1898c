//! `atan2`, `hypot` and `round` without libm calls, for the reference attitude of the hot
//! loop ([`crate::reference::ReferenceGenerator::eval_x`]).
//!
//! * [`atan2`]: the Cephes `atan` reduction and rational approximation, within 2 ulp of libm
//!   on its fast range `1e-300 <= |x| + |y| < 1e300`, libm's result (a cold call) outside.
//! * [`super::atan4::atan2_4`]: four `atan2` at once, branch-free, bit-identical per lane.
//! * [`hypot`]: `sqrt(x^2 + y^2)` for moderate inputs (within 1 ulp of libm), libm outside.
//! * [`round`]: `f64::round` exactly, without the `round` libcall of baseline x86-64.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

// Cephes `atan` (Moshier): atan(z) = z + z * z^2 P(z^2) / Q(z^2) on |z| <= 0.66 (Q monic); the
// coefficients written with the shortest digits that give the same doubles.
pub(super) const ATAN_P: [f64; 5] = [
    -8.750_608_600_031_904e-1,
    -1.615_753_718_733_365_2e1,
    -7.500_855_792_314_705e1,
    -1.228_866_684_490_136_1e2,
    -6.485_021_904_942_025e1,
];
pub(super) const ATAN_Q: [f64; 5] = [
    2.485_846_490_142_306_2e1,
    1.650_270_098_316_988_5e2,
    4.328_810_604_912_902_7e2,
    4.853_903_996_359_137e2,
    1.945_506_571_482_614e2,
];
/// tan(3 pi / 8) = 1 + sqrt(2).
pub(super) const TAN_3PI_8: f64 = 2.414213562373095;
// Multiples of pi as `HI + LO` (HI the nearest double, LO the rest, the Cephes "MOREBITS").
const PI_LO: f64 = 1.2246467991473532e-16;
const FRAC_PI_2_LO: f64 = 6.123233995736766e-17;
pub(super) const FRAC_PI_4_LO: f64 = 3.061616997868383e-17;
const FRAC_3PI_4_HI: f64 = 2.356194490192345;
const FRAC_3PI_4_LO: f64 = 9.184850993605148e-17;
/// `atan2`'s fast path: `ATAN2_MIN <= |x| + |y| < ATAN2_MAX` (the upper bound so that
/// `TAN_3PI_8 |x|` cannot overflow, the lower one so that the branch tests `r > tan(3 pi/8)`,
/// `r <= 0.66` are not distorted by subnormal rounding of `TAN_3PI_8 |x|`, `0.66 |x|`).
pub(super) const ATAN2_MAX: f64 = 1.0e300;
pub(super) const ATAN2_MIN: f64 = 1.0e-300;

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
#[path = "atan_tests.rs"]
mod tests;
