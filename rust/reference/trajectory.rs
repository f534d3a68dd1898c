//! Position reference trajectories `zeta_c(t)` (docs/model.md section 4).
//!
//! Frame and units: `zeta_c` is the desired position of the body origin (centre of volume) in the
//! NED Earth frame (x north, y east, z down), in m; time `t` in s. Altitude is `-z`, so a climbing
//! path has a *negative* `z` rate. [`Derivs`] holds `zeta_c` and its 1st..4th time derivatives
//! (m/s^k), all exact (analytic); the 4th derivative is needed for the desired angular
//! acceleration.

use crate::error::{check_finite, check_positive};
use crate::{SimError, Vec3};

/// `d[k] = d^k zeta_c / dt^k` (m/s^k, NED), `k = 0..=4`.
#[derive(Debug, Clone, Copy)]
pub struct Derivs {
    pub d: [Vec3; 5],
}

/// A position reference with exact derivatives up to 4th order.
pub trait Trajectory: Send + Sync + std::fmt::Debug {
    /// `zeta_c(t)` and its 1st..4th derivatives at time `t_s` (s).
    fn eval(&self, t_s: f64) -> Derivs;

    /// [`Trajectory::eval`] at two times: `[eval(t_s[0]), eval(t_s[1])]`, bit for bit (an
    /// override may compute both on two SIMD lanes, but with each lane's IEEE operations those
    /// of `eval`).
    #[inline]
    fn eval2(&self, t_s: [f64; 2]) -> [Derivs; 2] {
        [self.eval(t_s[0]), self.eval(t_s[1])]
    }
}

/// Helix around a vertical axis:
/// `zeta_c = [cx + R sin(w t + ph), cy + R cos(w t + ph), cz - climb t]`.
///
/// With `w > 0` and `ph = 0` the path starts east of the centre heading north and turns west: a
/// left turn, counter-clockwise seen from above (so the Frenet binormal points up, `e_b3 < 0`,
/// `sigma = -1`). A positive `climb_m_s` climbs (altitude `-z` grows).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Helix {
    /// Radius R (m), > 0.
    pub radius_m: f64,
    /// Angular rate w (rad/s), nonzero; its sign sets the turning sense.
    pub rate_rad_s: f64,
    /// Climb rate (m/s, positive = up, i.e. `zD` decreases).
    pub climb_m_s: f64,
    /// Centre `[cx, cy, cz]` of the helix at t = 0 (m, NED).
    pub center_m: Vec3,
    /// Phase ph (rad).
    pub phase_rad: f64,
}

impl Helix {
    /// A validated helix.
    pub fn new(
        radius_m: f64,
        rate_rad_s: f64,
        climb_m_s: f64,
        center_m: Vec3,
        phase_rad: f64,
    ) -> Result<Self, SimError> {
        let h = Helix {
            radius_m,
            rate_rad_s,
            climb_m_s,
            center_m,
            phase_rad,
        };
        h.validate()?;
        Ok(h)
    }

    /// The paper's helix `[500 sin(0.01 t), 500 cos(0.01 t), -2 t - 20000]`.
    pub fn paper() -> Self {
        Helix {
            radius_m: 500.0,
            rate_rad_s: 0.01,
            climb_m_s: 2.0,
            center_m: Vec3::new(0.0, 0.0, -20000.0),
            phase_rad: 0.0,
        }
    }

    /// A horizontal circle (climb 0, phase 0). Not validated: call [`Helix::validate`].
    pub fn circle(radius_m: f64, rate_rad_s: f64, center_m: Vec3) -> Self {
        Helix {
            radius_m,
            rate_rad_s,
            climb_m_s: 0.0,
            center_m,
            phase_rad: 0.0,
        }
    }

    /// All fields finite, radius > 0, rate != 0.
    pub fn validate(&self) -> Result<(), SimError> {
        check_positive("helix.radius_m", self.radius_m)?;
        check_finite("helix.rate_rad_s", self.rate_rad_s)?;
        if self.rate_rad_s == 0.0 {
            return Err(SimError::config(
                "helix.rate_rad_s",
                self.rate_rad_s,
                "must be nonzero (a zero rate is a fixed point; use a Line)",
            ));
        }
        check_finite("helix.climb_m_s", self.climb_m_s)?;
        check_finite("helix.center_m[0]", self.center_m.x)?;
        check_finite("helix.center_m[1]", self.center_m.y)?;
        check_finite("helix.center_m[2]", self.center_m.z)?;
        check_finite("helix.phase_rad", self.phase_rad)?;
        Ok(())
    }
}

impl Trajectory for Helix {
    #[inline]
    fn eval(&self, t_s: f64) -> Derivs {
        let (r, w) = (self.radius_m, self.rate_rad_s);
        let (s, c) = crate::fastmath::sin_cos(w * t_s + self.phase_rad);
        let (rw, rw2) = (r * w, r * w * w);
        let (rw3, rw4) = (rw2 * w, rw2 * w * w);
        let cm = &self.center_m;
        Derivs {
            d: [
                Vec3::new(cm.x + r * s, cm.y + r * c, cm.z - self.climb_m_s * t_s),
                Vec3::new(rw * c, -rw * s, -self.climb_m_s),
                Vec3::new(-rw2 * s, -rw2 * c, 0.0),
                Vec3::new(-rw3 * c, rw3 * s, 0.0),
                Vec3::new(rw4 * s, rw4 * c, 0.0),
            ],
        }
    }

    /// Both times on two SSE2 lanes ([`crate::fastmath::sin_cos_lanes`]), the operations of
    /// `eval` per lane (with the lane operand first: the same IEEE products and sums).
    #[cfg(target_arch = "x86_64")]
    #[inline]
    fn eval2(&self, t_s: [f64; 2]) -> [Derivs; 2] {
        use crate::simd::{Lane4, Pd2};
        let (r, w) = (self.radius_m, self.rate_rad_s);
        let t = Pd2::new(t_s[0], t_s[1]);
        let (s, c) = crate::fastmath::sin_cos_lanes(t * w + self.phase_rad);
        let (rw, rw2) = (r * w, r * w * w);
        let (rw3, rw4) = (rw2 * w, rw2 * w * w);
        let cm = &self.center_m;
        let rows = [
            [
                s * r + cm.x,
                c * r + cm.y,
                Pd2::splat(cm.z) - t * self.climb_m_s,
            ],
            [c * rw, s * -rw, Pd2::splat(-self.climb_m_s)],
            [s * -rw2, c * -rw2, Pd2::splat(0.0)],
            [c * -rw3, s * rw3, Pd2::splat(0.0)],
            [s * rw4, c * rw4, Pd2::splat(0.0)],
        ];
        let mut out = [Derivs {
            d: [Vec3::zeros(); 5],
        }; 2];
        for (k, row) in rows.iter().enumerate() {
            out[0].d[k] = Vec3::new(row[0].lo(), row[1].lo(), row[2].lo());
            out[1].d[k] = Vec3::new(row[0].hi(), row[1].hi(), row[2].hi());
        }
        out
    }
}

/// Straight line at constant velocity: `zeta_c = start + velocity t` (m, m/s, NED).
///
/// A line has no curvature, so it needs [`crate::reference::AttitudeMode::Level`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    pub start_m: Vec3,
    pub velocity_m_s: Vec3,
}

impl Line {
    /// A validated line.
    pub fn new(start_m: Vec3, velocity_m_s: Vec3) -> Result<Self, SimError> {
        let l = Line {
            start_m,
            velocity_m_s,
        };
        l.validate()?;
        Ok(l)
    }

    /// All components finite and `|velocity| > 0`.
    pub fn validate(&self) -> Result<(), SimError> {
        for k in 0..3 {
            check_finite(&format!("line.start_m[{k}]"), self.start_m[k])?;
            check_finite(&format!("line.velocity_m_s[{k}]"), self.velocity_m_s[k])?;
        }
        let speed = self.velocity_m_s.norm();
        if speed <= 0.0 {
            return Err(SimError::config(
                "line.velocity_m_s",
                format!(
                    "[{}, {}, {}]",
                    self.velocity_m_s.x, self.velocity_m_s.y, self.velocity_m_s.z
                ),
                "speed must be > 0 (the desired attitude is undefined at rest)",
            ));
        }
        Ok(())
    }
}

impl Trajectory for Line {
    #[inline]
    fn eval(&self, t_s: f64) -> Derivs {
        let z = Vec3::zeros();
        Derivs {
            d: [
                self.start_m + self.velocity_m_s * t_s,
                self.velocity_m_s,
                z,
                z,
                z,
            ],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_helix_closed_form() {
        let h = Helix::paper();
        h.validate().unwrap();
        for t in [0.0, 17.3, 250.0, 1234.5] {
            let d = h.eval(t).d;
            let (s, c) = (0.01 * t).sin_cos();
            let want = [
                Vec3::new(500.0 * s, 500.0 * c, -2.0 * t - 20000.0),
                Vec3::new(5.0 * c, -5.0 * s, -2.0),
                Vec3::new(-0.05 * s, -0.05 * c, 0.0),
                Vec3::new(-5e-4 * c, 5e-4 * s, 0.0),
                Vec3::new(5e-6 * s, 5e-6 * c, 0.0),
            ];
            for k in 0..5 {
                let err = (d[k] - want[k]).norm() / want[k].norm();
                assert!(err < 1e-14, "t = {t}, order {k}: err {err:e}");
            }
        }
    }

    /// Every derivative against an 8th-order central difference of the next lower one.
    #[test]
    fn helix_derivatives_match_finite_differences() {
        let h = Helix::new(320.0, -0.03, -1.5, Vec3::new(10.0, -20.0, -18000.0), 0.7).unwrap();
        let c = [1.0 / 280.0, -4.0 / 105.0, 0.2, -0.8];
        let step = 0.05;
        for t in [0.0, 3.3, 91.0] {
            let at = |k: i32| h.eval(t + k as f64 * step).d;
            for order in 0..4 {
                let mut fd = Vec3::zeros();
                for (i, ci) in c.iter().enumerate() {
                    let k = 4 - i as i32;
                    fd += (at(-k)[order] - at(k)[order]) * *ci;
                }
                fd /= step;
                let exact = h.eval(t).d[order + 1];
                let err = (fd - exact).norm() / exact.norm();
                assert!(err < 1e-9, "t = {t}, order {}: rel err {err:e}", order + 1);
            }
        }
    }

    /// `eval2` against two `eval` calls, bit for bit, on time pairs over `[-t_end, t_end]`
    /// and special times (libm range of `sin_cos`, NaN, infinities).
    fn check_eval2(traj: &dyn Trajectory, t_end: f64) {
        let mut times: Vec<f64> = (0..=2000)
            .map(|i| t_end * (i as f64 / 1000.0 - 1.0))
            .collect();
        times.extend([
            0.0,
            -0.0,
            1e7,
            -3e8,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ]);
        for (i, &ta) in times.iter().enumerate() {
            let n = times.len();
            for tb in [times[(i + 1) % n], times[(i * 7 + 3) % n], ta + 5e-4, ta] {
                let got = traj.eval2([ta, tb]);
                for (g, t) in got.iter().zip([ta, tb]) {
                    let want = traj.eval(t);
                    for k in 0..5 {
                        for j in 0..3 {
                            assert_eq!(
                                g.d[k][j].to_bits(),
                                want.d[k][j].to_bits(),
                                "{traj:?} t = {t} d[{k}][{j}]"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn eval2_is_two_evals() {
        check_eval2(&Helix::paper(), 5000.0);
        let h = Helix::new(320.0, -0.03, -1.5, Vec3::new(10.0, -20.0, -18000.0), 0.7).unwrap();
        check_eval2(&h, 5000.0);
        // w t + ph beyond the fast range 1e5 of sin_cos (and back inside).
        check_eval2(
            &Helix::new(50.0, 40.0, 0.0, Vec3::zeros(), -2.0).unwrap(),
            4000.0,
        );
        let l = Line::new(Vec3::new(1.0, 2.0, -3.0), Vec3::new(4.0, -1.0, 0.5)).unwrap();
        check_eval2(&l, 100.0);
        let term = |axis, amplitude_m, omega_rad_s, phase_rad| crate::reference::Term {
            axis,
            amplitude_m,
            omega_rad_s,
            phase_rad,
        };
        let f = crate::reference::Fourier::new(
            Vec3::new(0.0, 0.0, -20000.0),
            Vec3::new(0.0, 0.0, -3.0),
            vec![term(0, 300.0, 0.02, 0.0), term(1, 40.0, 0.045, 1.9)],
        )
        .unwrap();
        check_eval2(&f, 300.0);
    }

    #[test]
    fn line_eval() {
        let l = Line::new(Vec3::new(1.0, 2.0, -3.0), Vec3::new(4.0, -1.0, 0.5)).unwrap();
        let d = l.eval(2.0).d;
        assert_eq!(d[0], Vec3::new(9.0, 0.0, -2.0));
        assert_eq!(d[1], Vec3::new(4.0, -1.0, 0.5));
        for dk in &d[2..] {
            assert_eq!(*dk, Vec3::zeros());
        }
    }

    #[test]
    fn validation_rejects_bad_parameters() {
        let c = Vec3::new(0.0, 0.0, -20000.0);
        assert!(Helix::circle(100.0, 0.02, c).validate().is_ok());
        assert!(matches!(
            Helix::circle(0.0, 0.02, c).validate(),
            Err(SimError::Config { .. })
        ));
        assert!(matches!(
            Helix::circle(-5.0, 0.02, c).validate(),
            Err(SimError::Config { .. })
        ));
        assert!(matches!(
            Helix::circle(100.0, 0.0, c).validate(),
            Err(SimError::Config { .. })
        ));
        assert!(Helix::circle(100.0, f64::NAN, c).validate().is_err());
        assert!(Helix::new(100.0, 0.01, f64::INFINITY, c, 0.0).is_err());
        assert!(Helix::new(100.0, 0.01, 1.0, Vec3::new(f64::NAN, 0.0, 0.0), 0.0).is_err());
        assert!(Helix::new(100.0, 0.01, 1.0, c, f64::NAN).is_err());
        match Line::new(Vec3::zeros(), Vec3::zeros()) {
            Err(SimError::Config { param, .. }) => assert_eq!(param, "line.velocity_m_s"),
            other => panic!("expected a Config error, got {other:?}"),
        }
        assert!(Line::new(Vec3::new(f64::NAN, 0.0, 0.0), Vec3::x()).is_err());
        assert!(Line::new(Vec3::zeros(), Vec3::new(1.0, f64::INFINITY, 0.0)).is_err());
    }
}
