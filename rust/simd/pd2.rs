//! [`Pd2`]: two `f64` lanes (`lo`, `hi`) in one SSE2 register, for the lane-generic code that
//! evaluates two times at once (the reference at the two new stages of an RK4 step). SSE2 is
//! part of the x86-64 baseline, so the intrinsics are always available; inlined into AVX2
//! code they become VEX-encoded 128-bit instructions.

use super::Lane4;
use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Sub};

#[derive(Clone, Copy, Debug)]
pub struct Pd2(pub __m128d);

impl Pd2 {
    #[inline(always)]
    pub fn new(lo: f64, hi: f64) -> Pd2 {
        // SAFETY: SSE2 is part of the x86-64 baseline.
        Pd2(unsafe { _mm_setr_pd(lo, hi) })
    }
    #[inline(always)]
    pub fn lo(self) -> f64 {
        // SAFETY: SSE2 is part of the x86-64 baseline.
        unsafe { _mm_cvtsd_f64(self.0) }
    }
    #[inline(always)]
    pub fn hi(self) -> f64 {
        // SAFETY: SSE2 is part of the x86-64 baseline.
        unsafe { _mm_cvtsd_f64(_mm_unpackhi_pd(self.0, self.0)) }
    }
}

/// A lanewise operation of two `Pd2` by the SSE2 intrinsic `$intr`.
macro_rules! lanes {
    ($f:ident, $intr:ident) => {
        #[inline(always)]
        fn $f(self, o: Pd2) -> Pd2 {
            // SAFETY: SSE2 is part of the x86-64 baseline.
            Pd2(unsafe { $intr(self.0, o.0) })
        }
    };
}

macro_rules! binop {
    ($tr:ident, $f:ident, $intr:ident) => {
        impl $tr for Pd2 {
            type Output = Pd2;
            lanes!($f, $intr);
        }
    };
}
binop!(Add, add, _mm_add_pd);
binop!(Sub, sub, _mm_sub_pd);
binop!(Mul, mul, _mm_mul_pd);
binop!(Div, div, _mm_div_pd);

super::derived_ops!(Pd2);

impl Lane4 for Pd2 {
    const LANES: usize = 2;
    #[inline(always)]
    fn zero() -> Self {
        // SAFETY: SSE2 is part of the x86-64 baseline.
        Pd2(unsafe { _mm_setzero_pd() })
    }
    #[inline(always)]
    fn splat(v: f64) -> Self {
        // SAFETY: SSE2 is part of the x86-64 baseline.
        Pd2(unsafe { _mm_set1_pd(v) })
    }
    #[inline(always)]
    fn load(s: &[f64]) -> Self {
        let s: &[f64; 2] = s[..2].try_into().expect("two lanes");
        // SAFETY: `s` holds two f64 (unaligned load); SSE2 is part of the x86-64 baseline.
        Pd2(unsafe { _mm_loadu_pd(s.as_ptr()) })
    }
    #[inline(always)]
    fn store(self, s: &mut [f64]) {
        let s: &mut [f64; 2] = (&mut s[..2]).try_into().expect("two lanes");
        // SAFETY: `s` holds two f64 (unaligned store); SSE2 is part of the x86-64 baseline.
        unsafe { _mm_storeu_pd(s.as_mut_ptr(), self.0) }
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
    fn sum4(v: [Self; 4]) -> Self {
        // SAFETY: SSE2 is part of the x86-64 baseline.
        Pd2(unsafe {
            _mm_add_pd(
                _mm_unpacklo_pd(v[0].0, v[1].0),
                _mm_unpackhi_pd(v[0].0, v[1].0),
            )
        })
    }
    #[inline(always)]
    fn eq_select(self, other: Self, then: Self, otherwise: Self) -> Self {
        Self::select(self.eq_mask(other), then, otherwise)
    }
    #[inline(always)]
    fn sum(self) -> f64 {
        self.lo() + self.hi()
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: SSE2 is part of the x86-64 baseline.
        Pd2(unsafe { _mm_sqrt_pd(self.0) })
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
        unsafe { _mm_movemask_pd(self.0) == 3 }
    }
    #[inline(always)]
    fn trunc_small(self) -> Self {
        // SAFETY: SSE2 is part of the x86-64 baseline.
        Pd2(unsafe { _mm_cvtepi32_pd(_mm_cvttpd_epi32(self.0)) })
    }
}
