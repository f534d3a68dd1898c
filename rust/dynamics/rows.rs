//! The plant's regressor-shaped terms as nine four-lane rows ([`Rows`]): `T(gamma, y)` of
//! docs/model.md section 3.4 (`N1 + N2 = T theta`), `L(v)` of section 3.3 (`M v = L(v) theta`),
//! and the product `m theta`, generic over the lane type of the instruction-set build.
//!
//! A regressor-shaped 6x8 matrix ([`Reg`]) is stored as its 3x8 top block and its 3x4 bottom
//! block (columns 4..8; its columns 0..4 vanish there). As rows of four lanes that is
//! `[top0 lo, top0 hi, top1 lo, top1 hi, top2 lo, top2 hi, bot0, bot1, bot2]`, the memory
//! order of [`Reg`] and of the flat state layout (`4 n` is where row `n` starts), so loading
//! and storing are plain four-lane moves.
//!
//! Every function here does its arithmetic on whole rows (no lane is written on its own), so
//! that the compiler keeps the rows in vector registers instead of rebuilding them from
//! scalars. No closures: a closure is compiled without the target features of the function it
//! sits in. The dense forms ([`super::coriolis_gravity`], [`super::l_mat`]) are the test
//! oracles of these rows.
//!
//! Units: rows of `T` are in the units of `N1 + N2` per unit of theta (the columns' theta
//! entries: kg m^2, kg, kg m); `L(v)` rows likewise for `M v`.

use crate::dynamics::reg::{Reg, REG_LEN};
use crate::kinematics::Trig;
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

/// `T(gamma, y)` of docs/model.md section 3.4 (`N1 + N2 = T theta`), optionally with the Munk moment, built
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

/// The rows of `L(v)` (docs/model.md section 3.3, `M v = L(v) theta`).
#[inline(always)]
pub fn l_rows<V: Lane4>(v: &Vec6) -> Rows<V> {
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
    use crate::simd::F4;
    use crate::Vec3;

    /// The row forms equal the dense oracles, bit for bit (same operations), and the row
    /// product equals [`Reg::mul_vec`].
    #[test]
    fn row_forms_equal_dense_forms() {
        let trig = Trig::new(&Vec3::new(0.2, -0.3, 1.1));
        let y = Vec6::new(0.1, -0.2, 0.3, 5.0, -1.0, 2.0);
        for munk in [false, true] {
            assert_eq!(
                reg_of(&coriolis::<F4>(&trig, &y, 9.81, munk)).to_mat68(),
                coriolis_gravity(&trig, &y, 9.81, munk)
            );
        }
        let a = Vec6::new(1.0, -2.0, 3.0, -4.0, 5.0, -6.0);
        assert_eq!(reg_of(&l_rows::<F4>(&a)).to_mat68(), l_mat(&a));
        let t: Rows<F4> = coriolis(&trig, &y, 9.81, true);
        let th = Vec8::from_fn(|i, _| 1.0 + i as f64);
        assert_eq!(mul_vec(&t, &th), reg_of(&t).mul_vec(&th));
        let mut flat = [0.0; REG_LEN];
        store(&t, &mut flat);
        assert_eq!(rows_of::<F4>(&flat), t);
        assert_eq!(reg_rows::<F4>(&reg_of(&t)), t);
    }
}
