//! A run state's snapshot as bytes ([`encode`], [`decode`]): what a stepped run needs to
//! continue bit for bit, in a versioned little-endian format.
//!
//! Layout (every number 8 bytes, little-endian; `f64` as its IEEE bits):
//!
//! | field | type |
//! |---|---|
//! | `MAGIC` (16 bytes), then the format version | `u64` |
//! | the scenario's fingerprint ([`fingerprint`]) | `u64` |
//! | integrated states `N`, `dt_s`, `k_start`, `k`, `record_every`, `next_record`, `pending` (0 or 1) | `u64`, `f64`, `u64` x 5 |
//! | the state at `t_k` (`N` numbers), the reference `XRef` at `t_k` (18 numbers) | `f64` |
//! | what the run adds (a sampled controller's states and clock): its count, then its numbers | `u64`, `f64` |
//! | the record: samples `n`, steps, 6 + 6 limit counters, then every signal of the table (`width * n` numbers each) | `u64`, `f64` |
//!
//! The environment's stepper is not stored: it is deterministic, and restoring seeks it to
//! step `k` with the same bits as stepping ([`crate::integrator::rk4_run::Rk4Pos::resume`],
//! `Environment::seek`; the turbulence from its last exact re-synchronisation, in a time that
//! does not grow with `k`). Restoring onto another scenario (another fingerprint) or another loop (another
//! `N`) is an error naming `snapshot`.

use crate::error::SimError;
use crate::reference::XRef;
use crate::scenario::Scenario;
use crate::simulator::signals::{SignalId, N_SIGNALS, SIGNALS};
use crate::simulator::Record;
use crate::Vec6;

/// The first bytes of every snapshot.
pub const MAGIC: &[u8; 16] = b"stratotrack-run\0";
/// The format version this build writes and reads.
pub const FORMAT_VERSION: u64 = 1;

/// FNV-1a (64 bit) of the scenario's complete `Debug` text (every number in its shortest
/// round-trip form): equal scenarios have equal fingerprints, and a changed number changes it.
pub fn fingerprint(scn: &Scenario) -> u64 {
    let text = format!("{scn:?}");
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// What a snapshot holds (the integrator's position, the recording clock, the record).
#[derive(Debug, Clone)]
pub struct Snapshot {
    pub fingerprint: u64,
    pub n_states: usize,
    pub dt_s: f64,
    pub k_start: usize,
    pub k: usize,
    pub record_every: usize,
    pub next_record: usize,
    /// The sample at `k` waits for the command at `t_k` ([`super::run_state`]).
    pub pending: bool,
    pub state: Vec<f64>,
    pub xref: XRef,
    /// What the run adds ([`super::sampled`]: the controller's states, its clock).
    pub extra: Vec<f64>,
    pub record: Record,
}

fn put(out: &mut Vec<u8>, v: u64) {
    out.extend_from_slice(&v.to_le_bytes());
}

fn put_f(out: &mut Vec<u8>, v: &[f64]) {
    for x in v {
        put(out, x.to_bits());
    }
}

/// The snapshot's bytes.
pub fn encode(s: &Snapshot) -> Vec<u8> {
    let r = &s.record;
    let mut out =
        Vec::with_capacity(256 + 8 * (s.state.len() + r.n * crate::simulator::SAMPLE_FLOATS));
    out.extend_from_slice(MAGIC);
    for v in [
        FORMAT_VERSION,
        s.fingerprint,
        s.n_states as u64,
        s.dt_s.to_bits(),
        s.k_start as u64,
        s.k as u64,
        s.record_every as u64,
        s.next_record as u64,
        u64::from(s.pending),
    ] {
        put(&mut out, v);
    }
    put_f(&mut out, &s.state);
    for v in [&s.xref.x_c, &s.xref.xdot_c, &s.xref.xddot_c] {
        put_f(&mut out, v.as_slice());
    }
    put(&mut out, s.extra.len() as u64);
    put_f(&mut out, &s.extra);
    put(&mut out, r.n as u64);
    put(&mut out, r.steps);
    for c in r.position_limited_steps.iter().chain(&r.rate_limited_steps) {
        put(&mut out, *c);
    }
    for id in SignalId::ALL {
        put_f(&mut out, r.get(id));
    }
    out
}

fn bad(why: impl Into<String>) -> SimError {
    SimError::config("snapshot", "bytes", why.into())
}

/// Reads the numbers of a snapshot in order.
struct Reader<'a> {
    b: &'a [u8],
}

impl Reader<'_> {
    fn u(&mut self) -> Result<u64, SimError> {
        if self.b.len() < 8 {
            return Err(bad("is truncated (not a whole snapshot)"));
        }
        let (h, t) = self.b.split_at(8);
        self.b = t;
        Ok(u64::from_le_bytes(h.try_into().expect("8 bytes")))
    }
    fn count(&mut self, what: &str, max: usize) -> Result<usize, SimError> {
        let v = self.u()?;
        if v > max as u64 {
            return Err(bad(format!("is corrupt: {what} = {v} (at most {max})")));
        }
        Ok(v as usize)
    }
    fn floats(&mut self, n: usize) -> Result<Vec<f64>, SimError> {
        if self.b.len() / 8 < n {
            return Err(bad("is truncated (not a whole snapshot)"));
        }
        (0..n).map(|_| self.u().map(f64::from_bits)).collect()
    }
    fn vec6(&mut self) -> Result<Vec6, SimError> {
        Ok(Vec6::from_column_slice(&self.floats(6)?))
    }
}

/// The snapshot in `bytes`, checked to belong to a run of the scenario with fingerprint
/// `fingerprint` and `n_states` integrated states.
pub fn decode(bytes: &[u8], fingerprint: u64, n_states: usize) -> Result<Snapshot, SimError> {
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err(bad("is not a stratotrack run snapshot"));
    }
    let mut r = Reader {
        b: &bytes[MAGIC.len()..],
    };
    let version = r.u()?;
    if version != FORMAT_VERSION {
        return Err(bad(format!(
            "has format version {version}; this build reads version {FORMAT_VERSION}"
        )));
    }
    let fp = r.u()?;
    if fp != fingerprint {
        return Err(bad(format!(
            "was taken on another scenario (fingerprint {fp:016x}, this run's {fingerprint:016x}): a snapshot restores only onto a run of the same scenario"
        )));
    }
    let n = r.count("n_states", 1 << 20)?;
    if n != n_states {
        return Err(bad(format!(
            "has {n} states; this run's loop has {n_states}"
        )));
    }
    let dt_s = f64::from_bits(r.u()?);
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(bad(format!("is corrupt: dt_s = {dt_s}")));
    }
    let max_steps = crate::simulator::MAX_STEPS as usize;
    let (k_start, k) = (r.count("k_start", max_steps)?, r.count("k", max_steps)?);
    let record_every = r.count("record_every", max_steps)?.max(1);
    let next_record = r.count("next_record", max_steps.saturating_mul(2))?;
    let pending = r.count("pending", 1)? == 1;
    if k < k_start {
        return Err(bad(format!("is corrupt: k = {k} < k_start = {k_start}")));
    }
    let state = r.floats(n)?;
    let xref = XRef {
        x_c: r.vec6()?,
        xdot_c: r.vec6()?,
        xddot_c: r.vec6()?,
    };
    let n_extra = r.count("extra", 1 << 20)?;
    let extra = r.floats(n_extra)?;
    let n_rec = r.count("samples", crate::simulator::MAX_RECORDS)?;
    let steps = r.u()?;
    let mut counters = [0u64; 12];
    for c in &mut counters {
        *c = r.u()?;
    }
    let mut data: [Vec<f64>; N_SIGNALS] = Default::default();
    for (v, s) in data.iter_mut().zip(SIGNALS) {
        *v = r.floats(s.width * n_rec)?;
    }
    if !r.b.is_empty() {
        return Err(bad(format!("has {} bytes too many", r.b.len())));
    }
    let mut pos = [0u64; 6];
    let mut rate = [0u64; 6];
    pos.copy_from_slice(&counters[..6]);
    rate.copy_from_slice(&counters[6..]);
    Ok(Snapshot {
        fingerprint: fp,
        n_states: n,
        dt_s,
        k_start,
        k,
        record_every,
        next_record,
        pending,
        state,
        xref,
        extra,
        record: Record::from_parts(n_rec, data, steps, pos, rate),
    })
}
