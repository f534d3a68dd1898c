//! Forward-mode dual numbers with a fixed number `N` of partial derivatives:
//! `x = re + sum_k eps_k e_k` with `e_j e_k = 0`, so that `f(x)` carries `f(re)` and the
//! exact first derivatives `f'(re) eps` (to rounding). Seeding `eps = e_k` on input `k` gives
//! the Jacobian's column `k` in the outputs' `eps_k`.
//!
//! Units: the partials of a quantity in unit `U` along input `k` are in `U` per unit of input
//! `k`. `Copy`, allocation-free; the partials are a plain array (the compiler vectorises the
//! loops).

use super::scalar::Scalar;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A value and its `N` partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dual<const N: usize> {
    pub re: f64,
    pub eps: [f64; N],
}

impl<const N: usize> Dual<N> {
    /// A constant (zero partials).
    #[inline(always)]
    pub const fn constant(re: f64) -> Self {
        Dual { re, eps: [0.0; N] }
    }

    /// The input variable number `k`: value `re`, partial 1 along `k` (`k >= N`: a constant).
    #[inline(always)]
    pub fn variable(re: f64, k: usize) -> Self {
        let mut d = Self::constant(re);
        if k < N {
            d.eps[k] = 1.0;
        }
        d
    }

    /// `f(self)` given `f(re)` and `f'(re)` (the chain rule).
    #[inline(always)]
    pub fn chain(self, f: f64, fp: f64) -> Self {
        let mut eps = self.eps;
        for e in eps.iter_mut() {
            *e *= fp;
        }
        Dual { re: f, eps }
    }

    /// `a self + b other` on the partials (with value `re`).
    #[inline(always)]
    fn lin(re: f64, a: f64, x: &Self, b: f64, y: &Self) -> Self {
        let mut eps = [0.0; N];
        for ((e, xe), ye) in eps.iter_mut().zip(&x.eps).zip(&y.eps) {
            *e = a * xe + b * ye;
        }
        Dual { re, eps }
    }
}

impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        let mut eps = self.eps;
        for (e, oe) in eps.iter_mut().zip(&o.eps) {
            *e += oe;
        }
        Dual {
            re: self.re + o.re,
            eps,
        }
    }
}

impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        let mut eps = self.eps;
        for (e, oe) in eps.iter_mut().zip(&o.eps) {
            *e -= oe;
        }
        Dual {
            re: self.re - o.re,
            eps,
        }
    }
}

impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Self::lin(self.re * o.re, o.re, &self, self.re, &o)
    }
}

impl<const N: usize> Div for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        // (a/b)' = (a' - (a/b) b') / b
        let q = self.re / o.re;
        let inv = 1.0 / o.re;
        Self::lin(q, inv, &self, -q * inv, &o)
    }
}

impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.chain(-self.re, -1.0)
    }
}

impl<const N: usize> Add<f64> for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn add(mut self, c: f64) -> Self {
        self.re += c;
        self
    }
}

impl<const N: usize> Sub<f64> for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(mut self, c: f64) -> Self {
        self.re -= c;
        self
    }
}

impl<const N: usize> Mul<f64> for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, c: f64) -> Self {
        self.chain(self.re * c, c)
    }
}

impl<const N: usize> Div<f64> for Dual<N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, c: f64) -> Self {
        self.chain(self.re / c, 1.0 / c)
    }
}

impl<const N: usize> Scalar for Dual<N> {
    #[inline(always)]
    fn cst(v: f64) -> Self {
        Self::constant(v)
    }
    #[inline(always)]
    fn re(self) -> f64 {
        self.re
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let r = self.re.sqrt();
        self.chain(r, 0.5 / r)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = crate::fastmath::sin_cos(self.re);
        (self.chain(s, c), self.chain(c, -s))
    }
    #[inline(always)]
    fn hypot(self, o: Self) -> Self {
        let r = crate::fastmath::hypot(self.re, o.re);
        // d r = (x dx + y dy) / r; zero partials at the origin (not differentiable there).
        let inv = if r > 0.0 { 1.0 / r } else { 0.0 };
        Self::lin(r, self.re * inv, &self, o.re * inv, &o)
    }
    #[inline(always)]
    fn recip(self) -> Self {
        let inv = 1.0 / self.re;
        self.chain(inv, -inv * inv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Known derivatives of the elementary operations.
    #[test]
    fn elementary_derivatives() {
        let x = Dual::<2>::variable(0.7, 0);
        let y = Dual::<2>::variable(-1.3, 1);
        let f = x * y + x / y - y.sqrt_abs_helper();
        let want_dx = y.re + 1.0 / y.re;
        let want_dy = x.re - x.re / (y.re * y.re) + 0.5 / (-y.re).sqrt();
        assert!((f.eps[0] - want_dx).abs() < 1e-15);
        assert!(
            (f.eps[1] - want_dy).abs() < 1e-15,
            "{} {}",
            f.eps[1],
            want_dy
        );
        let (s, c) = x.sin_cos();
        let (s0, c0) = crate::fastmath::sin_cos(0.7);
        assert_eq!((s.re, s.eps[0]), (s0, c0));
        assert_eq!((c.re, c.eps[0]), (c0, -s0));
        assert!((s0 - 0.7f64.sin()).abs() <= 2.3e-16 && (c0 - 0.7f64.cos()).abs() <= 2.3e-16);
        let h = x.hypot(y);
        let r = 0.7f64.hypot(-1.3);
        assert!((h.eps[0] - 0.7 / r).abs() < 1e-16 && (h.eps[1] + 1.3 / r).abs() < 1e-16);
        let a = y.abs();
        assert_eq!((a.re, a.eps[1]), (1.3, -1.0));
        let cs = x.copysign(y);
        assert_eq!((cs.re, cs.eps[0]), (-0.7, -1.0));
        let rc = y.recip();
        assert!((rc.eps[1] + 1.0 / (1.3 * 1.3)).abs() < 1e-16);
    }

    impl<const N: usize> Dual<N> {
        /// `sqrt(|x|)` (the test's helper).
        fn sqrt_abs_helper(self) -> Self {
            Scalar::abs(self).sqrt()
        }
    }
}
