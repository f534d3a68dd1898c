//! A general smooth trajectory: a line plus a finite sum of sinusoids per axis,
//!
//! `zeta_c(t) = offset + velocity t + sum_k a_k sin(w_k t + ph_k) e_{axis_k}` (m, NED; t in s),
//!
//! with exact derivatives of every order. It covers the built-ins (a helix is one sine per
//! horizontal axis, phase-shifted by pi/2, plus a climb), figure-eights, Lissajous patterns,
//! racetracks approximated by a few harmonics, ... The terms are fixed at construction; `eval`
//! allocates nothing.

use crate::error::{check_finite, SimError};
use crate::reference::trajectory::{Derivs, Trajectory};
use crate::Vec3;

/// Most sinusoidal terms one trajectory may have.
pub const MAX_TERMS: usize = 64;

/// One sinusoid `amplitude sin(omega t + phase)` on one axis (0 = north, 1 = east, 2 = down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Term {
    pub axis: usize,
    pub amplitude_m: f64,
    pub omega_rad_s: f64,
    pub phase_rad: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Fourier {
    pub offset_m: Vec3,
    pub velocity_m_s: Vec3,
    pub terms: Vec<Term>,
}

impl Fourier {
    /// A validated trajectory: finite numbers, axes in 0..3, at most [`MAX_TERMS`] terms.
    pub fn new(offset_m: Vec3, velocity_m_s: Vec3, terms: Vec<Term>) -> Result<Self, SimError> {
        for i in 0..3 {
            check_finite(&format!("fourier.offset_m[{i}]"), offset_m[i])?;
            check_finite(&format!("fourier.velocity_m_s[{i}]"), velocity_m_s[i])?;
        }
        if terms.len() > MAX_TERMS {
            return Err(SimError::config(
                "fourier.terms",
                terms.len(),
                format!("at most {MAX_TERMS} terms"),
            ));
        }
        for (k, t) in terms.iter().enumerate() {
            if t.axis > 2 {
                return Err(SimError::config(
                    format!("fourier.terms[{k}].axis"),
                    t.axis,
                    "must be 0 (north), 1 (east) or 2 (down)",
                ));
            }
            check_finite(&format!("fourier.terms[{k}].amplitude_m"), t.amplitude_m)?;
            check_finite(&format!("fourier.terms[{k}].omega_rad_s"), t.omega_rad_s)?;
            check_finite(&format!("fourier.terms[{k}].phase_rad"), t.phase_rad)?;
        }
        Ok(Fourier {
            offset_m,
            velocity_m_s,
            terms,
        })
    }
}

impl Trajectory for Fourier {
    #[inline]
    fn eval(&self, t_s: f64) -> Derivs {
        let mut d = [Vec3::zeros(); 5];
        d[0] = self.offset_m + self.velocity_m_s * t_s;
        d[1] = self.velocity_m_s;
        for t in &self.terms {
            let (s, c) = (t.omega_rad_s * t_s + t.phase_rad).sin_cos();
            let (a, w) = (t.amplitude_m, t.omega_rad_s);
            let (w2, w3, w4) = (w * w, w * w * w, w * w * w * w);
            // d^k/dt^k sin(w t + ph) = w^k sin(w t + ph + k pi/2).
            d[0][t.axis] += a * s;
            d[1][t.axis] += a * w * c;
            d[2][t.axis] -= a * w2 * s;
            d[3][t.axis] -= a * w3 * c;
            d[4][t.axis] += a * w4 * s;
        }
        Derivs { d }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::Helix;
    use std::f64::consts::FRAC_PI_2;

    fn paper_as_fourier() -> Fourier {
        Fourier::new(
            Vec3::new(0.0, 0.0, -20000.0),
            Vec3::new(0.0, 0.0, -2.0),
            vec![
                Term {
                    axis: 0,
                    amplitude_m: 500.0,
                    omega_rad_s: 0.01,
                    phase_rad: 0.0,
                },
                Term {
                    axis: 1,
                    amplitude_m: 500.0,
                    omega_rad_s: 0.01,
                    phase_rad: FRAC_PI_2,
                },
            ],
        )
        .unwrap()
    }

    #[test]
    fn reproduces_the_paper_helix() {
        let (f, h) = (paper_as_fourier(), Helix::paper());
        for k in 0..200 {
            let t = k as f64 * 3.7;
            let (a, b) = (f.eval(t), h.eval(t));
            for o in 0..5 {
                let scale = b.d[o].norm().max(1e-12);
                assert!(
                    (a.d[o] - b.d[o]).norm() <= 1e-12 * scale.max(1.0),
                    "order {o} at t = {t}"
                );
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let f = Fourier::new(
            Vec3::new(10.0, -5.0, -20000.0),
            Vec3::new(1.0, 2.0, -1.5),
            vec![
                Term {
                    axis: 0,
                    amplitude_m: 300.0,
                    omega_rad_s: 0.02,
                    phase_rad: 0.3,
                },
                Term {
                    axis: 1,
                    amplitude_m: 150.0,
                    omega_rad_s: 0.04,
                    phase_rad: -1.0,
                },
                Term {
                    axis: 2,
                    amplitude_m: 20.0,
                    omega_rad_s: 0.05,
                    phase_rad: 2.0,
                },
            ],
        )
        .unwrap();
        let h = 1e-2;
        for &t in &[0.0, 17.0, 123.4] {
            for o in 0..4 {
                let g = |dt: f64| f.eval(t + dt).d[o];
                let fd = (g(-2.0 * h) - 8.0 * g(-h) + 8.0 * g(h) - g(2.0 * h)) / (12.0 * h);
                let exact = f.eval(t).d[o + 1];
                assert!(
                    (fd - exact).norm() <= 1e-7 * exact.norm().max(1e-6),
                    "order {} at t = {t}",
                    o + 1
                );
            }
        }
    }

    #[test]
    fn validation_names_the_term() {
        let bad = Term {
            axis: 3,
            amplitude_m: 1.0,
            omega_rad_s: 1.0,
            phase_rad: 0.0,
        };
        let e = Fourier::new(Vec3::zeros(), Vec3::zeros(), vec![bad])
            .unwrap_err()
            .to_string();
        assert!(e.contains("fourier.terms[0].axis"), "{e}");
        let nan = Term {
            axis: 0,
            amplitude_m: f64::NAN,
            omega_rad_s: 1.0,
            phase_rad: 0.0,
        };
        let e = Fourier::new(Vec3::zeros(), Vec3::zeros(), vec![nan])
            .unwrap_err()
            .to_string();
        assert!(e.contains("fourier.terms[0].amplitude_m"), "{e}");
    }
}
