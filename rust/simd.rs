//! Lanes of `f64` for the hot loop, and the instruction set they run on.
//!
//! One lane trait, [`Lane4`]: lanewise IEEE arithmetic, compares giving masks (all ones or all
//! zeros per lane), selects, bit operations on the IEEE representation, `abs`, `sqrt` and
//! horizontal sums. Its implementations:
//!
//! | type | lanes | registers | used by |
//! |---|---|---|---|
//! | [`F4`] | 4 | a plain array (portable) | every build off x86-64; tests |
//! | [`Sse4`] | 4 | two SSE2 registers | the baseline x86-64 build |
//! | `Avx4` | 4 | one AVX register (crate-private) | the AVX2 build |
//! | [`Pd2`] | 2 | one SSE2 register | both x86-64 builds (two times at once) |
//! | `f64` | 1 | a scalar | the scalar instances of lane-generic code |
//!
//! Types with fewer than four lanes use the first [`Lane4::LANES`] elements of the four-element
//! arrays. Every operation is lanewise IEEE arithmetic or, for the horizontal sums, the same
//! fixed association in all: the types give bit-identical results (tested below against
//! [`F4`]). No fused multiply-add, no reassociation.
//!
//! The instruction set of a run is a type ([`isa`]: `Baseline`, `Avx2`), chosen once per run
//! by `isa::select`; only CPU detection creates an `Avx2` token, so the AVX2 code cannot be
//! reached from safe code without the check. [`set_baseline_only`] forces the baseline build.

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};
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

/// Whether runs take the AVX2 build: the CPU has AVX2 and [`set_baseline_only`] was not asked
/// for. Both builds give bit-identical results; AVX2 is only faster.
#[inline]
pub fn avx2_enabled() -> bool {
    !BASELINE_ONLY.load(Ordering::Relaxed) && cpu_has_avx2()
}

/// Use the baseline (SSE2) build even where AVX2 is available (for tests and benchmarks;
/// process-wide, takes effect at the next run).
pub fn set_baseline_only(on: bool) {
    BASELINE_ONLY.store(on, Ordering::Relaxed);
}

/// Up to four `f64` lanes ([`Lane4::LANES`]; see the module documentation for the types).
/// Masks are lanes of all-ones (true) or all-zero bits.
pub trait Lane4:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Mul<f64, Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign
    + SubAssign
{
    /// The number of lanes (4, 2 or 1); arrays hold them in their first elements.
    const LANES: usize;
    fn zero() -> Self;
    fn splat(v: f64) -> Self;
    /// Lanes `s[0..LANES]`.
    fn load(s: &[f64]) -> Self;
    /// Into `s[0..LANES]`.
    fn store(self, s: &mut [f64]);
    /// From `a[0..LANES]`.
    fn from_array(a: [f64; 4]) -> Self;
    /// Into `[0..LANES]` (the rest zero).
    fn to_array(self) -> [f64; 4];
    /// Lane `i` of the result is the [`Lane4::sum`] of `v[i]`: `(v_i0 + v_i1) + (v_i2 + v_i3)`
    /// for four lanes.
    fn sum4(v: [Self; 4]) -> Self;
    /// Lanewise `if self == other { then } else { otherwise }` (IEEE equality).
    fn eq_select(self, other: Self, then: Self, otherwise: Self) -> Self;

    /// The sum of the lanes: `(l0 + l1) + (l2 + l3)`, `l0 + l1`, `l0`.
    fn sum(self) -> f64;
    /// Lanewise IEEE square root.
    fn sqrt(self) -> Self;
    /// All ones where `self == o` (IEEE: false for NaN).
    fn eq_mask(self, o: Self) -> Self;
    /// All ones where `self > o` (false for NaN).
    fn gt_mask(self, o: Self) -> Self;
    /// All ones where `self >= o` (false for NaN).
    fn ge_mask(self, o: Self) -> Self;
    /// All ones where `self < o` (false for NaN).
    fn lt_mask(self, o: Self) -> Self;
    /// Bitwise `self & o`.
    fn and(self, o: Self) -> Self;
    /// Bitwise `!self & o`.
    fn andnot(self, o: Self) -> Self;
    /// Bitwise `self | o`.
    fn or(self, o: Self) -> Self;
    /// Bitwise `self ^ o`.
    fn xor(self, o: Self) -> Self;
    /// Whether the sign bit of every lane is set (every lane of a mask true).
    fn all(self) -> bool;
    /// Truncation towards zero, exact for `|v| < 2^31` (elsewhere unspecified).
    fn trunc_small(self) -> Self;

    /// All ones where `self <= o` (false for NaN).
    #[inline(always)]
    fn le_mask(self, o: Self) -> Self {
        o.ge_mask(self)
    }
    /// `|v|`: the sign bit cleared (as `f64::abs`).
    #[inline(always)]
    fn abs(self) -> Self {
        Self::splat(-0.0).andnot(self)
    }
    /// Lanewise `if mask { then } else { otherwise }` for a mask.
    #[inline(always)]
    fn select(mask: Self, then: Self, otherwise: Self) -> Self {
        mask.and(then).or(mask.andnot(otherwise))
    }
    /// Whether `lo <= v < hi` in every lane (false for NaN).
    #[inline(always)]
    fn all_in(self, lo: f64, hi: f64) -> bool {
        self.ge_mask(Self::splat(lo))
            .and(self.lt_mask(Self::splat(hi)))
            .all()
    }
}

pub mod isa;
mod portable;
pub use portable::F4;

#[cfg(target_arch = "x86_64")]
pub(crate) use avx::Avx4;
#[cfg(target_arch = "x86_64")]
pub use pd2::Pd2;
#[cfg(target_arch = "x86_64")]
pub use sse::Sse4;

/// The operations of a register lane type that follow from its `+ - * /`, `xor` and
/// `splat`: with a scalar on the right, `+=`, `-=` and negation (a sign flip).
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
        impl std::ops::Div<f64> for $ty {
            type Output = $ty;
            #[inline(always)]
            fn div(self, o: f64) -> $ty {
                self / <$ty as $crate::simd::Lane4>::splat(o)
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
        impl std::ops::Neg for $ty {
            type Output = $ty;
            /// The sign bit flipped (as scalar negation).
            #[inline(always)]
            fn neg(self) -> $ty {
                use $crate::simd::Lane4;
                self.xor(<$ty as Lane4>::splat(-0.0))
            }
        }
    };
}
#[cfg(target_arch = "x86_64")]
use derived_ops;

#[cfg(target_arch = "x86_64")]
mod sse;

#[cfg(target_arch = "x86_64")]
mod pd2;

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

    /// Every lane type gives the bits of the portable one (in its [`Lane4::LANES`] lanes).
    fn same_as_portable<V: Lane4>() {
        let vs = [
            [1.5, -2.25, 3.0e300, 1e-310],
            [0.1, 7.0, -2.0, 3.0],
            [-0.0, 0.3, 1.0 / 3.0, -7.5e-5],
            [2.0, f64::MIN_POSITIVE, -1e10, 0.7],
            [f64::NAN, 0.3, -0.0, 2.0],
            [1.0, -f64::INFINITY, 0.0, 2.0],
        ];
        let p: [F4; 6] = vs.map(F4);
        let l: [V; 6] = vs.map(V::from_array);
        let n = V::LANES;
        let bits = |a: [f64; 4]| a.map(f64::to_bits)[..n].to_vec();
        let same = |a: V, b: F4| assert_eq!(bits(a.to_array()), bits(b.0));
        for i in 0..6 {
            let j = (i + 1) % 6;
            let (a, b, pa, pb) = (l[i], l[j], p[i], p[j]);
            same(a + b, pa + pb);
            same(a - b, pa - pb);
            same(a * b, pa * pb);
            same(a / b, pa / pb);
            same(-a, -pa);
            same(a * 0.3, pa * 0.3);
            same(a / 0.3, pa / 0.3);
            same(a.sqrt(), pa.sqrt());
            same(a.abs(), pa.abs());
            for (m, pm) in [
                (a.eq_mask(b), pa.eq_mask(pb)),
                (a.gt_mask(b), pa.gt_mask(pb)),
                (a.ge_mask(b), pa.ge_mask(pb)),
                (a.lt_mask(b), pa.lt_mask(pb)),
                (a.le_mask(b), pa.le_mask(pb)),
                (a.eq_mask(a), pa.eq_mask(pa)),
            ] {
                same(m, pm);
                same(V::select(m, a, b), F4::select(pm, pa, pb));
                let want = (0..n).all(|k| pm.0[k].to_bits() == u64::MAX);
                assert_eq!(m.all(), want);
            }
            same(a.and(b), pa.and(pb));
            same(a.andnot(b), pa.andnot(pb));
            same(a.or(b), pa.or(pb));
            same(a.xor(b), pa.xor(pb));
            let (ta, tp) = (
                V::from_array([2.5, -3.99, 1e9, -0.4]),
                F4([2.5, -3.99, 1e9, -0.4]),
            );
            same(ta.trunc_small(), tp.trunc_small());
            assert_eq!(
                a.all_in(-3.0, 10.0),
                (0..n).all(|k| (-3.0..10.0).contains(&vs[i][k]))
            );
            let sum_want = match n {
                4 => (vs[i][0] + vs[i][1]) + (vs[i][2] + vs[i][3]),
                2 => vs[i][0] + vs[i][1],
                _ => vs[i][0],
            };
            assert_eq!(a.sum().to_bits(), sum_want.to_bits());
            let mut buf = [0.0; 6];
            a.store(&mut buf[1..]);
            assert_eq!(bits(V::load(&buf[1..]).to_array()), bits(vs[i]));
        }
        let s4 = V::sum4([l[0], l[1], l[2], l[3]]).to_array();
        for i in 0..n {
            assert_eq!(s4[i].to_bits(), l[i].sum().to_bits());
        }
        assert_eq!(bits(V::splat(2.5).to_array()), bits([2.5; 4]));
        assert_eq!(bits(V::zero().to_array()), bits([0.0; 4]));
        assert_eq!(bits((l[0] + 0.7).to_array()), bits((p[0] + 0.7).0));
        assert_eq!(bits((l[1] - 0.7).to_array()), bits((p[1] - 0.7).0));
        let mut acc = l[0];
        acc += l[1];
        acc -= l[2];
        same(acc, (p[0] + p[1]) - p[2]);
        let k = V::from_array([1.0, 2.0, 1.0, -0.0]);
        let sel = k.eq_select(V::from_array([1.0, 1.0, 3.0, 0.0]), l[0], l[1]);
        assert_eq!(
            bits(sel.to_array()),
            bits([vs[0][0], vs[1][1], vs[1][2], vs[0][3]])
        );
    }

    /// [`same_as_portable`] on both lane types of a build.
    struct Check;
    impl isa::Kernel for Check {
        type Output = ();
        #[inline(always)]
        fn run<I: isa::Isa>(self, _: I) {
            same_as_portable::<I::L4>();
            same_as_portable::<I::L2>();
        }
    }

    #[test]
    fn lane_types_are_bit_identical() {
        use isa::{Isa, IsaLanes};
        same_as_portable::<F4>();
        same_as_portable::<f64>();
        isa::Baseline.run(Check);
        if let Some(avx2) = isa::Avx2::detect() {
            avx2.run(Check);
        }
    }
}
