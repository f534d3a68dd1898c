//! Complex numbers for complex-step derivatives, the independent oracle of the dual-number
//! Jacobians: for a real-analytic `f`, `f'(x) = Im f(x + i h) / h + O(h^2)` with no
//! subtractive cancellation, so `h = 1e-30` gives the derivative to rounding.
//!
//! The elementary functions are the complex ones (`sqrt`, `sin`, `cos` with `cosh`, `sinh`);
//! the sign-dependent operations of [`Scalar`] (`abs`, `copysign`, branches) look at the real
//! part, the usual complex-step convention. Used by the tests of [`super::jacobian`].

use super::scalar::Scalar;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// `re + i im`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Complex {
    pub re: f64,
    pub im: f64,
}

impl Complex {
    pub const fn new(re: f64, im: f64) -> Self {
        Complex { re, im }
    }
}

impl Add for Complex {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Complex::new(self.re + o.re, self.im + o.im)
    }
}

impl Sub for Complex {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Complex::new(self.re - o.re, self.im - o.im)
    }
}

impl Mul for Complex {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Complex::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}

impl Div for Complex {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        let d = o.re * o.re + o.im * o.im;
        Complex::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
}

impl Neg for Complex {
    type Output = Self;
    fn neg(self) -> Self {
        Complex::new(-self.re, -self.im)
    }
}

impl Add<f64> for Complex {
    type Output = Self;
    fn add(self, c: f64) -> Self {
        Complex::new(self.re + c, self.im)
    }
}

impl Sub<f64> for Complex {
    type Output = Self;
    fn sub(self, c: f64) -> Self {
        Complex::new(self.re - c, self.im)
    }
}

impl Mul<f64> for Complex {
    type Output = Self;
    fn mul(self, c: f64) -> Self {
        Complex::new(self.re * c, self.im * c)
    }
}

impl Div<f64> for Complex {
    type Output = Self;
    fn div(self, c: f64) -> Self {
        Complex::new(self.re / c, self.im / c)
    }
}

impl Scalar for Complex {
    fn cst(v: f64) -> Self {
        Complex::new(v, 0.0)
    }
    fn re(self) -> f64 {
        self.re
    }
    /// The principal square root.
    fn sqrt(self) -> Self {
        let m = self.re.hypot(self.im);
        let a = (0.5 * (m + self.re.abs())).sqrt();
        if a == 0.0 {
            return Complex::new(0.0, 0.0);
        }
        if self.re >= 0.0 {
            Complex::new(a, self.im / (2.0 * a))
        } else {
            Complex::new((self.im / (2.0 * a)).abs(), a.copysign(self.im))
        }
    }
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        let (sh, ch) = (self.im.sinh(), self.im.cosh());
        (Complex::new(s * ch, c * sh), Complex::new(c * ch, -s * sh))
    }
    fn hypot(self, o: Self) -> Self {
        (self * self + o * o).sqrt()
    }
}
