//! Certainty-equivalence (Slotine-Li) adaptive controller in the error coordinates of
//! `docs/model.md` section 5, the baseline of `docs/model.md` section 13.
//!
//! Same error dynamics `H z2dot + C1 z2 + C2 = tau` and the same parameter vector theta as the
//! immersion-and-invariance controller ([`crate::control::adaptive`]):
//!
//! * sliding variable `s = z2 + lambda z1` (rad/s and m/s, x coordinates: Euler-angle rates
//!   first, then NED velocity);
//! * regressor `W` (6x8) defined by `W theta = H lambda z2 - C1 z2 - C2 + (1/2) Hdot s`,
//!   evaluated in the factored form `W = P^T [ L(a) + T - (P Rdot)^T L(P s / 2) ]`,
//!   `a = P (lambda z2 + Rdot (y - P s / 2) - xddot_c)` (two `L(.)` evaluations, the same
//!   bracket as the I&I regressor; derivation in `docs/derivations.md` section 6);
//! * control `tau = -W thetahat - K s`, body wrench `R^T tau = -[bracket] thetahat - R^T K s`
//!   (because `R^T P^T = I`, `W thetahat` is never formed);
//! * adaptive law `thetahat_dot = Gamma W^T s = Gamma [bracket]^T (P s)`.
//!
//! Scaling (`docs/model.md` section 13, choice): `Gamma = gamma diag(thetahat(0))^2` (`gamma` in
//! 1/J: `W^T s` is a power per unit of theta, so `gamma` is the relative adaptation rate per
//! joule of "sliding power", the same number for every parameter whatever its magnitude), and
//! one of two dampings ([`CeDamping`]), `k_s` in 1/s:
//! * [`CeDamping::Diagonal`], docs/model.md section 13's: `K = k_s diag(M(thetahat(0)))` (kg m^2/s, kg/s);
//! * [`CeDamping::Inertial`]: `K(t) = k_s H(thetahat(0)) = k_s P^T M(thetahat(0)) P`, positive
//!   definite at every instant, so `Vdot = -s^T K s <= 0` still holds; the body wrench of
//!   `-K s` is `-k_s M(thetahat(0)) (P s)` (no `R^T` product). With it `s` decays at about
//!   `k_s` on every axis (`H^-1 K ~ k_s I`), where the diagonal `K` couples the large position
//!   part of `s` into roll through the `m z_g` entries of `H^-1` (`docs/comparison.md`).
//!
//! Lyapunov function `V = s^T H s / 2 + (thetahat - theta)^T Gamma^-1 (thetahat - theta) / 2`,
//! `Vdot = -s^T K s` along every ideal run (no skew-symmetry argument needed: `Hdot s / 2` sits
//! in `W`).

use crate::control::row_products as ctl_rows;
use crate::control::tracking::TrackingContext;
use crate::dynamics::mass_matrix;
use crate::dynamics::reg::Reg;
use crate::dynamics::rows::{self, Rows};
use crate::error::{check_finite, check_positive, SimError};
use crate::simd::{Lane4, F4};
use crate::{Mat6, Vec6, Vec8};

/// Numbers in the controller's integrated state: `thetahat` (8).
pub const STATE_LEN: usize = 8;

/// Which damping matrix `K` the control law uses (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CeDamping {
    /// `K = k_s diag(M(thetahat(0)))` (constant, x coordinates), `docs/model.md` section 13.
    Diagonal,
    /// `K(t) = k_s P^T M(thetahat(0)) P = k_s H(thetahat(0))`.
    Inertial,
}

impl CeDamping {
    pub fn parse(s: &str) -> Result<Self, SimError> {
        match s {
            "diagonal" => Ok(CeDamping::Diagonal),
            "inertial" => Ok(CeDamping::Inertial),
            other => Err(SimError::config(
                "gains.damping",
                format!("{other:?}"),
                "must be \"diagonal\" or \"inertial\"",
            )),
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            CeDamping::Diagonal => "diagonal",
            CeDamping::Inertial => "inertial",
        }
    }
}

/// Gains of the certainty-equivalence controller (the scalars; the per-axis and
/// per-parameter scaling by `thetahat(0)` is [`CeScaled`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CeGains {
    /// `lambda` of `s = z2 + lambda z1` (1/s), > 0.
    pub lambda_per_s: f64,
    /// `k_s` of `K = k_s diag(M(thetahat(0)))` (1/s), > 0.
    pub k_s_per_s: f64,
    /// `gamma` of `Gamma = gamma diag(thetahat(0))^2` (1/J), >= 0 (0: no adaptation).
    pub gamma_per_j: f64,
    /// The damping matrix `K`.
    pub damping: CeDamping,
}

impl CeGains {
    /// The gains chosen by the tuning protocol of `docs/comparison.md` (`benches/ce_tuning.py`:
    /// band entry within 20 % of I&I gain set A's on the paper scenario, peak roll <= 0.2 rad,
    /// least control energy).
    pub const TUNED: CeGains = CeGains {
        lambda_per_s: 1.5,
        k_s_per_s: 2.0,
        gamma_per_j: 1e-12,
        damping: CeDamping::Inertial,
    };

    /// `lambda > 0`, `k_s > 0`, `gamma >= 0`, all finite.
    pub fn validate(&self) -> Result<(), SimError> {
        check_positive("gains.lambda_per_s", self.lambda_per_s)?;
        check_positive("gains.k_s_per_s", self.k_s_per_s)?;
        check_finite("gains.gamma_per_j", self.gamma_per_j)?;
        if self.gamma_per_j < 0.0 {
            return Err(SimError::config(
                "gains.gamma_per_j",
                self.gamma_per_j,
                "must be >= 0 (Gamma must be positive semi-definite)",
            ));
        }
        Ok(())
    }

    /// `K` and `Gamma` scaled by the initial estimate. `diag(M(thetahat(0)))` must be positive
    /// (it is `[theta_1, theta_2, theta_3, theta_5, theta_6, theta_6]`, inertias and masses) and,
    /// for the inertial damping, `M(thetahat(0))` positive definite.
    pub fn scaled(&self, theta_hat0: &Vec8) -> Result<CeScaled, SimError> {
        self.validate()?;
        let m_diag = mass_matrix(theta_hat0).diagonal();
        for (i, idx) in [0usize, 1, 2, 4, 5, 5].iter().enumerate() {
            if !(m_diag[i] > 0.0) {
                return Err(SimError::config(
                    format!("theta_hat0[{idx}]"),
                    theta_hat0[*idx],
                    "must be > 0 for the certainty-equivalence controller (K = k_s diag(M(theta_hat0)) must be positive definite)",
                ));
            }
        }
        let m0 = mass_matrix(theta_hat0);
        if self.damping == CeDamping::Inertial && m0.cholesky().is_none() {
            return Err(SimError::config(
                "theta_hat0",
                "nominal",
                "M(theta_hat0) must be positive definite for the inertial damping K = k_s P^T M(theta_hat0) P",
            ));
        }
        Ok(CeScaled {
            lambda: self.lambda_per_s,
            damping: self.damping,
            k: self.k_s_per_s * m_diag,
            k_m0: self.k_s_per_s * m0,
            gamma: self.gamma_per_j * theta_hat0.component_mul(theta_hat0),
        })
    }
}

/// The gains as the control law uses them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CeScaled {
    /// `lambda` (1/s).
    pub lambda: f64,
    pub damping: CeDamping,
    /// Diagonal of `K` for [`CeDamping::Diagonal`] (kg m^2/s for the three attitude axes,
    /// kg/s for the three positions).
    pub k: Vec6,
    /// `k_s M(thetahat(0))` for [`CeDamping::Inertial`] (`K = P^T k_m0 P`).
    pub k_m0: Mat6,
    /// Diagonal of `Gamma` (units of theta^2 / J).
    pub gamma: Vec8,
}

/// `s = z2 + lambda z1`.
#[inline(always)]
pub fn sliding<V>(ctx: &TrackingContext<V>, lambda: f64) -> Vec6 {
    ctx.z2 + lambda * ctx.z1
}

/// The bracket `R^T W = T + L(a) - (P Rdot)^T L(P s / 2)` as rows, and `P s`.
#[inline(always)]
fn inner<V: Lane4>(ctx: &TrackingContext<V>, lambda: f64, s: &Vec6) -> (Rows<V>, Vec6) {
    let kin = &ctx.kin;
    let ps = kin.p_mul(s);
    let half_ps = 0.5 * ps;
    let a = kin.p_mul(&(lambda * ctx.z2 + (kin.rdot_mul(&(ctx.y - half_ps)) - ctx.xddot_c)));
    (ctl_rows::inner(&ctx.t_rows, &ctx.p_rdot, &a, &half_ps), ps)
}

/// The regressor `W` at the given context.
pub fn regressor(ctx: &TrackingContext, lambda: f64) -> Reg {
    let s = sliding(ctx, lambda);
    let (m, _) = inner::<F4>(ctx, lambda, &s);
    rows::reg_of(&ctl_rows::p_tr_mul(&ctx.kin.p, &m))
}

/// Evaluate the controller at its state `thetahat` (read in place): writes `thetahat_dot =
/// Gamma W^T s` into `deriv` and returns the body wrench `R^T tau` it asks for and `s`.
/// `tau = -W thetahat - K s` in the error coordinates.
#[inline(always)]
pub fn evaluate_into<V: Lane4>(
    ctx: &TrackingContext<V>,
    g: &CeScaled,
    state: &[f64; STATE_LEN],
    deriv: &mut [f64; STATE_LEN],
) -> (Vec6, Vec6) {
    let theta_hat = Vec8::from_column_slice(state);
    let s = sliding(ctx, g.lambda);
    let (m, ps) = inner(ctx, g.lambda, &s);
    let m_th = rows::mul_vec(&m, &theta_hat);
    // W^T s = (P^T m)^T s = m^T (P s).
    let [wts] = ctl_rows::tr_mul(&m, [&ps]);
    // R^T K s: R^T diag(k) s, or R^T P^T k_m0 P s = k_m0 (P s).
    let damping = match g.damping {
        CeDamping::Diagonal => ctx.kin.r_tr_mul(&g.k.component_mul(&s)),
        CeDamping::Inertial => g.k_m0 * ps,
    };
    let wrench = -m_th - damping;
    for j in 0..STATE_LEN {
        deriv[j] = g.gamma[j] * wts[j];
    }
    (wrench, s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::tracking::dense;
    use crate::dynamics::coriolis_gravity;
    use crate::kinematics::Trig;
    use crate::params::AirshipParams;
    use crate::{Mat6, Vec3};

    use crate::test_util::lcg;

    /// The dense damping matrix `K` at the context's attitude.
    fn dense_k(sc: &CeScaled, ctx: &TrackingContext) -> Mat6 {
        match sc.damping {
            CeDamping::Diagonal => Mat6::from_diagonal(&sc.k),
            CeDamping::Inertial => {
                let p = ctx.kin.p.to_mat6();
                p.transpose() * sc.k_m0 * p
            }
        }
    }

    use crate::test_util::random_desired;

    fn random_plant_state(s: &mut u64) -> (Vec6, Vec6) {
        let x = Vec6::new(
            lcg(s) * 0.8,
            lcg(s) * 1.2,
            lcg(s) * 3.0,
            lcg(s) * 300.0,
            lcg(s) * 300.0,
            -20000.0 + lcg(s) * 300.0,
        );
        let y = Vec6::from_fn(|i, _| lcg(s) * if i < 3 { 0.3 } else { 10.0 });
        (x, y)
    }

    /// `W theta = H lambda z2 - C1 z2 - C2 + (1/2) Hdot s` (docs/model.md section 13) against
    /// H, Hdot, C1, C2 built densely from M, R, Rdot (docs/model.md section 5), at 1200 random
    /// states, with and without the Munk terms, for three lambdas; and the sparsity `Reg`
    /// assumes.
    #[test]
    fn regressor_identity_at_random_states() {
        let prm = AirshipParams::default();
        let th = prm.theta();
        let m = mass_matrix(&th);
        let mut seed = 11u64;
        let mut worst: f64 = 0.0;
        for munk in [false, true] {
            for lambda in [0.3, 1.0, 4.0] {
                for _ in 0..200 {
                    let d = random_desired(&mut seed);
                    let (x, y) = random_plant_state(&mut seed);
                    let ctx = TrackingContext::new(&x, &y, &d.xref(), prm.g_m_s2, munk);
                    let w = regressor(&ctx, lambda);
                    let dense_w = w.to_mat68();
                    assert!(dense_w.fixed_view::<3, 4>(3, 0).iter().all(|v| *v == 0.0));
                    let lhs = dense_w * th;
                    let n12 = coriolis_gravity(
                        &Trig::new(&Vec3::new(x[0], x[1], x[2])),
                        &y,
                        prm.g_m_s2,
                        munk,
                    ) * th;
                    let dn = dense::build(&x, &y, &d, &m, &n12);
                    let s = ctx.z2 + lambda * ctx.z1;
                    let rhs =
                        dn.h * (lambda * ctx.z2) - dn.c1 * ctx.z2 - dn.c2 + 0.5 * (dn.hdot * s);
                    // Scale: the largest single term, so cancellation does not hide errors.
                    let scale = (dn.h * (lambda * ctx.z2))
                        .norm()
                        .max((dn.c1 * ctx.z2).norm())
                        .max((dn.hdot * s).norm())
                        .max(dn.c2.norm());
                    let err = (lhs - rhs).norm() / scale;
                    worst = worst.max(err);
                    assert!(err < 1e-12, "relative error {err:e}");
                }
            }
        }
        eprintln!("CE regressor identity: worst relative error {worst:e}");
    }

    /// The factored evaluation equals the formulas of docs/model.md section 13 with dense matrices:
    /// `tau = -W thetahat - K s` (wrench `R^T tau`), `thetahat_dot = Gamma W^T s`; and the
    /// scaling `K = k_s diag(M(thetahat(0)))`, `Gamma = gamma diag(thetahat(0))^2`.
    #[test]
    fn evaluate_matches_spec_formulas() {
        let prm = AirshipParams::default();
        let th = prm.theta();
        let th0 = Vec8::from(crate::scenario::PAPER_THETA_HAT0);
        for damping in [CeDamping::Diagonal, CeDamping::Inertial] {
            evaluate_matches_spec_formulas_with(damping, &th0, &th, &prm);
        }
    }

    fn evaluate_matches_spec_formulas_with(
        damping: CeDamping,
        th0: &Vec8,
        th: &Vec8,
        prm: &AirshipParams,
    ) {
        let g = CeGains {
            lambda_per_s: 0.7,
            k_s_per_s: 1.3,
            gamma_per_j: 2e-6,
            damping,
        };
        let sc = g.scaled(th0).unwrap();
        assert_eq!(sc.k_m0, 1.3 * mass_matrix(th0));
        let m0 = mass_matrix(th0);
        for i in 0..6 {
            assert_eq!(sc.k[i], 1.3 * m0[(i, i)]);
        }
        for j in 0..8 {
            assert_eq!(sc.gamma[j], 2e-6 * (th0[j] * th0[j]));
        }
        let mut seed = 5u64;
        for _ in 0..50 {
            let d = random_desired(&mut seed);
            let (x, y) = random_plant_state(&mut seed);
            let ctx = TrackingContext::new(&x, &y, &d.xref(), prm.g_m_s2, false);
            let theta_hat = th.component_mul(&Vec8::from_fn(|_, _| 1.0 + 0.3 * lcg(&mut seed)));
            let mut deriv = [0.0; STATE_LEN];
            let mut state = [0.0; STATE_LEN];
            state.copy_from_slice(theta_hat.as_slice());
            let (wrench, s) = evaluate_into::<F4>(&ctx, &sc, &state, &mut deriv);
            let wm = regressor(&ctx, g.lambda_per_s).to_mat68();
            let s_want = ctx.z2 + g.lambda_per_s * ctx.z1;
            assert!((s - s_want).norm() <= 1e-15 * s_want.norm());
            let tau = -(wm * theta_hat) - dense_k(&sc, &ctx) * s_want;
            let wrench_want = ctx.kin.r.to_mat6().transpose() * tau;
            assert!(
                (wrench - wrench_want).norm() <= 1e-12 * wrench_want.norm(),
                "{wrench} vs {wrench_want}"
            );
            let dth = sc.gamma.component_mul(&(wm.transpose() * s_want));
            let got = Vec8::from_column_slice(&deriv);
            assert!((got - dth).norm() <= 1e-12 * dth.norm());
        }
    }

    #[test]
    fn gain_conditions_name_the_gain() {
        assert!(CeGains::TUNED.validate().is_ok());
        let bad = [
            (
                CeGains {
                    lambda_per_s: 0.0,
                    ..CeGains::TUNED
                },
                "gains.lambda_per_s",
            ),
            (
                CeGains {
                    lambda_per_s: f64::NAN,
                    ..CeGains::TUNED
                },
                "gains.lambda_per_s",
            ),
            (
                CeGains {
                    k_s_per_s: -1.0,
                    ..CeGains::TUNED
                },
                "gains.k_s_per_s",
            ),
            (
                CeGains {
                    k_s_per_s: f64::NAN,
                    ..CeGains::TUNED
                },
                "gains.k_s_per_s",
            ),
            (
                CeGains {
                    gamma_per_j: -1e-9,
                    ..CeGains::TUNED
                },
                "gains.gamma_per_j",
            ),
            (
                CeGains {
                    gamma_per_j: f64::NAN,
                    ..CeGains::TUNED
                },
                "gains.gamma_per_j",
            ),
        ];
        for (g, name) in bad {
            let e = g.validate().unwrap_err().to_string();
            assert!(e.contains(name), "{e}");
        }
        // gamma = 0 (no adaptation) is allowed.
        assert!(CeGains {
            gamma_per_j: 0.0,
            ..CeGains::TUNED
        }
        .validate()
        .is_ok());
        let mut th0 = Vec8::from(crate::scenario::PAPER_THETA_HAT0);
        th0[4] = -1.0;
        let e = CeGains::TUNED.scaled(&th0).unwrap_err().to_string();
        assert!(e.contains("theta_hat0[4]"), "{e}");
        // Positive diagonal, indefinite M: |m x_g| larger than sqrt(I_y m).
        let mut th0 = Vec8::from(crate::scenario::PAPER_THETA_HAT0);
        th0[6] = 1e7;
        let e = CeGains::TUNED.scaled(&th0).unwrap_err().to_string();
        assert!(e.contains("positive definite"), "{e}");
        let diag = CeGains {
            damping: CeDamping::Diagonal,
            ..CeGains::TUNED
        };
        assert!(diag.scaled(&th0).is_ok());
    }
}
