//! Truncated Taylor jets for exact (automatic-differentiation) time derivatives.
//!
//! A [`Jet2`] `{ v, d1, d2 }` carries a scalar function of time `f(t)` together with `f'(t)` and
//! `f''(t)` (units: those of `f`, per s, per s^2). Arithmetic and the elementary functions apply
//! the chain/Leibniz rules truncated at second order, so derivatives are exact up to rounding.
//! [`Jet3v`] is a 3-vector of jets (e.g. a NED velocity `zeta_c'(t)` in m/s with its two
//! derivatives) with dot, cross and norm. No frame is implied by this module; callers use NED.
//!
//! Everything is `Copy` and allocation-free (used in the simulator's hot loop).

use crate::Vec3;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A scalar `f(t)` with its first and second time derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jet2 {
    pub v: f64,
    pub d1: f64,
    pub d2: f64,
}

impl Jet2 {
    #[inline]
    pub const fn new(v: f64, d1: f64, d2: f64) -> Self {
        Jet2 { v, d1, d2 }
    }

    /// A time-independent value.
    #[inline]
    pub const fn constant(v: f64) -> Self {
        Jet2 {
            v,
            d1: 0.0,
            d2: 0.0,
        }
    }

    /// Compose with a scalar function given its value `f`, first `fp` and second `fpp`
    /// derivatives at `self.v`: `(f(g))' = f' g'`, `(f(g))'' = f'' g'^2 + f' g''`.
    #[inline]
    pub fn chain(self, f: f64, fp: f64, fpp: f64) -> Self {
        Jet2 {
            v: f,
            d1: fp * self.d1,
            d2: fpp * self.d1 * self.d1 + fp * self.d2,
        }
    }

    #[inline]
    pub fn sqrt(self) -> Self {
        let r = self.v.sqrt();
        let r1 = self.d1 / (2.0 * r);
        Jet2 {
            v: r,
            d1: r1,
            d2: (self.d2 - 2.0 * r1 * r1) / (2.0 * r),
        }
    }

    /// `(sin, cos)` of the jet, sharing one `sin_cos` evaluation.
    #[inline]
    pub fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.v.sin_cos();
        (self.chain(s, c, -s), self.chain(c, -s, -c))
    }

    #[inline]
    pub fn sin(self) -> Self {
        self.sin_cos().0
    }

    #[inline]
    pub fn cos(self) -> Self {
        self.sin_cos().1
    }

    /// `asin`, valid for `|v| < 1`.
    #[inline]
    pub fn asin(self) -> Self {
        let q = 1.0 - self.v * self.v;
        let fp = 1.0 / q.sqrt();
        self.chain(self.v.asin(), fp, self.v * fp / q)
    }

    /// Four-quadrant `atan2(y, x)` (value in `[-pi, pi]` via [`crate::fastmath::atan2`], within
    /// 2 ulp of `f64::atan2`); derivatives need `x^2 + y^2 > 0`.
    #[inline]
    pub fn atan2(y: Self, x: Self) -> Self {
        let m = x.v * x.v + y.v * y.v;
        let n = x.v * y.d1 - y.v * x.d1;
        // d/dt (x y' - y x') = x y'' - y x'' (the x' y' terms cancel).
        let n1 = x.v * y.d2 - y.v * x.d2;
        let m1 = 2.0 * (x.v * x.d1 + y.v * y.d1);
        let d1 = n / m;
        Jet2 {
            v: crate::fastmath::atan2(y.v, x.v),
            d1,
            d2: (n1 - d1 * m1) / m,
        }
    }

    /// `sqrt(a^2 + b^2)` (value via [`crate::fastmath::hypot`]); derivatives need it to be > 0.
    #[inline]
    pub fn hypot(a: Self, b: Self) -> Self {
        let r = crate::fastmath::hypot(a.v, b.v);
        let r1 = (a.v * a.d1 + b.v * b.d1) / r;
        Jet2 {
            v: r,
            d1: r1,
            d2: (a.d1 * a.d1 + a.v * a.d2 + b.d1 * b.d1 + b.v * b.d2 - r1 * r1) / r,
        }
    }
}

impl Add for Jet2 {
    type Output = Jet2;
    #[inline]
    fn add(self, o: Jet2) -> Jet2 {
        Jet2::new(self.v + o.v, self.d1 + o.d1, self.d2 + o.d2)
    }
}

impl Sub for Jet2 {
    type Output = Jet2;
    #[inline]
    fn sub(self, o: Jet2) -> Jet2 {
        Jet2::new(self.v - o.v, self.d1 - o.d1, self.d2 - o.d2)
    }
}

impl Mul for Jet2 {
    type Output = Jet2;
    #[inline]
    fn mul(self, o: Jet2) -> Jet2 {
        Jet2::new(
            self.v * o.v,
            self.d1 * o.v + self.v * o.d1,
            self.d2 * o.v + 2.0 * self.d1 * o.d1 + self.v * o.d2,
        )
    }
}

impl Div for Jet2 {
    type Output = Jet2;
    #[inline]
    fn div(self, o: Jet2) -> Jet2 {
        let q = self.v / o.v;
        let q1 = (self.d1 - q * o.d1) / o.v;
        Jet2::new(q, q1, (self.d2 - 2.0 * q1 * o.d1 - q * o.d2) / o.v)
    }
}

impl Neg for Jet2 {
    type Output = Jet2;
    #[inline]
    fn neg(self) -> Jet2 {
        Jet2::new(-self.v, -self.d1, -self.d2)
    }
}

impl Add<f64> for Jet2 {
    type Output = Jet2;
    #[inline]
    fn add(self, c: f64) -> Jet2 {
        Jet2::new(self.v + c, self.d1, self.d2)
    }
}

impl Sub<f64> for Jet2 {
    type Output = Jet2;
    #[inline]
    fn sub(self, c: f64) -> Jet2 {
        Jet2::new(self.v - c, self.d1, self.d2)
    }
}

impl Mul<f64> for Jet2 {
    type Output = Jet2;
    #[inline]
    fn mul(self, c: f64) -> Jet2 {
        Jet2::new(self.v * c, self.d1 * c, self.d2 * c)
    }
}

impl Div<f64> for Jet2 {
    type Output = Jet2;
    #[inline]
    fn div(self, c: f64) -> Jet2 {
        Jet2::new(self.v / c, self.d1 / c, self.d2 / c)
    }
}

impl Mul<Jet2> for f64 {
    type Output = Jet2;
    #[inline]
    fn mul(self, j: Jet2) -> Jet2 {
        j * self
    }
}

/// A 3-vector of jets: `p(t)`, `p'(t)`, `p''(t)` component-wise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jet3v {
    pub x: Jet2,
    pub y: Jet2,
    pub z: Jet2,
}

impl Jet3v {
    /// From the value and the first two derivatives.
    #[inline]
    pub fn new(v: &Vec3, d1: &Vec3, d2: &Vec3) -> Self {
        Jet3v {
            x: Jet2::new(v.x, d1.x, d2.x),
            y: Jet2::new(v.y, d1.y, d2.y),
            z: Jet2::new(v.z, d1.z, d2.z),
        }
    }

    #[inline]
    pub fn value(&self) -> Vec3 {
        Vec3::new(self.x.v, self.y.v, self.z.v)
    }

    #[inline]
    pub fn deriv1(&self) -> Vec3 {
        Vec3::new(self.x.d1, self.y.d1, self.z.d1)
    }

    #[inline]
    pub fn deriv2(&self) -> Vec3 {
        Vec3::new(self.x.d2, self.y.d2, self.z.d2)
    }

    #[inline]
    pub fn dot(&self, o: &Jet3v) -> Jet2 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    #[inline]
    pub fn cross(&self, o: &Jet3v) -> Jet3v {
        Jet3v {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }

    /// Euclidean norm; derivatives need a nonzero vector.
    #[inline]
    pub fn norm(&self) -> Jet2 {
        self.dot(self).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TOL: f64 = 1e-14;

    fn close(j: Jet2, want: [f64; 3], tol: f64, what: &str) {
        let got = [j.v, j.d1, j.d2];
        for k in 0..3 {
            let err = (got[k] - want[k]).abs() / want[k].abs().max(1.0);
            assert!(
                err <= tol,
                "{what}: order {k}: got {} want {} (err {err:e})",
                got[k],
                want[k]
            );
        }
    }

    /// `t -> t^2`, `t -> sin t`, `t -> e^t` as jets at time t.
    fn sq(t: f64) -> Jet2 {
        Jet2::new(t * t, 2.0 * t, 2.0)
    }
    fn sn(t: f64) -> Jet2 {
        Jet2::new(t.sin(), t.cos(), -t.sin())
    }
    fn cs(t: f64) -> Jet2 {
        Jet2::new(t.cos(), -t.sin(), -t.cos())
    }
    fn ex(t: f64) -> Jet2 {
        Jet2::new(t.exp(), t.exp(), t.exp())
    }

    const TS: [f64; 5] = [-2.5, -0.6, 0.3, 1.1, 2.5];

    #[test]
    fn arithmetic() {
        for t in TS {
            let (s, c, e) = (t.sin(), t.cos(), t.exp());
            close(ex(t) + sq(t), [e + t * t, e + 2.0 * t, e + 2.0], TOL, "add");
            close(ex(t) - sq(t), [e - t * t, e - 2.0 * t, e - 2.0], TOL, "sub");
            close(-sq(t), [-t * t, -2.0 * t, -2.0], TOL, "neg");
            let m = [
                t * t * s,
                2.0 * t * s + t * t * c,
                2.0 * s + 4.0 * t * c - t * t * s,
            ];
            close(sq(t) * sn(t), m, TOL, "mul");
            let q = [s / e, (c - s) / e, -2.0 * c / e];
            close(sn(t) / ex(t), q, TOL, "div");
            close(sq(t) + 2.0, [t * t + 2.0, 2.0 * t, 2.0], TOL, "add f64");
            close(sq(t) - 2.0, [t * t - 2.0, 2.0 * t, 2.0], TOL, "sub f64");
            close(sq(t) * 3.0, [3.0 * t * t, 6.0 * t, 6.0], TOL, "mul f64");
            close(3.0 * sq(t), [3.0 * t * t, 6.0 * t, 6.0], TOL, "f64 mul");
            close(sq(t) / 4.0, [t * t / 4.0, t / 2.0, 0.5], TOL, "div f64");
            close(Jet2::constant(t), [t, 0.0, 0.0], 0.0, "constant");
        }
    }

    #[test]
    fn elementary_functions() {
        for t in TS {
            let (s2, c2) = (t * t).sin_cos();
            let sin_want = [s2, 2.0 * t * c2, 2.0 * c2 - 4.0 * t * t * s2];
            let cos_want = [c2, -2.0 * t * s2, -2.0 * s2 - 4.0 * t * t * c2];
            close(sq(t).sin(), sin_want, TOL, "sin");
            close(sq(t).cos(), cos_want, TOL, "cos");
            let (js, jc) = sq(t).sin_cos();
            close(js, sin_want, TOL, "sin_cos.0");
            close(jc, cos_want, TOL, "sin_cos.1");
            // sqrt(e^t) = e^(t/2).
            let h = (0.5 * t).exp();
            close(ex(t).sqrt(), [h, h / 2.0, h / 4.0], TOL, "sqrt");
            // atan2(e^t sin t, e^t cos t) = t in every quadrant.
            close(
                Jet2::atan2(ex(t) * sn(t), ex(t) * cs(t)),
                [t, 1.0, 0.0],
                TOL,
                "atan2 polar",
            );
            // atan2(t^2, 2) = atan(t^2 / 2).
            let u = t * t / 2.0;
            let d = 1.0 + u * u;
            let a1 = t / d;
            let a2 = (1.0 - 3.0 * u * u) / (d * d);
            close(
                Jet2::atan2(sq(t), Jet2::constant(2.0)),
                [u.atan(), a1, a2],
                TOL,
                "atan2",
            );
            // hypot(e^t cos t, e^t sin t) = e^t; hypot(t, 1) = sqrt(1 + t^2).
            let e = t.exp();
            close(
                Jet2::hypot(ex(t) * cs(t), ex(t) * sn(t)),
                [e, e, e],
                TOL,
                "hypot polar",
            );
            let r = (1.0 + t * t).sqrt();
            let jt = Jet2::new(t, 1.0, 0.0);
            close(
                Jet2::hypot(jt, Jet2::constant(1.0)),
                [r, t / r, 1.0 / (r * r * r)],
                TOL,
                "hypot",
            );
        }
        for t in [-1.2, -0.4, 0.0, 0.7, 1.3] {
            close(sn(t).asin(), [t, 1.0, 0.0], TOL, "asin(sin t)");
            // asin(t/2): 1/sqrt(4 - t^2), t/(4 - t^2)^(3/2).
            let q: f64 = 4.0 - t * t;
            let want = [(t / 2.0).asin(), 1.0 / q.sqrt(), t / q.powf(1.5)];
            close((Jet2::new(t, 1.0, 0.0) / 2.0).asin(), want, TOL, "asin");
        }
    }

    #[test]
    fn vector_ops() {
        for t in TS {
            let (s, c) = t.sin_cos();
            // p = [cos t, sin t, t], q = [1, t, t^2].
            let p = Jet3v::new(
                &Vec3::new(c, s, t),
                &Vec3::new(-s, c, 1.0),
                &Vec3::new(-c, -s, 0.0),
            );
            let q = Jet3v::new(
                &Vec3::new(1.0, t, t * t),
                &Vec3::new(0.0, 1.0, 2.0 * t),
                &Vec3::new(0.0, 0.0, 2.0),
            );
            assert_eq!(p.value(), Vec3::new(c, s, t));
            assert_eq!(p.deriv1(), Vec3::new(-s, c, 1.0));
            assert_eq!(p.deriv2(), Vec3::new(-c, -s, 0.0));
            let dot = [
                c + t * s + t * t * t,
                t * c + 3.0 * t * t,
                c - t * s + 6.0 * t,
            ];
            close(p.dot(&q), dot, TOL, "dot");
            let r = (1.0 + t * t).sqrt();
            close(p.norm(), [r, t / r, 1.0 / (r * r * r)], TOL, "norm");
            let x = p.cross(&q);
            let t2 = t * t;
            let cx = [
                t2 * s - t2,
                2.0 * t * s + t2 * c - 2.0 * t,
                2.0 * s + 4.0 * t * c - t2 * s - 2.0,
            ];
            let cy = [
                t - t2 * c,
                1.0 - 2.0 * t * c + t2 * s,
                -2.0 * c + 4.0 * t * s + t2 * c,
            ];
            let cz = [t * c - s, -t * s, -s - t * c];
            close(x.x, cx, TOL, "cross x");
            close(x.y, cy, TOL, "cross y");
            close(x.z, cz, TOL, "cross z");
        }
    }
}
