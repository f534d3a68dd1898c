//! Exact Jacobians of the plant, `A = df/dx` (12 x 12) and `B = df/du` (12 x 6), by one
//! forward-mode dual-number evaluation of the generic plant ([`super::GenericPlant`]) with
//! 18 partials (the 12 states, then the 6 inputs).
//!
//! State `s = [x; y] = [phi, theta, psi, x_N, y_E, z_D, p, q, r, u, v, w]` (rad, m NED, rad/s,
//! m/s; `y` air-relative with wind, as the closed loop integrates it), `f(s, u) = [xdot; ydot]`,
//! input `u` of docs/model.md section 3.6. Entries of `A` are in (unit of `f_i`) per (unit of
//! `s_j`), e.g. (m/s^2) per rad; of `B` per N or per rad.

use super::dual::Dual;
use super::generic_plant::GenericPlant;
use crate::Vec6;

/// 12 states + 6 inputs.
pub const N_PARTIALS: usize = 18;

pub type Vec12 = nalgebra::SVector<f64, 12>;
pub type Mat12 = nalgebra::SMatrix<f64, 12, 12>;
pub type Mat12x6 = nalgebra::SMatrix<f64, 12, 6>;

/// The plant's derivative and its Jacobians at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantJacobian {
    /// `f(s, u) = [xdot; ydot]`.
    pub f: Vec12,
    /// `df/ds`.
    pub a: Mat12,
    /// `df/du`.
    pub b: Mat12x6,
}

/// `f`, `A` and `B` of `plant` at state `x`, velocity `y` and input `u`.
pub fn plant_jacobian(plant: &GenericPlant, x: &Vec6, y: &Vec6, u: &Vec6) -> PlantJacobian {
    type D = Dual<N_PARTIALS>;
    let xs: [D; 6] = std::array::from_fn(|i| D::variable(x[i], i));
    let ys: [D; 6] = std::array::from_fn(|i| D::variable(y[i], 6 + i));
    let us: [D; 6] = std::array::from_fn(|i| D::variable(u[i], 12 + i));
    let (xd, yd) = plant.rhs(&xs, &ys, &us);
    let out = |i: usize| if i < 6 { &xd[i] } else { &yd[i - 6] };
    PlantJacobian {
        f: Vec12::from_fn(|i, _| out(i).re),
        a: Mat12::from_fn(|i, j| out(i).eps[j]),
        b: Mat12x6::from_fn(|i, j| out(i).eps[12 + j]),
    }
}
