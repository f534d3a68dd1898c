//! The integrators and their drivers.
//!
//! * [`Rhs`], [`RhsInfo`], [`StageRhs`] (this file): what an integrator asks of a right-hand
//!   side. The right-hand side takes a per-stage context (for the closed loop: the stage
//!   time, the reference and the environment's time part at that time);
//! * [`rk4`]: classic fixed-step fourth-order Runge-Kutta, one step;
//! * [`tsit5`]: the adaptive alternative: the Tsitouras 5(4) embedded pair with error control
//!   and dense output, which builds its own stage contexts through [`StageRhs`];
//! * the closed loop's drivers: [`loop_rhs`] (the closed loop as a right-hand side, one
//!   out-of-line copy per instruction-set build), [`rk4_run`] (the one fixed-step step loop,
//!   as one kernel per build, over a resumable position), [`rk4_driver`] (the whole fixed-step
//!   run from t = 0 on it: recording, hooks) and [`tsit5_driver`] (the adaptive run,
//!   configured by [`adaptive_config`]).
//!
//! Adding an integrator: its step in a file here (on [`Rhs`] or [`StageRhs`]), its driver next
//! to [`rk4_driver`] / [`tsit5_driver`] (the step loop over a [`crate::simulator::ClosedLoop`]
//! as a `Kernel` of `crate::simd::isa`), and one method on the registry's
//! `AnyLoop` (`rust/simulator/registry.rs`) that calls the driver.

pub mod adaptive_config;
pub mod events;
pub mod loop_rhs;
pub mod rk4;
pub mod rk4_driver;
pub mod rk4_events;
pub mod rk4_run;
pub mod tsit5;
pub mod tsit5_driver;
pub mod tsit5_events;
pub mod tsit5_sampled;

use nalgebra::SVector;

pub use rk4::{rk4_step, rk4_step_from, rk4_step_info, Rk4Work};

/// A right-hand side `x' = f(ctx, x)` that writes the derivative into `out`.
///
/// A trait rather than a closure so that the implementation can be `#[inline(always)]`:
/// a closure is a function of its own, compiled for the baseline instruction set even when it
/// is called from an AVX2 function, and the simulator's AVX2 build needs the whole right-hand
/// side inlined into it.
pub trait Rhs<const N: usize> {
    type Ctx;
    type Error;
    fn eval(
        &self,
        ctx: &Self::Ctx,
        x: &SVector<f64, N>,
        out: &mut SVector<f64, N>,
    ) -> Result<(), Self::Error>;
}

/// A right-hand side that also reports something about its evaluation (for the closed loop:
/// which actuators are at a limit). [`rk4_step_info`] returns what the first stage (at the
/// start of the step) reported.
pub trait RhsInfo<const N: usize>: Rhs<N> {
    type Info;
    fn eval_info(
        &self,
        ctx: &Self::Ctx,
        x: &SVector<f64, N>,
        out: &mut SVector<f64, N>,
    ) -> Result<Self::Info, Self::Error>;
}

/// A right-hand side whose context can be built for any time: what an adaptive integrator
/// needs, since its stage times `t + c_i h` change with the step size. `near` is a context of
/// the same step (at `t`), from which the implementation may take continuity hints (for the
/// closed loop: the 2 pi branch of the reference's psi_c). RK4 does not use this trait.
pub trait StageRhs<const N: usize>: Rhs<N> {
    fn context_at(&self, t_s: f64, near: &Self::Ctx) -> Result<Self::Ctx, Self::Error>;
    /// Two contexts at once (the closed loop evaluates a pair of reference times in one pass);
    /// by default two calls of [`StageRhs::context_at`].
    fn context_pair(
        &self,
        t_a_s: f64,
        t_b_s: f64,
        near: &Self::Ctx,
    ) -> Result<(Self::Ctx, Self::Ctx), Self::Error> {
        Ok((self.context_at(t_a_s, near)?, self.context_at(t_b_s, near)?))
    }
    /// The evaluation of a step's last (FSAL) stage, where a right-hand side with state
    /// events also takes its event functions (`tsit5_events.rs`); by default [`Rhs::eval`].
    #[inline(always)]
    fn eval_fsal(
        &self,
        ctx: &Self::Ctx,
        x: &SVector<f64, N>,
        out: &mut SVector<f64, N>,
    ) -> Result<(), Self::Error> {
        self.eval(ctx, x, out)
    }
}
