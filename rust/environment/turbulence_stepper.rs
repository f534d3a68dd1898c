//! A fixed-step evaluator of a [`SinusoidSet`]: each term's phasor `a exp(i theta)`,
//! `theta = omega t + phase`, is advanced by a fixed rotation per step, so the RK4 stage times
//! `t`, `t + h/2`, `t + h` cost no `sin`/`cos` (docs/model.md section 11.1). The turbulence is
//! `sum a sin theta` and its derivative `sum omega a cos theta`.
//!
//! Each term is stored as `(x, y) = (omega a cos theta, a sin theta)` (the two summands
//! themselves, so the sums need no multiplication); a rotation by the angle `phi` is then
//! `x' = x cos phi - y (omega sin phi)`, `y' = y cos phi + x (sin phi / omega)` with the two
//! scaled sines precomputed (`sin phi / omega := 0` for `omega = 0`, which does not rotate).
//! [`TurbulenceStepper::advance2`] (one RK4 step: the samples at `t + h/2` and `t + h`) rotates
//! by the whole step `omega h` once and takes the half step from the exact identity
//! `z(t + h/2) = (z(t) + z(t + h)) / (2 cos(omega h/2))`: per term 4 + 2 multiplications and
//! 2 + 6 additions, against two rotations and 4 + 8 + 4 operations. The identity is used only
//! while every `|cos(omega h/2)| >= 1/2` (else two half-step rotations); the samples equal
//! two [`TurbulenceStepper::advance`] calls to round-off.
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
//! results are the same bits in both builds and on every thread. No allocation after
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
    /// `omega a cos` and `a sin` of the current angles.
    x: [f64; 4],
    y: [f64; 4],
    /// The half-step rotation (`phi = omega h/2`): `cos phi`, `omega sin phi`, `sin phi / omega`.
    c1: [f64; 4],
    s1x: [f64; 4],
    s1y: [f64; 4],
    /// The whole-step rotation (`2 phi`), likewise.
    c2: [f64; 4],
    s2x: [f64; 4],
    s2y: [f64; 4],
    /// `1 / (2 cos phi)`.
    mid: [f64; 4],
    omega: [f64; 4],
    amp: [f64; 4],
    phase: [f64; 4],
}

/// `(cos, omega sin, sin / omega)` of the angle `omega dt` (`sin / omega := 0` for `omega = 0`).
fn rotation(omega: f64, dt: f64) -> (f64, f64, f64) {
    let (s, c) = (omega * dt).sin_cos();
    (c, omega * s, if omega == 0.0 { 0.0 } else { s / omega })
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

/// `N = 1`: rotate every block by a half step; `N = 2`: by a whole step, with the half-step
/// sample from the midpoint identity. Stores the last phasors; returns the sums `[w, wdot]`
/// (on the set's axes) at each of the `N` half steps.
#[inline(always)]
fn rotate<V: Lane4, const N: usize>(blocks: &mut [Block], groups: &[usize; 4]) -> [[Vec3; 2]; N] {
    let mut out = [[Vec3::zeros(); 2]; N];
    for g in 0..3 {
        let mut acc = [[V::zero(); 2]; N];
        for b in &mut blocks[groups[g]..groups[g + 1]] {
            let (x, y) = (V::from_array(b.x), V::from_array(b.y));
            let (c, sx, sy) = if N == 1 {
                (b.c1, b.s1x, b.s1y)
            } else {
                (b.c2, b.s2x, b.s2y)
            };
            let (c, sx, sy) = (V::from_array(c), V::from_array(sx), V::from_array(sy));
            let x2 = x * c - y * sx;
            let y2 = y * c + x * sy;
            if N == 2 {
                let m = V::from_array(b.mid);
                acc[0][0] += (y + y2) * m;
                acc[0][1] += (x + x2) * m;
            }
            acc[N - 1][0] += y2;
            acc[N - 1][1] += x2;
            b.x = x2.to_array();
            b.y = y2.to_array();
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
    /// Every `|cos(omega h/2)| >= 1/2`: [`Self::advance2`] may use the midpoint identity.
    midpoint: bool,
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
        let mut midpoint = true;
        for g in 0..3 {
            let terms: Vec<_> = set.terms().iter().filter(|t| t.axis == g).collect();
            for chunk in terms.chunks(4) {
                let mut b = Block::default();
                for (l, t) in chunk.iter().enumerate() {
                    let om = t.omega_rad_s;
                    (b.c1[l], b.s1x[l], b.s1y[l]) = rotation(om, half_step_s);
                    (b.c2[l], b.s2x[l], b.s2y[l]) = rotation(om, 2.0 * half_step_s);
                    midpoint &= b.c1[l].abs() >= 0.5;
                    b.mid[l] = 0.5 / b.c1[l];
                    b.amp[l] = t.amplitude_m_s;
                    b.omega[l] = om;
                    b.phase[l] = t.phase_rad;
                }
                // Padding lanes: zero amplitude, no rotation.
                for l in chunk.len()..4 {
                    b.c1[l] = 1.0;
                    b.c2[l] = 1.0;
                    b.mid[l] = 0.5;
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
            midpoint,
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
        self.current = if self.index.is_multiple_of(self.resync_every) {
            self.resync_and_sum()
        } else {
            let [[w, wd]] = rotate_dispatch::<1>(&mut self.blocks, &self.groups);
            self.set.to_ned(w, wd)
        };
        self.current
    }

    /// Two half steps (the RK4 step's `t + h/2` and `t + h`) in one pass over the phasors
    /// (the whole-step rotation and the midpoint identity, see the module documentation):
    /// two [`Self::advance`] calls to round-off.
    #[inline]
    pub fn advance2(&mut self) -> (TurbSample, TurbSample) {
        let r = self.resync_every;
        if !self.midpoint
            || (self.index + 1).is_multiple_of(r)
            || (self.index + 2).is_multiple_of(r)
        {
            let half = self.advance();
            return (half, self.advance());
        }
        self.index += 2;
        let [[w1, wd1], [w2, wd2]] = rotate_dispatch::<2>(&mut self.blocks, &self.groups);
        self.current = self.set.to_ned(w2, wd2);
        (self.set.to_ned(w1, wd1), self.current)
    }

    /// The stepper after `steps` calls of [`Self::advance2`] from its start, the same bits,
    /// at a cost that does not grow with `steps` (a snapshot's restore): a
    /// re-synchronisation depends on the time alone, so the state is that of the last one
    /// (half step `r`, a multiple of `resync_every`) advanced by the calls that follow it
    /// (fewer than `resync_every / 2 + 1`). Returns the turbulence there.
    pub fn seek2(&mut self, steps: u64) -> TurbSample {
        let target = 2 * steps;
        let r = target - target % self.resync_every;
        self.index = r;
        self.current = self.resync_and_sum();
        if r % 2 == 1 {
            // `r` was reached by the first of the two `advance` calls of an `advance2`
            self.advance();
        }
        while self.index < target {
            self.advance2();
        }
        self.current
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
                    b.x[l] = b.omega[l] * (b.amp[l] * c);
                    b.y[l] = b.amp[l] * s;
                    aw[l] += b.y[l];
                    awd[l] += b.x[l];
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

    /// `sum |a|` and `sum |a omega|` of the set (the scales of `w` and `wdot`).
    fn scales(st: &TurbulenceStepper) -> (f64, f64) {
        let t = st.set.terms();
        (
            t.iter().map(|t| t.amplitude_m_s.abs()).sum(),
            t.iter()
                .map(|t| (t.amplitude_m_s * t.omega_rad_s).abs())
                .sum(),
        )
    }

    fn close(a: &TurbSample, b: &TurbSample, sc: (f64, f64), tol: f64) -> bool {
        (a.w_m_s - b.w_m_s).amax() <= tol * sc.0 && (a.wdot_m_s2 - b.wdot_m_s2).amax() <= tol * sc.1
    }

    /// `advance2` (whole-step rotation and midpoint identity) is two `advance` calls to
    /// round-off, also across re-synchronisations (where it is two `advance` calls exactly).
    #[test]
    fn advance2_is_two_advances() {
        let (mut a, mut b) = (stepper(), stepper());
        assert!(a.midpoint);
        let sc = scales(&a);
        let mut differ = false;
        for _ in 0..2000 {
            let (h, f) = a.advance2();
            let (h2, f2) = (b.advance(), b.advance());
            assert!(close(&h, &h2, sc, 1e-14) && close(&f, &f2, sc, 1e-14));
            differ |= h != h2 || f != f2;
            assert_eq!(a.index(), b.index());
            if a.index() % 64 == 0 {
                assert_eq!(f, f2, "re-synchronised");
            }
        }
        assert!(differ, "the midpoint pass is another realisation");
    }

    /// A term rotating by more than 60 degrees per half step: `advance2` falls back to two
    /// half-step rotations (the same bits as two `advance` calls).
    #[test]
    fn coarse_steps_fall_back_to_two_rotations() {
        let set = SinusoidSet::ned(
            vec![
                crate::environment::Sinusoid {
                    axis: 1,
                    amplitude_m_s: 0.7,
                    omega_rad_s: 2.0,
                    phase_rad: 0.3,
                },
                crate::environment::Sinusoid {
                    axis: 2,
                    amplitude_m_s: 0.2,
                    omega_rad_s: 0.0,
                    phase_rad: 1.0,
                },
            ],
            "terms",
        )
        .unwrap();
        let mut a = TurbulenceStepper::new(&set, 0.0, 0.6, 1024).unwrap();
        let mut b = a.clone();
        assert!(!a.midpoint);
        for _ in 0..50 {
            let (h, f) = a.advance2();
            assert_eq!((h, f), (b.advance(), b.advance()));
        }
        let e = set.eval(a.time_s());
        assert!(close(&a.current(), &e, (0.9, 1.4), 1e-13));
        assert_eq!(
            a.current().w_m_s.z,
            0.2 * 1f64.sin(),
            "omega = 0 does not rotate"
        );
    }

    /// The phasors, bit for bit.
    fn same_state(a: &TurbulenceStepper, b: &TurbulenceStepper) {
        assert_eq!(a.index, b.index);
        assert_eq!(a.current, b.current);
        for (x, y) in a.blocks.iter().zip(&b.blocks) {
            assert_eq!(x.x.map(f64::to_bits), y.x.map(f64::to_bits));
            assert_eq!(x.y.map(f64::to_bits), y.y.map(f64::to_bits));
        }
    }

    /// `seek2(k)` is `k` calls of `advance2` from the start, bit for bit (and then steps on
    /// identically), for an even and an odd re-synchronisation period, with and without the
    /// midpoint identity, from a fresh stepper and from one elsewhere.
    #[test]
    fn seek_is_stepping_bit_for_bit() {
        let fine = DrydenConfig::stratosphere(12.0).realise(&Vec3::new(3.0, -4.0, 0.0));
        let coarse = SinusoidSet::ned(
            vec![crate::environment::Sinusoid {
                axis: 0,
                amplitude_m_s: 0.5,
                omega_rad_s: 3.0,
                phase_rad: 0.1,
            }],
            "terms",
        )
        .unwrap();
        for (set, half, resync) in [
            (&fine, 5e-4, 64),
            (&fine, 1e-2, 1024),
            (&fine, 5e-4, 37),
            (&coarse, 0.6, 9),
        ] {
            let mut stepped = TurbulenceStepper::new(set, 0.0, half, resync).unwrap();
            let mut elsewhere = stepped.clone();
            elsewhere.seek2(12_345);
            for k in 0..=700u64 {
                let mut fresh = TurbulenceStepper::new(set, 0.0, half, resync).unwrap();
                let got = fresh.seek2(k);
                assert_eq!(got, stepped.current());
                same_state(&fresh, &stepped);
                if k % 97 == 0 {
                    elsewhere.seek2(k);
                    same_state(&elsewhere, &stepped);
                    let mut a = fresh.clone();
                    let mut b = stepped.clone();
                    for _ in 0..50 {
                        assert_eq!(a.advance2(), b.advance2());
                    }
                }
                stepped.advance2();
            }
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
                let (mut z, mut w) = (x.clone(), x.clone());
                // SAFETY: the CPU has AVX2.
                let r = unsafe { rotate_avx2::<1>(&mut z, &st.groups) };
                let s = rotate_baseline::<1>(&mut w, &st.groups);
                assert_eq!(r, s);
                // SAFETY: the CPU has AVX2.
                let r2 = unsafe { rotate_avx2::<2>(&mut z, &st.groups) };
                let s2 = rotate_baseline::<2>(&mut w, &st.groups);
                assert_eq!(r2, s2);
                for (b0, b1) in z.iter().zip(&w) {
                    assert_eq!(b0.x.map(f64::to_bits), b1.x.map(f64::to_bits));
                    assert_eq!(b0.y.map(f64::to_bits), b1.y.map(f64::to_bits));
                }
            }
        }
    }
}
