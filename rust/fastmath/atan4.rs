//! [`atan2_lanes`]: [`atan2`] on every lane of a [`Lane4`] type, branch-free, each lane
//! bit-identical to [`atan2`]; [`atan2_4`] on four-element arrays.
//!
//! The kernel is `atan2`'s fast path with its branches replaced by lane masks. Every lane
//! performs the same IEEE operations as `atan2` in the same order (no FMA, no reassociation),
//! so the results are the same bits: within 2 ulp of libm on the fast range
//! `1e-300 <= |x| + |y| < 1e300`; when any lane is outside it (NaN, infinities, both zero,
//! tiny or huge), all go through scalar `atan2` (a cold branch), whose results there are
//! libm's.

use super::atan::{atan2, ATAN2_MAX, ATAN2_MIN, ATAN_P, ATAN_Q, FRAC_PI_4_LO, TAN_3PI_8};
use crate::simd::isa::{Baseline, IsaLanes};
use crate::simd::Lane4;
use std::f64::consts::FRAC_PI_4;

/// `atan2` on four lanes (the baseline build's four-lane type): lane `i` is bit-identical to
/// `atan2(y[i], x[i])`, for every input. Unused lanes should hold an in-range pair such as
/// `(0, 1)`, or the call takes the scalar path.
#[inline(always)]
pub fn atan2_4(y: [f64; 4], x: [f64; 4]) -> [f64; 4] {
    type L = <Baseline as IsaLanes>::L4;
    atan2_lanes(L::from_array(y), L::from_array(x)).to_array()
}

/// `atan2(y, x)` on every lane: each lane bit-identical to [`atan2`], for every input. Lanes
/// beyond [`Lane4::LANES`] are not computed.
#[inline(always)]
pub fn atan2_lanes<V: Lane4>(y: V, x: V) -> V {
    if !(x.abs() + y.abs()).all_in(ATAN2_MIN, ATAN2_MAX) {
        return atan2_lanes_scalar(y, x);
    }
    atan2_kernel(y, x)
}

#[cold]
#[inline(never)]
fn atan2_lanes_scalar<V: Lane4>(y: V, x: V) -> V {
    let (y, x) = (y.to_array(), x.to_array());
    let mut r = [0.0; 4];
    for i in 0..V::LANES {
        r[i] = atan2(y[i], x[i]);
    }
    V::from_array(r)
}

const SIGN: u64 = 1 << 63;

/// `atan2`'s fast path without branches, for `(y, x)` in its fast range (not checked), with
/// the same IEEE operations per lane, hence the same bits:
///
/// * the masks `big = |y| > tan(3 pi/8) |x|` and `mid = |y| > 0.66 |x|` (`big` implies `mid`;
///   in range, `!(|y| <= 0.66 |x|)` is `mid`) pick the ratio `z = num / den` with
///   `num = (|y| & !big) - (|x| & mid)`, `den = (|y| & mid) + (|x| & !big)`: `-|x| / |y|`,
///   `(|y| - |x|) / (|x| + |y|)` or `|y| / |x|` (the same roundings; `-|x|` comes out as
///   `0 - |x|`, which differs only for `|x| = 0`, in the sign of a zero `z` that the result
///   does not see: `pi/2 + (+-0 + (+-0 + lo)) = pi/2`);
/// * the offsets are `k pi/4` with `k = 2, 1, 0` (big, mid, small) and `4 - k` for negative
///   `x`: `k (pi/4)_hi`, `k (pi/4)_lo` are exact and equal `atan2`'s two-double constants;
/// * `z` is negated for negative `x` by flipping its sign bit, and `y`'s sign is copied
///   onto the result by bit operations.
#[inline(always)]
pub(super) fn atan2_kernel<T: Lane4>(y: T, x: T) -> T {
    let sign = T::splat(f64::from_bits(SIGN));
    let (ax, ay) = (sign.andnot(x), sign.andnot(y));
    let big = ay.gt_mask(ax * TAN_3PI_8);
    let mid = ay.gt_mask(ax * 0.66);
    let num = big.andnot(ay) - mid.and(ax);
    let den = mid.and(ay) + big.andnot(ax);
    let sx = sign.and(x);
    let z = (num / den).xor(sx);
    let one = T::splat(1.0);
    let k = ((mid.and(one) + big.and(one)) - 2.0).xor(sx) + 2.0;
    let (hi, lo) = (k * FRAC_PI_4, k * FRAC_PI_4_LO);
    let zz = z * z;
    let p = (((zz * ATAN_P[0] + ATAN_P[1]) * zz + ATAN_P[2]) * zz + ATAN_P[3]) * zz + ATAN_P[4];
    let q =
        ((((zz + ATAN_Q[0]) * zz + ATAN_Q[1]) * zz + ATAN_Q[2]) * zz + ATAN_Q[3]) * zz + ATAN_Q[4];
    let a = hi + (z + (z * (zz * p / q) + lo));
    sign.andnot(a).or(sign.and(y))
}
