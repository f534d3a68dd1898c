//! The scalar the generic plant is written against: `f64` (the plant's own numbers), the dual
//! numbers of [`super::dual`] (exact first derivatives, forward mode) and the complex numbers of
//! [`super::complex`] (complex-step derivatives, the test oracle).
//!
//! Only what the plant of docs/model.md sections 2, 3 and 11 needs: the field operations, with
//! `f64` constants on either side, `sqrt`, `(sin, cos)`, `hypot` and the sign-dependent
//! operations (`abs`, `copysign`, the branches of the half-angle formulas), which look at the
//! real part only. The functions are the analytic continuations the derivative needs: `abs(x)`
//! is `x` or `-x` by the sign of the real part (its derivative `sgn(re x)`), never a modulus.

use std::fmt::Debug;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A real scalar with (possibly) derivative parts; see the module documentation.
pub trait Scalar:
    Copy
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// A constant (no derivative part).
    fn cst(v: f64) -> Self;
    /// The real (value) part.
    fn re(self) -> f64;
    fn sqrt(self) -> Self;
    /// `(sin x, cos x)`.
    fn sin_cos(self) -> (Self, Self);
    /// `sqrt(x^2 + y^2)`.
    fn hypot(self, other: Self) -> Self;
    /// `x` or `-x` by the sign of the real part.
    #[inline(always)]
    fn abs(self) -> Self {
        if self.re() < 0.0 {
            -self
        } else {
            self
        }
    }
    /// `|x|` with the sign of `sign`'s real part (`f64::copysign` on the real parts).
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        if (self.re() < 0.0) != sign.re().is_sign_negative() {
            -self
        } else {
            self
        }
    }
    /// `1 / x`.
    #[inline(always)]
    fn recip(self) -> Self {
        Self::cst(1.0) / self
    }
}

impl Scalar for f64 {
    #[inline(always)]
    fn cst(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn re(self) -> f64 {
        self
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    /// The hot loop's own sine and cosine (bit-identical to its lanes).
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        crate::fastmath::sin_cos(self)
    }
    /// The hot loop's own `hypot`.
    #[inline(always)]
    fn hypot(self, other: Self) -> Self {
        crate::fastmath::hypot(self, other)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        f64::copysign(self, sign)
    }
}
