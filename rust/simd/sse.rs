//! [`Sse4`]: four lanes in two SSE2 registers (SSE2 is part of x86-64, so these are always
//! available): the baseline build's lanes, so that its row products are vector code
//! whatever the compiler's auto-vectorizer decides.

use super::Lane4;
use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Sub};

#[derive(Clone, Copy)]
pub struct Sse4(__m128d, __m128d);

macro_rules! binop {
    ($tr:ident, $f:ident, $intr:ident) => {
        impl $tr for Sse4 {
            type Output = Sse4;
            #[inline(always)]
            fn $f(self, o: Sse4) -> Sse4 {
                // SAFETY: SSE2 is part of the x86-64 baseline.
                unsafe { Sse4($intr(self.0, o.0), $intr(self.1, o.1)) }
            }
        }
    };
}
binop!(Add, add, _mm_add_pd);
binop!(Sub, sub, _mm_sub_pd);
binop!(Mul, mul, _mm_mul_pd);
binop!(Div, div, _mm_div_pd);

super::derived_ops!(Sse4);

/// `[a0 + a1, b0 + b1]`.
#[inline(always)]
fn pair_sums(a: __m128d, b: __m128d) -> __m128d {
    // SAFETY: SSE2 is part of the x86-64 baseline.
    unsafe { _mm_add_pd(_mm_unpacklo_pd(a, b), _mm_unpackhi_pd(a, b)) }
}

/// A lanewise operation of two `Sse4` by the SSE2 intrinsic `$intr`.
macro_rules! lanes {
    ($f:ident, $intr:ident) => {
        #[inline(always)]
        fn $f(self, o: Sse4) -> Sse4 {
            // SAFETY: SSE2 is part of the x86-64 baseline.
            unsafe { Sse4($intr(self.0, o.0), $intr(self.1, o.1)) }
        }
    };
}

impl Lane4 for Sse4 {
    const LANES: usize = 4;
    #[inline(always)]
    fn zero() -> Self {
        // SAFETY: SSE2 is part of the x86-64 baseline.
        unsafe { Sse4(_mm_setzero_pd(), _mm_setzero_pd()) }
    }
    #[inline(always)]
    fn splat(v: f64) -> Self {
        // SAFETY: SSE2 is part of the x86-64 baseline.
        unsafe { Sse4(_mm_set1_pd(v), _mm_set1_pd(v)) }
    }
    #[inline(always)]
    fn load(s: &[f64]) -> Self {
        let s: &[f64; 4] = s[..4].try_into().expect("four lanes");
        // SAFETY: `s` holds four f64 (unaligned loads).
        unsafe { Sse4(_mm_loadu_pd(s.as_ptr()), _mm_loadu_pd(s.as_ptr().add(2))) }
    }
    #[inline(always)]
    fn store(self, s: &mut [f64]) {
        let s: &mut [f64; 4] = (&mut s[..4]).try_into().expect("four lanes");
        // SAFETY: `s` holds four f64 (unaligned stores).
        unsafe {
            _mm_storeu_pd(s.as_mut_ptr(), self.0);
            _mm_storeu_pd(s.as_mut_ptr().add(2), self.1);
        }
    }
    #[inline(always)]
    fn from_array(a: [f64; 4]) -> Self {
        // SAFETY: SSE2 is part of the x86-64 baseline.
        unsafe { Sse4(_mm_setr_pd(a[0], a[1]), _mm_setr_pd(a[2], a[3])) }
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        let mut a = [0.0; 4];
        self.store(&mut a);
        a
    }
    #[inline(always)]
    fn sum4(v: [Self; 4]) -> Self {
        // Lanes 0, 1 from v0, v1 and lanes 2, 3 from v2, v3: (l0 + l1) + (l2 + l3) each.
        let half = |a: Sse4, b: Sse4| {
            // SAFETY: SSE2 is part of the x86-64 baseline.
            unsafe { _mm_add_pd(pair_sums(a.0, b.0), pair_sums(a.1, b.1)) }
        };
        Sse4(half(v[0], v[1]), half(v[2], v[3]))
    }
    #[inline(always)]
    fn eq_select(self, other: Self, then: Self, otherwise: Self) -> Self {
        // SAFETY: SSE2 is part of the x86-64 baseline (no blendv before SSE4.1).
        let pick = |a: __m128d, b: __m128d, t: __m128d, f: __m128d| unsafe {
            let mask = _mm_cmpeq_pd(a, b);
            _mm_or_pd(_mm_and_pd(mask, t), _mm_andnot_pd(mask, f))
        };
        Sse4(
            pick(self.0, other.0, then.0, otherwise.0),
            pick(self.1, other.1, then.1, otherwise.1),
        )
    }
    #[inline(always)]
    fn sum(self) -> f64 {
        let [a, b, c, d] = self.to_array();
        (a + b) + (c + d)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: SSE2 is part of the x86-64 baseline.
        unsafe { Sse4(_mm_sqrt_pd(self.0), _mm_sqrt_pd(self.1)) }
    }
    lanes!(eq_mask, _mm_cmpeq_pd);
    lanes!(gt_mask, _mm_cmpgt_pd);
    lanes!(ge_mask, _mm_cmpge_pd);
    lanes!(lt_mask, _mm_cmplt_pd);
    lanes!(and, _mm_and_pd);
    lanes!(andnot, _mm_andnot_pd);
    lanes!(or, _mm_or_pd);
    lanes!(xor, _mm_xor_pd);
    #[inline(always)]
    fn all(self) -> bool {
        // SAFETY: SSE2 is part of the x86-64 baseline.
        unsafe { _mm_movemask_pd(_mm_and_pd(self.0, self.1)) == 3 }
    }
    #[inline(always)]
    fn trunc_small(self) -> Self {
        // SAFETY: SSE2 is part of the x86-64 baseline.
        unsafe {
            Sse4(
                _mm_cvtepi32_pd(_mm_cvttpd_epi32(self.0)),
                _mm_cvtepi32_pd(_mm_cvttpd_epi32(self.1)),
            )
        }
    }
}
