//! The portable lane types: [`F4`] (four lanes in a plain array, written lane by lane) and
//! `f64` itself (one lane, for the scalar instances of lane-generic code).
//!
//! Masks are lanes whose bits are all ones (true) or all zeros (false); bit operations act on
//! the IEEE representation. Every lane performs the IEEE operation the scalar code would.

use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use super::Lane4;

/// Four `f64` lanes in a plain array. LLVM turns each lanewise operation into two SSE2
/// instructions on the baseline x86-64 target (one AVX instruction where available), which
/// nested scalar loops did not reliably get.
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

    /// Lanewise `f(a_i, b_i)`, written out (no closure in the loop body of callers).
    #[inline(always)]
    fn zip(self, o: F4, f: fn(f64, f64) -> f64) -> F4 {
        let (a, b) = (self.0, o.0);
        F4([f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])])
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

impl Neg for F4 {
    type Output = F4;
    #[inline(always)]
    fn neg(self) -> F4 {
        F4(self.0.map(|v| -v))
    }
}

/// A mask lane: all ones for `true`.
#[inline(always)]
fn mask(b: bool) -> f64 {
    f64::from_bits((b as u64).wrapping_neg())
}

#[inline(always)]
fn bits(a: f64, b: f64, f: fn(u64, u64) -> u64) -> f64 {
    f64::from_bits(f(a.to_bits(), b.to_bits()))
}

impl Lane4 for F4 {
    const LANES: usize = 4;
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
    #[inline(always)]
    fn sum(self) -> f64 {
        F4::sum(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F4(self.0.map(f64::sqrt))
    }
    #[inline(always)]
    fn eq_mask(self, o: Self) -> Self {
        self.zip(o, |a, b| mask(a == b))
    }
    #[inline(always)]
    fn gt_mask(self, o: Self) -> Self {
        self.zip(o, |a, b| mask(a > b))
    }
    #[inline(always)]
    fn ge_mask(self, o: Self) -> Self {
        self.zip(o, |a, b| mask(a >= b))
    }
    #[inline(always)]
    fn lt_mask(self, o: Self) -> Self {
        self.zip(o, |a, b| mask(a < b))
    }
    #[inline(always)]
    fn and(self, o: Self) -> Self {
        self.zip(o, |a, b| bits(a, b, |u, v| u & v))
    }
    #[inline(always)]
    fn andnot(self, o: Self) -> Self {
        self.zip(o, |a, b| bits(a, b, |u, v| !u & v))
    }
    #[inline(always)]
    fn or(self, o: Self) -> Self {
        self.zip(o, |a, b| bits(a, b, |u, v| u | v))
    }
    #[inline(always)]
    fn xor(self, o: Self) -> Self {
        self.zip(o, |a, b| bits(a, b, |u, v| u ^ v))
    }
    #[inline(always)]
    fn all(self) -> bool {
        let mut all = true;
        for v in self.0 {
            all &= v.is_sign_negative();
        }
        all
    }
    #[inline(always)]
    fn trunc_small(self) -> Self {
        F4(self.0.map(|v| (v as i32) as f64))
    }
}

/// One lane: the scalar instance of lane-generic code (arrays use element 0).
impl Lane4 for f64 {
    const LANES: usize = 1;
    #[inline(always)]
    fn zero() -> Self {
        0.0
    }
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn load(s: &[f64]) -> Self {
        s[0]
    }
    #[inline(always)]
    fn store(self, s: &mut [f64]) {
        s[0] = self;
    }
    #[inline(always)]
    fn from_array(a: [f64; 4]) -> Self {
        a[0]
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        [self, 0.0, 0.0, 0.0]
    }
    #[inline(always)]
    fn sum4(v: [Self; 4]) -> Self {
        v[0]
    }
    #[inline(always)]
    fn eq_select(self, other: Self, then: Self, otherwise: Self) -> Self {
        if self == other {
            then
        } else {
            otherwise
        }
    }
    #[inline(always)]
    fn sum(self) -> f64 {
        self
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn eq_mask(self, o: Self) -> Self {
        mask(self == o)
    }
    #[inline(always)]
    fn gt_mask(self, o: Self) -> Self {
        mask(self > o)
    }
    #[inline(always)]
    fn ge_mask(self, o: Self) -> Self {
        mask(self >= o)
    }
    #[inline(always)]
    fn lt_mask(self, o: Self) -> Self {
        mask(self < o)
    }
    #[inline(always)]
    fn and(self, o: Self) -> Self {
        bits(self, o, |u, v| u & v)
    }
    #[inline(always)]
    fn andnot(self, o: Self) -> Self {
        bits(self, o, |u, v| !u & v)
    }
    #[inline(always)]
    fn or(self, o: Self) -> Self {
        bits(self, o, |u, v| u | v)
    }
    #[inline(always)]
    fn xor(self, o: Self) -> Self {
        bits(self, o, |u, v| u ^ v)
    }
    #[inline(always)]
    fn all(self) -> bool {
        self.is_sign_negative()
    }
    #[inline(always)]
    fn trunc_small(self) -> Self {
        (self as i32) as f64
    }
}
