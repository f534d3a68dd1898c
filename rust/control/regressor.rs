//! The 6x8 regressor-shaped matrices (`L(a)`, `T`, `Y`, `Yf`) in a compact block form.
//!
//! Every such matrix has the same sparsity: its angular rows 0..3 may use all eight columns,
//! but its linear rows 3..6 only use columns 4..8 (`L(a)` rows 4-6 and `T` rows 4-6 have no
//! inertia columns, and block-diagonal factors `P^T`, `(P Rdot)^T` preserve the row blocks;
//! `Yf` inherits it from `Y` and `Yf(0) = 0`). [`Reg`] stores the 3x8 top block and the 3x4
//! bottom block: 36 numbers instead of 48, row-major so that the inner loops run over
//! contiguous columns.

use crate::kinematics::{Blk, Trig};
use crate::simd::F4;
use crate::{Mat3, Mat68, Vec6, Vec8};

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

    /// `L(a)` of spec 3.3 (`M a = L(a) theta`).
    #[inline(always)]
    pub fn l_of(a: &Vec6) -> Reg {
        Reg {
            top: [
                [a[0], 0.0, 0.0, -a[2], 0.0, 0.0, 0.0, -a[4]],
                [0.0, a[1], 0.0, 0.0, 0.0, 0.0, -a[5], a[3]],
                [0.0, 0.0, a[2], -a[0], 0.0, 0.0, a[4], 0.0],
            ],
            bot: [
                [a[3], 0.0, 0.0, a[1]],
                [0.0, a[4], a[2], -a[0]],
                [0.0, a[5], -a[1], 0.0],
            ],
        }
    }

    /// `T(gamma, y)` of spec 3.4 (`N1 + N2 = T theta`), optionally with the Munk moment.
    #[inline(always)]
    pub fn coriolis(trig: &Trig, y: &Vec6, g_m_s2: f64, munk: bool) -> Reg {
        let (p, q, r, u, v, w) = (y[0], y[1], y[2], y[3], y[4], y[5]);
        let gcs = g_m_s2 * trig.cth * trig.sphi;
        let gcc = g_m_s2 * trig.cth * trig.cphi;
        let gs = g_m_s2 * trig.sth;
        let (muw, muv) = if munk { (u * w, u * v) } else { (0.0, 0.0) };
        Reg {
            top: [
                [
                    0.0,
                    q * r,
                    -q * r,
                    p * q,
                    0.0,
                    0.0,
                    0.0,
                    u * r - w * p - gcs,
                ],
                [
                    -p * r,
                    0.0,
                    p * r,
                    r * r - p * p,
                    -muw,
                    muw,
                    v * p - u * q - gcc,
                    v * r - w * q - gs,
                ],
                [
                    p * q,
                    -p * q,
                    0.0,
                    -q * r,
                    muv,
                    -muv,
                    w * p - u * r + gcs,
                    0.0,
                ],
            ],
            bot: [
                [0.0, v * r - w * q, q * q + r * r, -p * r],
                [-u * r, w * p, -p * q, -q * r],
                [u * q, -v * p, -p * r, p * p + q * q],
            ],
        }
    }

    /// `self + k o`.
    #[inline(always)]
    pub fn axpy(&self, k: f64, o: &Reg) -> Reg {
        let mut out = *self;
        for i in 0..3 {
            for j in 0..8 {
                out.top[i][j] += k * o.top[i][j];
            }
            for j in 0..4 {
                out.bot[i][j] += k * o.bot[i][j];
            }
        }
        out
    }

    /// `self += L(a)` (16 entries).
    #[inline(always)]
    pub fn add_l(&mut self, a: &Vec6) {
        let (t, b) = (&mut self.top, &mut self.bot);
        t[0][0] += a[0];
        t[0][3] -= a[2];
        t[0][7] -= a[4];
        t[1][1] += a[1];
        t[1][6] -= a[5];
        t[1][7] += a[3];
        t[2][2] += a[2];
        t[2][3] -= a[0];
        t[2][6] += a[4];
        b[0][0] += a[3];
        b[0][3] += a[1];
        b[1][1] += a[4];
        b[1][2] += a[2];
        b[1][3] -= a[0];
        b[2][1] += a[5];
        b[2][2] -= a[1];
    }

    /// `self -= Q^T L(a)` for a block-diagonal `Q`, using the 16 nonzeros of `L(a)` (48
    /// multiply-adds instead of 108).
    #[inline(always)]
    pub fn sub_blk_tr_mul_l(&mut self, q: &Blk, a: &Vec6) {
        // Nonzeros of L(a): (row within the block, column within the block, value).
        let top = [
            (0, 0, a[0]),
            (0, 3, -a[2]),
            (0, 7, -a[4]),
            (1, 1, a[1]),
            (1, 6, -a[5]),
            (1, 7, a[3]),
            (2, 2, a[2]),
            (2, 3, -a[0]),
            (2, 6, a[4]),
        ];
        let bot = [
            (0, 0, a[3]),
            (0, 3, a[1]),
            (1, 1, a[4]),
            (1, 2, a[2]),
            (1, 3, -a[0]),
            (2, 1, a[5]),
            (2, 2, -a[1]),
        ];
        for (k, j, v) in top {
            for i in 0..3 {
                self.top[i][j] -= q.a[(k, i)] * v;
            }
        }
        for (k, j, v) in bot {
            for i in 0..3 {
                self.bot[i][j] -= q.g[(k, i)] * v;
            }
        }
    }

    /// With `Y = P^T self`: writes `Y - k Yf` into `dyf` (the layout of [`Reg::write`]) and
    /// returns `Y^T v`, without storing Y.
    #[inline(always)]
    pub fn regressor_update<Y: RegRows>(
        &self,
        p: &Blk,
        yf: &Y,
        k: f64,
        v: &Vec6,
        dyf: &mut [f64],
    ) -> Vec8 {
        let dyf: &mut [f64; REG_LEN] = dyf.try_into().expect("dyf holds REG_LEN numbers");
        let mut ytv = [F4::ZERO; 2];
        for i in 0..3 {
            let (mut y0, mut y1, mut yb) = (F4::ZERO, F4::ZERO, F4::ZERO);
            for kk in 0..3 {
                let (r0, r1, rb) = self.row_f4(kk);
                let (ca, cg) = (p.a[(kk, i)], p.g[(kk, i)]);
                y0 += r0 * ca;
                y1 += r1 * ca;
                yb += rb * cg;
            }
            let (f0, f1, fb) = yf.row_f4(i);
            (y0 - f0 * k).store(&mut dyf[8 * i..]);
            (y1 - f1 * k).store(&mut dyf[8 * i + 4..]);
            (yb - fb * k).store(&mut dyf[24 + 4 * i..]);
            ytv[0] += y0 * v[i];
            ytv[1] += y1 * v[i];
            ytv[1] += yb * v[3 + i];
        }
        vec8(&ytv)
    }

    /// `B^T self` for a block-diagonal `B`.
    #[inline(always)]
    pub fn blk_tr_mul(b: &Blk, m: &Reg) -> Reg {
        Reg {
            top: tr_mul_rows(&b.a, &m.top),
            bot: tr_mul_rows(&b.g, &m.bot),
        }
    }

    /// `self^T v`.
    #[inline(always)]
    pub fn tr_mul_vec(&self, v: &Vec6) -> Vec8 {
        let mut out = [0.0; 8];
        for i in 0..3 {
            for j in 0..8 {
                out[j] += self.top[i][j] * v[i];
            }
            for j in 0..4 {
                out[4 + j] += self.bot[i][j] * v[3 + i];
            }
        }
        Vec8::from(out)
    }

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

/// Row access to a regressor-shaped matrix: a [`Reg`], or the same 36 numbers in the flat
/// layout of [`Reg::write`] (how `Yf` sits in the integrated state, read there in place).
pub trait RegRows {
    /// Row `i` (0..3) of the top block, columns 0..8.
    fn top(&self, i: usize) -> &[f64; 8];
    /// Row `i` (0..3) of the bottom block, columns 4..8.
    fn bot(&self, i: usize) -> &[f64; 4];

    /// `(self^T v1, self^T v2, self^T v3)` in one pass.
    #[inline(always)]
    fn tr_mul_vec3(&self, v1: &Vec6, v2: &Vec6, v3: &Vec6) -> (Vec8, Vec8, Vec8) {
        let vs = [v1, v2, v3];
        let mut o = [[F4::ZERO; 2]; 3];
        for i in 0..3 {
            let (r0, r1, rb) = self.row_f4(i);
            for (on, v) in o.iter_mut().zip(vs) {
                on[0] += r0 * v[i];
                on[1] += r1 * v[i];
                on[1] += rb * v[3 + i];
            }
        }
        (vec8(&o[0]), vec8(&o[1]), vec8(&o[2]))
    }

    /// Row `i` of the top block (columns 0..4, 4..8) and of the bottom block (columns 4..8).
    #[inline(always)]
    fn row_f4(&self, i: usize) -> (F4, F4, F4) {
        (
            F4::load(&self.top(i)[0..4]),
            F4::load(&self.top(i)[4..8]),
            F4::load(self.bot(i)),
        )
    }

    /// `self theta` (each row's dot product summed in two halves of four lanes, pairwise).
    #[inline(always)]
    fn mul_vec(&self, th: &Vec8) -> Vec6 {
        let t0 = F4::load(&th.as_slice()[0..4]);
        let t1 = F4::load(&th.as_slice()[4..8]);
        let mut out = Vec6::zeros();
        for i in 0..3 {
            let (r0, r1, rb) = self.row_f4(i);
            out[i] = (r0 * t0 + r1 * t1).sum();
            out[3 + i] = (rb * t1).sum();
        }
        out
    }
}

impl RegRows for Reg {
    #[inline(always)]
    fn top(&self, i: usize) -> &[f64; 8] {
        &self.top[i]
    }
    #[inline(always)]
    fn bot(&self, i: usize) -> &[f64; 4] {
        &self.bot[i]
    }
}

impl RegRows for [f64; REG_LEN] {
    #[inline(always)]
    fn top(&self, i: usize) -> &[f64; 8] {
        self[8 * i..8 * i + 8].try_into().expect("row of 8")
    }
    #[inline(always)]
    fn bot(&self, i: usize) -> &[f64; 4] {
        self[24 + 4 * i..28 + 4 * i].try_into().expect("row of 4")
    }
}

/// The 8-vector of two four-lane halves.
#[inline(always)]
fn vec8(o: &[F4; 2]) -> Vec8 {
    let (a, b) = (o[0].0, o[1].0);
    Vec8::from([a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]])
}

/// `a^T m` for a 3x3 `a` and a 3xK row-major `m`.
#[inline(always)]
fn tr_mul_rows<const K: usize>(a: &Mat3, m: &[[f64; K]; 3]) -> [[f64; K]; 3] {
    let mut out = [[0.0; K]; 3];
    for i in 0..3 {
        for k in 0..3 {
            let c = a[(k, i)];
            for j in 0..K {
                out[i][j] += c * m[k][j];
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::{coriolis_gravity, l_mat};
    use crate::Vec3;

    #[test]
    fn compact_forms_equal_dense_ones() {
        let a = Vec6::new(1.0, -2.0, 3.0, -4.0, 5.0, -6.0);
        assert_eq!(Reg::l_of(&a).to_mat68(), l_mat(&a));
        let trig = Trig::new(&Vec3::new(0.2, -0.3, 1.1));
        let y = Vec6::new(0.1, -0.2, 0.3, 5.0, -1.0, 2.0);
        for munk in [false, true] {
            assert_eq!(
                Reg::coriolis(&trig, &y, 9.81, munk).to_mat68(),
                coriolis_gravity(&trig, &y, 9.81, munk)
            );
        }
        let m = Reg::coriolis(&trig, &y, 9.81, true).axpy(0.5, &Reg::l_of(&a));
        let th = Vec8::from_fn(|i, _| 1.0 + i as f64);
        let v6 = Vec6::from_fn(|i, _| 2.0 - i as f64);
        let d = m.to_mat68();
        assert!((m.mul_vec(&th) - d * th).norm() < 1e-12);
        assert!((m.tr_mul_vec(&v6) - d.transpose() * v6).norm() < 1e-12);
        let k = crate::kinematics::Kinematics::new(
            &Vec3::new(0.3, 0.2, -1.0),
            &Vec3::new(0.1, 0.2, 0.3),
        );
        let got = Reg::blk_tr_mul(&k.p, &m).to_mat68();
        let want = k.p.to_mat6().transpose() * d;
        assert!((got - want).abs().max() < 1e-12);
        let mut sub = m;
        sub.sub_blk_tr_mul_l(&k.rdot, &a);
        let want = d - k.rdot.to_mat6().transpose() * l_mat(&a);
        assert!((sub.to_mat68() - want).abs().max() < 1e-12);
        let mut added = m;
        added.add_l(&a);
        assert_eq!(added.to_mat68(), d + l_mat(&a));
        let mut buf = [0.0; REG_LEN];
        m.write(&mut buf);
        assert_eq!(Reg::read(&buf), m);
    }
}
