//! Helpers shared by the unit tests (compiled only for `cargo test`).

use crate::kinematics::Kinematics;
use crate::reference::Desired;
use crate::{Vec3, Vec6};

/// A 64-bit linear congruential generator (Knuth's MMIX constants) mapped to [-1, 1):
/// reproducible test inputs without a dependency.
pub fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

/// A random self-consistent desired state (rates consistent with the attitude).
pub fn random_desired(s: &mut u64) -> Desired {
    let gamma_c = Vec3::new(lcg(s) * 0.5, lcg(s) * 0.6, lcg(s) * 3.0);
    let omega_c = Vec3::new(lcg(s) * 0.05, lcg(s) * 0.05, lcg(s) * 0.05);
    let kc = Kinematics::new(&gamma_c, &omega_c);
    let zeta = Vec3::new(lcg(s) * 500.0, lcg(s) * 500.0, -20000.0 + lcg(s) * 100.0);
    let x_c = Vec6::new(gamma_c.x, gamma_c.y, gamma_c.z, zeta.x, zeta.y, zeta.z);
    let y_c = Vec6::new(
        omega_c.x,
        omega_c.y,
        omega_c.z,
        5.0 + lcg(s),
        lcg(s),
        lcg(s),
    );
    let ydot_c = Vec6::from_fn(|_, _| lcg(s) * 0.1);
    Desired {
        x_c,
        y_c,
        ydot_c,
        r_c: kc.r,
        rdot_c: kc.rdot,
        gammadot_c: kc.r.a * omega_c,
        gammaddot_c: Vec3::zeros(),
        xdot_c: kc.r.mul_vec(&y_c),
        xddot_c: kc.rdot.mul_vec(&y_c) + kc.r.mul_vec(&ydot_c),
    }
}
