//! [`ReferenceGenerator::eval_x2`]: the reference `x_c, xdot_c, xddot_c` (see [`super`]) at
//! two times at once, for the two new stages of an RK4 step (`t + dt/2`, `t + dt`).
//!
//! The per-time arithmetic of [`ReferenceGenerator::eval_x`] runs on two SSE2 lanes
//! ([`Pd2`], lane 0 = `t_a`, lane 1 = `t_b`), with the trajectory at both times from
//! [`Trajectory::eval2`] and the six `atan2` as three lane pairs (in the AVX2 build, psi and
//! theta together on one AVX register). Each lane performs the IEEE operations of `eval_x`
//! in the same order (no FMA, no reassociation), so the results are the bits of two
//! `eval_x` calls. All of `eval_x`'s checks are made on both lanes at once; when any fails
//! (or an input is outside a fast range), a cold branch returns two sequential `eval_x`
//! calls instead, hence exactly their results and, first `t_a`'s, their errors.

use super::*;

#[cfg(target_arch = "x86_64")]
use crate::fastmath::pair::{atan2_2, round2, Pd2};

impl ReferenceGenerator {
    /// `(eval_x(t_a_s, psi_hint_rad)?, eval_x(t_b_s, psi_hint_rad)?)`, bit for bit and error
    /// for error, evaluated on two lanes (cheaper than two calls).
    pub fn eval_x2(
        &self,
        t_a_s: f64,
        t_b_s: f64,
        psi_hint_rad: f64,
    ) -> Result<(XRef, XRef), SimError> {
        #[cfg(target_arch = "x86_64")]
        {
            if crate::simd::avx2_enabled() {
                // SAFETY: the CPU has AVX2 (checked at run time).
                return unsafe { self.eval_x2_avx2(t_a_s, t_b_s, psi_hint_rad) };
            }
            self.eval_x2_sse2(t_a_s, t_b_s, psi_hint_rad)
        }
        #[cfg(not(target_arch = "x86_64"))]
        self.eval_x2_sequential(t_a_s, t_b_s, psi_hint_rad)
    }

    /// The two sequential `eval_x` calls (the slow path, and the definition of `eval_x2`).
    #[cold]
    #[inline(never)]
    pub(super) fn eval_x2_sequential(
        &self,
        t_a_s: f64,
        t_b_s: f64,
        psi_hint_rad: f64,
    ) -> Result<(XRef, XRef), SimError> {
        Ok((
            self.eval_x(t_a_s, psi_hint_rad)?,
            self.eval_x(t_b_s, psi_hint_rad)?,
        ))
    }

    /// [`Self::eval_x2`] in the baseline build.
    #[cfg(target_arch = "x86_64")]
    #[inline(never)]
    pub(super) fn eval_x2_sse2(
        &self,
        t_a_s: f64,
        t_b_s: f64,
        psi_hint_rad: f64,
    ) -> Result<(XRef, XRef), SimError> {
        self.eval_x2_body::<Sse2>(t_a_s, t_b_s, psi_hint_rad)
    }

    /// [`Self::eval_x2`] compiled with AVX2. Safety: the CPU must have AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn eval_x2_avx2(
        &self,
        t_a_s: f64,
        t_b_s: f64,
        psi_hint_rad: f64,
    ) -> Result<(XRef, XRef), SimError> {
        self.eval_x2_body::<Avx2>(t_a_s, t_b_s, psi_hint_rad)
    }

    /// The body of [`Self::eval_x2`] (no closures: they would not get the AVX2 build's target
    /// features). The comments of `eval_x_body` explain the formulas.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn eval_x2_body<A: Atan2Pairs>(
        &self,
        t_a_s: f64,
        t_b_s: f64,
        psi_hint_rad: f64,
    ) -> Result<(XRef, XRef), SimError> {
        if !psi_hint_rad.is_finite() {
            return self.eval_x2_sequential(t_a_s, t_b_s, psi_hint_rad);
        }
        let dd = self.traj.eval2([t_a_s, t_b_s]);
        let (da, db) = (&dd[0].d, &dd[1].d);
        let finite = all_finite(&dd);
        let (x, y, z) = (pair(da, db, 1, 0), pair(da, db, 1, 1), pair(da, db, 1, 2));
        let (x1, y1, z1) = (pair(da, db, 2, 0), pair(da, db, 2, 1), pair(da, db, 2, 2));
        let (x2, y2, z2) = (pair(da, db, 3, 0), pair(da, db, 3, 1), pair(da, db, 3, 2));
        // Vec3::norm = sqrt((x^2 + y^2) + z^2); hypot's fast path sqrt(x^2 + y^2) holds
        // where the result is in [MIN_HORIZONTAL_SPEED, f64::MAX] (so x^2 + y^2 is finite
        // and far above hypot's 1e-300).
        let h2 = x * x + y * y;
        let speed = (h2 + z * z).sqrt();
        let hspeed = h2.sqrt();
        let mut ok = speed
            .ge(Pd2::splat(MIN_SPEED_M_S))
            .and(hspeed.ge(Pd2::splat(MIN_HORIZONTAL_SPEED_M_S)))
            .and(hspeed.le(Pd2::splat(f64::MAX)));
        let p = x * x1 + y * y1;
        let q = x1 * x1 + y1 * y1 + (x * x2 + y * y2);
        let ps = p + z * z1;
        let qs = q + z1 * z1 + z * z2;
        let h1 = p / hspeed;
        let hd2 = (q - h1 * h1) / hspeed;

        let (phi, flip_bits) = match self.mode {
            // atan2(0, 1) and its jets: +0 exactly.
            AttitudeMode::Level => ([Pd2::splat(0.0); 3], 0),
            AttitudeMode::Frenet => {
                // frenet_eb3 on both lanes: c = zd x zdd (nalgebra's cross and norm).
                let cx = y * z1 - z * y1;
                let cy = z * x1 - x * z1;
                let cz = x * y1 - y * x1;
                let cn = (cx * cx + cy * cy + cz * cz).sqrt();
                let kappa = cn / (speed * speed * speed);
                let eb3 = cz / cn;
                ok = ok
                    .and(kappa.ge(Pd2::splat(MIN_CURVATURE_1_M)))
                    .and(eb3.abs().ge(Pd2::splat(MIN_ABS_EB3)));
                let sigma = Pd2::splat(self.sigma);
                let flip_bits = eb3.xor(sigma).sign_bits();
                let (x3, y3, z3) = (pair(da, db, 4, 0), pair(da, db, 4, 1), pair(da, db, 4, 2));
                let q1 = 3.0 * (x1 * x2 + y1 * y2) + (x * x3 + y * y3);
                let n3 = [
                    z1 * h2 - z * p,
                    z2 * h2 + z1 * p - z * q,
                    z3 * h2 + 3.0 * z2 * p - z * q1,
                ];
                let c3 = [cz, x * y2 - y * x2, x1 * y2 - y1 * x2 + (x * y3 - y * x3)];
                let s1 = ps / speed;
                let s = [speed, s1, (qs - s1 * s1) / speed];
                // Jet2 multiplication s * c3.
                let r33 = [
                    s[0] * c3[0],
                    s[1] * c3[0] + s[0] * c3[1],
                    s[2] * c3[0] + 2.0 * s[1] * c3[1] + s[0] * c3[2],
                ];
                let v = atan2_2(n3[0] * sigma, r33[0] * sigma);
                let m = n3[0] * n3[0] + r33[0] * r33[0];
                let pm = n3[0] * n3[1] + r33[0] * r33[1];
                let (d1, d2) = atan2_jet(n3, r33, m, pm);
                ([v, d1, d2], flip_bits)
            }
        };
        if !(finite && ok.sign_bits() == 3 && flip_bits == 0) {
            return self.eval_x2_sequential(t_a_s, t_b_s, psi_hint_rad);
        }
        let (mz, mz1, mz2) = (-z, -z1, -z2);
        let (v_psi, v_theta) = A::atan2_pairs(y, x, mz, hspeed);
        let (psi1, psi2) = atan2_jet([y, y1, y2], [x, x1, x2], h2, p);
        let (theta1, theta2) = atan2_jet([mz, mz1, mz2], [hspeed, h1, hd2], h2 + z * z, ps);
        let tau = Pd2::splat(TAU);
        let psi = v_psi + tau * round2((psi_hint_rad - v_psi) / tau);
        let theta = [v_theta, theta1, theta2];
        let psi = [psi, psi1, psi2];
        Ok((
            xref(&phi, &theta, &psi, da, 0),
            xref(&phi, &theta, &psi, db, 1),
        ))
    }
}

/// The jets of `atan2(y, x)` (as `eval_x_body`): `m = x^2 + y^2`, `pm = (x^2 + y^2)' / 2`,
/// `atan2' = (x y' - y x') / m`, `atan2'' = ((x y'' - y x'') - 2 pm atan2') / m`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn atan2_jet(y: [Pd2; 3], x: [Pd2; 3], m: Pd2, pm: Pd2) -> (Pd2, Pd2) {
    let d1 = (x[0] * y[1] - y[0] * x[1]) / m;
    let xy2 = x[0] * y[2] - y[0] * x[2];
    (d1, (xy2 - d1 * 2.0 * pm) / m)
}

/// Component `i` of `d[k]` at both times.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn pair(da: &[Vec3; 5], db: &[Vec3; 5], k: usize, i: usize) -> Pd2 {
    Pd2::new(da[k][i], db[k][i])
}

/// Whether all 30 trajectory numbers are finite (as `check_derivs`; an overflowing sum of
/// finite numbers says no, which only sends the call to the slow path). Summed as the 30
/// contiguous numbers they are, on two lanes.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn all_finite(dd: &[Derivs; 2]) -> bool {
    const _: () = assert!(std::mem::size_of::<[Derivs; 2]>() == 30 * 8);
    // SAFETY: `Derivs` is `[Vec3; 5]` and `Vec3` is nalgebra's `#[repr(C)]` `Matrix` around a
    // `#[repr(transparent)]` `ArrayStorage<f64, 3, 1>` (plus a zero-sized marker): 15
    // contiguous f64 each, no padding (the size is asserted above).
    let v: &[f64; 30] = unsafe { &*(dd as *const [Derivs; 2] as *const [f64; 30]) };
    let mut sum = Pd2::load(&v[0..2]);
    for i in 1..15 {
        sum = sum + Pd2::load(&v[2 * i..2 * i + 2]);
    }
    (sum.lo() + sum.hi()).is_finite()
}

/// The `XRef` of lane `lane` (0 = lo, 1 = hi), `d` its trajectory.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn xref(phi: &[Pd2; 3], theta: &[Pd2; 3], psi: &[Pd2; 3], d: &[Vec3; 5], lane: usize) -> XRef {
    let mut a = [[0.0; 3]; 3];
    for j in 0..3 {
        a[j] = [
            lane_of(phi[j], lane),
            lane_of(theta[j], lane),
            lane_of(psi[j], lane),
        ];
    }
    XRef {
        x_c: Vec6::new(a[0][0], a[0][1], a[0][2], d[0].x, d[0].y, d[0].z),
        xdot_c: Vec6::new(a[1][0], a[1][1], a[1][2], d[1].x, d[1].y, d[1].z),
        xddot_c: Vec6::new(a[2][0], a[2][1], a[2][2], d[2].x, d[2].y, d[2].z),
    }
}

#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn lane_of(v: Pd2, lane: usize) -> f64 {
    if lane == 0 {
        v.lo()
    } else {
        v.hi()
    }
}

/// The `atan2` of `(y0, x0)` and `(y1, x1)`, each a lane pair, for [`eval_x2_body`].
#[cfg(target_arch = "x86_64")]
trait Atan2Pairs {
    fn atan2_pairs(y0: Pd2, x0: Pd2, y1: Pd2, x1: Pd2) -> (Pd2, Pd2);
}

#[cfg(target_arch = "x86_64")]
impl Atan2Pairs for Sse2 {
    #[inline(always)]
    fn atan2_pairs(y0: Pd2, x0: Pd2, y1: Pd2, x1: Pd2) -> (Pd2, Pd2) {
        (atan2_2(y0, x0), atan2_2(y1, x1))
    }
}

#[cfg(target_arch = "x86_64")]
impl Atan2Pairs for Avx2 {
    #[inline(always)]
    fn atan2_pairs(y0: Pd2, x0: Pd2, y1: Pd2, x1: Pd2) -> (Pd2, Pd2) {
        // SAFETY: only called from `eval_x2_avx2`, which runs where the CPU has AVX2.
        unsafe { crate::fastmath::pair::atan2_2x2_avx2(y0, x0, y1, x1) }
    }
}
