//! Non-certainty-equivalence (immersion and invariance) adaptive controller, spec section 6.
//!
//! * Filters: `zf1dot = -k_z zf1 + z1`, `zf2dot = -k_z zf2 + z2`, `Yfdot = -k_z Yf + Y`.
//! * Regressor `Y` (6x8), defined by `Y theta = H (k_d z2 + k_p z1) + Hdot b - C1 z2 - C2` with
//!   `b = (k_d - k_z) zf2 + k_p zf1 + z2`. The spec's eight-term sum is evaluated in the
//!   equivalent factored form
//!   `Y = P^T [ L(a) - (P Rdot)^T L(P b) + T ]`,
//!   `a = P (k_d z2 + k_p z1) + w - P Rdot P b` (w from [`TrackingContext`]), which needs two
//!   `L(.)` evaluations instead of seven (proof in `docs/derivations.md`; the identity test
//!   checks it against H, Hdot, C1, C2 built directly).
//! * Adaptive law: `thetahat_dot = delta (k_z Yf - Y)^T zf2 + delta Yf^T (k_d zf2 + k_p zf1)`,
//!   `kappa = delta Yf^T zf2`, estimate `thetahat + kappa`.
//! * Control: `tau = -Y (thetahat + kappa) - delta Yf Yf^T b` (generalized force in the error
//!   coordinates, N m and N); the body wrench is `R^T tau = N3 + B u`.

use crate::control::regressor::{Reg, REG_LEN};
use crate::control::rows::{self, Rows};
use crate::control::tracking::TrackingContext;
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

    /// The spec's conditions: `k_p, k_d, k_z > 0`, `delta >= 1/k_d`, `D != 0`.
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
const YF: usize = 12;
const TH: usize = YF + REG_LEN;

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
    rows::inner(&ctx.t_rows, &ctx.p_rdot, &a, &pb)
}

/// The regressor `Y` at the given context and `b`.
pub fn regressor(ctx: &TrackingContext, g: &AdaptiveGains, b: &Vec6) -> Reg {
    rows::reg_of(&rows::p_tr_mul(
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
    let zf1 = Vec6::from_column_slice(&s[0..6]);
    let zf2 = Vec6::from_column_slice(&s[6..12]);
    let yf_flat: &[f64; REG_LEN] = s[YF..TH].try_into().expect("Yf holds REG_LEN numbers");
    let theta_hat = Vec8::from_column_slice(&s[TH..]);
    let b = b_vec(ctx, g, &zf1, &zf2);
    let c = (g.k_z + g.k_d) * zf2 + g.k_p * zf1;
    // The products of Yf first, then those of the bracket and of Y, each set of rows dying
    // as soon as it is used (fewer rows live at once: fewer register spills).
    let yf: Rows<V> = rows::rows_of(yf_flat);
    let [yf_zf2, yf_b, yf_c] = rows::tr_mul(&yf, [&zf2, &b, &c]);
    let yf_yfb = rows::mul_vec(&yf, &yf_b);
    let theta_est = theta_hat + g.delta * yf_zf2;
    let inner: Rows<V> = regressor_inner(ctx, g, &b);
    let inner_th = rows::mul_vec(&inner, &theta_est);
    let y = rows::p_tr_mul(&ctx.kin.p, &inner);
    let dyf: &mut [f64; REG_LEN] = (&mut deriv[YF..TH])
        .try_into()
        .expect("dYf holds REG_LEN numbers");
    for n in 0..9 {
        (y[n] - V::load(&yf_flat[4 * n..]) * g.k_z).store(&mut dyf[4 * n..]);
    }
    let [y_zf2] = rows::tr_mul(&y, [&zf2]);
    let wrench = -inner_th - g.delta * ctx.kin.r_tr_mul(&yf_yfb);
    for i in 0..6 {
        deriv[i] = ctx.z1[i] - g.k_z * zf1[i];
        deriv[6 + i] = ctx.z2[i] - g.k_z * zf2[i];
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::tracking::dense;
    use crate::dynamics::{coriolis_gravity, mass_matrix};
    use crate::kinematics::{Kinematics, Trig};
    use crate::params::AirshipParams;
    use crate::reference::Desired;
    use crate::Vec3;

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    /// A random but self-consistent desired state (rates consistent with the attitude).
    fn random_desired(s: &mut u64) -> Desired {
        let gamma_c = Vec3::new(lcg(s) * 0.5, lcg(s) * 0.6, lcg(s) * 3.0);
        let omega_c = Vec3::new(lcg(s) * 0.05, lcg(s) * 0.05, lcg(s) * 0.05);
        let kc = Kinematics::new(&gamma_c, &omega_c);
        let zeta = Vec3::new(lcg(s) * 500.0, lcg(s) * 500.0, -20000.0 + lcg(s) * 100.0);
        let x_c = Vec6::new(gamma_c.x, gamma_c.y, gamma_c.z, zeta.x, zeta.y, zeta.z);
        let y_c = Vec6::new(
            omega_c.x,
            omega_c.y,
            omega_c.z,
            5.0 + lcg(s),
            lcg(s),
            lcg(s),
        );
        let ydot_c = Vec6::from_fn(|_, _| lcg(s) * 0.1);
        Desired {
            x_c,
            y_c,
            ydot_c,
            r_c: kc.r,
            rdot_c: kc.rdot,
            gammadot_c: kc.r.a * omega_c,
            gammaddot_c: Vec3::zeros(),
            xdot_c: kc.r.mul_vec(&y_c),
            xddot_c: kc.rdot.mul_vec(&y_c) + kc.r.mul_vec(&ydot_c),
        }
    }

    #[test]
    fn regressor_identity_at_random_states() {
        let prm = AirshipParams::default();
        let th = prm.theta();
        let m = mass_matrix(&th);
        let mut s = 3u64;
        let mut worst: f64 = 0.0;
        for munk in [false, true] {
            for g in [
                AdaptiveGains::PAPER_A,
                AdaptiveGains::PAPER_B,
                AdaptiveGains {
                    k_p: 2.0,
                    k_d: 5.0,
                    k_z: 1.5,
                    delta: 7.0,
                },
            ] {
                for _ in 0..200 {
                    let d = random_desired(&mut s);
                    let x = Vec6::new(
                        lcg(&mut s) * 0.8,
                        lcg(&mut s) * 1.2,
                        lcg(&mut s) * 3.0,
                        lcg(&mut s) * 300.0,
                        lcg(&mut s) * 300.0,
                        -20000.0 + lcg(&mut s) * 300.0,
                    );
                    let y = Vec6::from_fn(|i, _| lcg(&mut s) * if i < 3 { 0.3 } else { 10.0 });
                    let st = AdaptiveState {
                        zf1: Vec6::from_fn(|_, _| lcg(&mut s) * 30.0),
                        zf2: Vec6::from_fn(|_, _| lcg(&mut s) * 10.0),
                        yf: Reg::ZERO,
                        theta_hat: th,
                    };
                    let ctx = TrackingContext::new(&x, &y, &d.xref(), prm.g_m_s2, munk);
                    let b = b_vec(&ctx, &g, &st.zf1, &st.zf2);
                    let lhs = regressor(&ctx, &g, &b).mul_vec(&th);
                    let n12 = coriolis_gravity(
                        &Trig::new(&Vec3::new(x[0], x[1], x[2])),
                        &y,
                        prm.g_m_s2,
                        munk,
                    ) * th;
                    // The compact regressor keeps the sparsity the Reg type assumes.
                    let dense_y = regressor(&ctx, &g, &b).to_mat68();
                    assert!(dense_y.fixed_view::<3, 4>(3, 0).iter().all(|v| *v == 0.0));
                    let dn = dense::build(&x, &y, &d, &m, &n12);
                    let rhs = dn.h * (g.k_d * ctx.z2 + g.k_p * ctx.z1) + dn.hdot * b
                        - dn.c1 * ctx.z2
                        - dn.c2;
                    // Scale: the largest single term, so cancellation does not hide errors.
                    let scale = (dn.h * (g.k_d * ctx.z2 + g.k_p * ctx.z1))
                        .norm()
                        .max((dn.hdot * b).norm())
                        .max(dn.c2.norm());
                    let err = (lhs - rhs).norm() / scale;
                    worst = worst.max(err);
                    assert!(err < 1e-12, "relative error {err:e}");
                }
            }
        }
        eprintln!("regressor identity: worst relative error {worst:e}");
    }

    /// The factored evaluation (wrench = inner theta_est + ..., tau = P^T wrench, the merged
    /// adaptive law) equals the spec's formulas written out with dense matrices.
    #[test]
    fn evaluate_matches_spec_formulas() {
        let prm = AirshipParams::default();
        let th = prm.theta();
        let mut s = 5u64;
        let g = AdaptiveGains::PAPER_A;
        for _ in 0..50 {
            let d = random_desired(&mut s);
            let x = Vec6::new(
                lcg(&mut s) * 0.5,
                lcg(&mut s) * 0.5,
                lcg(&mut s) * 3.0,
                lcg(&mut s) * 300.0,
                lcg(&mut s) * 300.0,
                -20000.0,
            );
            let y = Vec6::from_fn(|i, _| lcg(&mut s) * if i < 3 { 0.3 } else { 10.0 });
            let mut yf = Reg::ZERO;
            for i in 0..3 {
                for j in 0..8 {
                    yf.top[i][j] = lcg(&mut s) * 1e-3;
                }
                for j in 0..4 {
                    yf.bot[i][j] = lcg(&mut s) * 1e-3;
                }
            }
            let st = AdaptiveState {
                zf1: Vec6::from_fn(|_, _| lcg(&mut s) * 30.0),
                zf2: Vec6::from_fn(|_, _| lcg(&mut s) * 10.0),
                yf,
                theta_hat: th * 1.1,
            };
            let ctx = TrackingContext::new(&x, &y, &d.xref(), prm.g_m_s2, false);
            let out = evaluate(&ctx, &g, &st);
            let b = b_vec(&ctx, &g, &st.zf1, &st.zf2);
            let ym = regressor(&ctx, &g, &b).to_mat68();
            let yfm = yf.to_mat68();
            let kappa = g.delta * yfm.transpose() * st.zf2;
            let est = st.theta_hat + kappa;
            let tau = -(ym * est) - g.delta * yfm * (yfm.transpose() * b);
            let dth = g.delta * (g.k_z * yfm - ym).transpose() * st.zf2
                + g.delta * yfm.transpose() * (g.k_d * st.zf2 + g.k_p * st.zf1);
            assert!((out.tau(&ctx) - tau).norm() <= 1e-12 * tau.norm());
            assert!(
                (ctx.kin.r.to_mat6().transpose() * tau - out.wrench).norm()
                    <= 1e-12 * out.wrench.norm()
            );
            assert!((out.theta_est - est).norm() <= 1e-14 * est.norm());
            assert!((out.deriv.theta_hat - dth).norm() <= 1e-12 * dth.norm().max(1e-30));
            assert!(
                (out.deriv.yf.to_mat68() - (ym - g.k_z * yfm)).abs().max()
                    <= 1e-12 * ym.abs().max()
            );
        }
    }

    #[test]
    fn gain_conditions() {
        assert!(AdaptiveGains::PAPER_A.validate().is_ok());
        assert!(AdaptiveGains::PAPER_B.validate().is_ok());
        let e = AdaptiveGains {
            delta: 0.2,
            ..AdaptiveGains::PAPER_A
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(e.contains("gains.delta") && e.contains("1/k_d"), "{e}");
        // k_z^2 - k_z k_d + k_p = 0: k_z = 2, k_d = 3, k_p = 2.
        let e = AdaptiveGains {
            k_p: 2.0,
            k_d: 3.0,
            k_z: 2.0,
            delta: 1.0,
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(e.contains("k_z^2 - k_z k_d + k_p"), "{e}");
        assert!(AdaptiveGains {
            k_p: -1.0,
            ..AdaptiveGains::PAPER_A
        }
        .validate()
        .is_err());
        assert!(AdaptiveGains {
            k_d: f64::NAN,
            ..AdaptiveGains::PAPER_A
        }
        .validate()
        .is_err());
    }

    #[test]
    fn paper_initial_filters() {
        let z1 = Vec6::new(0.0, -0.3805064, 0.0, -300.0, -500.0, 200.0);
        let z2 = Vec6::new(0.0, 0.0, 0.01, 0.0, 0.0, 2.0);
        let g = AdaptiveGains::PAPER_A;
        assert_eq!(g.d(), 73.0);
        let (zf1, _) = g.initial_filters(&z1, &z2);
        let want = Vec6::new(0.0, -0.0364869, -1.36986e-4, -28.76712, -47.94521, 19.15068);
        for i in 0..6 {
            assert!(
                (zf1[i] - want[i]).abs() <= 5e-6 * want[i].abs().max(1e-4),
                "zf1[{i}] = {}",
                zf1[i]
            );
        }
    }
}
