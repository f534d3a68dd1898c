//! [`Pd2`]: two `f64` lanes in one SSE2 register, and the fast functions on it that the
//! two-time reference evaluation needs ([`crate::reference::ReferenceGenerator::eval_x2`],
//! [`crate::reference::Helix`]'s `eval2`), each lane bit-identical to the scalar function:
//!
//! * [`sin_cos2`]: two [`super::sin_cos`] (same kernel; the quadrant by 64-bit integer lane
//!   operations on the bits of the rounding sum, as in `sin_cos`);
//! * [`atan2_2`]: two [`super::atan2`] (the branch-free kernel of [`super::atan4`]);
//! * [`round2`]: two [`super::round`] (truncation by `cvttpd2dq` where it is exact);
//! * [`atan2_2x2_avx2`]: four `atan2` given as two pairs, on one AVX register.
//!
//! Every lane performs the same IEEE operations as the scalar code, in the same order (no FMA,
//! no reassociation). Outside the fast ranges each function computes its lanes with the scalar
//! function (a cold branch), so the results are the same bits for every input. SSE2 is part of
//! the x86-64 baseline, so the intrinsics are always sound; inlined into AVX2 code they become
//! VEX-encoded 128-bit instructions (no closures here, so that this holds).
#![allow(unused_unsafe)]

use std::arch::x86_64::*;
use std::f64::consts::FRAC_2_PI;
use std::ops::{Add, Div, Mul, Neg, Sub};

use super::atan::{ATAN2_MAX, ATAN2_MIN};
use super::atan4::{atan2_kernel, AtanLane};
use super::{atan2, kernel, round, sin_cos, Lane, ROUND_MAGIC};

/// Two `f64` lanes (`lo`, `hi`) in one SSE2 register; lanewise IEEE arithmetic. Masks are
/// all-ones or all-zero bit patterns per lane.
#[derive(Clone, Copy, Debug)]
pub struct Pd2(pub __m128d);

const SIGN: u64 = 1 << 63;

impl Pd2 {
    #[inline(always)]
    pub fn new(lo: f64, hi: f64) -> Pd2 {
        // SAFETY: SSE2 is part of x86-64.
        Pd2(unsafe { _mm_setr_pd(lo, hi) })
    }
    #[inline(always)]
    pub fn splat(v: f64) -> Pd2 {
        // SAFETY: SSE2 is part of x86-64.
        Pd2(unsafe { _mm_set1_pd(v) })
    }
    /// Lanes `s[0..2]`.
    #[inline(always)]
    pub fn load(s: &[f64]) -> Pd2 {
        let s: &[f64; 2] = s[..2].try_into().expect("two lanes");
        // SAFETY: `s` holds two f64 (unaligned load); SSE2 is part of x86-64.
        Pd2(unsafe { _mm_loadu_pd(s.as_ptr()) })
    }
    #[inline(always)]
    pub fn lo(self) -> f64 {
        // SAFETY: SSE2 is part of x86-64.
        unsafe { _mm_cvtsd_f64(self.0) }
    }
    #[inline(always)]
    pub fn hi(self) -> f64 {
        // SAFETY: SSE2 is part of x86-64.
        unsafe { _mm_cvtsd_f64(_mm_unpackhi_pd(self.0, self.0)) }
    }
    #[inline(always)]
    pub fn sqrt(self) -> Pd2 {
        // SAFETY: SSE2 is part of x86-64.
        Pd2(unsafe { _mm_sqrt_pd(self.0) })
    }
    /// `|v|` (the sign bit cleared, as `f64::abs`).
    #[inline(always)]
    pub fn abs(self) -> Pd2 {
        Pd2::splat(f64::from_bits(SIGN)).andnot(self)
    }
    /// All ones where `self >= o` (false for NaN).
    #[inline(always)]
    pub fn ge(self, o: Pd2) -> Pd2 {
        // SAFETY: SSE2 is part of x86-64.
        Pd2(unsafe { _mm_cmpge_pd(self.0, o.0) })
    }
    /// All ones where `self <= o` (false for NaN).
    #[inline(always)]
    pub fn le(self, o: Pd2) -> Pd2 {
        // SAFETY: SSE2 is part of x86-64.
        Pd2(unsafe { _mm_cmple_pd(self.0, o.0) })
    }
    #[inline(always)]
    pub fn and(self, o: Pd2) -> Pd2 {
        // SAFETY: SSE2 is part of x86-64.
        Pd2(unsafe { _mm_and_pd(self.0, o.0) })
    }
    /// `!self & o`.
    #[inline(always)]
    pub fn andnot(self, o: Pd2) -> Pd2 {
        // SAFETY: SSE2 is part of x86-64.
        Pd2(unsafe { _mm_andnot_pd(self.0, o.0) })
    }
    #[inline(always)]
    pub fn or(self, o: Pd2) -> Pd2 {
        // SAFETY: SSE2 is part of x86-64.
        Pd2(unsafe { _mm_or_pd(self.0, o.0) })
    }
    #[inline(always)]
    pub fn xor(self, o: Pd2) -> Pd2 {
        // SAFETY: SSE2 is part of x86-64.
        Pd2(unsafe { _mm_xor_pd(self.0, o.0) })
    }
    /// The sign bits: bit 0 from `lo`, bit 1 from `hi` (for masks: 3 = both set).
    #[inline(always)]
    pub fn sign_bits(self) -> i32 {
        // SAFETY: SSE2 is part of x86-64.
        unsafe { _mm_movemask_pd(self.0) }
    }
}

macro_rules! op {
    ($tr:ident, $f:ident, $intr:ident) => {
        impl $tr for Pd2 {
            type Output = Pd2;
            #[inline(always)]
            fn $f(self, o: Pd2) -> Pd2 {
                // SAFETY: SSE2 is part of x86-64.
                Pd2(unsafe { $intr(self.0, o.0) })
            }
        }
        impl $tr<f64> for Pd2 {
            type Output = Pd2;
            #[inline(always)]
            fn $f(self, o: f64) -> Pd2 {
                self.$f(Pd2::splat(o))
            }
        }
        impl $tr<Pd2> for f64 {
            type Output = Pd2;
            #[inline(always)]
            fn $f(self, o: Pd2) -> Pd2 {
                Pd2::splat(self).$f(o)
            }
        }
    };
}
op!(Add, add, _mm_add_pd);
op!(Sub, sub, _mm_sub_pd);
op!(Mul, mul, _mm_mul_pd);
op!(Div, div, _mm_div_pd);

impl Neg for Pd2 {
    type Output = Pd2;
    /// The sign bit flipped (as scalar negation).
    #[inline(always)]
    fn neg(self) -> Pd2 {
        self.xor(Pd2::splat(f64::from_bits(SIGN)))
    }
}

impl Lane for Pd2 {}

/// For [`atan2_kernel`]; only lanes 0 and 1 of the four-lane arrays are used.
impl AtanLane for Pd2 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Pd2::splat(v)
    }
    #[inline(always)]
    fn from_array(a: [f64; 4]) -> Self {
        Pd2::new(a[0], a[1])
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        [self.lo(), self.hi(), 0.0, 0.0]
    }
    #[inline(always)]
    fn all_in(self, lo: f64, hi: f64) -> bool {
        self.all_in_range(lo, hi)
    }
    #[inline(always)]
    fn gt_mask(self, o: Self) -> Self {
        // SAFETY: SSE2 is part of x86-64.
        Pd2(unsafe { _mm_cmpgt_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn and(self, o: Self) -> Self {
        Pd2::and(self, o)
    }
    #[inline(always)]
    fn andnot(self, o: Self) -> Self {
        Pd2::andnot(self, o)
    }
    #[inline(always)]
    fn or(self, o: Self) -> Self {
        Pd2::or(self, o)
    }
    #[inline(always)]
    fn xor(self, o: Self) -> Self {
        Pd2::xor(self, o)
    }
}

impl Pd2 {
    /// Whether `lo <= v < hi` in both lanes (false for NaN).
    #[inline(always)]
    pub fn all_in_range(self, lo: f64, hi: f64) -> bool {
        // SAFETY: SSE2 is part of x86-64.
        unsafe {
            let ge = _mm_cmpge_pd(self.0, _mm_set1_pd(lo));
            let lt = _mm_cmplt_pd(self.0, _mm_set1_pd(hi));
            _mm_movemask_pd(_mm_and_pd(ge, lt)) == 3
        }
    }
}

/// `(sin, cos)` of both lanes: each lane bit-identical to [`sin_cos`].
#[inline(always)]
pub fn sin_cos2(x: Pd2) -> (Pd2, Pd2) {
    if !x.abs().all_in_range(0.0, 1.0e5) {
        return sin_cos2_scalar(x);
    }
    let (_, s, c) = kernel(x);
    // As in `sin_cos`: the low two bits of the rounding sum's mantissa are `k mod 4`; odd `k`
    // swaps sin and cos (by xor with `s ^ c`), then the sign bits `k & 2` and `(k + 1) & 2`.
    // SAFETY: SSE2 is part of x86-64.
    unsafe {
        let u = _mm_castpd_si128((x * FRAC_2_PI + ROUND_MAGIC).0);
        let (sb, cb) = (_mm_castpd_si128(s.0), _mm_castpd_si128(c.0));
        let one = _mm_set1_epi64x(1);
        let two = _mm_set1_epi64x(2);
        let odd = _mm_sub_epi64(_mm_setzero_si128(), _mm_and_si128(u, one));
        let swap = _mm_and_si128(_mm_xor_si128(sb, cb), odd);
        let (s1, c1) = (_mm_xor_si128(sb, swap), _mm_xor_si128(cb, swap));
        let ssign = _mm_slli_epi64::<62>(_mm_and_si128(u, two));
        let csign = _mm_slli_epi64::<62>(_mm_and_si128(_mm_add_epi64(u, one), two));
        (
            Pd2(_mm_castsi128_pd(_mm_xor_si128(s1, ssign))),
            Pd2(_mm_castsi128_pd(_mm_xor_si128(c1, csign))),
        )
    }
}

#[cold]
#[inline(never)]
fn sin_cos2_scalar(x: Pd2) -> (Pd2, Pd2) {
    let ((s0, c0), (s1, c1)) = (sin_cos(x.lo()), sin_cos(x.hi()));
    (Pd2::new(s0, s1), Pd2::new(c0, c1))
}

/// `atan2` of both lanes: each lane bit-identical to [`atan2`], for every input.
#[inline(always)]
pub fn atan2_2(y: Pd2, x: Pd2) -> Pd2 {
    if !(x.abs() + y.abs()).all_in_range(ATAN2_MIN, ATAN2_MAX) {
        return atan2_2_scalar(y, x);
    }
    atan2_kernel(y, x)
}

#[cold]
#[inline(never)]
fn atan2_2_scalar(y: Pd2, x: Pd2) -> Pd2 {
    Pd2::new(atan2(y.lo(), x.lo()), atan2(y.hi(), x.hi()))
}

/// `round` of both lanes: each lane equal to [`round`] (half away from zero), for every
/// input. Below 2^30 the truncation of `x + copysign(0.5 - 2^-54, x)` is `cvttpd2dq` (exact
/// there), as `round`'s `as i64`; beyond, the scalar function.
#[inline(always)]
pub fn round2(x: Pd2) -> Pd2 {
    const TWO_30: f64 = 1_073_741_824.0;
    const HALF_BELOW: f64 = 0.49999999999999994; // 0.5 - 2^-54
    if !x.abs().all_in_range(0.0, TWO_30) {
        return round2_scalar(x);
    }
    let sign = Pd2::splat(f64::from_bits(SIGN));
    let xs = sign.and(x);
    let v = x + Pd2::splat(HALF_BELOW).or(xs);
    // SAFETY: SSE2 is part of x86-64.
    let t = Pd2(unsafe { _mm_cvtepi32_pd(_mm_cvttpd_epi32(v.0)) });
    sign.andnot(t).or(xs)
}

#[cold]
#[inline(never)]
fn round2_scalar(x: Pd2) -> Pd2 {
    Pd2::new(round(x.lo()), round(x.hi()))
}

/// `atan2` of two pairs `(y0, x0)`, `(y1, x1)` on one AVX register (the lanes of [`atan2_2`],
/// the same bits).
///
/// # Safety
/// The CPU must have AVX2 (call it from `#[target_feature(enable = "avx2")]` code).
#[target_feature(enable = "avx2")]
#[inline]
pub unsafe fn atan2_2x2_avx2(y0: Pd2, x0: Pd2, y1: Pd2, x1: Pd2) -> (Pd2, Pd2) {
    let y = _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(y0.0), y1.0);
    let x = _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(x0.0), x1.0);
    let r = super::atan4::atan2_m256_avx2(y, x);
    (
        Pd2(_mm256_castpd256_pd128(r)),
        Pd2(_mm256_extractf128_pd::<1>(r)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every two-lane function against its scalar one, bit for bit, on ordinary values and on
    /// the inputs that take the slow paths (NaN, infinities, zeros, huge and tiny values).
    #[test]
    fn lanes_equal_scalar_functions() {
        let mut xs: Vec<f64> = (-2000..=2000).map(|i| i as f64 * 0.0137).collect();
        xs.extend([
            0.0, -0.0, 0.5, -0.5, 2.5, -2.5, 1e-310, 1e5, -3e5, 2e9, 1e300, 5e15,
        ]);
        xs.extend([
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            f64::MIN_POSITIVE,
        ]);
        let n = xs.len();
        let same = |a: Pd2, b: (f64, f64), what: &str| {
            assert_eq!(a.lo().to_bits(), b.0.to_bits(), "{what} lo");
            assert_eq!(a.hi().to_bits(), b.1.to_bits(), "{what} hi");
        };
        for i in 0..n {
            let (a, b) = (xs[i], xs[(i * 13 + 5) % n]);
            let v = Pd2::new(a, b);
            let (s, c) = sin_cos2(v);
            let ((sa, ca), (sb, cb)) = (sin_cos(a), sin_cos(b));
            same(s, (sa, sb), &format!("sin ({a}, {b})"));
            same(c, (ca, cb), &format!("cos ({a}, {b})"));
            same(
                round2(v),
                (round(a), round(b)),
                &format!("round ({a}, {b})"),
            );
            let (y, x) = (xs[(i * 7 + 1) % n], xs[(i * 3 + 2) % n]);
            let w = Pd2::new(y, x);
            let want = (atan2(a, y), atan2(b, x));
            same(
                atan2_2(v, w),
                want,
                &format!("atan2 ({a}, {b}) / ({y}, {x})"),
            );
            if crate::simd::cpu_has_avx2() {
                // SAFETY: the CPU has AVX2.
                let (r0, r1) = unsafe { atan2_2x2_avx2(v, w, w, v) };
                same(r0, want, "atan2_2x2_avx2 first pair");
                same(r1, (atan2(y, a), atan2(x, b)), "atan2_2x2_avx2 second pair");
            }
        }
    }
}
