//! The two closed loops: plant + adaptive controller (80 states) and plant + PID (18 states).
//!
//! State layouts (all SI):
//! * adaptive, as integrated (68 numbers): `x` 0..6, `y` 6..12, `zf1` 12..18, `zf2` 18..24,
//!   `Yf` 24..60 in the compact [`Reg`] form (its 12 structurally zero entries are not
//!   integrated), `thetahat` 60..68;
//! * adaptive, spec layout (80 numbers, [`ClosedLoop::full_state`]): `x`, `y`, `zf1`, `zf2`,
//!   `Yf` 24..72 (column-major 6x8: entry (i, j) at 24 + 6 j + i), `thetahat` 72..80;
//! * PID: `x` 0..6, `y` 6..12, `int z1 dt` 12..18.
//!
//! Per right-hand-side evaluation the kinematics, `T(gamma, y)` and the tracking errors are
//! computed once ([`TrackingContext`]) and shared by controller and plant, all in one function
//! ([`ClosedLoop::rhs_with`]) of which each instruction-set build has its own out-of-line copy
//! ([`crate::simulator::build`]).

use nalgebra::SVector;

use crate::control::adaptive::{self, AdaptiveGains, STATE_LEN};
use crate::control::pid::{computed_torque, PidGains, PidMode};
use crate::control::regressor::{Reg, REG_LEN};
use crate::control::TrackingContext;
use crate::error::SimError;
use crate::reference::{Desired, XRef};
use crate::simd::{Lane4, F4};
use crate::simulator::build::Build;
use crate::simulator::plant::{Command, Plant};
use crate::{Mat6, Vec6, Vec8};

/// States integrated by the adaptive loop.
pub const ADAPTIVE_N: usize = 12 + STATE_LEN;
/// States of the adaptive loop in the spec's layout (with the zero block of Yf).
pub const ADAPTIVE_FULL_N: usize = 80;
const YF: usize = 24;
const TH: usize = YF + REG_LEN;
pub const PID_N: usize = 18;
const X_LABELS: [&str; 6] = ["phi", "theta", "psi", "x_n", "y_e", "z_d"];
const Y_LABELS: [&str; 6] = ["p", "q", "r", "u", "v", "w"];

/// Signals recorded alongside the state.
#[derive(Debug, Clone, Copy)]
pub struct Outputs {
    pub z1: Vec6,
    pub z2: Vec6,
    /// Actuator vector u.
    pub u: Vec6,
    /// Raw controller output: tau (generalized force in error coordinates) for the adaptive
    /// controller, u_pid for the PID baseline (whatever its mode).
    pub raw: Vec6,
    pub theta_est: Vec8,
}

/// A closed loop of `N` states.
pub trait ClosedLoop<const N: usize>: Sync {
    fn plant(&self) -> &Plant;
    fn initial_state(&self, x0: &Vec6, y0: &Vec6, d0: &XRef) -> SVector<f64, N>;
    /// Write the time derivative of state `s` at `t_s` (reference `d`) into `ds`, with the
    /// four-lane arithmetic on lanes `V` (inlined into each build's copy, [`Build::rhs`]).
    fn rhs_with<V: Lane4>(
        &self,
        t_s: f64,
        s: &SVector<f64, N>,
        d: &XRef,
        ds: &mut SVector<f64, N>,
    ) -> Result<(), SimError>;
    /// [`ClosedLoop::rhs_with`] in the instruction-set build `B` (its out-of-line copy).
    #[inline(always)]
    fn rhs<B: Build>(
        &self,
        t_s: f64,
        s: &SVector<f64, N>,
        d: &XRef,
        ds: &mut SVector<f64, N>,
    ) -> Result<(), SimError>
    where
        Self: Sized,
    {
        B::rhs(self, t_s, s, d, ds)
    }
    fn outputs(&self, t_s: f64, s: &SVector<f64, N>, d: &Desired) -> Result<Outputs, SimError>;
    /// Label of integrated state `i`.
    fn state_label(&self, i: usize) -> String;
    /// The state in the spec's layout (identity except for the adaptive loop's Yf).
    fn full_state(&self, s: &SVector<f64, N>) -> Vec<f64> {
        s.as_slice().to_vec()
    }
}

#[inline(always)]
fn plant_states<const N: usize>(s: &SVector<f64, N>) -> (Vec6, Vec6) {
    (
        s.fixed_rows::<6>(0).into_owned(),
        s.fixed_rows::<6>(6).into_owned(),
    )
}

/// `xdot` and `ydot` into the first twelve numbers of a derivative.
#[inline(always)]
fn write_plant_derivs<const N: usize>(ds: &mut SVector<f64, N>, xdot: &Vec6, ydot: &Vec6) {
    ds.fixed_rows_mut::<6>(0).copy_from(xdot);
    ds.fixed_rows_mut::<6>(6).copy_from(ydot);
}

/// The controller's states (after the twelve plant states) of the adaptive loop.
#[inline(always)]
fn controller_part(s: &SVector<f64, ADAPTIVE_N>) -> &[f64; STATE_LEN] {
    let (_, c) = s.as_slice().split_at(12);
    c.try_into().expect("ADAPTIVE_N = 12 + STATE_LEN")
}

#[inline(always)]
fn controller_part_mut(s: &mut SVector<f64, ADAPTIVE_N>) -> &mut [f64; STATE_LEN] {
    let (_, c) = s.as_mut_slice().split_at_mut(12);
    c.try_into().expect("ADAPTIVE_N = 12 + STATE_LEN")
}

fn plant_label(i: usize) -> Option<String> {
    match i {
        0..=5 => Some(format!("x[{i}] ({})", X_LABELS[i])),
        6..=11 => Some(format!("y[{}] ({})", i - 6, Y_LABELS[i - 6])),
        _ => None,
    }
}

/// Plant + non-certainty-equivalence adaptive controller.
#[derive(Debug, Clone)]
pub struct AdaptiveLoop {
    pub plant: Plant,
    pub gains: AdaptiveGains,
    pub theta_hat0: Vec8,
}

impl AdaptiveLoop {
    #[inline(always)]
    fn context(&self, x: &Vec6, y: &Vec6, d: &XRef) -> TrackingContext {
        TrackingContext::new(x, y, d, self.plant.prm.g_m_s2, self.plant.munk)
    }
}

impl ClosedLoop<ADAPTIVE_N> for AdaptiveLoop {
    fn plant(&self) -> &Plant {
        &self.plant
    }

    fn initial_state(&self, x0: &Vec6, y0: &Vec6, d0: &XRef) -> SVector<f64, ADAPTIVE_N> {
        let ctx = self.context(x0, y0, d0);
        let (zf1, zf2) = self.gains.initial_filters(&ctx.z1, &ctx.z2);
        let mut s = SVector::<f64, ADAPTIVE_N>::zeros();
        s.fixed_rows_mut::<6>(0).copy_from(x0);
        s.fixed_rows_mut::<6>(6).copy_from(y0);
        s.fixed_rows_mut::<6>(12).copy_from(&zf1);
        s.fixed_rows_mut::<6>(18).copy_from(&zf2);
        s.fixed_rows_mut::<8>(TH).copy_from(&self.theta_hat0);
        s
    }

    /// Context, controller and plant in one function.
    #[inline(always)]
    fn rhs_with<V: Lane4>(
        &self,
        t_s: f64,
        s: &SVector<f64, ADAPTIVE_N>,
        d: &XRef,
        ds: &mut SVector<f64, ADAPTIVE_N>,
    ) -> Result<(), SimError> {
        let (x, y) = plant_states(s);
        let ctx = TrackingContext::<V>::on_lanes(&x, &y, d, self.plant.prm.g_m_s2, self.plant.munk);
        let (wrench, _) = adaptive::evaluate_into::<V>(
            &ctx,
            &self.gains,
            controller_part(s),
            controller_part_mut(ds),
        );
        let wrench = self
            .plant
            .applied_wrench(&y, &Command::Wrench(wrench), t_s)?;
        write_plant_derivs(ds, &ctx.xdot, &self.plant.ydot(&ctx.t_rows, &wrench));
        Ok(())
    }

    fn outputs(
        &self,
        t_s: f64,
        s: &SVector<f64, ADAPTIVE_N>,
        d: &Desired,
    ) -> Result<Outputs, SimError> {
        let (x, y) = plant_states(s);
        let ctx = self.context(&x, &y, &d.xref());
        let mut deriv = [0.0; STATE_LEN];
        let (wrench, theta_est) =
            adaptive::evaluate_into::<F4>(&ctx, &self.gains, controller_part(s), &mut deriv);
        let u = self
            .plant
            .actuator_vector(&y, &Command::Wrench(wrench), t_s)?;
        Ok(Outputs {
            z1: ctx.z1,
            z2: ctx.z2,
            u,
            // tau = P^T wrench (see AdaptiveOutput::tau).
            raw: ctx.kin.p.tr_mul_vec(&wrench),
            theta_est,
        })
    }

    fn state_label(&self, i: usize) -> String {
        plant_label(i).unwrap_or_else(|| match i {
            12..=17 => format!("zf1[{}]", i - 12),
            18..=23 => format!("zf2[{}]", i - 18),
            YF..=59 => {
                let k = i - YF;
                let (r, c) = if k < 24 {
                    (k / 8, k % 8)
                } else {
                    (3 + (k - 24) / 4, 4 + (k - 24) % 4)
                };
                format!("Yf[{r}, {c}]")
            }
            _ => format!("thetahat[{}]", i - TH),
        })
    }

    fn full_state(&self, s: &SVector<f64, ADAPTIVE_N>) -> Vec<f64> {
        let mut out = vec![0.0; ADAPTIVE_FULL_N];
        out[..YF].copy_from_slice(&s.as_slice()[..YF]);
        let yf = Reg::read(&s.as_slice()[YF..TH]).to_mat68();
        out[YF..72].copy_from_slice(yf.as_slice());
        out[72..].copy_from_slice(&s.as_slice()[TH..]);
        out
    }
}

/// Plant + PID baseline.
#[derive(Debug, Clone)]
pub struct PidLoop {
    pub plant: Plant,
    pub gains: PidGains,
    /// Nominal parameters (thetahat(0)) for the acceleration mode.
    pub theta_nom: Vec8,
    pub m_nom: Mat6,
}

impl PidLoop {
    #[inline(always)]
    fn command<V: Lane4>(
        &self,
        s: &SVector<f64, PID_N>,
        d: &XRef,
    ) -> (TrackingContext<V>, Vec6, Command) {
        let (x, y) = plant_states(s);
        let ctx = TrackingContext::<V>::on_lanes(&x, &y, d, self.plant.prm.g_m_s2, self.plant.munk);
        let z1_int: Vec6 = s.fixed_rows::<6>(12).into_owned();
        let u_pid = self.gains.output(&ctx.z1, &z1_int, &ctx.z2);
        let cmd = match self.gains.mode {
            PidMode::Actuator => Command::Actuator(u_pid),
            PidMode::Force => Command::Wrench(ctx.kin.r.tr_mul_vec(&u_pid)),
            PidMode::Acceleration => {
                let tau = computed_torque(&ctx, &self.m_nom, &self.theta_nom, &u_pid);
                Command::Wrench(ctx.kin.r.tr_mul_vec(&tau))
            }
        };
        (ctx, u_pid, cmd)
    }
}

impl ClosedLoop<PID_N> for PidLoop {
    fn plant(&self) -> &Plant {
        &self.plant
    }

    fn initial_state(&self, x0: &Vec6, y0: &Vec6, _d0: &XRef) -> SVector<f64, PID_N> {
        let mut s = SVector::<f64, PID_N>::zeros();
        s.fixed_rows_mut::<6>(0).copy_from(x0);
        s.fixed_rows_mut::<6>(6).copy_from(y0);
        s
    }

    /// Context, PID law and plant in one function.
    #[inline(always)]
    fn rhs_with<V: Lane4>(
        &self,
        t_s: f64,
        s: &SVector<f64, PID_N>,
        d: &XRef,
        ds: &mut SVector<f64, PID_N>,
    ) -> Result<(), SimError> {
        let (_, y) = plant_states(s);
        let (ctx, _, cmd) = self.command::<V>(s, d);
        let wrench = self.plant.applied_wrench(&y, &cmd, t_s)?;
        write_plant_derivs(ds, &ctx.xdot, &self.plant.ydot(&ctx.t_rows, &wrench));
        ds.fixed_rows_mut::<6>(12).copy_from(&ctx.z1);
        Ok(())
    }

    fn outputs(&self, t_s: f64, s: &SVector<f64, PID_N>, d: &Desired) -> Result<Outputs, SimError> {
        let (_, y) = plant_states(s);
        let (ctx, u_pid, cmd) = self.command::<F4>(s, &d.xref());
        let u = self.plant.actuator_vector(&y, &cmd, t_s)?;
        Ok(Outputs {
            z1: ctx.z1,
            z2: ctx.z2,
            u,
            raw: u_pid,
            theta_est: self.theta_nom,
        })
    }

    fn state_label(&self, i: usize) -> String {
        plant_label(i).unwrap_or_else(|| format!("int_z1[{}]", i - 12))
    }
}
