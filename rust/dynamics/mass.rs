//! Generalized mass matrix (docs/model.md section 3.3, reconstructed): `M a = L(a) theta` for every 6-vector `a`.
//! Column j of M is `L(e_j) theta`. Includes added mass/inertia through theta_2, theta_3
//! (`rho Vol k3`) and theta_5, theta_6 (`rho Vol k1`, `rho Vol k2`).

use crate::{Mat6, Mat68, Vec6, Vec8};

/// `L(a)`: the 6x8 matrix with `M a = L(a) theta`.
#[inline]
pub fn l_mat(a: &Vec6) -> Mat68 {
    let mut l = Mat68::zeros();
    l[(0, 0)] = a[0];
    l[(0, 3)] = -a[2];
    l[(0, 7)] = -a[4];
    l[(1, 1)] = a[1];
    l[(1, 6)] = -a[5];
    l[(1, 7)] = a[3];
    l[(2, 2)] = a[2];
    l[(2, 3)] = -a[0];
    l[(2, 6)] = a[4];
    l[(3, 4)] = a[3];
    l[(3, 7)] = a[1];
    l[(4, 5)] = a[4];
    l[(4, 6)] = a[2];
    l[(4, 7)] = -a[0];
    l[(5, 5)] = a[5];
    l[(5, 6)] = -a[1];
    l
}

/// The mass matrix `M(theta)`, symmetric (positive definite for physical theta).
pub fn mass_matrix(theta: &Vec8) -> Mat6 {
    let mut m = Mat6::zeros();
    for j in 0..6 {
        let mut e = Vec6::zeros();
        e[j] = 1.0;
        m.set_column(j, &(l_mat(&e) * theta));
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::AirshipParams;

    use crate::test_util::lcg;

    #[test]
    fn mass_matrix_symmetric_positive_definite_and_linear() {
        let th = AirshipParams::default().theta();
        let m = mass_matrix(&th);
        assert_eq!(m, m.transpose());
        let eig = m.symmetric_eigenvalues();
        assert!(eig.min() > 0.0, "eigenvalues {eig}");
        let mut s = 7u64;
        for _ in 0..100 {
            let a = Vec6::from_fn(|_, _| lcg(&mut s) * 10.0);
            let lhs = m * a;
            let rhs = l_mat(&a) * th;
            assert!((lhs - rhs).norm() <= 1e-15 * lhs.norm().max(1.0) * 1e3);
        }
    }

    #[test]
    fn mass_matrix_known_entries() {
        let th = AirshipParams::default().theta();
        let m = mass_matrix(&th);
        // Diagonal: I_x, I_y', I_z', m1, m2, m2; couplings m z_g, m x_g, I_xz.
        assert_eq!(m[(0, 0)], 5e7);
        assert_eq!(m[(3, 3)], th[4]);
        assert_eq!(m[(4, 4)], th[5]);
        assert_eq!(m[(5, 5)], th[5]);
        assert_eq!(m[(0, 2)], 6e4); // -I_xz with I_xz = -6e4
        assert_eq!(m[(0, 4)], -8.4e5); // -m z_g
        assert_eq!(m[(1, 3)], 8.4e5); // m z_g
        assert_eq!(m[(1, 5)], -2.8e5); // -m x_g
        assert_eq!(m[(2, 4)], 2.8e5); // m x_g
    }
}
