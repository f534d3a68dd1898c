//! Sensors of a sampled controller (docs/model.md section 16): each measured quantity gets its
//! own noise, bias and delay in whole samples.
//!
//! Channels (18, in this order; units SI): attitude `[phi, theta, psi]` (rad), position
//! `[x_n, y_e, z_d]` (m, NED), body rates `[p, q, r]` (rad/s), ground-relative body velocity
//! `[u, v, w]` (m/s), airspeed (m/s), then the air data: air-relative body velocity
//! `[u_r, v_r, w_r]` (m/s), angle of attack `alpha` and sideslip `beta` (rad). Each channel is
//! measured on its own (the measured airspeed is not the norm of the measured `v_r`). At
//! sample `j` channel `c` reads
//!
//! ```text
//! m_c(j) = truth_c(j - d_c) + b_c + sigma_c n(seed, j, c)
//! ```
//!
//! with the truth `d_c` samples earlier (the first sample's before the start), and `n` a
//! standard normal drawn from the counter `(seed, j, c)` alone (SplitMix64 mixing, Box-Muller):
//! the same numbers for every integrator, thread count and split of the run. The desired state
//! is never noisy.

use std::collections::VecDeque;

use crate::environment::rng::SplitMix64;
use crate::error::{check_finite, SimError};

/// Measured channels.
pub const CHANNELS: usize = 18;
/// The channels' names (for errors and the documentation).
pub const CHANNEL_NAMES: [&str; CHANNELS] = [
    "phi", "theta", "psi", "x_n", "y_e", "z_d", "p", "q", "r", "u", "v", "w", "airspeed", "u_r",
    "v_r", "w_r", "alpha", "beta",
];
/// Most samples a channel may be delayed.
pub const MAX_DELAY: usize = 100_000;

/// The sensors' configuration: per channel noise sigma, bias and delay (samples), and the seed.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensors {
    pub sigma: [f64; CHANNELS],
    pub bias: [f64; CHANNELS],
    pub delay: [usize; CHANNELS],
    pub seed: u64,
}

impl Sensors {
    pub fn validate(&self) -> Result<(), SimError> {
        for (c, name) in CHANNEL_NAMES.iter().enumerate() {
            check_finite(&format!("sensors.sigma[{c}] ({name})"), self.sigma[c])?;
            if self.sigma[c] < 0.0 {
                return Err(SimError::config(
                    format!("sensors.sigma[{c}] ({name})"),
                    self.sigma[c],
                    "must be >= 0",
                ));
            }
            check_finite(&format!("sensors.bias[{c}] ({name})"), self.bias[c])?;
            if self.delay[c] > MAX_DELAY {
                return Err(SimError::config(
                    format!("sensors.delay[{c}] ({name})"),
                    self.delay[c],
                    format!("at most {MAX_DELAY} samples"),
                ));
            }
        }
        Ok(())
    }

    /// The longest delay (samples).
    pub fn max_delay(&self) -> usize {
        self.delay.iter().copied().max().unwrap_or(0)
    }

    /// The standard normal of sample `j`, channel `c`.
    pub fn normal(&self, j: u64, c: usize) -> f64 {
        let key = SplitMix64::new(self.seed).next_u64() ^ j.wrapping_mul(0xD1B5_4A32_D192_ED03);
        let base = SplitMix64::new(key).next_u64();
        let mut g = SplitMix64::new(base ^ (c as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        // u1 in (0, 1], u2 in [0, 1)
        let u1 = 1.0 - g.next_f64();
        let u2 = g.next_f64();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// The sensors' state: the truth of the last `max_delay + 1` samples (newest last) and the
/// index of the newest.
#[derive(Debug, Clone, Default)]
pub struct SensorState {
    pub history: VecDeque<[f64; CHANNELS]>,
    /// Samples pushed (the newest is sample `count - 1`).
    pub count: u64,
}

impl SensorState {
    /// Push the truth of the next sample.
    pub fn push(&mut self, s: &Sensors, truth: [f64; CHANNELS]) {
        self.history.push_back(truth);
        while self.history.len() > s.max_delay() + 1 {
            self.history.pop_front();
        }
        self.count += 1;
    }

    /// The measurement of the newest sample (none pushed yet: all zeros).
    pub fn measured(&self, s: &Sensors) -> [f64; CHANNELS] {
        let mut m = [0.0; CHANNELS];
        let Some(j) = self.count.checked_sub(1) else {
            return m;
        };
        let n = self.history.len();
        for (c, mc) in m.iter_mut().enumerate() {
            // the truth d samples earlier, the oldest kept before the start
            let back = s.delay[c].min(n - 1);
            let truth = self.history[n - 1 - back][c];
            *mc = truth + s.bias[c] + s.sigma[c] * s.normal(j, c);
        }
        m
    }

    /// The state as numbers (for a snapshot): count, length, then the history.
    pub fn to_numbers(&self) -> Vec<f64> {
        let mut v = vec![self.count as f64, self.history.len() as f64];
        for h in &self.history {
            v.extend_from_slice(h);
        }
        v
    }

    /// The state from [`SensorState::to_numbers`]; `None` if malformed.
    pub fn from_numbers(v: &[f64]) -> Option<Self> {
        let (count, len) = (*v.first()?, *v.get(1)?);
        if len < 0.0 || len.fract() != 0.0 || v.len() != 2 + CHANNELS * len as usize {
            return None;
        }
        let history = v[2..]
            .chunks_exact(CHANNELS)
            .map(|c| c.try_into().expect("CHANNELS numbers"))
            .collect();
        Some(SensorState {
            history,
            count: count as u64,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sensors() -> Sensors {
        Sensors {
            sigma: [1.0; CHANNELS],
            bias: [0.0; CHANNELS],
            delay: [0; CHANNELS],
            seed: 7,
        }
    }

    #[test]
    fn normals_have_unit_moments_and_depend_on_the_counter_only() {
        let s = sensors();
        let n = 100_000;
        let xs: Vec<f64> = (0..n).map(|j| s.normal(j, 3)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n as f64;
        assert!(
            mean.abs() < 0.015 && (var - 1.0).abs() < 0.02,
            "{mean} {var}"
        );
        assert_eq!(s.normal(12, 4), s.normal(12, 4));
        assert_ne!(s.normal(12, 4), s.normal(12, 5));
        assert_ne!(
            s.normal(12, 4),
            Sensors {
                seed: 8,
                ..s.clone()
            }
            .normal(12, 4)
        );
    }

    /// Every channel's place in the measurement is the field of its name.
    #[test]
    fn channels_sit_on_their_fields_of_the_measurement() {
        let mut at = Vec::new();
        for (name, w, _) in crate::simulator::MEASUREMENT {
            at.extend(std::iter::repeat_n(*name, *w));
        }
        let field = [
            "attitude_rad",
            "attitude_rad",
            "attitude_rad",
            "position_m",
            "position_m",
            "position_m",
            "rates_rad_s",
            "rates_rad_s",
            "rates_rad_s",
            "velocity_m_s",
            "velocity_m_s",
            "velocity_m_s",
            "airspeed_m_s",
            "air_velocity_m_s",
            "air_velocity_m_s",
            "air_velocity_m_s",
            "alpha_rad",
            "beta_rad",
        ];
        for c in 0..CHANNELS {
            assert_eq!(at[super::AT[c]], field[c], "{}", CHANNEL_NAMES[c]);
        }
        // the axes in order
        assert_eq!(super::AT[13..16], [13, 14, 15]);
    }

    #[test]
    fn a_delay_reads_the_truth_that_many_samples_earlier() {
        let mut s = sensors();
        s.sigma = [0.0; CHANNELS];
        s.delay[2] = 3;
        let mut st = SensorState::default();
        for j in 0..10 {
            st.push(&s, [j as f64; CHANNELS]);
            let m = st.measured(&s);
            assert_eq!(m[0], j as f64);
            assert_eq!(m[2], (j as f64 - 3.0).max(0.0));
        }
        assert_eq!(st.history.len(), 4);
        let back = SensorState::from_numbers(&st.to_numbers()).unwrap();
        assert_eq!(back.measured(&s), st.measured(&s));
    }
}

/// The sensors of a run: the configuration, the state and the measurement of the newest
/// sample (the [`super::MEASUREMENT`] layout, its channels measured).
#[derive(Debug, Clone)]
pub struct Sampler {
    pub sensors: Sensors,
    pub state: SensorState,
    pub held: Vec<f64>,
}

/// Where the channels are in the [`super::MEASUREMENT`] layout (`t_s`, attitude,
/// position, rates, velocity, air velocity 13..16, airspeed 16, alpha 17, beta 18).
const AT: [usize; CHANNELS] = [
    1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 16, 13, 14, 15, 17, 18,
];

impl Sampler {
    pub fn new(sensors: Sensors) -> Self {
        Sampler {
            sensors,
            state: SensorState::default(),
            held: Vec::new(),
        }
    }

    /// Take the next sample of the true measurement `m` (layout of [`super::MEASUREMENT`]);
    /// returns the measured one (also kept in `held`).
    pub fn sample(&mut self, mut m: Vec<f64>) -> &[f64] {
        let truth: [f64; CHANNELS] = std::array::from_fn(|c| m[AT[c]]);
        self.state.push(&self.sensors, truth);
        let meas = self.state.measured(&self.sensors);
        for c in 0..CHANNELS {
            m[AT[c]] = meas[c];
        }
        self.held = m;
        &self.held
    }

    /// The state and the held measurement as numbers (for a snapshot).
    pub fn to_numbers(&self) -> Vec<f64> {
        let mut v = vec![self.held.len() as f64];
        v.extend_from_slice(&self.held);
        v.extend(self.state.to_numbers());
        v
    }

    /// Restore from [`Sampler::to_numbers`]; false if malformed.
    pub fn restore(&mut self, v: &[f64]) -> bool {
        let Some(&n) = v.first() else { return false };
        let n = n as usize;
        if v.len() < 1 + n {
            return false;
        }
        match SensorState::from_numbers(&v[1 + n..]) {
            Some(st) => {
                self.held = v[1..1 + n].to_vec();
                self.state = st;
                true
            }
            None => false,
        }
    }
}
