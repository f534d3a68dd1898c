//! A four-lane `f64` value for the hot loop's row operations.
//!
//! `F4` is a plain `[f64; 4]` whose operations are written lane by lane; LLVM turns each into
//! two SSE2 instructions on the baseline x86-64 target (one AVX instruction where available),
//! which the nested scalar loops over 8- and 4-column rows did not reliably get. Every lane
//! is computed with the same IEEE operations, in the same order, as the scalar code would, so
//! the results do not depend on the instruction set. There is no fused multiply-add and no
//! reassociation except where a function says so ([`F4::sum`]).

use std::ops::{Add, AddAssign, Mul, MulAssign, Sub, SubAssign};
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
        }
        let mut c = a;
        c += b;
        c -= a;
        assert_eq!(c.0[1], (a.0[1] + b.0[1]) - a.0[1]);
        assert_eq!(F4([1.0, 2.0, 3.0, 4.0]).sum(), 10.0);
        let mut buf = [0.0; 5];
        a.store(&mut buf[1..]);
        assert_eq!(F4::load(&buf[1..]), a);
    }
}
