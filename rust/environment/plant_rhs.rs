//! The plant's state derivative on its own, at a given input vector `u` (no controller, no
//! actuator dynamics): the model as a function, for trim, linearisation and model-based design
//! (Python `stratotrack.model.plant_rhs`).
//!
//! At plant state `x = [gamma; zeta]`, body velocity `y = [omega; upsilon]` (air-relative when
//! the environment has wind, as the closed loop integrates it) and input `u` (docs/model.md
//! section 3.6):
//!
//! ```text
//! xdot = R(gamma) y_ground                     (docs/model.md section 2; zetadot = R_g v_r + w)
//! ydot = M^-1 (T(gamma, y) theta + N3(y) + B(Q) u [+ G_w])   (sections 3 and 11)
//! ```
//!
//! It is the same computation, in the same order, as the closed loop's with an open-loop
//! controller and ideal actuators ([`crate::simulator::Loop::rhs_with`]): the kinematics of
//! the state, the ground-relative velocity of the environment, the plant's wrench
//! `N3_plant + B_plant u` ([`Plant::wrench_of_u`]) and the environment's `ydot`
//! ([`Environment::plant_ydot`]). With still air or zero wind every wind term is an exact zero.

use super::Environment;
use crate::dynamics::{rows, Plant};
use crate::kinematics::Kinematics;
use crate::simd::F4;
use crate::{Vec3, Vec6};

/// `(xdot, ydot)` of `plant` in environment `env` at its stage `stage` (the environment's time
/// part, [`Environment::stage_at`]), plant state `x`, body velocity `y` (air-relative with
/// wind) and input vector `u`.
pub fn plant_rhs<E: Environment>(
    plant: &Plant,
    env: &E,
    stage: &E::Stage,
    x: &Vec6,
    y: &Vec6,
    u: &Vec6,
) -> (Vec6, Vec6) {
    let gamma = Vec3::new(x[0], x[1], x[2]);
    let omega = Vec3::new(y[0], y[1], y[2]);
    let kin = Kinematics::on_lanes::<F4>(&gamma, &omega);
    let (y_ground, local) = env.ground_velocity(stage, x, y, &kin);
    let t_rows = rows::coriolis::<F4>(&kin.trig, &y_ground, plant.prm.g_m_s2, plant.munk);
    let xdot = kin.r.mul_vec(&y_ground);
    let wrench = plant.wrench_of_u(y, u);
    let ydot = env.plant_ydot(plant, &local, &kin, &t_rows, y, &xdot, &wrench);
    (xdot, ydot)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::{StillAir, Wind, WindConfig};
    use crate::params::AirshipParams;

    /// Still air: `ydot = M^-1 (T theta + N3 + B u)` with the dense oracles; zero wind is
    /// still air bit for bit.
    #[test]
    fn still_air_equals_dense_model_and_zero_wind_is_still_air() {
        let prm = AirshipParams::default();
        let plant = Plant::new(prm, prm, false).unwrap();
        let x = Vec6::new(0.1, -0.2, 0.7, 10.0, -20.0, -2e4);
        let y = Vec6::new(0.01, -0.02, 0.03, 8.0, 0.5, -0.3);
        let u = Vec6::new(1e3, 2e3, -5e2, 3e2, 0.1, -0.05);
        let (xdot, ydot) = plant_rhs(&plant, &StillAir, &(), &x, &y, &u);
        let trig = crate::kinematics::Trig::new(&Vec3::new(x[0], x[1], x[2]));
        let ad = crate::dynamics::AirData::new(&y);
        let f = crate::dynamics::coriolis_gravity(&trig, &y, prm.g_m_s2, false) * plant.theta
            + crate::dynamics::aero_forces(&prm, &ad)
            + crate::dynamics::input_matrix(&prm, ad.q_pa(prm.rho_kg_m3)) * u;
        let want = crate::dynamics::mass_matrix(&plant.theta)
            .lu()
            .solve(&f)
            .unwrap();
        assert!(
            (ydot - want).amax() <= 1e-12 * want.amax(),
            "{ydot} vs {want}"
        );
        let k = Kinematics::new(&Vec3::new(x[0], x[1], x[2]), &Vec3::new(y[0], y[1], y[2]));
        assert_eq!(xdot, k.r.mul_vec(&y));
        let calm = Wind::new(&WindConfig::default()).unwrap();
        let st = calm.stage_at(3.0);
        assert_eq!(plant_rhs(&plant, &calm, &st, &x, &y, &u), (xdot, ydot));
    }
}
