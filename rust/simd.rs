//! A four-lane `f64` value for the hot loop's row operations.
//!
//! `F4` is a plain `[f64; 4]` whose operations are written lane by lane; LLVM turns each into
//! two SSE2 instructions on the baseline x86-64 target (one AVX instruction where available),
//! which the nested scalar loops over 8- and 4-column rows did not reliably get. Every lane
//! is computed with the same IEEE operations, in the same order, as the scalar code would, so
//! the results do not depend on the instruction set. There is no fused multiply-add and no
//! reassociation except where a function says so ([`F4::sum`]).

use std::ops::{Add, AddAssign, Mul, MulAssign, Sub, SubAssign};
use std::ops::{Div, DivAssign};
use std::sync::atomic::{AtomicBool, Ordering};

static BASELINE_ONLY: AtomicBool = AtomicBool::new(false);

/// Whether the CPU has AVX2 (cached by the standard library after the first call).
#[inline(always)]
pub fn cpu_has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Whether the simulator's step loop runs its AVX2 build: the CPU has AVX2 and
/// [`set_baseline_only`] was not asked for. Both builds give bit-identical results; AVX2 is
/// only faster.
#[inline]
pub fn avx2_enabled() -> bool {
    !BASELINE_ONLY.load(Ordering::Relaxed) && cpu_has_avx2()
}

/// Use the baseline (SSE2) build of the step loop even where AVX2 is available (for tests
/// and benchmarks; process-wide, takes effect at the next run).
pub fn set_baseline_only(on: bool) {
    BASELINE_ONLY.store(on, Ordering::Relaxed);
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C, align(32))]
pub struct F4(pub [f64; 4]);

impl F4 {
    pub const ZERO: F4 = F4([0.0; 4]);

    #[inline(always)]
    pub fn splat(v: f64) -> F4 {
        F4([v; 4])
    }

    /// Lanes `s[0..4]`.
    #[inline(always)]
    pub fn load(s: &[f64]) -> F4 {
        F4([s[0], s[1], s[2], s[3]])
    }

    #[inline(always)]
    pub fn store(self, s: &mut [f64]) {
        s[..4].copy_from_slice(&self.0);
    }

    /// `(l0 + l1) + (l2 + l3)`.
    #[inline(always)]
    pub fn sum(self) -> f64 {
        let a = self.0;
        (a[0] + a[1]) + (a[2] + a[3])
    }

    /// The [`F4::sum`] of each of four values, as the lanes of one (pairs of adjacent lanes
    /// first, then the two pair sums: a horizontal add and a cross-half add on AVX).
    #[inline(always)]
    pub fn sum4(v: [F4; 4]) -> F4 {
        let [a, b, c, d] = v.map(|x| x.0);
        let lo = F4([a[0] + a[1], b[0] + b[1], c[0] + c[1], d[0] + d[1]]);
        let hi = F4([a[2] + a[3], b[2] + b[3], c[2] + c[3], d[2] + d[3]]);
        lo + hi
    }
}

macro_rules! lanewise {
    ($tr:ident, $f:ident, $op:tt, $tra:ident, $fa:ident) => {
        impl $tr for F4 {
            type Output = F4;
            #[inline(always)]
            fn $f(self, o: F4) -> F4 {
                let (a, b) = (self.0, o.0);
                F4([a[0] $op b[0], a[1] $op b[1], a[2] $op b[2], a[3] $op b[3]])
            }
        }
        impl $tr<f64> for F4 {
            type Output = F4;
            #[inline(always)]
            fn $f(self, o: f64) -> F4 {
                self $op F4::splat(o)
            }
        }
        impl $tra for F4 {
            #[inline(always)]
            fn $fa(&mut self, o: F4) {
                *self = *self $op o;
            }
        }
    };
}

lanewise!(Add, add, +, AddAssign, add_assign);
lanewise!(Sub, sub, -, SubAssign, sub_assign);
lanewise!(Mul, mul, *, MulAssign, mul_assign);
lanewise!(Div, div, /, DivAssign, div_assign);

/// Four `f64` lanes: the operations the hot loop's row products need, implemented by the
/// portable [`F4`] (other architectures), and on x86-64 by [`Sse4`] (two SSE2 registers, the
/// baseline build) and `Avx4` (one AVX register, the AVX2 build; crate-private). Every
/// operation is lanewise IEEE arithmetic or, for [`Lane4::sum4`], the same fixed association
/// in all: they give bit-identical results.
pub trait Lane4:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Mul<f64, Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + AddAssign
    + SubAssign
{
    fn zero() -> Self;
    fn splat(v: f64) -> Self;
    /// Lanes `s[0..4]`.
    fn load(s: &[f64]) -> Self;
    /// Into `s[0..4]`.
    fn store(self, s: &mut [f64]);
    fn from_array(a: [f64; 4]) -> Self;
    fn to_array(self) -> [f64; 4];
    /// Lane `i` of the result is `(v_i0 + v_i1) + (v_i2 + v_i3)`.
    fn sum4(v: [Self; 4]) -> Self;
    /// Lanewise `if self == other { then } else { otherwise }` (IEEE equality).
    fn eq_select(self, other: Self, then: Self, otherwise: Self) -> Self;
}

impl Lane4 for F4 {
    #[inline(always)]
    fn zero() -> Self {
        F4::ZERO
    }
    #[inline(always)]
    fn splat(v: f64) -> Self {
        F4::splat(v)
    }
    #[inline(always)]
    fn load(s: &[f64]) -> Self {
        F4::load(s)
    }
    #[inline(always)]
    fn store(self, s: &mut [f64]) {
        F4::store(self, s)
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
    fn sum4(v: [Self; 4]) -> Self {
        F4::sum4(v)
    }
    #[inline(always)]
    fn eq_select(self, other: Self, then: Self, otherwise: Self) -> Self {
        let mut out = otherwise;
        for i in 0..4 {
            if self.0[i] == other.0[i] {
                out.0[i] = then.0[i];
            }
        }
        out
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use avx::Avx4;
#[cfg(target_arch = "x86_64")]
pub use sse::Sse4;

/// The operations of a register lane type that follow from its `+ - *` and `splat`: with a
/// scalar on the right, and `+=`, `-=`.
#[cfg(target_arch = "x86_64")]
macro_rules! derived_ops {
    ($ty:ident) => {
        impl std::ops::Mul<f64> for $ty {
            type Output = $ty;
            #[inline(always)]
            fn mul(self, o: f64) -> $ty {
                self * <$ty as $crate::simd::Lane4>::splat(o)
            }
        }
        impl std::ops::Add<f64> for $ty {
            type Output = $ty;
            #[inline(always)]
            fn add(self, o: f64) -> $ty {
                self + <$ty as $crate::simd::Lane4>::splat(o)
            }
        }
        impl std::ops::Sub<f64> for $ty {
            type Output = $ty;
            #[inline(always)]
            fn sub(self, o: f64) -> $ty {
                self - <$ty as $crate::simd::Lane4>::splat(o)
            }
        }
        impl std::ops::AddAssign for $ty {
            #[inline(always)]
            fn add_assign(&mut self, o: $ty) {
                *self = *self + o;
            }
        }
        impl std::ops::SubAssign for $ty {
            #[inline(always)]
            fn sub_assign(&mut self, o: $ty) {
                *self = *self - o;
            }
        }
    };
}
#[cfg(target_arch = "x86_64")]
use derived_ops;

#[cfg(target_arch = "x86_64")]
mod sse;

#[cfg(target_arch = "x86_64")]
mod avx;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_equal_scalar_operations() {
        let a = F4([1.5, -2.25, 3.0e300, 1e-310]);
        let b = F4([0.1, 7.0, -2.0, 3.0]);
        for i in 0..4 {
            assert_eq!((a + b).0[i], a.0[i] + b.0[i]);
            assert_eq!((a - b).0[i], a.0[i] - b.0[i]);
            assert_eq!((a * b).0[i], a.0[i] * b.0[i]);
            assert_eq!((a * 0.3).0[i], a.0[i] * 0.3);
            assert_eq!((a / b).0[i], a.0[i] / b.0[i]);
        }
        let mut c = a;
        c += b;
        c -= a;
        assert_eq!(c.0[1], (a.0[1] + b.0[1]) - a.0[1]);
        assert_eq!(F4([1.0, 2.0, 3.0, 4.0]).sum(), 10.0);
        let v = [a, b, a * b, b - a];
        let s4 = F4::sum4(v);
        for (i, x) in v.iter().enumerate() {
            assert_eq!(s4.0[i].to_bits(), x.sum().to_bits());
        }
        let mut buf = [0.0; 5];
        a.store(&mut buf[1..]);
        assert_eq!(F4::load(&buf[1..]), a);
    }

    /// Every lane type gives the bits of the portable one.
    fn same_as_portable<V: Lane4>() {
        let vs = [
            [1.5, -2.25, 3.0e300, 1e-310],
            [0.1, 7.0, -2.0, 3.0],
            [-0.0, 0.3, 1.0 / 3.0, -7.5e-5],
            [2.0, f64::MIN_POSITIVE, -1e10, 0.7],
        ];
        let p: [F4; 4] = vs.map(F4);
        let l: [V; 4] = vs.map(V::from_array);
        let bits = |a: [f64; 4]| a.map(f64::to_bits);
        for i in 0..4 {
            let j = (i + 1) % 4;
            assert_eq!(bits((l[i] + l[j]).to_array()), bits((p[i] + p[j]).0));
            assert_eq!(bits((l[i] - l[j]).to_array()), bits((p[i] - p[j]).0));
            assert_eq!(bits((l[i] * l[j]).to_array()), bits((p[i] * p[j]).0));
            assert_eq!(bits((l[i] * 0.3).to_array()), bits((p[i] * 0.3).0));
            let mut buf = [0.0; 6];
            l[i].store(&mut buf[1..]);
            assert_eq!(bits(V::load(&buf[1..]).to_array()), bits(vs[i]));
        }
        assert_eq!(bits(V::sum4(l).to_array()), bits(F4::sum4(p).0));
        assert_eq!(bits(V::splat(2.5).to_array()), bits([2.5; 4]));
        assert_eq!(bits(V::zero().to_array()), bits([0.0; 4]));
        assert_eq!(bits((l[0] + 0.7).to_array()), bits((p[0] + 0.7).0));
        assert_eq!(bits((l[1] - 0.7).to_array()), bits((p[1] - 0.7).0));
        let k = V::from_array([1.0, 2.0, 1.0, -0.0]);
        let sel = k.eq_select(V::from_array([1.0, 1.0, 3.0, 0.0]), l[0], l[1]);
        assert_eq!(
            bits(sel.to_array()),
            bits([vs[0][0], vs[1][1], vs[1][2], vs[0][3]])
        );
    }

    #[test]
    fn lane_types_are_bit_identical() {
        same_as_portable::<F4>();
        #[cfg(target_arch = "x86_64")]
        {
            same_as_portable::<Sse4>();
            if cpu_has_avx2() {
                same_as_portable::<Avx4>();
            }
        }
    }
}
