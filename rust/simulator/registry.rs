//! The registry: the one declaration of the controllers, actuations and environments the
//! simulator can run (the `registry!` invocation below, one line each).
//!
//! From it come:
//! * the state size of every combination (`12 + C::N + A::N`, a compile-time constant per
//!   loop, [`layout::n_states`]);
//! * the constructor from a [`Scenario`]: a match on the scenario's controller configuration,
//!   actuators and wind, whose patterns are the registry's. A configuration variant that is not
//!   registered leaves the match non-exhaustive: the crate does not compile;
//! * the run-time dispatch: every combination is a monomorphized, fully inlined
//!   [`Loop`], held behind [`AnyLoop`], so a run pays one virtual call and then runs the
//!   loop's own step loop.
//!
//! Adding a controller: its file in `rust/control/` (a type implementing
//! [`crate::control::Controller`]), its export in `rust/control/mod.rs`, its configuration
//! variant in [`crate::scenario::ControllerConfig`], and one line below. An actuation or an
//! environment: its type and one line below (its option in [`Scenario`] if it needs a new one).

use std::sync::Arc;

use super::sampled::SampledLoop;
use super::stepped::{AnyRun, Stepped};
use super::{layout, AdaptiveRunResult, Hook, Loop, Plant, RunConfig, RunResult};
use crate::actuation::{Actuation, Ideal, Physical};
use crate::control::{
    AdaptiveController, CeController, Controller, External, LqrController, OpenLoop, PidController,
};
use crate::environment::{Environment, StillAir, Wind};
use crate::error::SimError;
use crate::integrator::adaptive_config::AdaptiveConfig;
use crate::integrator::{rk4_driver, tsit5_driver};
use crate::reference::ReferenceGenerator;
use crate::scenario::{ControllerConfig, Scenario};

/// A closed loop behind one virtual call per run: what the simulator does with the
/// monomorphized loop the registry built. Implemented for every [`Loop`]; adding an
/// operation (another integrator's driver) is one method here.
pub trait AnyLoop: std::fmt::Debug + Send + Sync {
    /// Number of states in the documented layout.
    fn n_states(&self) -> usize;
    /// Natural magnitudes of the states in the documented layout
    /// ([`super::ClosedLoop::state_scales`]).
    fn state_scales(&self) -> Vec<f64>;
    /// A fixed-step RK4 run of `n_steps` steps ([`rk4_driver`]).
    #[allow(clippy::too_many_arguments)]
    fn run_fixed(
        &self,
        refgen: &ReferenceGenerator,
        scn: &Scenario,
        cfg: &RunConfig,
        n_steps: usize,
        chunk: usize,
        hook: Hook,
    ) -> RunResult;
    /// A stepped RK4 run ([`super::stepped`]) from the initial state at `t0_s`.
    fn start(
        self: Arc<Self>,
        refgen: &ReferenceGenerator,
        scn: &Scenario,
        t0_s: f64,
        dt_s: f64,
        record_every: usize,
    ) -> Result<Box<dyn AnyRun>, SimError>;
    /// The state after each of `n` RK4 steps of `dt_s` (documented layout).
    fn states_fixed(
        &self,
        refgen: &ReferenceGenerator,
        scn: &Scenario,
        dt_s: f64,
        n: usize,
        push: &mut dyn FnMut(Vec<f64>),
    ) -> Result<(), SimError>;
    /// An adaptive run of `n_rec` record intervals ([`tsit5_driver`]).
    #[allow(clippy::too_many_arguments)]
    fn run_adaptive(
        &self,
        refgen: &ReferenceGenerator,
        scn: &Scenario,
        cfg: &AdaptiveConfig,
        n_rec: usize,
        atol_full: &[f64],
        chunk: usize,
        hook: Hook,
    ) -> AdaptiveRunResult;
    /// The right-hand side at `t_s` and `state` (documented layout), the reference heading
    /// nearest `psi_hint_rad` ([`super::rhs_at`]).
    fn rhs(
        &self,
        refgen: &ReferenceGenerator,
        t_s: f64,
        psi_hint_rad: f64,
        state: &[f64],
    ) -> Result<Vec<f64>, SimError>;
}

impl<const N: usize, C, A, E> AnyLoop for Loop<N, C, A, E>
where
    C: Controller + 'static,
    A: Actuation + 'static,
    E: Environment + 'static,
    E::Stepper: Send + Sync,
{
    fn n_states(&self) -> usize {
        layout::PLANT_N + C::FULL_N + A::N
    }

    fn state_scales(&self) -> Vec<f64> {
        super::ClosedLoop::state_scales(self)
    }

    fn run_fixed(
        &self,
        refgen: &ReferenceGenerator,
        scn: &Scenario,
        cfg: &RunConfig,
        n_steps: usize,
        chunk: usize,
        hook: Hook,
    ) -> RunResult {
        rk4_driver::run_fixed(self, refgen, scn, cfg, n_steps, chunk, hook)
    }

    fn start(
        self: Arc<Self>,
        refgen: &ReferenceGenerator,
        scn: &Scenario,
        t0_s: f64,
        dt_s: f64,
        record_every: usize,
    ) -> Result<Box<dyn AnyRun>, SimError> {
        Ok(Box::new(Stepped::start(
            self,
            refgen,
            scn,
            t0_s,
            dt_s,
            record_every,
        )?))
    }

    fn states_fixed(
        &self,
        refgen: &ReferenceGenerator,
        scn: &Scenario,
        dt_s: f64,
        n: usize,
        push: &mut dyn FnMut(Vec<f64>),
    ) -> Result<(), SimError> {
        rk4_driver::states_fixed(self, refgen, scn, dt_s, n, push)
    }

    fn run_adaptive(
        &self,
        refgen: &ReferenceGenerator,
        scn: &Scenario,
        cfg: &AdaptiveConfig,
        n_rec: usize,
        atol_full: &[f64],
        chunk: usize,
        hook: Hook,
    ) -> AdaptiveRunResult {
        tsit5_driver::run_adaptive(self, refgen, scn, cfg, n_rec, atol_full, chunk, hook)
    }

    fn rhs(
        &self,
        refgen: &ReferenceGenerator,
        t_s: f64,
        psi_hint_rad: f64,
        state: &[f64],
    ) -> Result<Vec<f64>, SimError> {
        let n = AnyLoop::n_states(self);
        super::rhs_at::rhs_full(self, refgen, n, t_s, psi_hint_rad, state)
    }
}

/// States of the loop of controller `C` with actuation `A` (any environment).
pub const fn loop_n<C: Controller, A: Actuation>() -> usize {
    layout::n_states(C::N, A::N)
}

/// The registry's expansion. Each line is `Type: pattern => constructor; example: value,`:
/// the pattern is matched against the scenario's controller configuration (controllers), its
/// `actuators` (actuations) or its `wind` (environments); the constructor may use `$scn` and
/// the pattern's bindings; the example is a configuration the pattern matches (for the tests).
/// Generates `fn $build($scn, $plant)`, which builds the [`Loop`] of the three types with its
/// state count, and, for the tests, the registered examples.
macro_rules! registry {
    (
        fn $build:ident($scn:ident, $plant:ident);
        controllers { $($C:ty: $cpat:pat => $cnew:expr; example: $cex:expr,)* }
        actuations $acts:tt
        environments $envs:tt
    ) => {
        /// The closed loop of a validated scenario, as the registry declares it.
        pub(super) fn $build($scn: &Scenario, $plant: Plant) -> Result<Arc<dyn AnyLoop>, SimError> {
            match &$scn.controller {
                $($cpat => {
                    let c: $C = $cnew;
                    registry!(@actuation $scn, $plant, c, $C, $acts, $envs)
                })*
            }
        }

        /// Every registered controller: (type, example configuration, whether the pattern
        /// matches it, states in the documented layout).
        #[cfg(test)]
        #[allow(unused_variables, clippy::redundant_pattern_matching)]
        pub(super) fn registered_controllers() -> Vec<(&'static str, ControllerConfig, bool, usize)> {
            vec![$({
                let ex: ControllerConfig = $cex;
                let m = matches!(&ex, $cpat);
                (stringify!($C), ex, m, <$C as Controller>::FULL_N)
            }),*]
        }

        registry!(@examples $acts, $envs);
    };
    (@examples { $($A:ty: $apat:pat => $anew:expr; example: $aex:expr,)* },
        { $($E:ty: $epat:pat => $enew:expr; example: $eex:expr,)* }) => {
        /// Every registered actuation: (type, example, whether the pattern matches, states).
        #[cfg(test)]
        #[allow(unused_variables, clippy::redundant_pattern_matching)]
        pub(super) fn registered_actuations(
        ) -> Vec<(&'static str, Option<crate::actuation::Actuators>, bool, usize)> {
            vec![$({
                let ex: Option<crate::actuation::Actuators> = $aex;
                let m = matches!(&ex, $apat);
                (stringify!($A), ex, m, <$A as Actuation>::N)
            }),*]
        }

        /// Every registered environment: (type, example, whether the pattern matches).
        #[cfg(test)]
        #[allow(unused_variables, clippy::redundant_pattern_matching)]
        pub(super) fn registered_environments(
        ) -> Vec<(&'static str, Option<crate::environment::Wind>, bool)> {
            vec![$({
                let ex: Option<crate::environment::Wind> = $eex;
                let m = matches!(&ex, $epat);
                (stringify!($E), ex, m)
            }),*]
        }
    };
    (@actuation $scn:ident, $plant:ident, $c:ident, $C:ty,
        { $($A:ty: $apat:pat => $anew:expr; example: $aex:expr,)* }, $envs:tt) => {
        match &$scn.actuators {
            $($apat => {
                let a: $A = $anew;
                registry!(@environment $scn, $plant, $c, $C, a, $A, $envs)
            })*
        }
    };
    (@environment $scn:ident, $plant:ident, $c:ident, $C:ty, $a:ident, $A:ty,
        { $($E:ty: $epat:pat => $enew:expr; example: $eex:expr,)* }) => {
        match &$scn.wind {
            $($epat => {
                let e: $E = $enew;
                // Sampled-data control of a built-in controller: the external loop with the
                // controller as a discrete update (`sampled.rs`); an external command is
                // sampled by whoever gives it.
                let l: Arc<dyn AnyLoop> = match $scn.sample_period_s {
                    Some(ts) if !matches!($scn.controller, ControllerConfig::External { .. }) => {
                        Arc::new(SampledLoop::<{ loop_n::<External, $A>() }, $C, $A, $E>::new(
                            $plant, $c, $a, e, &$scn.controller, ts, $scn.theta_hat0,
                        ))
                    }
                    _ => Arc::new(Loop::<{ loop_n::<$C, $A>() }, $C, $A, $E>::new($plant, $c, $a, e)),
                };
                Ok(l)
            })*
        }
    };
}

registry! {
    fn build_loop(scn, plant);
    controllers {
        AdaptiveController: ControllerConfig::Adaptive(gains) => AdaptiveController {
            gains: *gains,
            theta_hat0: scn.theta_hat0,
        }; example: ControllerConfig::Adaptive(crate::control::AdaptiveGains::PAPER_A),
        PidController: ControllerConfig::Pid(gains) => PidController::new(*gains, scn.theta_hat0);
            example: ControllerConfig::Pid(crate::control::PidGains::paper(
                crate::control::PidMode::Acceleration,
            )),
        CeController: ControllerConfig::Ce(gains) => CeController::new(*gains, scn.theta_hat0)?;
            example: ControllerConfig::Ce(crate::control::CeGains::TUNED),
        OpenLoop: ControllerConfig::OpenLoop { u_trim } => OpenLoop {
            u_trim: *u_trim,
            theta_nom: scn.theta_hat0,
        }; example: ControllerConfig::OpenLoop { u_trim: crate::Vec6::zeros() },
        External: ControllerConfig::External { output, initial } => External {
            output: *output,
            initial: *initial,
            theta_nom: scn.theta_hat0,
        }; example: ControllerConfig::External {
            output: crate::control::ExternalOutput::Tau,
            initial: crate::Vec6::zeros(),
        },
        LqrController: ControllerConfig::Lqr(gains) => LqrController::new(*gains, scn.theta_hat0);
            example: ControllerConfig::Lqr(crate::control::LqrGains::zero()),
    }
    actuations {
        Ideal: None => Ideal; example: None,
        Physical: Some(model) => Physical { model: *model };
            example: Some(crate::actuation::Actuators::new(Default::default()).unwrap()),
    }
    environments {
        StillAir: None => StillAir; example: None,
        Wind: Some(wind) => wind.clone(); example: Some(
            Wind::new(&crate::environment::WindConfig {
                mean_m_s: crate::Vec3::new(2.0, 1.0, 0.0),
                ..Default::default()
            })
            .unwrap(),
        ),
    }
}

/// A loop with ideal actuators in still air (the paper's).
pub type IdealLoop<const N: usize, C> = Loop<N, C, Ideal, StillAir>;
/// States integrated by the adaptive loop (ideal actuators).
pub const ADAPTIVE_N: usize = loop_n::<AdaptiveController, Ideal>();
/// States of the PID loop (ideal actuators).
pub const PID_N: usize = loop_n::<PidController, Ideal>();
/// States of the certainty-equivalence loop (ideal actuators).
pub const CE_N: usize = loop_n::<CeController, Ideal>();
/// The paper's adaptive loop.
pub type AdaptiveLoop = IdealLoop<ADAPTIVE_N, AdaptiveController>;
/// The paper's PID loop.
pub type PidLoop = IdealLoop<PID_N, PidController>;
/// The certainty-equivalence loop.
pub type CeLoop = IdealLoop<CE_N, CeController>;
