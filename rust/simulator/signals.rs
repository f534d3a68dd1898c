//! The table of recorded signals: every per-sample signal of a [`Record`], in order, with the
//! name it has on both sides of the binding, its width (numbers per sample), its unit and a
//! label. The record's storage ([`SignalId`] indexes one flat, time-major vector per signal),
//! its accessors, the binding's arrays and the bytes-per-sample figure ([`SAMPLE_BYTES`]) all
//! come from this one table ([`SIGNALS`]).
//!
//! Per-run counters (accepted steps, steps at an actuator limit) are not per-sample signals:
//! they are fields of the [`Record`].

use super::Record;

/// One recorded signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Signal {
    /// Its name in Rust ([`Record::signal`]) and in Python (the result's attribute).
    pub name: &'static str,
    /// Numbers per sample (`t`: 1, stored as a one-dimensional array).
    pub width: usize,
    /// Units of its components, in order.
    pub unit: &'static str,
    /// What it holds.
    pub label: &'static str,
}

/// `SIGNALS`, the [`SignalId`] enum and one accessor per signal on [`Record`], from one list.
macro_rules! signal_table {
    ($($(#[$doc:meta])* $id:ident => $name:ident: $width:expr, $unit:literal, $label:literal;)*) => {
        /// Every recorded per-sample signal, in order.
        pub const SIGNALS: &[Signal] = &[$(Signal {
            name: stringify!($name),
            width: $width,
            unit: $unit,
            label: $label,
        }),*];

        /// A signal by its position in [`SIGNALS`].
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum SignalId {
            $($(#[$doc])* $id,)*
        }

        impl SignalId {
            /// Every signal, in the order of [`SIGNALS`].
            pub const ALL: [SignalId; N_SIGNALS] = [$(SignalId::$id),*];
        }

        impl Record {
            $($(#[$doc])*
            #[inline]
            pub fn $name(&self) -> &[f64] {
                self.get(SignalId::$id)
            })*
        }
    };
}

signal_table! {
    /// Time (s).
    T => t: 1, "s", "time";
    /// Plant attitude and position `x = [phi, theta, psi, x_n, y_e, z_d]`.
    X => x: 6, "rad, rad, rad, m, m, m", "attitude and position x";
    /// Body rates and velocities `y = [p, q, r, u, v, w]`, ground-relative (with wind the
    /// integrated state holds the air-relative velocity).
    Y => y: 6, "rad/s, rad/s, rad/s, m/s, m/s, m/s", "body rates and velocity y";
    /// Reference `x_c`.
    XRef => x_ref: 6, "rad, rad, rad, m, m, m", "reference x_c";
    /// Reference `y_c`.
    YRef => y_ref: 6, "rad/s, rad/s, rad/s, m/s, m/s, m/s", "reference y_c";
    /// Tracking error `z1 = x - x_c`.
    Z1 => z1: 6, "rad, rad, rad, m, m, m", "tracking error z1 = x - x_c";
    /// Tracking error `z2 = R y - R_c y_c`.
    Z2 => z2: 6, "rad/s, rad/s, rad/s, m/s, m/s, m/s", "tracking error z2 = R y - R_c y_c";
    /// The controller's parameter estimate (`thetahat + kappa` for I&I).
    ThetaEst => theta_est: 8, "SI (docs/model.md section 3.5)", "parameter estimate";
    /// Applied input vector `u`.
    U => u: 6, "N, N, N, N, rad, rad", "applied input u";
    /// Commanded input vector (equal to `u` with ideal actuators).
    UCmd => u_cmd: 6, "N, N, N, N, rad, rad", "commanded input u_cmd";
    /// The controller's own output: `tau` (adaptive controllers, error coordinates), `u_pid`
    /// (PID), `u` (open loop).
    Tau => tau: 6, "N m, N m, N m, N, N, N", "controller output tau";
    /// Commanded physical actuators `[F_1, F_2, mu_1, mu_2, delta_R, delta_E]`.
    ActuatorsCmd => actuators_cmd: 6, "N, N, rad, rad, rad, rad", "commanded actuators";
    /// Applied physical actuators `[F_1, F_2, mu_1, mu_2, delta_R, delta_E]`.
    Actuators => actuators: 6, "N, N, rad, rad, rad, rad", "applied actuators";
    /// Wind at the airship (NED).
    Wind => wind: 3, "m/s, m/s, m/s", "wind (NED)";
    /// Air data of the air-relative velocity: airspeed, angle of attack, sideslip.
    Air => air: 3, "m/s, rad, rad", "airspeed, angle of attack, sideslip";
}

/// Number of recorded signals.
pub const N_SIGNALS: usize = SIGNALS.len();

/// Numbers one sample holds (the sum of the widths).
pub const SAMPLE_FLOATS: usize = sample_floats(SIGNALS);

/// Bytes one sample takes in memory.
pub const SAMPLE_BYTES: usize = SAMPLE_FLOATS * std::mem::size_of::<f64>();

/// The sum of the widths of `signals`.
pub const fn sample_floats(signals: &[Signal]) -> usize {
    let (mut i, mut n) = (0, 0);
    while i < signals.len() {
        n += signals[i].width;
        i += 1;
    }
    n
}

impl SignalId {
    /// Its entry in [`SIGNALS`].
    pub const fn signal(self) -> &'static Signal {
        &SIGNALS[self as usize]
    }

    /// The signal called `name`.
    pub fn by_name(name: &str) -> Option<SignalId> {
        SignalId::ALL
            .into_iter()
            .find(|id| id.signal().name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_in_order_with_unique_names() {
        let names: Vec<&str> = SIGNALS.iter().map(|s| s.name).collect();
        assert_eq!(
            names,
            [
                "t",
                "x",
                "y",
                "x_ref",
                "y_ref",
                "z1",
                "z2",
                "theta_est",
                "u",
                "u_cmd",
                "tau",
                "actuators_cmd",
                "actuators",
                "wind",
                "air"
            ]
        );
        for (i, id) in SignalId::ALL.into_iter().enumerate() {
            assert_eq!(id as usize, i);
            assert_eq!(SignalId::by_name(SIGNALS[i].name), Some(id));
        }
        assert_eq!(SignalId::by_name("raw"), None);
    }

    #[test]
    fn a_sample_holds_81_numbers() {
        assert_eq!(SAMPLE_FLOATS, 81);
        assert_eq!(SAMPLE_BYTES, 648);
    }
}
