//! State events of the closed loop (docs/model.md section 19): the event log, which event
//! functions crossed, the step's dense interpolant and the bracketed root finder.
//!
//! An actuation with switches ([`Actuation::HAS_EVENTS`]) carries a discrete mode; with the
//! mode held its right-hand side is smooth. Its event functions `g` have, in each mode, an
//! expected sign ([`Actuation::expected`]); `phi_i = -expected_i g_i` is positive where
//! component `i` disagrees with the mode, i.e. where the step crossed its switch. The
//! integrator locates the earliest crossing `t*` as the root of `max_i phi_i` over the
//! components that disagree at the step's end ([`illinois`], on the cubic Hermite
//! interpolant of the step, [`hermite`]), steps to `t*`, switches the mode
//! ([`Actuation::switch`]) and goes on. Times in s.

use nalgebra::SVector;

use crate::actuation::{Actuation, Event, EventKind, N_EVENT_KINDS};
use crate::error::SimError;

/// Most events inside one step before the run stops (a Zeno / chattering guard).
pub const MAX_EVENTS_PER_STEP: usize = 64;

/// The time tolerance of a located event: `EVENT_TIME_RTOL max(1, |t|)` (s).
pub const EVENT_TIME_RTOL: f64 = 1e-12;

/// The events of a run: counts per [`EventKind`] and, when asked for, the list.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EventLog {
    /// Count per kind, indexed by `EventKind as usize`.
    pub counts: [u64; N_EVENT_KINDS],
    /// Every event in order, when recording them (`None`: counts only), at most
    /// [`MAX_LISTED_EVENTS`].
    pub list: Option<Vec<Event>>,
    /// Whether events were left out of the list (more than [`MAX_LISTED_EVENTS`]).
    pub truncated: bool,
}

/// Most events kept in an [`EventLog`]'s list (the counts go on).
pub const MAX_LISTED_EVENTS: usize = 1_000_000;

impl EventLog {
    /// An empty log; with `keep_list`, the events themselves are kept too.
    pub fn new(keep_list: bool) -> Self {
        EventLog {
            counts: [0; N_EVENT_KINDS],
            list: keep_list.then(Vec::new),
            truncated: false,
        }
    }

    /// Count (and keep) one event.
    pub fn push(&mut self, e: Event) {
        self.counts[e.kind as usize] += 1;
        if let Some(l) = &mut self.list {
            if l.len() < MAX_LISTED_EVENTS {
                l.push(e);
            } else {
                self.truncated = true;
            }
        }
    }

    /// The count of one kind.
    pub fn count(&self, kind: EventKind) -> u64 {
        self.counts[kind as usize]
    }

    /// All events counted.
    pub fn total(&self) -> u64 {
        self.counts.iter().sum()
    }
}

/// The components of `g` that disagree with `mode` (bit `i`: component `i`), bookkeeping-only
/// ones excluded: the switches a step ending at `g` crossed.
#[inline]
pub fn pending<A: Actuation>(act: &A, mode: &A::Mode, g: &A::Guards) -> u64 {
    let mut bits = 0u64;
    for (i, &gi) in g.as_ref().iter().enumerate() {
        let e = act.expected(mode, i);
        if e * gi < 0.0 && !act.bookkeeping(i, g) {
            bits |= 1 << i;
        }
    }
    bits
}

/// `max_i phi_i = max_i (-expected_i g_i)` over the components in `bits`.
#[inline]
pub fn phi_max<A: Actuation>(act: &A, mode: &A::Mode, g: &A::Guards, bits: u64) -> f64 {
    let mut m = f64::NEG_INFINITY;
    for (i, &gi) in g.as_ref().iter().enumerate() {
        if bits & (1 << i) != 0 {
            m = m.max(-act.expected(mode, i) * gi);
        }
    }
    m
}

/// The cubic Hermite interpolant of a step from `(s0, f0)` to `(s1, f1)` over `h` (s) at
/// `theta = (t - t0) / h` in `[0, 1]`: third order in the state, enough for event times of
/// a fourth-order method (the state error at the event is `O(h^4)` per event).
#[inline]
pub fn hermite<const N: usize>(
    s0: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    s1: &SVector<f64, N>,
    f1: &SVector<f64, N>,
    h: f64,
    theta: f64,
) -> SVector<f64, N> {
    let (t2, t3) = (theta * theta, theta * theta * theta);
    let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    let h10 = (t3 - 2.0 * t2 + theta) * h;
    let h01 = -2.0 * t3 + 3.0 * t2;
    let h11 = (t3 - t2) * h;
    let mut out = SVector::<f64, N>::zeros();
    for i in 0..N {
        out[i] = h00 * s0[i] + h10 * f0[i] + h01 * s1[i] + h11 * f1[i];
    }
    out
}

/// The Illinois (modified regula falsi) root finder on a bracket `[a, b]` with `fa <= 0 <
/// fb`: the smallest bracket end `b` with `f(b) > 0` found once the bracket is narrower than
/// `tol` (s), i.e. a time at or just after the crossing (the side where the switch already
/// happened). `f` is one event-function evaluation per call. At most 200 iterations (the
/// bracket then is returned as it stands).
pub fn illinois(
    mut f: impl FnMut(f64) -> Result<f64, SimError>,
    mut a: f64,
    mut fa: f64,
    mut b: f64,
    mut fb: f64,
    tol: f64,
) -> Result<f64, SimError> {
    debug_assert!(fa <= 0.0 && fb > 0.0);
    // Which end was kept last (-1 a, +1 b, 0 none): a twice-kept end has its value halved.
    let mut side = 0i8;
    for _ in 0..200 {
        if b - a <= tol {
            break;
        }
        let mut t = (a * fb - b * fa) / (fb - fa);
        // Stay strictly inside, at least a quarter of the tolerance from either end.
        let guard = 0.25 * tol;
        if !(t > a + guard && t < b - guard) {
            t = 0.5 * (a + b);
        }
        let ft = f(t)?;
        if ft > 0.0 {
            b = t;
            fb = ft;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = t;
            fa = ft;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    Ok(b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    #[test]
    fn illinois_finds_roots_to_the_tolerance() {
        for (root, k) in [(0.3, 1.0), (1e-9, 3.0), (0.999_999, 0.2)] {
            let f = |t: f64| Ok(k * (t - root) + (t - root).powi(3));
            let (a, b) = (0.0, 1.0);
            let t = illinois(f, a, f(a).unwrap(), b, f(b).unwrap(), 1e-13).unwrap();
            assert!(t >= root && t - root <= 1e-13, "root {root}: {t}");
        }
        // A kink (the max of two functions) converges too.
        let f = |t: f64| Ok((t - 0.6).max(2.0 * (t - 0.55)));
        let t = illinois(f, 0.0, -0.6, 1.0, 0.9, 1e-12).unwrap();
        assert!((t - 0.55).abs() <= 1e-12, "{t}");
    }

    #[test]
    fn hermite_is_exact_for_cubics() {
        // x(t) = t^3 - 2 t + 1, x' = 3 t^2 - 2 on [0.5, 1.5].
        let x = |t: f64| Vector2::new(t * t * t - 2.0 * t + 1.0, 0.0);
        let d = |t: f64| Vector2::new(3.0 * t * t - 2.0, 0.0);
        let (t0, h) = (0.5, 1.0);
        for th in [0.0, 0.1, 0.37, 0.8, 1.0] {
            let v = hermite(&x(t0), &d(t0), &x(t0 + h), &d(t0 + h), h, th);
            assert!((v[0] - x(t0 + th * h)[0]).abs() < 1e-14);
        }
    }

    #[test]
    fn log_counts_and_keeps() {
        let mut log = EventLog::new(true);
        let e = Event {
            t_s: 1.5,
            kind: EventKind::RateEntered,
            channel: 2,
            direction: 1,
        };
        log.push(e);
        log.push(Event {
            kind: EventKind::RateLeft,
            ..e
        });
        assert_eq!(log.count(EventKind::RateEntered), 1);
        assert_eq!(log.total(), 2);
        assert_eq!(log.list.as_ref().unwrap().len(), 2);
        let mut counts_only = EventLog::new(false);
        counts_only.push(e);
        assert!(counts_only.list.is_none());
    }
}
