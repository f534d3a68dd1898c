//! [`atan2_4`]: four [`atan2`] at once, branch-free, each lane bit-identical to [`atan2`].
//!
//! The kernel is `atan2`'s fast path with its branches replaced by lane masks, generic over
//! `AtanLane`: on x86-64 it runs on two SSE2 registers (`sse::Pd4`; the portable
//! [`F4`], whose compares and selects LLVM turns into scalar branches, is the fallback
//! elsewhere), and on `f64` for the tests. Every lane performs the same IEEE operations as
//! `atan2` in the same order (no FMA, no reassociation), so the results are the same bits:
//! within 2 ulp of libm on the fast range `1e-300 <= |x| + |y| < 1e300`; when any lane is
//! outside it (NaN, infinities, both zero, tiny or huge), all four go through scalar
//! `atan2` (a cold branch), whose results there are libm's.

use std::ops::Div;

use super::atan::{atan2, ATAN2_MAX, ATAN2_MIN, ATAN_P, ATAN_Q, FRAC_PI_4_LO, TAN_3PI_8};
use super::Lane;
use crate::simd::F4;
use std::f64::consts::FRAC_PI_4;

#[cfg(target_arch = "x86_64")]
type Lanes = sse::Pd4;
#[cfg(not(target_arch = "x86_64"))]
type Lanes = F4;

/// `atan2` on four lanes: lane `i` is bit-identical to `atan2(y[i], x[i])`, for every input.
/// Unused lanes should hold an in-range pair such as `(0, 1)`, or the call takes the scalar
/// path.
#[inline(always)]
pub fn atan2_4(y: [f64; 4], x: [f64; 4]) -> [f64; 4] {
    let (yv, xv) = (Lanes::from_array(y), Lanes::from_array(x));
    let sign = Lanes::splat(f64::from_bits(SIGN));
    let sum = sign.andnot(xv) + sign.andnot(yv);
    if !sum.all_in(ATAN2_MIN, ATAN2_MAX) {
        return atan2_4_scalar(y, x);
    }
    atan2_kernel(yv, xv).to_array()
}

#[cold]
#[inline(never)]
fn atan2_4_scalar(y: [f64; 4], x: [f64; 4]) -> [f64; 4] {
    [
        atan2(y[0], x[0]),
        atan2(y[1], x[1]),
        atan2(y[2], x[2]),
        atan2(y[3], x[3]),
    ]
}

/// What [`atan2_kernel`] needs beyond [`Lane`]: division and bitwise operations on the IEEE
/// representation (masks are all-ones or all-zero bit patterns).
pub(super) trait AtanLane: Lane + Div<Output = Self> {
    fn splat(v: f64) -> Self;
    fn from_array(a: [f64; 4]) -> Self;
    fn to_array(self) -> [f64; 4];
    /// Whether `lo <= v < hi` in every lane (false for NaN).
    fn all_in(self, lo: f64, hi: f64) -> bool;
    /// All ones where `self > o`, else zero.
    fn gt_mask(self, o: Self) -> Self;
    fn and(self, o: Self) -> Self;
    /// `!self & o`.
    fn andnot(self, o: Self) -> Self;
    fn or(self, o: Self) -> Self;
    fn xor(self, o: Self) -> Self;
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
pub(super) fn atan2_kernel<T: AtanLane>(y: T, x: T) -> T {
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

/// Only lane 0 is used (the kernel on one value, for the tests).
impl AtanLane for f64 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn from_array(a: [f64; 4]) -> Self {
        a[0]
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        [self, 0.0, 0.0, 0.0]
    }
    #[inline(always)]
    fn all_in(self, lo: f64, hi: f64) -> bool {
        (lo..hi).contains(&self)
    }
    #[inline(always)]
    fn gt_mask(self, o: Self) -> Self {
        f64::from_bits(((self > o) as u64).wrapping_neg())
    }
    #[inline(always)]
    fn and(self, o: Self) -> Self {
        f64::from_bits(self.to_bits() & o.to_bits())
    }
    #[inline(always)]
    fn andnot(self, o: Self) -> Self {
        f64::from_bits(!self.to_bits() & o.to_bits())
    }
    #[inline(always)]
    fn or(self, o: Self) -> Self {
        f64::from_bits(self.to_bits() | o.to_bits())
    }
    #[inline(always)]
    fn xor(self, o: Self) -> Self {
        f64::from_bits(self.to_bits() ^ o.to_bits())
    }
}

/// Lanewise `e(u, v)` on the bits of `a`, `b`, written out (no closures: see `crate::simd`).
macro_rules! bitwise4 {
    ($a:expr, $b:expr, |$u:ident, $v:ident| $e:expr) => {{
        let (a, b) = ($a.0, $b.0);
        let mut r = [0.0; 4];
        for i in 0..4 {
            let ($u, $v) = (a[i].to_bits(), b[i].to_bits());
            r[i] = f64::from_bits($e);
        }
        F4(r)
    }};
}

impl AtanLane for F4 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        F4::splat(v)
    }
    #[inline(always)]
    fn from_array(a: [f64; 4]) -> Self {
        F4(a)
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        self.0
    }
    #[inline(always)]
    fn all_in(self, lo: f64, hi: f64) -> bool {
        let mut ok = true;
        for v in self.0 {
            ok &= (v >= lo) & (v < hi);
        }
        ok
    }
    #[inline(always)]
    fn gt_mask(self, o: Self) -> Self {
        let (a, b) = (self.0, o.0);
        let mut r = [0.0; 4];
        for i in 0..4 {
            r[i] = f64::from_bits(((a[i] > b[i]) as u64).wrapping_neg());
        }
        F4(r)
    }
    #[inline(always)]
    fn and(self, o: Self) -> Self {
        bitwise4!(self, o, |u, v| u & v)
    }
    #[inline(always)]
    fn andnot(self, o: Self) -> Self {
        bitwise4!(self, o, |u, v| !u & v)
    }
    #[inline(always)]
    fn or(self, o: Self) -> Self {
        bitwise4!(self, o, |u, v| u | v)
    }
    #[inline(always)]
    fn xor(self, o: Self) -> Self {
        bitwise4!(self, o, |u, v| u ^ v)
    }
}

#[cfg(target_arch = "x86_64")]
pub(super) mod sse {
    //! [`Pd4`]: four lanes in two SSE2 registers (part of the x86-64 baseline, so always
    //! available: the intrinsics are sound to call; the `unsafe` blocks are for older
    //! compilers, where they are not yet safe functions).
    #![allow(unused_unsafe)]

    use super::{AtanLane, Lane};
    use std::arch::x86_64::*;
    use std::ops::{Add, Div, Mul, Sub};

    #[derive(Clone, Copy)]
    pub struct Pd4(__m128d, __m128d);

    macro_rules! op {
        ($tr:ident, $f:ident, $intr:ident) => {
            impl $tr for Pd4 {
                type Output = Pd4;
                #[inline(always)]
                fn $f(self, o: Pd4) -> Pd4 {
                    // SAFETY: SSE2 is part of x86-64.
                    unsafe { Pd4($intr(self.0, o.0), $intr(self.1, o.1)) }
                }
            }
            impl $tr<f64> for Pd4 {
                type Output = Pd4;
                #[inline(always)]
                fn $f(self, o: f64) -> Pd4 {
                    self.$f(Pd4::splat(o))
                }
            }
        };
    }
    op!(Add, add, _mm_add_pd);
    op!(Sub, sub, _mm_sub_pd);
    op!(Mul, mul, _mm_mul_pd);
    op!(Div, div, _mm_div_pd);

    impl Lane for Pd4 {}

    macro_rules! bitop {
        ($f:ident, $intr:ident) => {
            #[inline(always)]
            fn $f(self, o: Pd4) -> Pd4 {
                // SAFETY: SSE2 is part of x86-64.
                unsafe { Pd4($intr(self.0, o.0), $intr(self.1, o.1)) }
            }
        };
    }

    impl AtanLane for Pd4 {
        #[inline(always)]
        fn splat(v: f64) -> Self {
            // SAFETY: SSE2 is part of x86-64.
            unsafe { Pd4(_mm_set1_pd(v), _mm_set1_pd(v)) }
        }
        #[inline(always)]
        fn from_array(a: [f64; 4]) -> Self {
            // SAFETY: SSE2; `a` holds four f64 (unaligned loads).
            unsafe { Pd4(_mm_loadu_pd(a.as_ptr()), _mm_loadu_pd(a.as_ptr().add(2))) }
        }
        #[inline(always)]
        fn to_array(self) -> [f64; 4] {
            let mut a = [0.0; 4];
            // SAFETY: SSE2; `a` holds four f64 (unaligned stores).
            unsafe {
                _mm_storeu_pd(a.as_mut_ptr(), self.0);
                _mm_storeu_pd(a.as_mut_ptr().add(2), self.1);
            }
            a
        }
        #[inline(always)]
        fn all_in(self, lo: f64, hi: f64) -> bool {
            // SAFETY: SSE2 is part of x86-64.
            unsafe {
                let (l, h) = (_mm_set1_pd(lo), _mm_set1_pd(hi));
                let a = _mm_and_pd(_mm_cmpge_pd(self.0, l), _mm_cmplt_pd(self.0, h));
                let b = _mm_and_pd(_mm_cmpge_pd(self.1, l), _mm_cmplt_pd(self.1, h));
                _mm_movemask_pd(_mm_and_pd(a, b)) == 3
            }
        }
        bitop!(gt_mask, _mm_cmpgt_pd);
        bitop!(and, _mm_and_pd);
        bitop!(andnot, _mm_andnot_pd);
        bitop!(or, _mm_or_pd);
        bitop!(xor, _mm_xor_pd);
    }
}

/// [`atan2_4`] on one AVX register, for code compiled with AVX2 (the same bits).
///
/// # Safety
/// The CPU must have AVX2 (call it from `#[target_feature(enable = "avx2")]` code).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub unsafe fn atan2_4_avx2(y: [f64; 4], x: [f64; 4]) -> [f64; 4] {
    let (yv, xv) = (avx::Pd256::from_array(y), avx::Pd256::from_array(x));
    let sign = avx::Pd256::splat(f64::from_bits(SIGN));
    let sum = sign.andnot(xv) + sign.andnot(yv);
    if !sum.all_in(ATAN2_MIN, ATAN2_MAX) {
        return atan2_4_scalar(y, x);
    }
    atan2_kernel(yv, xv).to_array()
}

/// [`atan2_4_avx2`] on a register (for [`super::pair::atan2_2x2_avx2`]).
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(super) unsafe fn atan2_m256_avx2(
    y: std::arch::x86_64::__m256d,
    x: std::arch::x86_64::__m256d,
) -> std::arch::x86_64::__m256d {
    let (yv, xv) = (avx::Pd256(y), avx::Pd256(x));
    let sign = avx::Pd256::splat(f64::from_bits(SIGN));
    let sum = sign.andnot(xv) + sign.andnot(yv);
    if !sum.all_in(ATAN2_MIN, ATAN2_MAX) {
        return avx::Pd256::from_array(atan2_4_scalar(yv.to_array(), xv.to_array())).0;
    }
    atan2_kernel(yv, xv).0
}

#[cfg(target_arch = "x86_64")]
pub(super) mod avx {
    //! [`Pd256`]: four lanes in one AVX register. Soundness: only [`super::atan2_4_avx2`]
    //! (AVX2 code, entered after a run-time check) creates one.

    use super::{AtanLane, Lane};
    use std::arch::x86_64::*;
    use std::ops::{Add, Div, Mul, Sub};

    #[derive(Clone, Copy)]
    pub struct Pd256(pub(in crate::fastmath) __m256d);

    macro_rules! op {
        ($tr:ident, $f:ident, $intr:ident) => {
            impl $tr for Pd256 {
                type Output = Pd256;
                #[inline(always)]
                fn $f(self, o: Pd256) -> Pd256 {
                    // SAFETY: see the module documentation (AVX is available).
                    unsafe { Pd256($intr(self.0, o.0)) }
                }
            }
            impl $tr<f64> for Pd256 {
                type Output = Pd256;
                #[inline(always)]
                fn $f(self, o: f64) -> Pd256 {
                    self.$f(Pd256::splat(o))
                }
            }
        };
    }
    op!(Add, add, _mm256_add_pd);
    op!(Sub, sub, _mm256_sub_pd);
    op!(Mul, mul, _mm256_mul_pd);
    op!(Div, div, _mm256_div_pd);

    impl Lane for Pd256 {}

    macro_rules! bitop {
        ($f:ident, $intr:ident) => {
            #[inline(always)]
            fn $f(self, o: Pd256) -> Pd256 {
                // SAFETY: see the module documentation.
                unsafe { Pd256($intr(self.0, o.0)) }
            }
        };
    }

    impl AtanLane for Pd256 {
        #[inline(always)]
        fn splat(v: f64) -> Self {
            // SAFETY: see the module documentation.
            unsafe { Pd256(_mm256_set1_pd(v)) }
        }
        #[inline(always)]
        fn from_array(a: [f64; 4]) -> Self {
            // SAFETY: `a` holds four f64 (unaligned load); AVX as above.
            unsafe { Pd256(_mm256_loadu_pd(a.as_ptr())) }
        }
        #[inline(always)]
        fn to_array(self) -> [f64; 4] {
            let mut a = [0.0; 4];
            // SAFETY: `a` holds four f64 (unaligned store); AVX as above.
            unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) };
            a
        }
        #[inline(always)]
        fn all_in(self, lo: f64, hi: f64) -> bool {
            // SAFETY: see the module documentation.
            unsafe {
                let ge = _mm256_cmp_pd::<_CMP_GE_OQ>(self.0, _mm256_set1_pd(lo));
                let lt = _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, _mm256_set1_pd(hi));
                _mm256_movemask_pd(_mm256_and_pd(ge, lt)) == 15
            }
        }
        #[inline(always)]
        fn gt_mask(self, o: Pd256) -> Pd256 {
            // SAFETY: see the module documentation.
            unsafe { Pd256(_mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0)) }
        }
        bitop!(and, _mm256_and_pd);
        bitop!(andnot, _mm256_andnot_pd);
        bitop!(or, _mm256_or_pd);
        bitop!(xor, _mm256_xor_pd);
    }
}
