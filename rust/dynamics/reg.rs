//! The 6x8 regressor-shaped matrices (`L(a)`, `T`, `Y`, `Yf`) in a compact block form.
//!
//! Every such matrix has the same sparsity: its angular rows 0..3 may use all eight columns,
//! but its linear rows 3..6 only use columns 4..8 (`L(a)` rows 4-6 and `T` rows 4-6 have no
//! inertia columns, and block-diagonal factors `P^T`, `(P Rdot)^T` preserve the row blocks;
//! `Yf` inherits it from `Y` and `Yf(0) = 0`). [`Reg`] stores the 3x8 top block and the 3x4
//! bottom block: 36 numbers instead of 48, row-major so that the inner loops run over
//! contiguous columns.

use crate::simd::F4;
use crate::{Mat68, Vec6, Vec8};

/// Numbers stored by a [`Reg`].
pub const REG_LEN: usize = 36;

/// A 6x8 matrix whose rows 3..6 vanish in columns 0..4.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(32))]
pub struct Reg {
    /// Rows 0..3, columns 0..8.
    pub top: [[f64; 8]; 3],
    /// Rows 3..6, columns 4..8.
    pub bot: [[f64; 4]; 3],
}

impl Reg {
    pub const ZERO: Reg = Reg {
        top: [[0.0; 8]; 3],
        bot: [[0.0; 4]; 3],
    };

    /// Read from / write to a flat slice of [`REG_LEN`] numbers (top row-major, then bottom).
    #[inline(always)]
    pub fn read(s: &[f64]) -> Reg {
        let mut m = Reg::ZERO;
        for i in 0..3 {
            m.top[i].copy_from_slice(&s[8 * i..8 * i + 8]);
            m.bot[i].copy_from_slice(&s[24 + 4 * i..28 + 4 * i]);
        }
        m
    }

    #[inline(always)]
    pub fn write(&self, s: &mut [f64]) {
        for i in 0..3 {
            s[8 * i..8 * i + 8].copy_from_slice(&self.top[i]);
            s[24 + 4 * i..28 + 4 * i].copy_from_slice(&self.bot[i]);
        }
    }

    /// `self theta` (each row's dot product summed in two halves of four lanes, pairwise; the
    /// same association as [`crate::dynamics::rows::mul_vec`]).
    #[inline(always)]
    pub fn mul_vec(&self, th: &Vec8) -> Vec6 {
        let t0 = F4::load(&th.as_slice()[0..4]);
        let t1 = F4::load(&th.as_slice()[4..8]);
        let mut out = Vec6::zeros();
        for i in 0..3 {
            let (r0, r1, rb) = (
                F4::load(&self.top[i][0..4]),
                F4::load(&self.top[i][4..8]),
                F4::load(&self.bot[i]),
            );
            out[i] = (r0 * t0 + r1 * t1).sum();
            out[3 + i] = (rb * t1).sum();
        }
        out
    }

    /// The dense 6x8 matrix.
    pub fn to_mat68(&self) -> Mat68 {
        let mut m = Mat68::zeros();
        for i in 0..3 {
            for j in 0..8 {
                m[(i, j)] = self.top[i][j];
            }
            for j in 0..4 {
                m[(3 + i, 4 + j)] = self.bot[i][j];
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_layout_round_trip_and_product() {
        let mut m = Reg::ZERO;
        for i in 0..3 {
            for j in 0..8 {
                m.top[i][j] = (1 + i * 8 + j) as f64 * 0.37;
            }
            for j in 0..4 {
                m.bot[i][j] = -((i * 4 + j) as f64) * 1.3;
            }
        }
        let th = Vec8::from_fn(|i, _| 1.0 + i as f64);
        assert!((m.mul_vec(&th) - m.to_mat68() * th).norm() < 1e-12);
        let mut buf = [0.0; REG_LEN];
        m.write(&mut buf);
        assert_eq!(Reg::read(&buf), m);
    }
}
