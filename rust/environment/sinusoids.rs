//! Turbulence as a finite sum of sinusoids (docs/model.md section 11.1):
//!
//! `w_turb(t) = F sum_k a_k sin(omega_k t + phase_k) e_{axis_k}` (m/s; t in s),
//!
//! where `F` rotates the three axes the terms are given on into NED: the identity for terms
//! given on NED axes (0 north, 1 east, 2 down, like the Fourier path), the Dryden `(u, v, w)`
//! frame (along the mean wind, across it to the right, down) for a Dryden realisation.
//! [`SinusoidSet::ned_terms`] gives the same wind as explicit NED terms.

use crate::error::{check_finite, SimError};
use crate::{Mat3, Vec3};

/// Most sinusoids one turbulence may have (on all axes together).
pub const MAX_SINUSOIDS: usize = 3 * 1024;

/// One term `amplitude sin(omega t + phase)` on one axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sinusoid {
    pub axis: usize,
    pub amplitude_m_s: f64,
    pub omega_rad_s: f64,
    pub phase_rad: f64,
}

/// The turbulence velocity and its time derivative at one instant (NED).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TurbSample {
    /// `w_turb(t)` (m/s).
    pub w_m_s: Vec3,
    /// `d w_turb / dt` (m/s^2).
    pub wdot_m_s2: Vec3,
}

/// A validated set of sinusoids on the axes of a frame.
#[derive(Debug, Clone, PartialEq)]
pub struct SinusoidSet {
    /// Columns: the frame's axes in NED; `None` = the NED axes themselves.
    frame: Option<Mat3>,
    terms: Vec<Sinusoid>,
}

impl SinusoidSet {
    /// Terms on NED axes, validated (axis 0..3, finite numbers, at most [`MAX_SINUSOIDS`]).
    /// `param` names the list in errors (e.g. `wind.turbulence.terms`).
    pub fn ned(terms: Vec<Sinusoid>, param: &str) -> Result<Self, SimError> {
        if terms.len() > MAX_SINUSOIDS {
            return Err(SimError::config(
                param,
                terms.len(),
                format!("at most {MAX_SINUSOIDS} terms"),
            ));
        }
        for (k, t) in terms.iter().enumerate() {
            if t.axis > 2 {
                return Err(SimError::config(
                    format!("{param}[{k}].axis"),
                    t.axis,
                    "must be 0 (north), 1 (east) or 2 (down)",
                ));
            }
            check_finite(&format!("{param}[{k}].amplitude_m_s"), t.amplitude_m_s)?;
            check_finite(&format!("{param}[{k}].omega_rad_s"), t.omega_rad_s)?;
            check_finite(&format!("{param}[{k}].phase_rad"), t.phase_rad)?;
        }
        Ok(SinusoidSet { frame: None, terms })
    }

    /// Terms on the axes of `frame` (columns = the axes in NED, orthonormal), built by the
    /// crate from validated numbers.
    pub(crate) fn in_frame(frame: Option<Mat3>, terms: Vec<Sinusoid>) -> Self {
        SinusoidSet { frame, terms }
    }

    /// The terms on the set's own axes.
    pub fn terms(&self) -> &[Sinusoid] {
        &self.terms
    }

    /// The frame (columns in NED), `None` for NED axes.
    pub fn frame(&self) -> Option<&Mat3> {
        self.frame.as_ref()
    }

    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// The same wind as terms on NED axes: a term on a frame axis `g` becomes one term per
    /// NED axis `i` with `F[i][g] != 0`, of amplitude `a F[i][g]` (same frequency and phase).
    pub fn ned_terms(&self) -> Vec<Sinusoid> {
        match &self.frame {
            None => self.terms.clone(),
            Some(f) => {
                let mut out = Vec::with_capacity(3 * self.terms.len());
                for t in &self.terms {
                    for i in 0..3 {
                        let c = f[(i, t.axis)];
                        if c != 0.0 {
                            out.push(Sinusoid {
                                axis: i,
                                amplitude_m_s: t.amplitude_m_s * c,
                                ..*t
                            });
                        }
                    }
                }
                out
            }
        }
    }

    /// From sums on the frame's axes to NED.
    #[inline]
    pub(crate) fn to_ned(&self, w: Vec3, wdot: Vec3) -> TurbSample {
        match &self.frame {
            None => TurbSample {
                w_m_s: w,
                wdot_m_s2: wdot,
            },
            Some(f) => TurbSample {
                w_m_s: f * w,
                wdot_m_s2: f * wdot,
            },
        }
    }

    /// The turbulence at `t_s`, each term from `sin_cos` of its angle (no accumulated state).
    pub fn eval(&self, t_s: f64) -> TurbSample {
        let (mut w, mut wdot) = (Vec3::zeros(), Vec3::zeros());
        for t in &self.terms {
            let (s, c) = crate::fastmath::sin_cos(t.omega_rad_s * t_s + t.phase_rad);
            w[t.axis] += t.amplitude_m_s * s;
            wdot[t.axis] += t.amplitude_m_s * t.omega_rad_s * c;
        }
        self.to_ned(w, wdot)
    }

    /// `sum_k a_k^2 / 2` per axis of the set's frame (the variance of each axis, m^2/s^2).
    pub fn variance(&self) -> [f64; 3] {
        let mut v = [0.0; 3];
        for t in &self.terms {
            v[t.axis] += 0.5 * t.amplitude_m_s * t.amplitude_m_s;
        }
        v
    }
}
