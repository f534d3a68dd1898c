//! The plant's state-dependent terms of one right-hand-side evaluation, computed once and
//! shared by the controller (through [`crate::control::TrackingContext`]) and the plant.
//!
//! At attitude `gamma` and body velocity `y = [omega; upsilon]` (docs/model.md sections 2-3):
//! the kinematic matrices `R`, `P = R^-1`, `Rdot` ([`Kinematics`]) and `T(gamma, y)` with
//! `N1 + N2 = T theta` as four-lane rows on the build's lanes `V`.
//!
//! With wind (docs/model.md section 11) the controller sees the ground-relative velocity and
//! the plant integrates the air-relative one; both share `kin` (it depends on `gamma` and
//! `omega` only) and each has its own `T` rows.

use crate::dynamics::rows::{self, Rows};
use crate::kinematics::Kinematics;
use crate::simd::{Lane4, F4};
use crate::{Vec3, Vec6};

/// `R`, `P`, `Rdot` and `T(gamma, y)` at one state.
#[derive(Debug, Clone, Copy)]
pub struct PlantTerms<V = F4> {
    pub kin: Kinematics,
    /// `T(gamma, y)` (optionally with the Munk moment), as rows.
    pub t_rows: Rows<V>,
}

impl<V: Lane4> PlantTerms<V> {
    /// The terms at plant state `x = [gamma; zeta]`, `y = [omega; upsilon]`, with gravity
    /// `g_m_s2` (m/s^2) in `T` and, if `munk`, the Munk moment.
    #[inline(always)]
    pub fn new(x: &Vec6, y: &Vec6, g_m_s2: f64, munk: bool) -> Self {
        let gamma = Vec3::new(x[0], x[1], x[2]);
        let omega = Vec3::new(y[0], y[1], y[2]);
        let kin = Kinematics::on_lanes::<V>(&gamma, &omega);
        PlantTerms {
            t_rows: rows::coriolis(&kin.trig, y, g_m_s2, munk),
            kin,
        }
    }
}
