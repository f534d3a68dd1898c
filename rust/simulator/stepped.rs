//! A run you can step, behind one virtual call per operation ([`AnyRun`]): built by the
//! registry's `AnyLoop::start` for the scenario's monomorphized loop, it holds the loop, the
//! reference, the scenario's limits and a [`RunState`]. [`AnyRun::advance_to`] takes the steps
//! to a time on the step grid (after writing an external controller's held command,
//! [`crate::control::External`]); [`AnyRun::measure`] gives the [`MEASUREMENT`] at the current
//! time; [`AnyRun::snapshot`] / [`AnyRun::restore`] copy the whole run state as bytes
//! ([`super::snapshot`]).
//!
//! A run that failed (divergence, a check) keeps its record and refuses to go on until a
//! snapshot is restored; a run stopped by Ctrl-C or a hook is consistent and may go on.

use std::sync::Arc;

use nalgebra::SVector;

use super::run_state::{HookClock, RunState};
use super::sampled::steps_per_sample;
use super::sensors::Sampler;
use super::snapshot::{self, Snapshot};
use super::{Hook, Record};
use crate::actuation::Actuation;
use crate::control::{Command, Controller, ExternalOutput};
use crate::dynamics::AirData;
use crate::environment::Environment;
use crate::error::SimError;
use crate::integrator::rk4_run::Rk4Pos;
use crate::reference::ReferenceGenerator;
use crate::scenario::{ControllerConfig, Limits, Scenario};
use crate::simd::F4;
use crate::simulator::layout::{self, CONTROLLER, X, Y};
use crate::simulator::{ClosedLoop, Loop, MAX_STEPS};
use crate::Vec6;

/// The measurement of a stepped run (name, numbers, unit), in the order of
/// [`AnyRun::measure`]'s numbers: the plant's state and air data, and the desired state of
/// docs/model.md section 4 at the same time.
pub const MEASUREMENT: &[(&str, usize, &str)] = &[
    ("t_s", 1, "s"),
    ("attitude_rad", 3, "rad (phi, theta, psi)"),
    ("position_m", 3, "m (NED)"),
    ("rates_rad_s", 3, "rad/s (p, q, r)"),
    ("velocity_m_s", 3, "m/s (ground-relative body u, v, w)"),
    (
        "air_velocity_m_s",
        3,
        "m/s (air-relative body u_r, v_r, w_r)",
    ),
    ("airspeed_m_s", 1, "m/s"),
    ("alpha_rad", 1, "rad"),
    ("beta_rad", 1, "rad"),
    ("desired_x", 6, "rad, m (x_c = [gamma_c; zeta_c])"),
    ("desired_y", 6, "rad/s, m/s (y_c = [omega_c; v_c])"),
    ("desired_xdot", 6, "rad/s, m/s (xdot_c)"),
    ("desired_xddot", 6, "rad/s^2, m/s^2 (xddot_c)"),
    ("desired_ydot", 6, "rad/s^2, m/s^2 (ydot_c)"),
];

/// Numbers of one measurement.
pub const MEASUREMENT_FLOATS: usize = {
    let mut n = 0;
    let mut i = 0;
    while i < MEASUREMENT.len() {
        n += MEASUREMENT[i].1;
        i += 1;
    }
    n
};

/// The actuators of `l` at rest at the command held in `pos` (given at the start, before any
/// step), as a continuous run starts them at the controller's first command (docs/model.md
/// section 10).
pub(crate) fn start_actuators<const N: usize, C: Controller, A: Actuation, E: Environment>(
    l: &Loop<N, C, A, E>,
    refgen: &ReferenceGenerator,
    pos: &mut Rk4Pos<N, Loop<N, C, A, E>>,
) -> Result<(), SimError> {
    if A::N == 0 {
        return Ok(());
    }
    let t = pos.time_of(pos.k);
    let d = refgen.eval(t, pos.c0.xref.x_c[2])?;
    let o = l.outputs(t, &pos.s, &d)?;
    let y_air: Vec6 = pos.s.fixed_rows::<6>(Y).into_owned();
    let at = layout::actuation(C::N);
    l.actuation.initial_state(
        &l.plant,
        &Command::Actuator(o.u_cmd),
        &y_air,
        &mut pos.s.as_mut_slice()[at..at + A::N],
    )
}

/// The [`MEASUREMENT`] of loop `l` at the position `pos`: the state, the ground-relative
/// velocity and the air data of the tracking context the loop itself evaluates there (the
/// step loop's environment stage; the record takes the exact one, equal to round-off).
pub(crate) fn measurement<const N: usize, C: Controller, A: Actuation, E: Environment>(
    l: &Loop<N, C, A, E>,
    refgen: &ReferenceGenerator,
    pos: &Rk4Pos<N, Loop<N, C, A, E>>,
) -> Result<Vec<f64>, SimError> {
    let (t, s) = (pos.time_of(pos.k), &pos.s);
    let d = refgen.eval(t, pos.c0.xref.x_c[2])?;
    let (ctx, y_air, _) = l.context::<F4>(s, &pos.c0.xref, &pos.c0.env);
    let ad = AirData::new(&y_air);
    let mut m = Vec::with_capacity(MEASUREMENT_FLOATS);
    m.push(t);
    m.extend_from_slice(&s.as_slice()[X..X + 6]);
    m.extend_from_slice(&ctx.y.as_slice()[0..6]);
    m.extend_from_slice(&y_air.as_slice()[3..6]);
    m.extend_from_slice(&[ad.speed_m_s, ad.alpha_rad(), ad.beta_rad()]);
    for v in [&d.x_c, &d.y_c, &d.xdot_c, &d.xddot_c, &d.ydot_c] {
        m.extend_from_slice(v.as_slice());
    }
    debug_assert_eq!(m.len(), MEASUREMENT_FLOATS);
    Ok(m)
}

/// A stepped fixed-step RK4 run (see the module documentation).
pub trait AnyRun: Send + Sync {
    /// Time of the state (s).
    fn t_s(&self) -> f64;
    /// Steps taken from t = 0.
    fn k(&self) -> usize;
    fn dt_s(&self) -> f64;
    /// Steps between two recorded samples.
    fn record_every(&self) -> usize;
    /// The external controller's output, if the scenario's controller is external.
    fn external(&self) -> Option<ExternalOutput>;
    /// Integrate to `t_s` (a whole number of steps, not before the current time); an external
    /// controller's `command` (6 finite numbers) is written first and held. `hook(k, n_to)`
    /// is called every `chunk` steps.
    fn advance_to(
        &mut self,
        t_s: f64,
        command: Option<&[f64]>,
        chunk: usize,
        hook: Hook,
    ) -> Result<(), SimError>;
    /// The [`MEASUREMENT`] at the current time.
    fn measure(&self) -> Result<Vec<f64>, SimError>;
    /// The samples recorded so far (with a sample waiting for the command at the current
    /// time taken with the command held now).
    fn record(&self) -> Result<Record, SimError>;
    /// The state in the documented layout.
    fn state(&self) -> Vec<f64>;
    /// What stopped the run, if it failed.
    fn failure(&self) -> Option<&SimError>;
    /// The whole run state as bytes ([`super::snapshot`]).
    fn snapshot(&self) -> Result<Vec<u8>, SimError>;
    /// Continue from a snapshot of a run of the same scenario.
    fn restore(&mut self, bytes: &[u8]) -> Result<(), SimError>;
}

/// The stepped run of loop `Loop<N, C, A, E>`.
pub(crate) struct Stepped<const N: usize, C: Controller, A: Actuation, E: Environment> {
    l: Arc<Loop<N, C, A, E>>,
    refgen: ReferenceGenerator,
    limits: Limits,
    fingerprint: u64,
    external: Option<ExternalOutput>,
    st: RunState<N, Loop<N, C, A, E>>,
    /// The sensors at the sample instants, if the scenario has them.
    sampling: Option<Sampling>,
    failure: Option<SimError>,
}

/// The sensors of an external controller's run: sampled every `m` steps.
#[derive(Clone)]
struct Sampling {
    m: usize,
    next_sample: usize,
    sampler: Sampler,
}

/// The step of `t_s` on the grid of `dt_s`, or an error naming `t_s`.
pub fn grid_step(t_s: f64, dt_s: f64) -> Result<usize, SimError> {
    if !t_s.is_finite() || t_s < 0.0 {
        return Err(SimError::config("t_s", t_s, "must be finite and >= 0"));
    }
    let n = (t_s / dt_s).round();
    if n > MAX_STEPS as f64 {
        return Err(SimError::config(
            "t_s",
            t_s,
            format!("t_s / dt_s = {n:e} steps exceeds the limit {MAX_STEPS:e}"),
        ));
    }
    if (n * dt_s - t_s).abs() > 1e-9 * t_s.max(dt_s) {
        return Err(SimError::config(
            "t_s",
            t_s,
            format!(
                "must be on the step grid k dt_s, dt_s = {dt_s} s (nearest: {} s)",
                n * dt_s
            ),
        ));
    }
    Ok(n as usize)
}

/// The step of a run's start `t0_s` (on the grid of `dt_s`), the arguments checked.
pub(crate) fn start_step(t0_s: f64, dt_s: f64, record_every: usize) -> Result<usize, SimError> {
    if !dt_s.is_finite() || dt_s <= 0.0 {
        return Err(SimError::config("dt_s", dt_s, "must be finite and > 0"));
    }
    if record_every < 1 {
        return Err(SimError::config(
            "record_every",
            record_every,
            "must be >= 1",
        ));
    }
    grid_step(t0_s, dt_s).map_err(|e| match e {
        SimError::Config { value, reason, .. } => SimError::Config {
            param: "t0_s".into(),
            value,
            reason,
        },
        e => e,
    })
}

/// A failed run does not go on; a built-in controller takes no command.
pub(crate) fn check_advance(
    failure: Option<&SimError>,
    t: f64,
    _t_s: f64,
    command: Option<&[f64]>,
) -> Result<(), SimError> {
    if let Some(e) = failure {
        return Err(SimError::config(
            "run",
            format!("stopped at t = {t} s"),
            format!("the run failed ({e}); restore a snapshot to go on"),
        ));
    }
    if let Some(cmd) = command {
        return Err(SimError::config(
            "command",
            format!("{cmd:?}"),
            format!("the scenario's controller is built in: advance(t_s) takes no command (at t = {t} s); use st.External for a command from outside"),
        ));
    }
    Ok(())
}

/// The error of an `advance` to `t_s` before the run's time `t`.
pub(crate) fn backwards(t_s: f64, t: f64) -> SimError {
    SimError::config(
        "t_s",
        t_s,
        format!(
            "is before the run's time t = {t} s: a run does not go backwards (restore a snapshot)"
        ),
    )
}

/// A failed run has no state to snapshot.
pub(crate) fn check_snapshot(failure: Option<&SimError>, t: f64) -> Result<(), SimError> {
    match failure {
        Some(e) => Err(SimError::config(
            "run",
            format!("stopped at t = {t} s"),
            format!("the run failed ({e}): there is no state to snapshot"),
        )),
        None => Ok(()),
    }
}

impl<const N: usize, C: Controller, A: Actuation, E: Environment> Stepped<N, C, A, E>
where
    E::Stepper: Send + Sync,
{
    /// The run of `l` from the scenario's initial state at `t0_s` (on the grid of `dt_s`).
    pub fn start(
        l: Arc<Loop<N, C, A, E>>,
        refgen: &ReferenceGenerator,
        scn: &Scenario,
        t0_s: f64,
        dt_s: f64,
        record_every: usize,
    ) -> Result<Self, SimError> {
        let k0 = start_step(t0_s, dt_s, record_every)?;
        let external = match scn.controller {
            ControllerConfig::External { output, .. } => Some(output),
            _ => None,
        };
        let defer = external.is_some();
        let st = RunState::start(&*l, refgen, scn, dt_s, record_every, k0, 1, defer)?;
        let sampling = match (&scn.sensors, scn.sample_period_s) {
            (Some(s), Some(ts)) => Some(Sampling {
                m: steps_per_sample(ts, dt_s)?,
                next_sample: k0,
                sampler: Sampler::new(s.clone()),
            }),
            _ => None,
        };
        let mut run = Stepped {
            l,
            refgen: refgen.clone(),
            limits: scn.limits,
            fingerprint: snapshot::fingerprint(scn),
            external,
            st,
            sampling,
            failure: None,
        };
        run.sample()?;
        Ok(run)
    }

    /// The sensors' sample at the current step, if it is a sample instant.
    fn sample(&mut self) -> Result<(), SimError> {
        if let Some(smp) = &mut self.sampling {
            if self.st.pos.k == smp.next_sample {
                smp.sampler
                    .sample(measurement(&*self.l, &self.refgen, &self.st.pos)?);
                smp.next_sample += smp.m;
            }
        }
        Ok(())
    }

    /// Take the steps to `n_to`, stopping at the sensors' sample instants.
    fn advance_steps(
        &mut self,
        n_to: usize,
        clock: &mut HookClock,
        hook: Hook,
    ) -> Result<(), SimError> {
        loop {
            let seg = match &self.sampling {
                Some(smp) => smp.next_sample.min(n_to),
                None => n_to,
            };
            self.st
                .advance(&*self.l, &self.refgen, &self.limits, seg, clock, &mut *hook)?;
            self.sample()?;
            if self.st.pos.k >= n_to {
                return Ok(());
            }
        }
    }

    /// Write the held command (checked) at the current time.
    fn hold(&mut self, cmd: &[f64]) -> Result<(), SimError> {
        let t = self.st.t_s();
        let Some(out) = self.external else {
            return check_advance(None, t, t, Some(cmd));
        };
        if cmd.len() != 6 {
            return Err(SimError::config(
                "command",
                format!("{} numbers", cmd.len()),
                format!(
                    "must be 6 numbers ({}) at t = {t} s",
                    match out {
                        ExternalOutput::Tau => "the wrench tau, N m and N",
                        ExternalOutput::U => "the input vector u, N and rad",
                        ExternalOutput::Actuators =>
                            "[F_1, F_2, mu_1, mu_2, delta_R, delta_E], N and rad",
                    }
                ),
            ));
        }
        for (i, v) in cmd.iter().enumerate() {
            if !v.is_finite() {
                return Err(SimError::config(
                    format!("command[{i}]"),
                    *v,
                    format!("must be finite (the command at t = {t} s)"),
                ));
            }
        }
        let s = self.st.pos.s.as_mut_slice();
        s[CONTROLLER..CONTROLLER + 6].copy_from_slice(cmd);
        if self.st.pos.k == self.st.pos.k_start && self.st.pending {
            start_actuators(&self.l, &self.refgen, &mut self.st.pos)?;
        }
        Ok(())
    }
}

impl<const N: usize, C, A, E> AnyRun for Stepped<N, C, A, E>
where
    C: Controller + 'static,
    A: Actuation + 'static,
    E: Environment + 'static,
    E::Stepper: Send + Sync,
{
    fn t_s(&self) -> f64 {
        self.st.t_s()
    }

    fn k(&self) -> usize {
        self.st.pos.k
    }

    fn dt_s(&self) -> f64 {
        self.st.pos.dt_s
    }

    fn record_every(&self) -> usize {
        self.st.record_every
    }

    fn external(&self) -> Option<ExternalOutput> {
        self.external
    }

    fn advance_to(
        &mut self,
        t_s: f64,
        command: Option<&[f64]>,
        chunk: usize,
        hook: Hook,
    ) -> Result<(), SimError> {
        check_advance(self.failure.as_ref(), self.st.t_s(), t_s, None)?;
        let n_to = grid_step(t_s, self.st.pos.dt_s)?;
        if n_to < self.st.pos.k {
            return Err(backwards(t_s, self.st.t_s()));
        }
        if let Some(cmd) = command {
            self.hold(cmd)?;
        }
        self.st.flush(&*self.l, &self.refgen)?;
        let mut clock = HookClock::new(self.st.pos.k, chunk, n_to);
        let res = self.advance_steps(n_to, &mut clock, hook);
        if let Err(e) = &res {
            if !matches!(e, SimError::Interrupted { .. }) {
                self.failure = Some(e.clone());
            }
        }
        res
    }

    fn measure(&self) -> Result<Vec<f64>, SimError> {
        match &self.sampling {
            // the sensors' measurement of the last sample instant
            Some(smp) => Ok(smp.sampler.held.clone()),
            None => measurement(&*self.l, &self.refgen, &self.st.pos),
        }
    }

    fn record(&self) -> Result<Record, SimError> {
        self.st.record_now(&*self.l, &self.refgen)
    }

    fn state(&self) -> Vec<f64> {
        self.l.full_state(&self.st.pos.s)
    }

    fn failure(&self) -> Option<&SimError> {
        self.failure.as_ref()
    }

    fn snapshot(&self) -> Result<Vec<u8>, SimError> {
        check_snapshot(self.failure.as_ref(), self.st.t_s())?;
        let p = &self.st.pos;
        Ok(snapshot::encode(&Snapshot {
            fingerprint: self.fingerprint,
            n_states: N,
            dt_s: p.dt_s,
            k_start: p.k_start,
            k: p.k,
            record_every: self.st.record_every,
            next_record: self.st.next_record,
            pending: self.st.pending,
            state: p.s.as_slice().to_vec(),
            xref: p.c0.xref,
            extra: match &self.sampling {
                Some(smp) => {
                    let mut v = vec![smp.next_sample as f64];
                    v.extend(smp.sampler.to_numbers());
                    v
                }
                None => Vec::new(),
            },
            record: self.st.record.clone(),
        }))
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<(), SimError> {
        let snap = snapshot::decode(bytes, self.fingerprint, N)?;
        let mut sampling = self.sampling.clone();
        let ok = match &mut sampling {
            Some(smp) => {
                !snap.extra.is_empty() && {
                    smp.next_sample = snap.extra[0] as usize;
                    smp.sampler.restore(&snap.extra[1..])
                }
            }
            None => snap.extra.is_empty(),
        };
        if !ok {
            return Err(SimError::config(
                "snapshot",
                "bytes",
                "is not a snapshot of a run of this loop (its sensors' part does not match)",
            ));
        }
        let s = SVector::<f64, N>::from_column_slice(&snap.state);
        let pos = Rk4Pos::resume(&*self.l, snap.dt_s, snap.k_start, snap.k, s, snap.xref)?;
        self.st = RunState {
            pos,
            record: snap.record,
            record_every: snap.record_every,
            next_record: snap.next_record,
            defer: self.st.defer,
            pending: snap.pending && self.st.defer,
            patch: None,
        };
        self.sampling = sampling;
        self.failure = None;
        Ok(())
    }
}
