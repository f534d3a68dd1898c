//! Tracking errors and the error dynamics of docs/model.md section 5,
//! `H(z1) z2dot + C1 z2 + C2 = tau`, `tau = P^T (N3 + B u)`, with `z1 = x - x_c`,
//! `z2 = R y - R_c y_c`, `H = P^T M P`, `C1 = -P^T M P Rdot P`,
//! `C2 = P^T M P Rdot P (R - R_c) y_c - P^T M P [(Rdot - Rdot_c) y_c + (R - R_c) ydot_c]
//!       - P^T (N1 + N2 - M ydot_c)` (corrected sign of the `ydot_c` term).
//!
//! Everything the regressor and the computed-torque law need is written through the single
//! 6-vector `w = P (Rdot y - xddot_c)`, `xddot_c = Rdot_c y_c + R_c ydot_c`, for which
//! `-C1 z2 - C2 = P^T M w + P^T T theta` (derivation in `docs/derivations.md`).

use crate::dynamics::rows::Rows;
use crate::dynamics::PlantTerms;
use crate::kinematics::{skew, Blk, Kinematics};
use crate::reference::XRef;
use crate::simd::{Lane4, F4};
use crate::{Mat3, Vec6};

/// Per-evaluation context of the controllers: the plant's terms ([`PlantTerms`]: kinematics
/// and `T(gamma, y)`, which the plant reuses), the tracking errors, `y` and `xddot_c` (the
/// vector `w` of the module documentation is [`TrackingContext::w`], computed on demand: only
/// the PID's computed-torque mode needs it).
///
/// `V` is the lane type of `T`'s rows (the instruction-set build's, see [`crate::simd::Lane4`]).
#[derive(Debug, Clone, Copy)]
pub struct TrackingContext<V = F4> {
    pub kin: Kinematics,
    /// `P Rdot` (block diagonal).
    pub p_rdot: Blk,
    /// `T(gamma, y)` with `N1 + N2 = T theta`, as rows.
    pub t_rows: Rows<V>,
    /// `xdot = R y` (the kinematics, docs/model.md (1)).
    pub xdot: Vec6,
    pub z1: Vec6,
    pub z2: Vec6,
    /// The body velocity `y` of the context.
    pub y: Vec6,
    /// The reference's `xddot_c` (`w = P (Rdot y - xddot_c)`).
    pub xddot_c: Vec6,
}

impl TrackingContext {
    /// The context with `T` on the portable lanes.
    #[inline(always)]
    pub fn new(x: &Vec6, y: &Vec6, d: &XRef, g_m_s2: f64, munk: bool) -> Self {
        Self::on_lanes(x, y, d, g_m_s2, munk)
    }
}

impl<V: Lane4> TrackingContext<V> {
    /// The context with `T` on lanes `V`.
    #[inline(always)]
    pub fn on_lanes(x: &Vec6, y: &Vec6, d: &XRef, g_m_s2: f64, munk: bool) -> Self {
        Self::from_terms(PlantTerms::new(x, y, g_m_s2, munk), x, y, d)
    }

    /// The context from the plant's terms at the same `x`, `y`.
    #[inline(always)]
    pub fn from_terms(terms: PlantTerms<V>, x: &Vec6, y: &Vec6, d: &XRef) -> Self {
        let PlantTerms { kin, t_rows } = terms;
        let z1 = x - d.x_c;
        let xdot = kin.r.mul_vec(y);
        let z2 = xdot - d.xdot_c;
        TrackingContext {
            kin,
            p_rdot: Blk::new(p_rdot_gamma(&kin), skew(&kin.omega)),
            t_rows,
            xdot,
            z1,
            z2,
            y: *y,
            xddot_c: d.xddot_c,
        }
    }

    /// `w = P (Rdot y - xddot_c)` (see the module documentation).
    #[inline(always)]
    pub fn w(&self) -> Vec6 {
        self.kin
            .p
            .mul_vec(&(self.kin.rdot_mul(&self.y) - self.xddot_c))
    }
}

/// `R_gamma^-1 Rdot_gamma` from the structure of both factors: the first column of
/// `Rdot_gamma` is zero and `R_gamma^-1 = [[1, 0, -s_th], [0, c_phi, s_phi c_th],
/// [0, -s_phi, c_phi c_th]]` (12 multiplications instead of 27; the same value as the dense
/// product, whose extra terms are exact zeros).
#[inline(always)]
fn p_rdot_gamma(kin: &Kinematics) -> Mat3 {
    let (p, d) = (&kin.p.a, &kin.rdot.a);
    let col = |j: usize| {
        let (a0, a1, a2) = (d[(0, j)], d[(1, j)], d[(2, j)]);
        [
            a0 + p[(0, 2)] * a2,
            p[(1, 1)] * a1 + p[(1, 2)] * a2,
            p[(2, 1)] * a1 + p[(2, 2)] * a2,
        ]
    };
    let (c1, c2) = (col(1), col(2));
    Mat3::new(0.0, c1[0], c2[0], 0.0, c1[1], c2[1], 0.0, c1[2], c2[2])
}

#[cfg(test)]
pub(crate) mod dense {
    //! Direct (dense, unoptimized) H, Hdot, C1, C2 of docs/model.md section 5 for the identity tests.
    use super::*;
    use crate::reference::Desired;
    use crate::{Mat6, Vec3};

    pub struct Dense {
        pub h: Mat6,
        pub hdot: Mat6,
        pub c1: Mat6,
        pub c2: Vec6,
    }

    pub fn build(x: &Vec6, y: &Vec6, d: &Desired, m: &Mat6, n12: &Vec6) -> Dense {
        let kin = Kinematics::new(&Vec3::new(x[0], x[1], x[2]), &Vec3::new(y[0], y[1], y[2]));
        let (r, p, rdot) = (kin.r.to_mat6(), kin.p.to_mat6(), kin.rdot.to_mat6());
        let (rc, rdotc) = (d.r_c.to_mat6(), d.rdot_c.to_mat6());
        let pdot = -p * rdot * p;
        let h = p.transpose() * m * p;
        let hdot = pdot.transpose() * m * p + p.transpose() * m * pdot;
        let c1 = -p.transpose() * m * p * rdot * p;
        let c2 = p.transpose() * m * p * rdot * p * (r - rc) * d.y_c
            - p.transpose() * m * p * ((rdot - rdotc) * d.y_c + (r - rc) * d.ydot_c)
            - p.transpose() * (n12 - m * d.ydot_c);
        Dense { h, hdot, c1, c2 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::{AttitudeMode, Helix, ReferenceGenerator, Trajectory};
    use crate::Vec3;
    use std::sync::Arc;

    /// The structured `R_gamma^-1 Rdot_gamma` equals the dense product.
    #[test]
    fn p_rdot_gamma_equals_dense_product() {
        for (g, w) in [
            (Vec3::new(0.3, -0.7, 2.1), Vec3::new(0.05, -0.02, 0.11)),
            (Vec3::new(-1.2, 1.1, -0.4), Vec3::new(-0.3, 0.2, 0.0)),
        ] {
            let kin = Kinematics::new(&g, &w);
            let dense = kin.p.a * kin.rdot.a;
            assert!((p_rdot_gamma(&kin) - dense).abs().max() <= 1e-15 * dense.abs().max());
        }
    }

    /// The reference generator's xdot_c and xddot_c equal R_c y_c and Rdot_c y_c + R_c ydot_c
    /// (the identities the factored w relies on), on the paper helix and a wavy helix.
    #[test]
    fn desired_xdot_xddot_are_consistent() {
        let trajs: Vec<Arc<dyn Trajectory>> = vec![
            Arc::new(Helix::paper()),
            Arc::new(Helix::new(300.0, 0.02, -1.5, Vec3::new(10.0, -20.0, -19000.0), 0.7).unwrap()),
        ];
        for tr in trajs {
            let g = ReferenceGenerator::new(tr, AttitudeMode::Frenet).unwrap();
            let mut psi = 0.0;
            for k in 0..50 {
                let d = g.eval(k as f64 * 7.3, psi).unwrap();
                psi = d.x_c[2];
                let xd = d.r_c.mul_vec(&d.y_c);
                let xdd = d.rdot_c.mul_vec(&d.y_c) + d.r_c.mul_vec(&d.ydot_c);
                assert!((xd - d.xdot_c).norm() <= 1e-13 * xd.norm().max(1.0));
                assert!((xdd - d.xddot_c).norm() <= 1e-13 * xdd.norm().max(1e-3));
            }
        }
    }
}
