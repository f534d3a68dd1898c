//! The recorded part of one run: one flat, time-major vector per signal of the table
//! ([`super::signals::SIGNALS`]; row k of a signal of width w is `[k * w .. (k + 1) * w]`), and
//! the per-run counters. Memory grows with the number of recorded samples only
//! ([`SAMPLE_BYTES`] each).

use super::signals::{SignalId, N_SIGNALS, SAMPLE_BYTES, SIGNALS};
use crate::actuation::Flags;
use crate::error::SimError;
use crate::integrator::events::EventLog;
use crate::reference::Desired;
use crate::simulator::closed_loop::Outputs;

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Record {
    /// Samples recorded.
    pub n: usize,
    /// The signals, indexed by [`SignalId`] (each `width * n` numbers).
    data: [Vec<f64>; N_SIGNALS],
    /// Accepted steps, and per channel those that started with the command clipped by a
    /// position limit / the lag's rate clipped (docs/model.md section 10).
    pub steps: u64,
    pub position_limited_steps: [u64; 6],
    pub rate_limited_steps: [u64; 6],
    /// The actuators' located switches (docs/model.md section 19): counts per kind and the
    /// list (empty for actuations without switches).
    pub events: EventLog,
}

fn try_vec(n: usize, samples: usize) -> Result<Vec<f64>, SimError> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| {
        SimError::config(
            "record_every",
            format!("{samples} samples of {SAMPLE_BYTES} B"),
            "not enough memory for the record: record less often or shorten t_final_s",
        )
    })?;
    Ok(v)
}

impl Record {
    /// Count one accepted step that started with the actuators `flags` at a limit.
    #[inline(always)]
    pub(crate) fn count_limits(&mut self, flags: Flags) {
        self.steps += 1;
        if flags.any() {
            for j in 0..6 {
                self.position_limited_steps[j] += u64::from(flags.at_position_limit(j));
                self.rate_limited_steps[j] += u64::from(flags.rate_limited(j));
            }
        }
    }

    /// Room for `n` samples, or a configuration error if that much memory is not available.
    pub fn try_with_capacity(n: usize) -> Result<Self, SimError> {
        let mut r = Record::default();
        for (v, s) in r.data.iter_mut().zip(SIGNALS) {
            *v = try_vec(s.width * n, n)?;
        }
        Ok(r)
    }

    /// Signal `id` (`width * n` numbers, time-major).
    #[inline]
    pub fn get(&self, id: SignalId) -> &[f64] {
        &self.data[id as usize]
    }

    /// The signal called `name` in [`SIGNALS`]. Panics on a name that is not there
    /// ([`SignalId::by_name`] to look a name up).
    pub fn signal(&self, name: &str) -> &[f64] {
        let id = SignalId::by_name(name).unwrap_or_else(|| {
            panic!("no recorded signal {name:?} (the signals: docs of simulator::signals)")
        });
        self.get(id)
    }

    /// A record from its parts (a run state's snapshot, [`super::run_state`]): `data` in the
    /// order of [`SIGNALS`], each `width * n` numbers (checked by the caller).
    pub(crate) fn from_parts(
        n: usize,
        data: [Vec<f64>; N_SIGNALS],
        steps: u64,
        position_limited_steps: [u64; 6],
        rate_limited_steps: [u64; 6],
    ) -> Self {
        Record {
            n,
            data,
            steps,
            position_limited_steps,
            rate_limited_steps,
            events: EventLog::default(),
        }
    }

    /// The signals' vectors, in the order of [`SIGNALS`] (for the binding, without a copy).
    pub fn into_signals(self) -> [Vec<f64>; N_SIGNALS] {
        self.data
    }

    #[inline(always)]
    fn put(&mut self, id: SignalId, v: &[f64]) {
        self.data[id as usize].extend_from_slice(v);
    }

    pub(crate) fn push(&mut self, t: f64, s: &[f64], d: &Desired, o: &Outputs) {
        use SignalId as S;
        self.n += 1;
        self.put(S::T, &[t]);
        self.put(S::X, &s[0..6]);
        self.put(S::Y, o.y.as_slice());
        self.put(S::XRef, d.x_c.as_slice());
        self.put(S::YRef, d.y_c.as_slice());
        self.put(S::Z1, o.z1.as_slice());
        self.put(S::Z2, o.z2.as_slice());
        self.put(S::ThetaEst, o.theta_est.as_slice());
        self.put(S::U, o.u.as_slice());
        self.put(S::UCmd, o.u_cmd.as_slice());
        self.put(S::Tau, o.tau.as_slice());
        self.put(S::ActuatorsCmd, o.actuators_cmd.as_slice());
        self.put(S::Actuators, o.actuators.as_slice());
        self.put(S::Wind, o.wind_m_s.as_slice());
        self.put(S::Air, &[o.airspeed_m_s, o.alpha_rad, o.beta_rad]);
    }
}
