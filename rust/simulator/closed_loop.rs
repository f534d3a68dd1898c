//! The closed loop: plant + controller + actuation + environment, one generic type ([`Loop`])
//! for every combination, integrated by the step loop through [`ClosedLoop`].
//!
//! State layout: [`crate::simulator::layout`] (plant 12, then the controller's states, then the
//! actuation's). The adaptive loop integrates 68 numbers (its `Yf` in the compact [`Reg`] form,
//! whose 12 structurally zero entries are not integrated); [`ClosedLoop::full_state`] gives the
//! documented 80-number layout (`Yf` as a full 6x8 matrix, column-major).
//!
//! Per right-hand-side evaluation the plant's terms (kinematics, `T(gamma, y)`) and the
//! tracking errors are computed once and shared by controller, actuation and plant, all in one
//! function ([`ClosedLoop::rhs_with`]) of which each instruction-set build has its own
//! out-of-line copy ([`crate::integrator::loop_rhs`]). With still air and ideal actuators the extra
//! seams compile to nothing.
//!
//! [`Reg`]: crate::dynamics::Reg

use nalgebra::SVector;

use crate::actuation::{Actuation, Flags};
use crate::control::{Controller, TrackingContext};
use crate::dynamics::{AirData, Plant, PlantTerms};
use crate::environment::Environment;
use crate::error::SimError;
use crate::integrator::loop_rhs::Build;
use crate::kinematics::Kinematics;
use crate::reference::{Desired, XRef};
use crate::simd::{Lane4, F4};
use crate::simulator::layout::{self, CONTROLLER, PLANT_N, X, Y};
use crate::{Vec3, Vec6, Vec8};

/// Signals recorded alongside the state.
#[derive(Debug, Clone, Copy)]
pub struct Outputs {
    /// Ground-relative body velocity `[omega; v]` (the navigation output; with wind the state
    /// holds the air-relative one).
    pub y: Vec6,
    pub z1: Vec6,
    pub z2: Vec6,
    /// Applied input vector u.
    pub u: Vec6,
    /// Commanded input vector (equal to `u` with ideal actuators).
    pub u_cmd: Vec6,
    /// The controller's own output ([`crate::control::ControlOutputs::tau`]).
    pub tau: Vec6,
    pub theta_est: Vec8,
    /// Commanded and applied physical actuators `[F_1, F_2, mu_1, mu_2, delta_R, delta_E]`.
    pub actuators_cmd: Vec6,
    pub actuators: Vec6,
    /// Wind at the airship (NED, m/s; zero in still air).
    pub wind_m_s: Vec3,
    /// Air data of the air-relative velocity: airspeed (m/s), angle of attack and sideslip (rad).
    pub airspeed_m_s: f64,
    pub alpha_rad: f64,
    pub beta_rad: f64,
}

/// The context of one right-hand-side evaluation: the stage time, the reference and the
/// environment's time-dependent part at that time.
#[derive(Debug, Clone, Copy)]
pub struct StageCtx<W> {
    pub t_s: f64,
    pub xref: XRef,
    pub env: W,
}

/// A closed loop of `N` states.
pub trait ClosedLoop<const N: usize>: Sync {
    type Env: Environment;
    /// Its actuation (whose mode and event functions the step loop carries).
    type Act: Actuation;

    fn actuation(&self) -> &Self::Act;

    fn plant(&self) -> &Plant;
    fn environment(&self) -> &Self::Env;
    fn initial_state(
        &self,
        x0: &Vec6,
        y0: &Vec6,
        c0: &StageCtx<<Self::Env as Environment>::Stage>,
    ) -> Result<SVector<f64, N>, SimError>;
    /// Write the time derivative of state `s` at stage `c` into `ds`, with the four-lane
    /// arithmetic on lanes `V` (inlined into each build's copy, [`Build::rhs`]); returns the
    /// actuators at a limit. Each switch decided from its sign (the actuation's default
    /// mode).
    #[inline(always)]
    fn rhs_with<V: Lane4>(
        &self,
        c: &StageCtx<<Self::Env as Environment>::Stage>,
        s: &SVector<f64, N>,
        ds: &mut SVector<f64, N>,
    ) -> Result<Flags, SimError> {
        self.rhs_mode::<V>(c, &Default::default(), s, ds, None)
    }
    /// [`ClosedLoop::rhs_with`] with the actuation's mode `mode` held (docs/model.md section
    /// 19); with `g`, also its event functions at this evaluation.
    fn rhs_mode<V: Lane4>(
        &self,
        c: &StageCtx<<Self::Env as Environment>::Stage>,
        mode: &<Self::Act as Actuation>::Mode,
        s: &SVector<f64, N>,
        ds: &mut SVector<f64, N>,
        g: Option<&mut <Self::Act as Actuation>::Guards>,
    ) -> Result<Flags, SimError>;
    /// [`ClosedLoop::rhs_with`] in the instruction-set build `B` (its out-of-line copy).
    #[inline(always)]
    fn rhs<B: Build>(
        &self,
        c: &StageCtx<<Self::Env as Environment>::Stage>,
        s: &SVector<f64, N>,
        ds: &mut SVector<f64, N>,
    ) -> Result<Flags, SimError>
    where
        Self: Sized,
    {
        B::rhs(self, c, s, ds)
    }
    /// The recorded signals at time `t_s` (full reference `d`).
    fn outputs(&self, t_s: f64, s: &SVector<f64, N>, d: &Desired) -> Result<Outputs, SimError>;
    /// Label of integrated state `i`.
    fn state_label(&self, i: usize) -> String;
    /// The state in the documented layout (identity except for the adaptive loop's Yf).
    fn full_state(&self, s: &SVector<f64, N>) -> Vec<f64>;
    /// Index in the documented layout of integrated state `i`.
    fn full_index(&self, i: usize) -> usize;
    /// Natural magnitudes (SI) of the states in the documented layout, one scale per block:
    /// attitude 1 rad, position 100 m, body rates 0.01 rad/s, body velocities 1 m/s, then the
    /// controller's and the actuation's. The default absolute tolerances of an adaptive run are
    /// `rtol` times these (docs/step-size.md).
    fn state_scales(&self) -> Vec<f64>;
}

/// Plant + controller `C` + actuation `A` + environment `E`, with `N = 12 + C::N + A::N`
/// states (checked at compile time).
#[derive(Debug, Clone)]
pub struct Loop<const N: usize, C, A, E> {
    pub plant: Plant,
    pub controller: C,
    pub actuation: A,
    pub env: E,
}

impl<const N: usize, C: Controller, A: Actuation, E: Environment> Loop<N, C, A, E> {
    const ACT: usize = layout::actuation(C::N);

    pub fn new(plant: Plant, controller: C, actuation: A, env: E) -> Self {
        const {
            assert!(
                N == layout::n_states(C::N, A::N),
                "N must be 12 + C::N + A::N"
            )
        };
        Loop {
            plant,
            controller,
            actuation,
            env,
        }
    }

    /// The kinematics, the ground-relative velocity and the tracking context at state `s`.
    #[inline(always)]
    pub(crate) fn context<V: Lane4>(
        &self,
        s: &SVector<f64, N>,
        xref: &XRef,
        env: &E::Stage,
    ) -> (TrackingContext<V>, Vec6, E::Local) {
        let x: Vec6 = s.fixed_rows::<6>(X).into_owned();
        let y_air: Vec6 = s.fixed_rows::<6>(Y).into_owned();
        let (g, munk) = (self.plant.prm.g_m_s2, self.plant.munk);
        let gamma = Vec3::new(x[0], x[1], x[2]);
        let omega = Vec3::new(y_air[0], y_air[1], y_air[2]);
        let kin = Kinematics::on_lanes::<V>(&gamma, &omega);
        let (y, local) = self.env.ground_velocity(env, &x, &y_air, &kin);
        let terms = PlantTerms {
            t_rows: crate::dynamics::rows::coriolis(&kin.trig, &y, g, munk),
            kin,
        };
        (
            TrackingContext::from_terms(terms, &x, &y, xref),
            y_air,
            local,
        )
    }

    #[inline(always)]
    fn ctrl(s: &[f64]) -> &[f64] {
        &s[CONTROLLER..CONTROLLER + C::N]
    }

    #[inline(always)]
    fn act(s: &[f64]) -> &[f64] {
        &s[Self::ACT..Self::ACT + A::N]
    }
}

impl<const N: usize, C: Controller, A: Actuation, E: Environment> ClosedLoop<N>
    for Loop<N, C, A, E>
{
    type Env = E;
    type Act = A;

    fn actuation(&self) -> &A {
        &self.actuation
    }

    fn plant(&self) -> &Plant {
        &self.plant
    }

    fn environment(&self) -> &E {
        &self.env
    }

    fn initial_state(
        &self,
        x0: &Vec6,
        y0: &Vec6,
        c0: &StageCtx<E::Stage>,
    ) -> Result<SVector<f64, N>, SimError> {
        let mut s = SVector::<f64, N>::zeros();
        s.fixed_rows_mut::<6>(X).copy_from(x0);
        s.fixed_rows_mut::<6>(Y).copy_from(y0);
        let (ctx, y_air, _) = self.context::<F4>(&s, &c0.xref, &c0.env);
        let sl = s.as_mut_slice();
        self.controller
            .initial_state(&ctx, &mut sl[CONTROLLER..CONTROLLER + C::N]);
        let cmd = self.controller.outputs(&ctx, Self::ctrl(sl)).command;
        let (_, act) = sl.split_at_mut(Self::ACT);
        self.actuation
            .initial_state(&self.plant, &cmd, &y_air, &mut act[..A::N])?;
        Ok(s)
    }

    /// Context, controller, actuation and plant in one function.
    #[inline(always)]
    fn rhs_mode<V: Lane4>(
        &self,
        c: &StageCtx<E::Stage>,
        mode: &A::Mode,
        s: &SVector<f64, N>,
        ds: &mut SVector<f64, N>,
        g: Option<&mut A::Guards>,
    ) -> Result<Flags, SimError> {
        let (ctx, y_air, local) = self.context::<V>(s, &c.xref, &c.env);
        let (sl, dsl) = (s.as_slice(), ds.as_mut_slice());
        let (d_plant, d_rest) = dsl.split_at_mut(PLANT_N);
        let (d_ctrl, d_act) = d_rest.split_at_mut(C::N);
        let pre = self.actuation.prepare(&self.plant, &y_air);
        let cmd = self.controller.evaluate::<V>(&ctx, Self::ctrl(sl), d_ctrl);
        let a = self.actuation.actuate_mode(
            &self.plant,
            &cmd,
            &pre,
            &y_air,
            Self::act(sl),
            &mut d_act[..A::N],
            c.t_s,
            mode,
            g,
        )?;
        // With a held mode the flags are the mode's: the freeze is a function of the mode.
        if self.actuation.freezes_adaptation() && a.flags.any() {
            self.controller.freeze_adaptation(d_ctrl);
        }
        let ydot = self.env.plant_ydot(
            &self.plant,
            &local,
            &ctx.kin,
            &ctx.t_rows,
            &y_air,
            &ctx.xdot,
            &a.wrench,
        );
        d_plant[X..X + 6].copy_from_slice(ctx.xdot.as_slice());
        d_plant[Y..Y + 6].copy_from_slice(ydot.as_slice());
        Ok(a.flags)
    }

    fn outputs(&self, t_s: f64, s: &SVector<f64, N>, d: &Desired) -> Result<Outputs, SimError> {
        let env = self.env.stage_at(t_s);
        let (ctx, y_air, _) = self.context::<F4>(s, &d.xref(), &env);
        let o = self.controller.outputs(&ctx, Self::ctrl(s.as_slice()));
        let inputs = self.actuation.inputs(
            &self.plant,
            &o.command,
            &y_air,
            Self::act(s.as_slice()),
            t_s,
        )?;
        let ad = AirData::new(&y_air);
        Ok(Outputs {
            y: ctx.y,
            z1: ctx.z1,
            z2: ctx.z2,
            u: inputs.u,
            u_cmd: inputs.u_cmd,
            tau: o.tau,
            theta_est: o.theta_est,
            actuators_cmd: inputs.actuators_cmd,
            actuators: inputs.actuators,
            wind_m_s: self.env.wind_m_s(&env, &s.fixed_rows::<6>(X).into_owned()),
            airspeed_m_s: ad.speed_m_s,
            alpha_rad: ad.alpha_rad(),
            beta_rad: ad.beta_rad(),
        })
    }

    fn state_label(&self, i: usize) -> String {
        layout::plant_label(i).unwrap_or_else(|| {
            if i < Self::ACT {
                self.controller.state_label(i - CONTROLLER)
            } else {
                self.actuation.state_label(i - Self::ACT)
            }
        })
    }

    fn full_state(&self, s: &SVector<f64, N>) -> Vec<f64> {
        let sl = s.as_slice();
        let mut out = vec![0.0; PLANT_N + C::FULL_N + A::N];
        out[..PLANT_N].copy_from_slice(&sl[..PLANT_N]);
        self.controller
            .full_state(Self::ctrl(sl), &mut out[PLANT_N..PLANT_N + C::FULL_N]);
        out[PLANT_N + C::FULL_N..].copy_from_slice(Self::act(sl));
        out
    }

    fn full_index(&self, i: usize) -> usize {
        if i < CONTROLLER {
            i
        } else if i < Self::ACT {
            CONTROLLER + self.controller.full_index(i - CONTROLLER)
        } else {
            i - Self::ACT + PLANT_N + C::FULL_N
        }
    }

    fn state_scales(&self) -> Vec<f64> {
        let mut v = vec![1.0; PLANT_N + C::FULL_N + A::N];
        v[X + 3..X + 6].fill(100.0);
        v[Y..Y + 3].fill(0.01);
        self.controller
            .state_scales(&mut v[PLANT_N..PLANT_N + C::FULL_N]);
        self.actuation.state_scales(&mut v[PLANT_N + C::FULL_N..]);
        v
    }
}
