//! Exact Jacobians of the plant, `A = df/dx` (12 x 12) and `B = df/du` (12 x 6), by one
//! forward-mode dual-number evaluation of the generic plant ([`super::GenericPlant`]) with
//! 16 partials: the 12 states except the horizontal position `x_N, y_E`, then the 6 inputs.
//! The generic plant never reads `x_N, y_E` (nothing in the model depends on them: the wind
//! varies with altitude only), so their two columns of `A` are exact zeros without a seed;
//! the tests check them against finite differences and complex steps like every other column.
//!
//! State `s = [x; y] = [phi, theta, psi, x_N, y_E, z_D, p, q, r, u, v, w]` (rad, m NED, rad/s,
//! m/s; `y` air-relative with wind, as the closed loop integrates it), `f(s, u) = [xdot; ydot]`,
//! input `u` of docs/model.md section 3.6. Entries of `A` are in (unit of `f_i`) per (unit of
//! `s_j`), e.g. (m/s^2) per rad; of `B` per N or per rad.

use super::dual::Dual;
use super::generic_plant::GenericPlant;
use crate::simd::isa::{self, Isa, Kernel};
use crate::Vec6;

/// 10 states (all but `x_N`, `y_E`) + 6 inputs.
pub const N_PARTIALS: usize = 16;

/// The partial of each of the 12 states (`None`: not seeded, a zero column).
const STATE_PARTIAL: [Option<usize>; 12] = [
    Some(0),
    Some(1),
    Some(2),
    None,
    None,
    Some(3),
    Some(4),
    Some(5),
    Some(6),
    Some(7),
    Some(8),
    Some(9),
];
/// The partial of input 0.
const INPUT0: usize = 10;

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

/// `f`, `A` and `B` of `plant` at state `x`, velocity `y` and input `u`, in the instruction-set
/// build of the machine (AVX2 where the CPU has it, as the simulator's runs; the builds give
/// the same bits, `avx2_and_baseline_builds_are_bit_identical`).
pub fn plant_jacobian(plant: &GenericPlant, x: &Vec6, y: &Vec6, u: &Vec6) -> PlantJacobian {
    isa::select(JacobianKernel { plant, x, y, u })
}

/// [`plant_jacobian`] in the build `isa` ([`crate::simd::isa::Baseline`] or `Avx2`).
pub fn plant_jacobian_in<I: Isa>(
    isa: I,
    plant: &GenericPlant,
    x: &Vec6,
    y: &Vec6,
    u: &Vec6,
) -> PlantJacobian {
    isa.run(JacobianKernel { plant, x, y, u })
}

/// The dual evaluation as a kernel: compiled into each instruction-set build's out-of-line
/// copy (the partials' loops are then four lanes wide with AVX2).
struct JacobianKernel<'a> {
    plant: &'a GenericPlant,
    x: &'a Vec6,
    y: &'a Vec6,
    u: &'a Vec6,
}

impl Kernel for JacobianKernel<'_> {
    type Output = PlantJacobian;
    #[inline(always)]
    fn run<I: Isa>(self, _isa: I) -> PlantJacobian {
        jacobian_inline(self.plant, self.x, self.y, self.u)
    }
}

#[inline(always)]
fn jacobian_inline(plant: &GenericPlant, x: &Vec6, y: &Vec6, u: &Vec6) -> PlantJacobian {
    type D = Dual<N_PARTIALS>;
    let seed = |v: f64, k: usize| STATE_PARTIAL[k].map_or(D::constant(v), |p| D::variable(v, p));
    let xs: [D; 6] = std::array::from_fn(|i| seed(x[i], i));
    let ys: [D; 6] = std::array::from_fn(|i| seed(y[i], 6 + i));
    let us: [D; 6] = std::array::from_fn(|i| D::variable(u[i], INPUT0 + i));
    let (xd, yd) = plant.rhs(&xs, &ys, &us);
    let out = |i: usize| if i < 6 { &xd[i] } else { &yd[i - 6] };
    PlantJacobian {
        f: Vec12::from_fn(|i, _| out(i).re),
        a: Mat12::from_fn(|i, j| STATE_PARTIAL[j].map_or(0.0, |p| out(i).eps[p])),
        b: Mat12x6::from_fn(|i, j| out(i).eps[INPUT0 + j]),
    }
}
