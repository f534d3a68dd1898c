//! The named state layout of every closed loop (offsets are compile-time constants).
//!
//! A closed loop integrates, in this order (docs/model.md sections 2, 6, 10):
//!
//! | block | offset | numbers |
//! |---|---|---|
//! | plant attitude `gamma = [phi, theta, psi]` (rad) | [`GAMMA`] | 3 |
//! | plant position `zeta = [x_n, y_e, z_d]` (m, NED) | [`ZETA`] | 3 |
//! | body rates `omega = [p, q, r]` (rad/s) | [`OMEGA`] | 3 |
//! | body velocity `upsilon = [u, v, w]` (m/s; air-relative when there is wind) | [`UPSILON`] | 3 |
//! | the controller's states ([`crate::control::Controller::N`]) | [`CONTROLLER`] | `C::N` |
//! | the actuation's states ([`crate::actuation::Actuation::N`]) | [`actuation`]`(C::N)` | `A::N` |
//!
//! `x = [gamma; zeta]` starts at [`X`], `y = [omega; upsilon]` at [`Y`].

/// `x = [phi, theta, psi, x_n, y_e, z_d]`.
pub const X: usize = 0;
pub const GAMMA: usize = X;
pub const PHI: usize = GAMMA;
pub const THETA: usize = GAMMA + 1;
pub const PSI: usize = GAMMA + 2;
pub const ZETA: usize = X + 3;
/// `y = [p, q, r, u, v, w]`.
pub const Y: usize = 6;
pub const OMEGA: usize = Y;
pub const UPSILON: usize = Y + 3;
/// Numbers of the plant's state.
pub const PLANT_N: usize = 12;
/// Where the controller's states start.
pub const CONTROLLER: usize = PLANT_N;

/// Where the actuation's states start after a controller of `controller_n` states.
pub const fn actuation(controller_n: usize) -> usize {
    CONTROLLER + controller_n
}

/// States of a closed loop with `controller_n` controller and `actuation_n` actuation states.
pub const fn n_states(controller_n: usize, actuation_n: usize) -> usize {
    actuation(controller_n) + actuation_n
}

/// Labels of the plant's states (`x[i] (name)` and `y[i] (name)`).
pub fn plant_label(i: usize) -> Option<String> {
    const X_LABELS: [&str; 6] = ["phi", "theta", "psi", "x_n", "y_e", "z_d"];
    const Y_LABELS: [&str; 6] = ["p", "q", "r", "u", "v", "w"];
    match i {
        X..=5 => Some(format!("x[{i}] ({})", X_LABELS[i - X])),
        Y..=11 => Some(format!("y[{}] ({})", i - Y, Y_LABELS[i - Y])),
        _ => None,
    }
}
