//! [`Avx4`]: four lanes in one AVX register.
//!
//! Soundness: its methods execute AVX instructions, so an `Avx4` must only be used where the
//! CPU has AVX2. The crate uses it only as the four-lane type of [`super::isa::Avx2`], whose
//! code runs inside `#[target_feature(enable = "avx2")]` functions entered with an `Avx2`
//! token (which only CPU detection creates), and in tests behind the same check. Neither the
//! type nor the `Isa` trait naming it is exported from the crate, so no safe code outside it
//! can create one on a CPU without AVX.

use super::Lane4;
use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Sub};

#[derive(Clone, Copy)]
pub struct Avx4(__m256d);

macro_rules! binop {
    ($tr:ident, $f:ident, $intr:ident) => {
        impl $tr for Avx4 {
            type Output = Avx4;
            #[inline(always)]
            fn $f(self, o: Avx4) -> Avx4 {
                // SAFETY: see the module documentation (AVX is available).
                Avx4(unsafe { $intr(self.0, o.0) })
            }
        }
    };
}
binop!(Add, add, _mm256_add_pd);
binop!(Sub, sub, _mm256_sub_pd);
binop!(Mul, mul, _mm256_mul_pd);
binop!(Div, div, _mm256_div_pd);

super::derived_ops!(Avx4);

/// A lanewise operation of two `Avx4` by the AVX intrinsic `$intr`.
macro_rules! lanes {
    ($f:ident, $intr:ident) => {
        #[inline(always)]
        fn $f(self, o: Avx4) -> Avx4 {
            // SAFETY: see the module documentation.
            Avx4(unsafe { $intr(self.0, o.0) })
        }
    };
}

/// A compare of two `Avx4` with predicate `$p`.
macro_rules! cmp {
    ($f:ident, $p:ident) => {
        #[inline(always)]
        fn $f(self, o: Avx4) -> Avx4 {
            // SAFETY: see the module documentation.
            Avx4(unsafe { _mm256_cmp_pd::<$p>(self.0, o.0) })
        }
    };
}

impl Lane4 for Avx4 {
    const LANES: usize = 4;
    #[inline(always)]
    fn zero() -> Self {
        // SAFETY: see the module documentation.
        Avx4(unsafe { _mm256_setzero_pd() })
    }
    #[inline(always)]
    fn splat(v: f64) -> Self {
        // SAFETY: see the module documentation.
        Avx4(unsafe { _mm256_set1_pd(v) })
    }
    #[inline(always)]
    fn load(s: &[f64]) -> Self {
        let s: &[f64; 4] = s[..4].try_into().expect("four lanes");
        // SAFETY: `s` holds four f64 (unaligned load); AVX as above.
        Avx4(unsafe { _mm256_loadu_pd(s.as_ptr()) })
    }
    #[inline(always)]
    fn store(self, s: &mut [f64]) {
        let s: &mut [f64; 4] = (&mut s[..4]).try_into().expect("four lanes");
        // SAFETY: `s` holds four f64 (unaligned store); AVX as above.
        unsafe { _mm256_storeu_pd(s.as_mut_ptr(), self.0) }
    }
    #[inline(always)]
    fn from_array(a: [f64; 4]) -> Self {
        // SAFETY: see the module documentation. (Built in registers: a store of scalars
        // reloaded as one vector would stall on store forwarding.)
        Avx4(unsafe { _mm256_setr_pd(a[0], a[1], a[2], a[3]) })
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        let mut a = [0.0; 4];
        self.store(&mut a);
        a
    }
    #[inline(always)]
    fn sum4(v: [Self; 4]) -> Self {
        // SAFETY: see the module documentation.
        unsafe {
            // [a0+a1, b0+b1, a2+a3, b2+b3] and the same of c, d.
            let ab = _mm256_hadd_pd(v[0].0, v[1].0);
            let cd = _mm256_hadd_pd(v[2].0, v[3].0);
            let lo = _mm256_permute2f128_pd::<0x20>(ab, cd);
            let hi = _mm256_permute2f128_pd::<0x31>(ab, cd);
            Avx4(_mm256_add_pd(lo, hi))
        }
    }
    #[inline(always)]
    fn eq_select(self, other: Self, then: Self, otherwise: Self) -> Self {
        // SAFETY: see the module documentation.
        unsafe {
            let mask = _mm256_cmp_pd::<_CMP_EQ_OQ>(self.0, other.0);
            Avx4(_mm256_blendv_pd(otherwise.0, then.0, mask))
        }
    }
    #[inline(always)]
    fn sum(self) -> f64 {
        let [a, b, c, d] = self.to_array();
        (a + b) + (c + d)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: see the module documentation.
        Avx4(unsafe { _mm256_sqrt_pd(self.0) })
    }
    cmp!(eq_mask, _CMP_EQ_OQ);
    cmp!(gt_mask, _CMP_GT_OQ);
    cmp!(ge_mask, _CMP_GE_OQ);
    cmp!(lt_mask, _CMP_LT_OQ);
    lanes!(and, _mm256_and_pd);
    lanes!(andnot, _mm256_andnot_pd);
    lanes!(or, _mm256_or_pd);
    lanes!(xor, _mm256_xor_pd);
    #[inline(always)]
    fn all(self) -> bool {
        // SAFETY: see the module documentation.
        unsafe { _mm256_movemask_pd(self.0) == 15 }
    }
    #[inline(always)]
    fn trunc_small(self) -> Self {
        // SAFETY: see the module documentation.
        Avx4(unsafe { _mm256_cvtepi32_pd(_mm256_cvttpd_epi32(self.0)) })
    }
    #[inline(always)]
    fn select(mask: Self, then: Self, otherwise: Self) -> Self {
        // SAFETY: see the module documentation. (`blendv` reads the sign bits: the same
        // lanes as the bitwise select for a mask.)
        Avx4(unsafe { _mm256_blendv_pd(otherwise.0, then.0, mask.0) })
    }
}
