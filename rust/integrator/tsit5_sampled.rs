//! Sampled-data control under the adaptive integrator (docs/model.md section 15, the sample
//! instants as time events of [`super::tsit5_driver`]).
//!
//! The continuous part is the external loop of a [`SampledLoop`] (plant, held command,
//! actuation), integrated by Tsitouras 5(4). Each sample instant `t_j = j T_s` is a time
//! event: the step is cut to end on it, the discrete update of section 15 runs there (the
//! tracking context of the state at `t_j`, the command `c_j = kappa(ctx_j, xi_j)` written into
//! the held command, the controller's states `xi` integrated over the period with the context
//! held), and the integrator restarts from the new state (FSAL invalidated, the proposed step
//! kept). The recorded `tau` and `theta_est` are those of the last update, as with RK4.
//!
//! **The controller's states over a period** are integrated as under RK4, by `m` RK4 substeps
//! with the context held, here of `T_s / m`, `m = ceil(T_s / CONTROLLER_SUBSTEP_S)`
//! ([choice]: the adaptive run has no `dt`; a sampled RK4 run with `dt = T_s / m` has the same
//! discrete controller, so the two differ by the plant's integration only). Times in s.
//!
//! Not available here yet: sensors (their noise stream is indexed by the RK4 run's samples;
//! a `ConfigurationError` naming `sensors`).

use nalgebra::SVector;

use super::adaptive_config::AdaptiveConfig;
use super::loop_rhs::Ctx;
use super::tsit5::StepStats;
use super::tsit5_driver::{run_adaptive_events, TimeEvents};
use crate::actuation::Actuation;
use crate::control::{Command, Controller, External};
use crate::environment::Environment;
use crate::error::SimError;
use crate::reference::ReferenceGenerator;
use crate::scenario::Scenario;
use crate::simd::isa::Baseline;
use crate::simd::F4;
use crate::simulator::layout::{self, CONTROLLER, PLANT_N, Y};
use crate::simulator::sampled::{held_command, integrate_controller, SampledLoop};
use crate::simulator::{AdaptiveRunResult, ClosedLoop, Hook, Loop, Outputs, Record};
use crate::{Vec6, Vec8};

/// The longest RK4 substep of the controller's states over a sample period (s).
pub const CONTROLLER_SUBSTEP_S: f64 = 1e-3;

/// RK4 substeps of the controller's states over a period `ts` (s).
pub fn controller_substeps(ts: f64) -> usize {
    ((ts / CONTROLLER_SUBSTEP_S) * (1.0 - 1e-12))
        .ceil()
        .max(1.0) as usize
}

/// The sample instants of a sampled controller as time events.
struct Samples<'a, C> {
    controller: &'a C,
    ts: f64,
    /// Index of the next sample instant.
    next: u64,
    m: usize,
    xi: Vec<f64>,
    work: [Vec<f64>; 5],
    /// `(tau, theta_est)` of the last update.
    held: Option<(Vec6, Vec8)>,
}

impl<C: Controller> Samples<'_, C> {
    /// The update at `c.t_s` (sampled.rs, `SampledRun::update`, on the adaptive run's state).
    fn update<const M: usize, A: Actuation, E: Environment>(
        &mut self,
        held: &Loop<M, External, A, E>,
        c: &Ctx<Loop<M, External, A, E>, M>,
        s: &mut SVector<f64, M>,
        init: bool,
        refgen: Option<&ReferenceGenerator>,
    ) -> Result<(), SimError> {
        let ctx = held.context::<F4>(s, &c.xref, &c.env).0;
        if init {
            self.controller.initial_state(&ctx, &mut self.xi);
        }
        let o = self.controller.outputs(&ctx, &self.xi);
        let v = held_command(o.command, held.controller.output)?;
        s.as_mut_slice()[CONTROLLER..CONTROLLER + 6].copy_from_slice(v.as_slice());
        if let (true, Some(refgen)) = (init && A::N > 0, refgen) {
            // The physical actuators start at rest at the first command (stepped.rs,
            // `start_actuators`).
            let d = refgen.eval(c.t_s, c.xref.x_c[2])?;
            let out = held.outputs(c.t_s, s, &d)?;
            let y_air: Vec6 = s.fixed_rows::<6>(Y).into_owned();
            let at = layout::actuation(External::N);
            held.actuation.initial_state(
                &held.plant,
                &Command::Actuator(out.u_cmd),
                &y_air,
                &mut s.as_mut_slice()[at..at + A::N],
            )?;
        }
        let freeze = held.actuation.freezes_adaptation() && {
            let mut ds = SVector::<f64, M>::zeros();
            held.rhs::<Baseline>(c, s, &mut ds)?.any()
        };
        let h = self.ts / self.m as f64;
        integrate_controller(
            self.controller,
            &ctx,
            &mut self.xi,
            &mut self.work,
            h,
            self.m,
            freeze,
        );
        self.held = Some((o.tau, o.theta_est));
        Ok(())
    }
}

/// The time events of a sampled loop, with the reference for the actuators' start.
struct SampleEvents<'a, C> {
    smp: Samples<'a, C>,
    refgen: &'a ReferenceGenerator,
}

impl<const M: usize, C: Controller, A: Actuation, E: Environment>
    TimeEvents<M, Loop<M, External, A, E>> for SampleEvents<'_, C>
{
    fn start(
        &mut self,
        l: &Loop<M, External, A, E>,
        c: &Ctx<Loop<M, External, A, E>, M>,
        s: &mut SVector<f64, M>,
    ) -> Result<(), SimError> {
        self.smp.update(l, c, s, true, Some(self.refgen))?;
        self.smp.next = 1;
        Ok(())
    }
    #[inline(always)]
    fn next_s(&self) -> f64 {
        self.smp.next as f64 * self.smp.ts
    }
    fn apply(
        &mut self,
        l: &Loop<M, External, A, E>,
        c: &Ctx<Loop<M, External, A, E>, M>,
        s: &mut SVector<f64, M>,
    ) -> Result<(), SimError> {
        self.smp.update(l, c, s, false, None)?;
        self.smp.next += 1;
        Ok(())
    }
    #[inline(always)]
    fn patch(&self, out: &mut Outputs) {
        if let Some((tau, theta_est)) = self.smp.held {
            out.tau = tau;
            out.theta_est = theta_est;
        }
    }
}

/// An adaptive run of the sampled loop `l` (`atol_full` in its documented layout: plant, the
/// controller's states, the held command, the actuation's states).
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_adaptive_sampled<const M: usize, C, A, E>(
    l: &SampledLoop<M, C, A, E>,
    refgen: &ReferenceGenerator,
    scn: &Scenario,
    cfg: &AdaptiveConfig,
    n_rec: usize,
    atol_full: &[f64],
    chunk: usize,
    hook: Hook,
) -> AdaptiveRunResult
where
    C: Controller,
    A: Actuation,
    E: Environment,
{
    if scn.sensors.is_some() {
        return AdaptiveRunResult {
            record: Record::default(),
            error: Some(SimError::config(
                "sensors",
                "set",
                "sensors run with fixed-step RK4 only (their noise is indexed by its samples): use the RK4 integrator",
            )),
            stats: StepStats::default(),
            steps: Vec::new(),
            events: Default::default(),
        };
    }
    // The external loop's own layout: plant, held command, actuation.
    let mut atol = Vec::with_capacity(M);
    atol.extend_from_slice(&atol_full[..PLANT_N]);
    atol.extend_from_slice(&atol_full[PLANT_N + C::FULL_N..]);
    let m = controller_substeps(l.sample_period_s);
    let mut ev = SampleEvents {
        smp: Samples {
            controller: &l.controller,
            ts: l.sample_period_s,
            next: 0,
            m,
            xi: vec![0.0; C::N],
            work: Default::default(),
            held: None,
        },
        refgen,
    };
    debug_assert_eq!(ClosedLoop::full_index(&l.held, M - 1), M - 1);
    run_adaptive_events(
        &l.held, &mut ev, refgen, scn, cfg, n_rec, &atol, chunk, hook,
    )
}
