//! The controller's regressor-shaped matrices as nine four-lane rows ([`Rows`]), and every
//! product the controller takes of them, written on whole rows only.
//!
//! A regressor-shaped 6x8 matrix ([`Reg`]) is stored as its 3x8 top block and its 3x4 bottom
//! block (columns 4..8; its columns 0..4 vanish there). As rows of four lanes that is
//! `[top0 lo, top0 hi, top1 lo, top1 hi, top2 lo, top2 hi, bot0, bot1, bot2]`, the memory
//! order of [`Reg`] and of the flat state layout (`4 n` is where row `n` starts), so loading
//! and storing are plain four-lane moves.
//!
//! No closures here: a closure is compiled without the target features of the function it
//! sits in, so the AVX copy would call its vector operations out of line.
//!
//! Every function here does its arithmetic on whole rows (no lane is written on its own), so
//! that the compiler keeps the rows in vector registers instead of rebuilding them from
//! scalars. Structural zeros are skipped only where they are exact: the first column of
//! `R_gamma^-1` is `e_1` and its `(0, 1)` entry is zero; `Q = P Rdot` has a zero first
//! angular column and `S(omega)` (zero diagonal) as its linear block. Dropping `0 * x`
//! terms and `1 * x` factors changes nothing but the sign of an exact zero.

use crate::control::regressor::{Reg, REG_LEN};
use crate::kinematics::{Blk, Trig};
use crate::simd::Lane4;
use crate::{Vec6, Vec8};

/// Nine four-lane rows of a regressor-shaped matrix (see the module documentation).
pub type Rows<V> = [V; 9];

/// Rows of the flat layout of [`REG_LEN`] numbers (how `Yf` sits in the integrated state).
#[inline(always)]
pub fn rows_of<V: Lane4>(s: &[f64; REG_LEN]) -> Rows<V> {
    let mut r = [V::zero(); 9];
    for n in 0..9 {
        r[n] = V::load(&s[4 * n..]);
    }
    r
}

/// Rows of a [`Reg`].
#[inline(always)]
pub fn reg_rows<V: Lane4>(m: &Reg) -> Rows<V> {
    let mut r = [V::zero(); 9];
    for i in 0..3 {
        r[2 * i] = V::load(&m.top[i][0..4]);
        r[2 * i + 1] = V::load(&m.top[i][4..8]);
        r[6 + i] = V::load(&m.bot[i]);
    }
    r
}

/// The [`Reg`] of rows.
pub fn reg_of<V: Lane4>(r: &Rows<V>) -> Reg {
    let mut s = [0.0; REG_LEN];
    store(r, &mut s);
    Reg::read(&s)
}

/// Store rows into the flat layout.
#[inline(always)]
pub fn store<V: Lane4>(r: &Rows<V>, s: &mut [f64; REG_LEN]) {
    for n in 0..9 {
        r[n].store(&mut s[4 * n..]);
    }
}

/// `T(gamma, y)` of spec 3.4 (`N1 + N2 = T theta`), optionally with the Munk moment, built
/// directly as rows (in registers: no scalar stores reloaded as vectors).
#[inline(always)]
pub fn coriolis<V: Lane4>(trig: &Trig, y: &Vec6, g_m_s2: f64, munk: bool) -> Rows<V> {
    let (p, q, r, u, v, w) = (y[0], y[1], y[2], y[3], y[4], y[5]);
    let gcs = g_m_s2 * trig.cth * trig.sphi;
    let gcc = g_m_s2 * trig.cth * trig.cphi;
    let gs = g_m_s2 * trig.sth;
    let (muw, muv) = if munk { (u * w, u * v) } else { (0.0, 0.0) };
    let f = V::from_array;
    [
        f([0.0, q * r, -q * r, p * q]),
        f([0.0, 0.0, 0.0, u * r - w * p - gcs]),
        f([-p * r, 0.0, p * r, r * r - p * p]),
        f([-muw, muw, v * p - u * q - gcc, v * r - w * q - gs]),
        f([p * q, -p * q, 0.0, -q * r]),
        f([muv, -muv, w * p - u * r + gcs, 0.0]),
        f([0.0, v * r - w * q, q * q + r * r, -p * r]),
        f([-u * r, w * p, -p * q, -q * r]),
        f([u * q, -v * p, -p * r, p * p + q * q]),
    ]
}

/// The rows of `L(v)` (spec 3.3, `M v = L(v) theta`).
#[inline(always)]
fn l_rows<V: Lane4>(v: &Vec6) -> Rows<V> {
    let z = 0.0;
    let f = V::from_array;
    [
        f([v[0], z, z, -v[2]]),
        f([z, z, z, -v[4]]),
        f([z, v[1], z, z]),
        f([z, z, -v[5], v[3]]),
        f([z, z, v[2], -v[0]]),
        f([z, z, v[4], z]),
        f([v[3], z, z, v[1]]),
        f([z, v[4], v[2], -v[0]]),
        f([z, v[5], -v[1], z]),
    ]
}

/// `T + L(a) - Q^T L(v)` for `Q = P Rdot` (zero first angular column, `S(omega)` as linear
/// block): the bracket of the factored regressor, `R^T Y`.
#[inline(always)]
pub fn inner<V: Lane4>(t: &Rows<V>, q: &Blk, a: &Vec6, v: &Vec6) -> Rows<V> {
    let la: Rows<V> = l_rows(a);
    let lv: Rows<V> = l_rows(v);
    let mut out = *t;
    for n in 0..9 {
        out[n] += la[n];
    }
    // Top rows 1 and 2 (row 0 of Q_a^T is the zero first column of Q_a).
    for i in 1..3 {
        for half in 0..2 {
            let n = 2 * i + half;
            for k in 0..3 {
                out[n] -= lv[2 * k + half] * q.a[(k, i)];
            }
        }
    }
    // Bottom rows: S(omega) has a zero diagonal.
    for i in 0..3 {
        for k in 0..3 {
            if k != i {
                out[6 + i] -= lv[6 + k] * q.g[(k, i)];
            }
        }
    }
    out
}

/// `P^T m` for `P = blockdiag(R_gamma^-1, R_g^T)`: the first column of `R_gamma^-1` is `e_1`
/// and its `(0, 1)` entry is zero, so top row 0 is copied and top row 1 has two terms.
#[inline(always)]
pub fn p_tr_mul<V: Lane4>(p: &Blk, m: &Rows<V>) -> Rows<V> {
    let (a, g) = (&p.a, &p.g);
    let mut y = *m;
    for h in 0..2 {
        y[2 + h] = m[2 + h] * a[(1, 1)] + m[4 + h] * a[(2, 1)];
        y[4 + h] = (m[h] * a[(0, 2)] + m[2 + h] * a[(1, 2)]) + m[4 + h] * a[(2, 2)];
    }
    for i in 0..3 {
        y[6 + i] = (m[6] * g[(0, i)] + m[7] * g[(1, i)]) + m[8] * g[(2, i)];
    }
    y
}

/// `m^T v` for up to three vectors at once.
#[inline(always)]
pub fn tr_mul<V: Lane4, const K: usize>(m: &Rows<V>, vs: [&Vec6; K]) -> [Vec8; K] {
    let mut o = [[V::zero(); 2]; K];
    for i in 0..3 {
        for k in 0..K {
            let v = vs[k];
            o[k][0] += m[2 * i] * v[i];
            o[k][1] += m[2 * i + 1] * v[i];
            o[k][1] += m[6 + i] * v[3 + i];
        }
    }
    let mut out = [Vec8::zeros(); K];
    for k in 0..K {
        o[k][0].store(&mut out[k].as_mut_slice()[0..4]);
        o[k][1].store(&mut out[k].as_mut_slice()[4..8]);
    }
    out
}

/// The six lanewise products whose lane sums are `m th` (top rows: both halves summed
/// lanewise first; the same association as [`Reg::mul_vec`]).
#[inline(always)]
fn products<V: Lane4>(m: &Rows<V>, th: &Vec8) -> [V; 6] {
    let t0 = V::load(&th.as_slice()[0..4]);
    let t1 = V::load(&th.as_slice()[4..8]);
    [
        m[0] * t0 + m[1] * t1,
        m[2] * t0 + m[3] * t1,
        m[4] * t0 + m[5] * t1,
        m[6] * t1,
        m[7] * t1,
        m[8] * t1,
    ]
}

/// `m th`: the six lane sums, four by one [`Lane4::sum4`] and two by a second one (the same
/// association as [`Reg::mul_vec`]).
#[inline(always)]
pub fn mul_vec<V: Lane4>(m: &Rows<V>, th: &Vec8) -> Vec6 {
    let p = products(m, th);
    let z = V::zero();
    let s0 = V::sum4([p[0], p[1], p[2], p[3]]).to_array();
    let s1 = V::sum4([p[4], p[5], z, z]).to_array();
    Vec6::new(s0[0], s0[1], s0[2], s0[3], s1[0], s1[1])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::{coriolis_gravity, l_mat};
    use crate::kinematics::Kinematics;
    use crate::simd::F4;
    use crate::Vec3;

    #[test]
    fn row_forms_equal_dense_products() {
        let a = Vec6::new(1.0, -2.0, 3.0, -4.0, 5.0, -6.0);
        let v = Vec6::new(0.3, 0.7, -1.1, 2.0, -0.5, 0.9);
        let trig = Trig::new(&Vec3::new(0.2, -0.3, 1.1));
        let y = Vec6::new(0.1, -0.2, 0.3, 5.0, -1.0, 2.0);
        for munk in [false, true] {
            assert_eq!(
                reg_of(&coriolis::<F4>(&trig, &y, 9.81, munk)).to_mat68(),
                coriolis_gravity(&trig, &y, 9.81, munk)
            );
        }
        let t_rows: Rows<F4> = coriolis(&trig, &y, 9.81, true);
        let t = reg_of(&t_rows);
        let k = Kinematics::new(&Vec3::new(0.3, 0.2, -1.0), &Vec3::new(0.1, 0.2, 0.3));
        let q_a = k.p.a * k.rdot.a;
        let q_g = crate::kinematics::skew(&Vec3::new(0.1, 0.2, 0.3));
        let q = Blk::new(q_a, q_g);
        assert_eq!(reg_of(&l_rows::<F4>(&a)).to_mat68(), l_mat(&a));
        let m: Rows<F4> = inner(&t_rows, &q, &a, &v);
        let want = t.to_mat68() + l_mat(&a) - q.to_mat6().transpose() * l_mat(&v);
        assert!((reg_of(&m).to_mat68() - want).abs().max() < 1e-13);
        let y_rows = p_tr_mul(&k.p, &m);
        let want_y = k.p.to_mat6().transpose() * want;
        assert!((reg_of(&y_rows).to_mat68() - want_y).abs().max() < 1e-13);
        let th = Vec8::from_fn(|i, _| 1.0 + i as f64);
        let th2 = Vec8::from_fn(|i, _| 0.5 - i as f64);
        assert_eq!(mul_vec(&m, &th), reg_of(&m).mul_vec(&th));
        assert_eq!(mul_vec(&y_rows, &th2), reg_of(&y_rows).mul_vec(&th2));
        let [u1, u2] = tr_mul(&m, [&a, &v]);
        assert!((u1 - want.transpose() * a).norm() < 1e-12);
        assert!((u2 - want.transpose() * v).norm() < 1e-12);
        let mut flat = [0.0; REG_LEN];
        store(&m, &mut flat);
        assert_eq!(rows_of::<F4>(&flat), m);
        assert_eq!(reg_rows::<F4>(&reg_of(&m)), m);
    }
}
