//! Non-certainty-equivalence (immersion and invariance) adaptive controller, docs/model.md section 6.
//!
//! * Filters: `zf1dot = -k_z zf1 + z1`, `zf2dot = -k_z zf2 + z2`, `Yfdot = -k_z Yf + Y`.
//! * Regressor `Y` (6x8), defined by `Y theta = H (k_d z2 + k_p z1) + Hdot b - C1 z2 - C2` with
//!   `b = (k_d - k_z) zf2 + k_p zf1 + z2`. The eight-term sum of docs/model.md section 6.3 is evaluated in the
//!   equivalent factored form
//!   `Y = P^T [ L(a) - (P Rdot)^T L(P b) + T ]`,
//!   `a = P (k_d z2 + k_p z1) + w - P Rdot P b` (w from [`TrackingContext`]), which needs two
//!   `L(.)` evaluations instead of seven (proof in `docs/derivations.md`; the identity test
//!   checks it against H, Hdot, C1, C2 built directly).
//! * Adaptive law: `thetahat_dot = delta (k_z Yf - Y)^T zf2 + delta Yf^T (k_d zf2 + k_p zf1)`,
//!   `kappa = delta Yf^T zf2`, estimate `thetahat + kappa`.
//! * Control: `tau = -Y (thetahat + kappa) - delta Yf Yf^T b` (generalized force in the error
//!   coordinates, N m and N); the body wrench is `R^T tau = N3 + B u`.

use crate::control::controller::{Command, ControlOutputs, Controller};
use crate::control::row_products as ctl_rows;
use crate::control::tracking::TrackingContext;
use crate::dynamics::reg::{Reg, REG_LEN};
use crate::dynamics::rows::{self, Rows};
use crate::error::{check_positive, SimError};
use crate::simd::{Lane4, F4};
use crate::{Vec6, Vec8};

/// Gains of the adaptive controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveGains {
    pub k_p: f64,
    pub k_d: f64,
    pub k_z: f64,
    pub delta: f64,
}

impl AdaptiveGains {
    /// Gain set A of the paper (Figs. 2-7).
    pub const PAPER_A: AdaptiveGains = AdaptiveGains {
        k_p: 3.0,
        k_d: 3.0,
        k_z: 10.0,
        delta: 100.0,
    };
    /// Gain set B of the paper (Figs. 8-9).
    pub const PAPER_B: AdaptiveGains = AdaptiveGains {
        k_p: 1.0,
        k_d: 1.0,
        k_z: 3.0,
        delta: 10.0,
    };

    /// `D = k_z (k_z - k_d) + k_p`, the denominator of the initial conditions (16).
    pub fn d(&self) -> f64 {
        self.k_z * (self.k_z - self.k_d) + self.k_p
    }

    /// The conditions of docs/model.md section 6.1: `k_p, k_d, k_z > 0`, `delta >= 1/k_d`, `D != 0`.
    pub fn validate(&self) -> Result<(), SimError> {
        check_positive("gains.k_p", self.k_p)?;
        check_positive("gains.k_d", self.k_d)?;
        check_positive("gains.k_z", self.k_z)?;
        check_positive("gains.delta", self.delta)?;
        if self.delta < 1.0 / self.k_d {
            return Err(SimError::config(
                "gains.delta",
                self.delta,
                format!(
                    "must satisfy delta >= 1/k_d = {} (Lyapunov condition of Theorem 1)",
                    1.0 / self.k_d
                ),
            ));
        }
        let d = self.d();
        let scale = (self.k_z * self.k_z).max(self.k_z * self.k_d).max(self.k_p);
        if d.abs() <= 1e-9 * scale {
            return Err(SimError::config(
                "gains.k_z",
                self.k_z,
                format!("k_z^2 - k_z k_d + k_p = {d:e} must be non-zero (initial conditions (16) divide by it)"),
            ));
        }
        Ok(())
    }

    /// Initial filter states of (16): `zf1(0) = ((k_z - k_d) z1 - z2)/D`, `zf2(0) = (k_p z1 + k_z z2)/D`.
    pub fn initial_filters(&self, z1: &Vec6, z2: &Vec6) -> (Vec6, Vec6) {
        let d = self.d();
        (
            ((self.k_z - self.k_d) * z1 - z2) / d,
            (self.k_p * z1 + self.k_z * z2) / d,
        )
    }
}

/// Numbers in the controller's state as integrated: `zf1` (6), `zf2` (6), `Yf` in the compact
/// [`Reg`] form ([`REG_LEN`]), `thetahat` (8), in this order ([`AdaptiveState::read`]).
pub const STATE_LEN: usize = 12 + REG_LEN + 8;
/// Offsets of the controller's states: `zf1`, `zf2`, `Yf` (compact), `thetahat`.
pub const ZF1: usize = 0;
pub const ZF2: usize = 6;
pub const YF: usize = 12;
pub const TH: usize = YF + REG_LEN;

/// The controller's own states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveState {
    pub zf1: Vec6,
    pub zf2: Vec6,
    pub yf: Reg,
    pub theta_hat: Vec8,
}

impl AdaptiveState {
    /// From the flat layout of [`STATE_LEN`] numbers.
    #[inline(always)]
    pub fn read(s: &[f64; STATE_LEN]) -> Self {
        AdaptiveState {
            zf1: Vec6::from_column_slice(&s[0..6]),
            zf2: Vec6::from_column_slice(&s[6..12]),
            yf: Reg::read(&s[YF..TH]),
            theta_hat: Vec8::from_column_slice(&s[TH..]),
        }
    }

    /// To the flat layout of [`STATE_LEN`] numbers.
    #[inline(always)]
    pub fn write(&self, s: &mut [f64; STATE_LEN]) {
        s[0..6].copy_from_slice(self.zf1.as_slice());
        s[6..12].copy_from_slice(self.zf2.as_slice());
        self.yf.write(&mut s[YF..TH]);
        s[TH..].copy_from_slice(self.theta_hat.as_slice());
    }
}

/// What one evaluation of the controller produces (the control force in error coordinates is
/// `tau = P^T wrench`, see [`AdaptiveOutput::tau`]).
#[derive(Debug, Clone, Copy)]
pub struct AdaptiveOutput {
    /// Body wrench `R^T tau = N3 + B u` the controller asks for.
    pub wrench: Vec6,
    /// `thetahat + kappa`.
    pub theta_est: Vec8,
    /// Time derivative of the controller's states.
    pub deriv: AdaptiveState,
}

impl AdaptiveOutput {
    /// `tau = -Y (thetahat + kappa) - delta Yf Yf^T b = P^T wrench` (because `wrench = R^T tau`).
    #[inline(always)]
    pub fn tau(&self, ctx: &TrackingContext) -> Vec6 {
        ctx.kin.p.tr_mul_vec(&self.wrench)
    }
}

/// `pb = P b` and `a = P (k_d z2 + k_p z1 + Rdot (y - P b) - xddot_c)`, the two vectors
/// the factored regressor applies `L(.)` to (one `Rdot` product for `Rdot y - Rdot P b`).
#[inline(always)]
fn l_arguments<V>(ctx: &TrackingContext<V>, g: &AdaptiveGains, b: &Vec6) -> (Vec6, Vec6) {
    let kin = &ctx.kin;
    let pb = kin.p_mul(b);
    let a =
        kin.p_mul(&(g.k_d * ctx.z2 + g.k_p * ctx.z1 + (kin.rdot_mul(&(ctx.y - pb)) - ctx.xddot_c)));
    (a, pb)
}

/// `R^T Y = T + L(a) - (P Rdot)^T L(P b)` (the bracket of the factored regressor) as rows.
#[inline(always)]
fn regressor_inner<V: Lane4>(ctx: &TrackingContext<V>, g: &AdaptiveGains, b: &Vec6) -> Rows<V> {
    let (a, pb) = l_arguments(ctx, g, b);
    ctl_rows::inner(&ctx.t_rows, &ctx.p_rdot, &a, &pb)
}

/// The regressor `Y` at the given context and `b`.
pub fn regressor(ctx: &TrackingContext, g: &AdaptiveGains, b: &Vec6) -> Reg {
    rows::reg_of(&ctl_rows::p_tr_mul(
        &ctx.kin.p,
        &regressor_inner::<F4>(ctx, g, b),
    ))
}

/// `b = (k_d - k_z) zf2 + k_p zf1 + z2`.
#[inline(always)]
pub fn b_vec<V>(ctx: &TrackingContext<V>, g: &AdaptiveGains, zf1: &Vec6, zf2: &Vec6) -> Vec6 {
    (g.k_d - g.k_z) * zf2 + g.k_p * zf1 + ctx.z2
}

/// Evaluate the controller at its states `s` (the flat layout of [`STATE_LEN`] numbers, read in
/// place): writes their derivative (same layout) into `deriv` and returns the body wrench it
/// asks for and the estimate `thetahat + kappa`.
///
/// Uses `(k_z Yf - Y)^T zf2 + Yf^T (k_d zf2 + k_p zf1) = Yf^T ((k_z + k_d) zf2 + k_p zf1) - Y^T zf2`
/// and `R^T Y = inner` (because `R^T P^T = I`); all regressor-shaped products run on the
/// four-lane rows of [`rows`].
#[inline(always)]
pub fn evaluate_into<V: Lane4>(
    ctx: &TrackingContext<V>,
    g: &AdaptiveGains,
    s: &[f64; STATE_LEN],
    deriv: &mut [f64; STATE_LEN],
) -> (Vec6, Vec8) {
    let zf1 = Vec6::from_column_slice(&s[ZF1..ZF1 + 6]);
    let zf2 = Vec6::from_column_slice(&s[ZF2..ZF2 + 6]);
    let yf_flat: &[f64; REG_LEN] = s[YF..TH].try_into().expect("Yf holds REG_LEN numbers");
    let theta_hat = Vec8::from_column_slice(&s[TH..]);
    let b = b_vec(ctx, g, &zf1, &zf2);
    let c = (g.k_z + g.k_d) * zf2 + g.k_p * zf1;
    // The products of Yf first, then those of the bracket and of Y, each set of rows dying
    // as soon as it is used (fewer rows live at once: fewer register spills).
    let yf: Rows<V> = rows::rows_of(yf_flat);
    let [yf_zf2, yf_b, yf_c] = ctl_rows::tr_mul(&yf, [&zf2, &b, &c]);
    let yf_yfb = rows::mul_vec(&yf, &yf_b);
    let theta_est = theta_hat + g.delta * yf_zf2;
    let inner: Rows<V> = regressor_inner(ctx, g, &b);
    let inner_th = rows::mul_vec(&inner, &theta_est);
    let y = ctl_rows::p_tr_mul(&ctx.kin.p, &inner);
    let dyf: &mut [f64; REG_LEN] = (&mut deriv[YF..TH])
        .try_into()
        .expect("dYf holds REG_LEN numbers");
    for n in 0..9 {
        (y[n] - V::load(&yf_flat[4 * n..]) * g.k_z).store(&mut dyf[4 * n..]);
    }
    let [y_zf2] = ctl_rows::tr_mul(&y, [&zf2]);
    let wrench = -inner_th - g.delta * ctx.kin.r_tr_mul(&yf_yfb);
    for i in 0..6 {
        deriv[ZF1 + i] = ctx.z1[i] - g.k_z * zf1[i];
        deriv[ZF2 + i] = ctx.z2[i] - g.k_z * zf2[i];
    }
    for j in 0..8 {
        deriv[TH + j] = g.delta * (yf_c[j] - y_zf2[j]);
    }
    (wrench, theta_est)
}

/// [`evaluate_into`] with the derivative returned as an [`AdaptiveState`].
pub fn evaluate(ctx: &TrackingContext, g: &AdaptiveGains, st: &AdaptiveState) -> AdaptiveOutput {
    let mut s = [0.0; STATE_LEN];
    st.write(&mut s);
    let mut deriv = [0.0; STATE_LEN];
    let (wrench, theta_est) = evaluate_into::<F4>(ctx, g, &s, &mut deriv);
    AdaptiveOutput {
        wrench,
        theta_est,
        deriv: AdaptiveState::read(&deriv),
    }
}

/// The I&I adaptive controller as a closed-loop [`Controller`]: its gains and the initial
/// estimate `thetahat(0)`.
#[derive(Debug, Clone)]
pub struct AdaptiveController {
    pub gains: AdaptiveGains,
    pub theta_hat0: Vec8,
}

impl Controller for AdaptiveController {
    const N: usize = STATE_LEN;
    /// `zf1`, `zf2`, `Yf` as a full 6x8 matrix (column-major), `thetahat`.
    const FULL_N: usize = 12 + 48 + 8;

    fn initial_state(&self, ctx: &TrackingContext, s: &mut [f64]) {
        let (zf1, zf2) = self.gains.initial_filters(&ctx.z1, &ctx.z2);
        s.fill(0.0);
        s[ZF1..ZF1 + 6].copy_from_slice(zf1.as_slice());
        s[ZF2..ZF2 + 6].copy_from_slice(zf2.as_slice());
        s[TH..].copy_from_slice(self.theta_hat0.as_slice());
    }

    #[inline(always)]
    fn evaluate<V: Lane4>(&self, ctx: &TrackingContext<V>, s: &[f64], ds: &mut [f64]) -> Command {
        let (wrench, _) = evaluate_into::<V>(ctx, &self.gains, state_ref(s), state_mut(ds));
        Command::Wrench(wrench)
    }

    fn outputs(&self, ctx: &TrackingContext, s: &[f64]) -> ControlOutputs {
        let mut deriv = [0.0; STATE_LEN];
        let (wrench, theta_est) = evaluate_into::<F4>(ctx, &self.gains, state_ref(s), &mut deriv);
        ControlOutputs {
            command: Command::Wrench(wrench),
            // tau = P^T wrench (see AdaptiveOutput::tau).
            tau: ctx.kin.p.tr_mul_vec(&wrench),
            theta_est,
        }
    }

    fn freeze_adaptation(&self, ds: &mut [f64]) {
        ds[TH..TH + 8].fill(0.0);
    }

    fn state_label(&self, i: usize) -> String {
        match i {
            ZF1..=5 => format!("zf1[{}]", i - ZF1),
            ZF2..=11 => format!("zf2[{}]", i - ZF2),
            YF..=47 => {
                let k = i - YF;
                let (r, c) = if k < 24 {
                    (k / 8, k % 8)
                } else {
                    (3 + (k - 24) / 4, 4 + (k - 24) % 4)
                };
                format!("Yf[{r}, {c}]")
            }
            _ => format!("thetahat[{}]", i - TH),
        }
    }

    /// The compact Yf: rows 0-2 full (8 columns), rows 3-5 columns 4-7; Yf column-major in the
    /// documented layout.
    fn full_index(&self, i: usize) -> usize {
        match i {
            _ if i < YF => i,
            _ if i < TH => {
                let k = i - YF;
                let (r, c) = if k < 24 {
                    (k / 8, k % 8)
                } else {
                    (3 + (k - 24) / 4, 4 + (k - 24) % 4)
                };
                YF + 6 * c + r
            }
            _ => i + (Self::FULL_N - Self::N),
        }
    }

    /// zf1, zf2: like z1 / z2 (0.01 rad-ish rows, 1 m rows); Yf: 1 ((N or N m) / theta_j);
    /// thetahat_j: |thetahat_j(0)| (1e4 if 0). Chosen from the magnitudes on the paper
    /// scenario; Yf sets the step on the helix (docs/step-size.md).
    fn state_scales(&self, out: &mut [f64]) {
        for k in 0..2 {
            out[6 * k..6 * k + 3].fill(0.01);
            out[6 * k + 3..6 * k + 6].fill(1.0);
        }
        out[YF..YF + 48].fill(1.0);
        for (o, t) in out[YF + 48..].iter_mut().zip(self.theta_hat0.iter()) {
            *o = if *t == 0.0 { 1e4 } else { t.abs() };
        }
    }

    fn full_state(&self, s: &[f64], out: &mut [f64]) {
        out[..YF].copy_from_slice(&s[..YF]);
        let yf = Reg::read(&s[YF..TH]).to_mat68();
        out[YF..YF + 48].copy_from_slice(yf.as_slice());
        out[YF + 48..].copy_from_slice(&s[TH..]);
    }
}

#[inline(always)]
fn state_ref(s: &[f64]) -> &[f64; STATE_LEN] {
    s.try_into()
        .expect("the adaptive controller has STATE_LEN states")
}

#[inline(always)]
fn state_mut(s: &mut [f64]) -> &mut [f64; STATE_LEN] {
    s.try_into()
        .expect("the adaptive controller has STATE_LEN states")
}

#[cfg(test)]
#[path = "adaptive_tests.rs"]
mod tests;
