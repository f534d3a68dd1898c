//! A fixed-step evaluator of a [`SinusoidSet`]: each term's phasor `exp(i (omega t + phase))`
//! is advanced by a fixed rotation `exp(i omega h/2)` per half step, so the RK4 stage times
//! `t`, `t + h/2`, `t + h` cost no `sin`/`cos` (docs/model.md section 11.1).
//!
//! Time of half step `n`: `t_n = t0 + n h/2` (computed from `n`, never accumulated). Every
//! `resync_every` half steps all phasors are recomputed from `sin_cos(omega t_n + phase)`,
//! the values [`SinusoidSet::eval`] uses, so the rotation's round-off cannot grow beyond
//! `resync_every` steps (about 1e-13 relative with the default 1024).
//!
//! Layout: terms grouped by axis, four to a block (zero-amplitude padding), each block's
//! lanes in [`F4`] (lanewise IEEE operations: the same bits in every instruction-set build and
//! on every thread). Per half step and term: 4 multiplications and 2 additions for the
//! rotation, 2 and 2 for the sums. No allocation after construction.

use super::sinusoids::{SinusoidSet, TurbSample};
use crate::error::{check_positive, SimError};
use crate::simd::F4;
use crate::Vec3;

/// Default number of half steps between exact re-synchronisations.
pub const DEFAULT_RESYNC_EVERY: u64 = 1024;

#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(32))]
struct Block {
    /// `cos` and `sin` of the current angles.
    c: F4,
    s: F4,
    /// `cos` and `sin` of `omega h/2`.
    rc: F4,
    rs: F4,
    amp: F4,
    amp_omega: F4,
    omega: F4,
    phase: F4,
}

/// The fixed-step evaluator; see the module documentation.
#[derive(Debug, Clone)]
pub struct TurbulenceStepper {
    set: SinusoidSet,
    blocks: Vec<Block>,
    /// Blocks of axis `g`: `groups[g]..groups[g + 1]`.
    groups: [usize; 4],
    t0_s: f64,
    half_step_s: f64,
    index: u64,
    resync_every: u64,
    current: TurbSample,
}

impl TurbulenceStepper {
    /// A stepper at `t0_s` advancing by `half_step_s > 0` (h/2 of the RK4 step) per call of
    /// [`Self::advance`], re-synchronised every `resync_every >= 1` half steps.
    pub fn new(
        set: &SinusoidSet,
        t0_s: f64,
        half_step_s: f64,
        resync_every: u64,
    ) -> Result<Self, SimError> {
        crate::error::check_finite("t0_s", t0_s)?;
        check_positive("half_step_s", half_step_s)?;
        if resync_every == 0 {
            return Err(SimError::config("resync_every", 0, "must be >= 1"));
        }
        let mut blocks = Vec::new();
        let mut groups = [0; 4];
        for g in 0..3 {
            let terms: Vec<_> = set.terms().iter().filter(|t| t.axis == g).collect();
            for chunk in terms.chunks(4) {
                let mut b = Block::default();
                for (l, t) in chunk.iter().enumerate() {
                    let (rs, rc) = (t.omega_rad_s * half_step_s).sin_cos();
                    b.rc.0[l] = rc;
                    b.rs.0[l] = rs;
                    b.amp.0[l] = t.amplitude_m_s;
                    b.amp_omega.0[l] = t.amplitude_m_s * t.omega_rad_s;
                    b.omega.0[l] = t.omega_rad_s;
                    b.phase.0[l] = t.phase_rad;
                }
                // Padding lanes: zero amplitude, no rotation.
                for l in chunk.len()..4 {
                    b.rc.0[l] = 1.0;
                }
                blocks.push(b);
            }
            groups[g + 1] = blocks.len();
        }
        let mut st = TurbulenceStepper {
            set: set.clone(),
            blocks,
            groups,
            t0_s,
            half_step_s,
            index: 0,
            resync_every,
            current: TurbSample::default(),
        };
        st.current = st.resync_and_sum();
        Ok(st)
    }

    /// The time of the current sample (s).
    #[inline]
    pub fn time_s(&self) -> f64 {
        self.t0_s + self.index as f64 * self.half_step_s
    }

    /// Half steps taken since `t0_s`.
    pub fn index(&self) -> u64 {
        self.index
    }

    /// The turbulence at [`Self::time_s`].
    #[inline]
    pub fn current(&self) -> TurbSample {
        self.current
    }

    /// Advance by one half step and return the turbulence there.
    #[inline(always)]
    pub fn advance(&mut self) -> TurbSample {
        self.index += 1;
        self.current = if self.index % self.resync_every == 0 {
            self.resync_and_sum()
        } else {
            self.rotate_and_sum()
        };
        self.current
    }

    /// Two half steps (the RK4 step's `t + h/2` and `t + h`).
    #[inline(always)]
    pub fn advance2(&mut self) -> (TurbSample, TurbSample) {
        let half = self.advance();
        (half, self.advance())
    }

    /// Restart at `t0_s` (for example after a step of another size), exactly evaluated.
    pub fn reset(&mut self, t0_s: f64) {
        self.t0_s = t0_s;
        self.index = 0;
        self.current = self.resync_and_sum();
    }

    #[inline(always)]
    fn rotate_and_sum(&mut self) -> TurbSample {
        let mut w = Vec3::zeros();
        let mut wd = Vec3::zeros();
        for g in 0..3 {
            let (mut aw, mut awd) = (F4::ZERO, F4::ZERO);
            for b in &mut self.blocks[self.groups[g]..self.groups[g + 1]] {
                let c = b.c * b.rc - b.s * b.rs;
                let s = b.c * b.rs + b.s * b.rc;
                b.c = c;
                b.s = s;
                aw += b.amp * s;
                awd += b.amp_omega * c;
            }
            w[g] = aw.sum();
            wd[g] = awd.sum();
        }
        self.set.to_ned(w, wd)
    }

    #[cold]
    fn resync_and_sum(&mut self) -> TurbSample {
        let t = self.time_s();
        for b in &mut self.blocks {
            for l in 0..4 {
                let (s, c) = crate::fastmath::sin_cos(b.omega.0[l] * t + b.phase.0[l]);
                b.c.0[l] = c;
                b.s.0[l] = s;
            }
        }
        let mut w = Vec3::zeros();
        let mut wd = Vec3::zeros();
        for g in 0..3 {
            let (mut aw, mut awd) = (F4::ZERO, F4::ZERO);
            for b in &self.blocks[self.groups[g]..self.groups[g + 1]] {
                aw += b.amp * b.s;
                awd += b.amp_omega * b.c;
            }
            w[g] = aw.sum();
            wd[g] = awd.sum();
        }
        self.set.to_ned(w, wd)
    }
}
