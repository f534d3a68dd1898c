//! The controller's products of regressor-shaped rows ([`Rows`], see [`crate::dynamics::rows`]):
//! the bracket `T + L(a) - (P Rdot)^T L(P b)` of the factored regressor, `P^T (.)` and
//! `(.)^T v`, written on whole rows only.
//!
//! No closures here: a closure is compiled without the target features of the function it
//! sits in, so the AVX copy would call its vector operations out of line.
//!
//! Structural zeros are skipped only where they are exact: the first column of
//! `R_gamma^-1` is `e_1` and its `(0, 1)` entry is zero; `Q = P Rdot` has a zero first
//! angular column and `S(omega)` (zero diagonal) as its linear block. Dropping `0 * x`
//! terms and `1 * x` factors changes nothing but the sign of an exact zero.

use crate::dynamics::rows::{l_rows, Rows};
use crate::kinematics::Blk;
use crate::simd::Lane4;
use crate::{Vec6, Vec8};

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::l_mat;
    use crate::dynamics::reg::REG_LEN;
    use crate::dynamics::rows::{coriolis, mul_vec, reg_of, rows_of, store};
    use crate::kinematics::{Kinematics, Trig};
    use crate::simd::F4;
    use crate::Vec3;

    #[test]
    fn controller_products_equal_dense_products() {
        let a = Vec6::new(1.0, -2.0, 3.0, -4.0, 5.0, -6.0);
        let v = Vec6::new(0.3, 0.7, -1.1, 2.0, -0.5, 0.9);
        let trig = Trig::new(&Vec3::new(0.2, -0.3, 1.1));
        let y = Vec6::new(0.1, -0.2, 0.3, 5.0, -1.0, 2.0);
        let t_rows: Rows<F4> = coriolis(&trig, &y, 9.81, true);
        let t = reg_of(&t_rows);
        let k = Kinematics::new(&Vec3::new(0.3, 0.2, -1.0), &Vec3::new(0.1, 0.2, 0.3));
        let q_a = k.p.a * k.rdot.a;
        let q_g = crate::kinematics::skew(&Vec3::new(0.1, 0.2, 0.3));
        let q = Blk::new(q_a, q_g);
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
    }
}
