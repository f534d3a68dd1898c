//! The fixed-step RK4 step loop of a closed loop whose actuation has switches
//! ([`Actuation::HAS_EVENTS`]): steps on the grid `t_k = k dt_s` with the actuation's mode
//! held, the switches located and stepped to (docs/model.md section 19).
//!
//! Per grid step, with the mode `m` of the step's start held: the RK4 step from the first
//! stage `f_k` (the previous step's end evaluation), then the right-hand side at the end
//! state with `m` and its event functions `g` (this is the next step's first stage: no extra
//! evaluation when nothing switches). If a component of `g` disagrees with `m`
//! ([`events::pending`]), the earliest crossing `t*` is located on the step's cubic Hermite
//! interpolant ([`events::illinois`], to `EVENT_TIME_RTOL max(1, t)`), the step is redone as
//! an exact RK4 sub-step `t_k -> t*` in `m`, the crossed components switch (and any others
//! that are then due at once, [`Actuation::reconcile`]), and a sub-step `t* -> t_k+1` in the
//! new mode follows (which may hold another event: the same again). Off-grid stage contexts
//! take the reference and the environment's `stage_at(t)` directly; the grid's own come from
//! the stepper as without events. Bookkeeping-only sign changes (the vectoring error through
//! 0) update the mode at the step's end, without location. More than
//! [`events::MAX_EVENTS_PER_STEP`] events in one grid step stop the run (chattering).

use nalgebra::SVector;

use super::events::{self, hermite, illinois, pending, phi_max, EventLog};
use super::loop_rhs::{Ctx, Guards, HeldRhs, Mode};
use super::rk4_run::OnStep;
use crate::actuation::{Actuation, Event, EventKind, Flags, CHANNEL_NAMES};
use crate::environment::Environment;
use crate::error::SimError;
use crate::integrator::{rk4_step_from, RhsInfo, Rk4Work};
use crate::reference::ReferenceGenerator;
use crate::scenario::Limits;
use crate::simd::isa::Isa;
use crate::simulator::checks::{check_heading, check_state};
use crate::simulator::{ClosedLoop, StageCtx};

/// The mode the run carries, and whether it is set (a fresh run sets it at its first step
/// from the signs of the event functions).
pub(crate) struct ModeState<const N: usize, L: ClosedLoop<N>> {
    pub mode: Mode<L, N>,
    pub ready: bool,
    pub log: EventLog,
}

impl<const N: usize, L: ClosedLoop<N>> ModeState<N, L> {
    pub fn new() -> Self {
        ModeState {
            mode: Mode::<L, N>::default(),
            ready: false,
            log: EventLog::new(true),
        }
    }
}

/// The stage context at any time `t` (s): the reference and the environment evaluated there
/// directly (`psi_hint` the heading of a nearby context, for the 2 pi branch).
#[inline]
fn ctx_at<const N: usize, L: ClosedLoop<N>>(
    l: &L,
    refgen: &ReferenceGenerator,
    t: f64,
    psi_hint: f64,
) -> Result<Ctx<L, N>, SimError> {
    Ok(StageCtx {
        t_s: t,
        xref: refgen.eval_x(t, psi_hint)?,
        env: l.environment().stage_at(t),
    })
}

/// One end of a (sub-)step: time, context, state, derivative, event functions, flags.
struct End<const N: usize, L: ClosedLoop<N>> {
    c: Ctx<L, N>,
    s: SVector<f64, N>,
    f: SVector<f64, N>,
    g: Guards<L, N>,
    flags: Flags,
}

impl<const N: usize, L: ClosedLoop<N>> Clone for End<N, L> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<const N: usize, L: ClosedLoop<N>> Copy for End<N, L> {}

/// The first stage at `(c0, s)` in the carried mode, the mode first set and made to agree
/// with the state (a state set from outside: a fresh start, a new sampled command).
fn first_stage<const N: usize, L: ClosedLoop<N>, I: Isa>(
    l: &L,
    isa: I,
    c0: &Ctx<L, N>,
    s: &SVector<f64, N>,
    ms: &mut ModeState<N, L>,
) -> Result<End<N, L>, SimError> {
    let act = l.actuation();
    let mut f = SVector::zeros();
    if !ms.ready {
        let (_, g) = HeldRhs(l, isa, Mode::<L, N>::default()).eval_info(c0, s, &mut f)?;
        ms.mode = act.mode_from(&g);
        ms.ready = true;
    }
    let (mut flags, mut g) = HeldRhs(l, isa, ms.mode).eval_info(c0, s, &mut f)?;
    let t = c0.t_s;
    for _ in 0..4 {
        let before = ms.mode;
        let log = &mut ms.log;
        let m = act.reconcile(&before, &g, 0, &mut |kind, channel, direction| {
            log.push(Event {
                t_s: t,
                kind,
                channel,
                direction,
            })
        });
        if m == before {
            break;
        }
        log_freeze(act, &before, &m, t, &mut ms.log);
        ms.mode = m;
        (flags, g) = HeldRhs(l, isa, m).eval_info(c0, s, &mut f)?;
    }
    Ok(End {
        c: *c0,
        s: *s,
        f,
        g,
        flags,
    })
}

/// Log a freeze toggle between two modes.
fn log_freeze<A: Actuation>(act: &A, a: &A::Mode, b: &A::Mode, t_s: f64, log: &mut EventLog) {
    let (fa, fb) = (act.frozen_in(a), act.frozen_in(b));
    if fa != fb {
        log.push(Event {
            t_s,
            kind: if fb {
                EventKind::FreezeOn
            } else {
                EventKind::FreezeOff
            },
            channel: 6,
            direction: 0,
        });
    }
}

/// The steps `k -> n_to` with events (see the module documentation).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn loop_steps_events<const N: usize, L: ClosedLoop<N>, I: Isa>(
    l: &L,
    refgen: &ReferenceGenerator,
    lim: &Limits,
    isa: I,
    stepper: &mut <L::Env as Environment>::Stepper,
    dt: f64,
    n_to: usize,
    s: &mut SVector<f64, N>,
    c0: &mut Ctx<L, N>,
    k: &mut usize,
    ms: &mut ModeState<N, L>,
    work: &mut Rk4Work<N>,
    on_step: &mut OnStep<N>,
) -> Result<(), SimError> {
    if *k >= n_to {
        return Ok(());
    }
    let act = l.actuation();
    let env = l.environment();
    let mut a = first_stage(l, isa, c0, s, ms)?;
    while *k < n_to {
        let t_next = (*k + 1) as f64 * dt;
        let (e_half, e1) = env.advance(stepper, *k);
        let t_half = c0.t_s + 0.5 * dt;
        let (x_half, x1) = refgen.eval_x2_on(isa, t_half, t_next, c0.xref.x_c[2])?;
        let c_half = StageCtx {
            t_s: t_half,
            xref: x_half,
            env: e_half,
        };
        let c1 = StageCtx {
            t_s: t_next,
            xref: x1,
            env: e1,
        };
        let rhs = HeldRhs(l, isa, ms.mode);
        let mut x = a.s;
        rk4_step_from(&rhs, &mut x, dt, &a.f, &c_half, &c1, work)?;
        let mut f1 = SVector::zeros();
        let (flags1, g1) = rhs.eval_info(&c1, &x, &mut f1)?;
        let mut b = End {
            c: c1,
            s: x,
            f: f1,
            g: g1,
            flags: flags1,
        };
        if pending(act, &ms.mode, &b.g) != 0 {
            b = events_in_step(l, refgen, isa, ms, a, b, work)?;
        }
        ms.mode = act.settle(&ms.mode, &b.g);
        *s = b.s;
        check_state(l, t_next, s, &c1.xref, lim)?;
        check_heading(t_next, c0.xref.x_c[2], c1.xref.x_c[2])?;
        *k += 1;
        *c0 = c1;
        on_step(*k, t_next, s, &c1.xref, a.flags)?;
        a = b;
    }
    Ok(())
}

/// The grid step from `a` whose end `b` (in the mode held) crossed switches, redone in
/// sub-steps at the located events; returns the end in the final mode.
fn events_in_step<const N: usize, L: ClosedLoop<N>, I: Isa>(
    l: &L,
    refgen: &ReferenceGenerator,
    isa: I,
    ms: &mut ModeState<N, L>,
    mut a: End<N, L>,
    mut b: End<N, L>,
    work: &mut Rk4Work<N>,
) -> Result<End<N, L>, SimError> {
    let act = l.actuation();
    let tb = b.c.t_s;
    let tol = events::EVENT_TIME_RTOL * tb.abs().max(1.0);
    let mut n_events = 0usize;
    loop {
        let bits = pending(act, &ms.mode, &b.g);
        if bits == 0 {
            return Ok(b);
        }
        let m = ms.mode;
        let rhs = HeldRhs(l, isa, m);
        let (ta, h) = (a.c.t_s, tb - a.c.t_s);
        let hint = a.c.xref.x_c[2];
        // Locate the earliest crossing on the interpolant.
        let phi_a = phi_max(act, &m, &a.g, bits).min(0.0);
        let phi_b = phi_max(act, &m, &b.g, bits);
        let mut scratch = SVector::zeros();
        let (mut t_hit, mut g_hit) = (tb, b.g);
        let t_star = if h > tol {
            illinois(
                |t| {
                    let st = hermite(&a.s, &a.f, &b.s, &b.f, h, (t - ta) / h);
                    let c = ctx_at(l, refgen, t, hint)?;
                    let (_, g) = rhs.eval_info(&c, &st, &mut scratch)?;
                    let p = phi_max(act, &m, &g, bits);
                    if p > 0.0 && t < t_hit {
                        (t_hit, g_hit) = (t, g);
                    }
                    Ok(p)
                },
                ta,
                phi_a,
                tb,
                phi_b,
                tol,
            )?
        } else {
            tb
        };
        let g_cross = if t_star == t_hit { g_hit } else { b.g };
        let mut crossed = 0u64;
        for (i, &gi) in g_cross.as_ref().iter().enumerate() {
            if bits & (1 << i) != 0 && -act.expected(&m, i) * gi > 0.0 {
                crossed |= 1 << i;
            }
        }
        if crossed == 0 {
            crossed = bits;
        }
        // The exact sub-step to the crossing, in the mode held.
        let mut e = if t_star < tb {
            let c_star = ctx_at(l, refgen, t_star, hint)?;
            let c_mid = ctx_at(l, refgen, ta + 0.5 * (t_star - ta), hint)?;
            let mut x = a.s;
            rk4_step_from(&rhs, &mut x, t_star - ta, &a.f, &c_mid, &c_star, work)?;
            End {
                c: c_star,
                s: x,
                ..b
            }
        } else {
            b
        };
        // Switch the crossed components, then any others due at once.
        let mut new = m;
        let mut last_channel = 0u8;
        for i in 0..64 {
            if crossed & (1 << i) != 0 {
                if let Some((m2, kind, channel, direction)) = act.switch(&new, i, &g_cross) {
                    new = m2;
                    last_channel = channel;
                    n_events += 1;
                    ms.log.push(Event {
                        t_s: t_star,
                        kind,
                        channel,
                        direction,
                    });
                }
            }
        }
        (e.flags, e.g) = HeldRhs(l, isa, new).eval_info(&e.c, &e.s, &mut e.f)?;
        for _ in 0..4 {
            let log = &mut ms.log;
            let mut n = 0usize;
            let m2 = act.reconcile(&new, &e.g, crossed, &mut |kind, channel, direction| {
                n += 1;
                log.push(Event {
                    t_s: t_star,
                    kind,
                    channel,
                    direction,
                })
            });
            n_events += n;
            if m2 == new {
                break;
            }
            new = m2;
            (e.flags, e.g) = HeldRhs(l, isa, new).eval_info(&e.c, &e.s, &mut e.f)?;
        }
        log_freeze(act, &m, &new, t_star, &mut ms.log);
        ms.mode = new;
        if n_events > events::MAX_EVENTS_PER_STEP {
            let channel = CHANNEL_NAMES
                .get(usize::from(last_channel))
                .unwrap_or(&"freeze");
            return Err(SimError::Diverged {
                t_s: t_star,
                state: format!(
                    "actuator switches within one step (chattering, last at channel {channel})"
                ),
                value: n_events as f64,
                limit: events::MAX_EVENTS_PER_STEP as f64,
            });
        }
        if t_star >= tb {
            return Ok(e);
        }
        // The rest of the grid step in the new mode, ending on the grid's own context.
        let c_mid = ctx_at(l, refgen, t_star + 0.5 * (tb - t_star), hint)?;
        let rest = HeldRhs(l, isa, new);
        let mut x = e.s;
        rk4_step_from(&rest, &mut x, tb - t_star, &e.f, &c_mid, &b.c, work)?;
        let c_b = b.c;
        let mut f = SVector::zeros();
        let (flags, g) = rest.eval_info(&c_b, &x, &mut f)?;
        a = e;
        b = End {
            c: c_b,
            s: x,
            f,
            g,
            flags,
        };
    }
}
