//! A fixed-step evaluator of a [`SinusoidSet`]: each term's scaled phasor
//! `z = a exp(i (omega t + phase))` is advanced by a fixed rotation `exp(i omega h/2)` per half
//! step, so the RK4 stage times `t`, `t + h/2`, `t + h` cost no `sin`/`cos`
//! (docs/model.md section 11.1). The turbulence is `sum Im z` and its derivative
//! `sum omega Re z`.
//!
//! Time of half step `n`: `t_n = t0 + n h/2` (computed from `n`, never accumulated). Every
//! `resync_every` half steps all phasors are recomputed from `sin_cos(omega t_n + phase)`, so
//! the rotation's round-off cannot grow beyond `resync_every` steps (about 1e-13 relative with
//! the default 1024).
//!
//! Layout: terms grouped by axis, four to a block (zero-amplitude padding). The rotation and
//! the sums run on four-lane values ([`crate::simd::Lane4`]): an out-of-line baseline copy
//! (`Sse4`, two SSE2 registers) and an AVX2 copy (`Avx4`) chosen at run time like the
//! simulator's step loop; both do the same IEEE operations in the same order (no FMA), so the
//! results are the same bits in both builds and on every thread. Per term and half step: 4
//! multiplications and 2 additions for the rotation, 1 and 2 for the sums; [`Self::advance2`]
//! does both half steps of an RK4 step in one pass over memory. No allocation after
//! construction.

use super::sinusoids::{SinusoidSet, TurbSample};
use crate::error::{check_positive, SimError};
use crate::simd::Lane4;
use crate::Vec3;

/// Default number of half steps between exact re-synchronisations.
pub const DEFAULT_RESYNC_EVERY: u64 = 1024;

#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(32))]
struct Block {
    /// `a cos` and `a sin` of the current angles.
    re: [f64; 4],
    im: [f64; 4],
    /// `cos` and `sin` of `omega h/2`.
    rc: [f64; 4],
    rs: [f64; 4],
    omega: [f64; 4],
    amp: [f64; 4],
    phase: [f64; 4],
}

/// The baseline build's lanes.
#[cfg(target_arch = "x86_64")]
type BaseLanes = crate::simd::Sse4;
#[cfg(not(target_arch = "x86_64"))]
type BaseLanes = crate::simd::F4;

/// `(l0 + l1) + (l2 + l3)`, the same association in every lane type.
#[inline(always)]
fn hsum<V: Lane4>(v: V) -> f64 {
    let a = v.to_array();
    (a[0] + a[1]) + (a[2] + a[3])
}

/// Rotate every block once (`n = 1`) or twice (`n = 2`), storing the last phasors; the sums
/// `[w, wdot]` (on the set's axes) after each rotation.
#[inline(always)]
fn rotate<V: Lane4, const N: usize>(blocks: &mut [Block], groups: &[usize; 4]) -> [[Vec3; 2]; N] {
    let mut out = [[Vec3::zeros(); 2]; N];
    for g in 0..3 {
        let mut acc = [[V::zero(); 2]; N];
        for b in &mut blocks[groups[g]..groups[g + 1]] {
            let (rc, rs, om) = (
                V::from_array(b.rc),
                V::from_array(b.rs),
                V::from_array(b.omega),
            );
            let (mut re, mut im) = (V::from_array(b.re), V::from_array(b.im));
            for a in acc.iter_mut() {
                let r = re * rc - im * rs;
                let i = re * rs + im * rc;
                re = r;
                im = i;
                a[0] += im;
                a[1] += om * re;
            }
            b.re = re.to_array();
            b.im = im.to_array();
        }
        for (o, a) in out.iter_mut().zip(acc) {
            o[0][g] = hsum(a[0]);
            o[1][g] = hsum(a[1]);
        }
    }
    out
}

#[inline(never)]
fn rotate_baseline<const N: usize>(blocks: &mut [Block], groups: &[usize; 4]) -> [[Vec3; 2]; N] {
    rotate::<BaseLanes, N>(blocks, groups)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
fn rotate_avx2<const N: usize>(blocks: &mut [Block], groups: &[usize; 4]) -> [[Vec3; 2]; N] {
    rotate::<crate::simd::Avx4, N>(blocks, groups)
}

/// The build the simulator runs: AVX2 where the CPU has it (and it is not switched off).
#[inline(always)]
fn rotate_dispatch<const N: usize>(blocks: &mut [Block], groups: &[usize; 4]) -> [[Vec3; 2]; N] {
    #[cfg(target_arch = "x86_64")]
    if crate::simd::avx2_enabled() {
        // SAFETY: the CPU has AVX2 (checked just above).
        return unsafe { rotate_avx2::<N>(blocks, groups) };
    }
    rotate_baseline::<N>(blocks, groups)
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
                    b.rc[l] = rc;
                    b.rs[l] = rs;
                    b.amp[l] = t.amplitude_m_s;
                    b.omega[l] = t.omega_rad_s;
                    b.phase[l] = t.phase_rad;
                }
                // Padding lanes: zero amplitude, no rotation.
                for l in chunk.len()..4 {
                    b.rc[l] = 1.0;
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
    #[inline]
    pub fn advance(&mut self) -> TurbSample {
        self.index += 1;
        self.current = if self.index % self.resync_every == 0 {
            self.resync_and_sum()
        } else {
            let [[w, wd]] = rotate_dispatch::<1>(&mut self.blocks, &self.groups);
            self.set.to_ned(w, wd)
        };
        self.current
    }

    /// Two half steps (the RK4 step's `t + h/2` and `t + h`) in one pass over the phasors:
    /// the same bits as two [`Self::advance`] calls.
    #[inline]
    pub fn advance2(&mut self) -> (TurbSample, TurbSample) {
        let r = self.resync_every;
        if (self.index + 1) % r == 0 || (self.index + 2) % r == 0 {
            let half = self.advance();
            return (half, self.advance());
        }
        self.index += 2;
        let [[w1, wd1], [w2, wd2]] = rotate_dispatch::<2>(&mut self.blocks, &self.groups);
        self.current = self.set.to_ned(w2, wd2);
        (self.set.to_ned(w1, wd1), self.current)
    }

    /// Restart at `t0_s` (for example after a step of another size), exactly evaluated.
    pub fn reset(&mut self, t0_s: f64) {
        self.t0_s = t0_s;
        self.index = 0;
        self.current = self.resync_and_sum();
    }

    #[cold]
    fn resync_and_sum(&mut self) -> TurbSample {
        let t = self.time_s();
        let mut w = Vec3::zeros();
        let mut wd = Vec3::zeros();
        for g in 0..3 {
            let (mut aw, mut awd) = ([0.0; 4], [0.0; 4]);
            for b in &mut self.blocks[self.groups[g]..self.groups[g + 1]] {
                for l in 0..4 {
                    let (s, c) = crate::fastmath::sin_cos(b.omega[l] * t + b.phase[l]);
                    b.re[l] = b.amp[l] * c;
                    b.im[l] = b.amp[l] * s;
                    aw[l] += b.im[l];
                    awd[l] += b.omega[l] * b.re[l];
                }
            }
            w[g] = (aw[0] + aw[1]) + (aw[2] + aw[3]);
            wd[g] = (awd[0] + awd[1]) + (awd[2] + awd[3]);
        }
        self.set.to_ned(w, wd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::DrydenConfig;

    fn stepper() -> TurbulenceStepper {
        let set = DrydenConfig::stratosphere(12.0).realise(&Vec3::new(3.0, -4.0, 0.0));
        TurbulenceStepper::new(&set, 0.5, 5e-4, 64).unwrap()
    }

    /// `advance2` is two `advance` calls, bit for bit, also across re-synchronisations.
    #[test]
    fn advance2_is_two_advances() {
        let (mut a, mut b) = (stepper(), stepper());
        for _ in 0..200 {
            let (h, f) = a.advance2();
            assert_eq!(h, b.advance());
            assert_eq!(f, b.advance());
            assert_eq!(a.index(), b.index());
        }
    }

    /// The baseline and AVX2 copies give the same bits.
    #[test]
    fn builds_are_bit_identical() {
        let st = stepper();
        let (mut x, mut y) = (st.blocks.clone(), st.blocks.clone());
        for _ in 0..100 {
            let p = rotate::<crate::simd::F4, 2>(&mut x, &st.groups);
            let q = rotate_baseline::<2>(&mut y, &st.groups);
            assert_eq!(p, q);
            #[cfg(target_arch = "x86_64")]
            if crate::simd::cpu_has_avx2() {
                let mut z = x.clone();
                // SAFETY: the CPU has AVX2.
                let r = unsafe { rotate_avx2::<1>(&mut z, &st.groups) };
                let mut w = x.clone();
                let s = rotate_baseline::<1>(&mut w, &st.groups);
                assert_eq!(r, s);
                for (b0, b1) in z.iter().zip(&w) {
                    assert_eq!(b0.re.map(f64::to_bits), b1.re.map(f64::to_bits));
                    assert_eq!(b0.im.map(f64::to_bits), b1.im.map(f64::to_bits));
                }
            }
        }
    }
}
