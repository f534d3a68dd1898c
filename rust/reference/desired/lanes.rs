//! The reference `x_c, xdot_c, xddot_c` (see [`super`]) written once, generic over the lanes
//! it runs on: [`ReferenceGenerator::eval_x`] is its instance on one time (`f64` lanes, the
//! three `atan2` on the build's four-lane type), [`ReferenceGenerator::eval_x2`] its instance
//! on two times at once (the two new stages of an RK4 step: the build's two-lane type, psi
//! and theta on one four-lane `atan2`, phi on a two-lane one). Each lane performs the same
//! IEEE operations in the same order (no FMA, no reassociation), so `eval_x2` gives the bits
//! of two `eval_x` calls, in both instruction-set builds.
//!
//! Checks: on one time each failed check is its error ([`SimError`], in the order of the
//! code); on two times a failed check on either lane (or an input outside a fast range)
//! sends the call to a cold branch that returns two sequential `eval_x` calls instead, hence
//! exactly their results and, first `t_a`'s, their errors.

use super::*;
use crate::simd::isa::{self, Isa, Kernel};
use crate::simd::Lane4;

/// Why a lane evaluation stopped: a check failed on some lane of several (`Slow`: evaluate
/// the times one by one), or on the single one (its error).
enum Fail {
    Slow,
    Err(SimError),
}

/// `Ok` where every lane of `ok` is true, else the error `e()` for one lane, `Slow` for more.
#[inline(always)]
fn require<T: Lane4, const W: usize>(ok: T, e: impl FnOnce() -> SimError) -> Result<(), Fail> {
    if ok.all() {
        Ok(())
    } else if W == 1 {
        Err(Fail::Err(e()))
    } else {
        Err(Fail::Slow)
    }
}

/// Lane 0.
#[inline(always)]
fn lane0<T: Lane4>(v: T) -> f64 {
    v.to_array()[0]
}

/// The components of `d^k zeta_c / dt^k` at the `W` times, as lanes (`[a, b, a, b]` for two).
#[inline(always)]
fn gather<T: Lane4, const W: usize>(ds: &[Derivs; W], k: usize) -> [T; 3] {
    let (a, b) = (&ds[0].d[k], &ds[W - 1].d[k]);
    [
        T::from_array([a.x, b.x, a.x, b.x]),
        T::from_array([a.y, b.y, a.y, b.y]),
        T::from_array([a.z, b.z, a.z, b.z]),
    ]
}

/// `(atan2', atan2'')` of `atan2(y, x)` from the jets `y`, `x` (value, first, second
/// derivative), given `m = x^2 + y^2 > 0` and `pm = (x^2 + y^2)' / 2`:
/// `atan2' = (x y' - y x') / m`, `atan2'' = ((x y'' - y x'') - 2 pm atan2') / m` (the x' y'
/// terms cancel).
#[inline(always)]
fn atan2_jet<T: Lane4>(y: [T; 3], x: [T; 3], m: T, pm: T) -> (T, T) {
    let d1 = (x[0] * y[1] - y[0] * x[1]) / m;
    let xy2 = x[0] * y[2] - y[0] * x[2];
    (d1, (xy2 - d1 * 2.0 * pm) / m)
}

/// `[value, first, second derivative]` of phi_c, theta_c and psi_c (unwrapped) on lanes `T`.
struct Angles<T> {
    phi: [T; 3],
    theta: [T; 3],
    psi: [T; 3],
}

/// The `atan2` of psi, theta and (in Frenet mode) phi on the `W` time lanes `T`, on the
/// build's lanes: for one time, all three on one four-lane `atan2` (phi's lane `(0, 1)` in
/// level mode); for two, psi and theta on one four-lane `atan2`, phi on a two-lane one.
#[inline(always)]
fn atan2_angles<I: Isa, T: Lane4, const W: usize>(y: [T; 3], x: [T; 3], frenet: bool) -> [T; 3] {
    let (ya, xa) = (
        [y[0].to_array(), y[1].to_array()],
        [x[0].to_array(), x[1].to_array()],
    );
    if W == 1 {
        let yv = I::L4::from_array([ya[0][0], ya[1][0], lane0(y[2]), 0.0]);
        let xv = I::L4::from_array([xa[0][0], xa[1][0], lane0(x[2]), 1.0]);
        let r = fastmath::atan2_lanes(yv, xv).to_array();
        return [T::splat(r[0]), T::splat(r[1]), T::splat(r[2])];
    }
    let yv = I::L4::from_array([ya[0][0], ya[0][1], ya[1][0], ya[1][1]]);
    let xv = I::L4::from_array([xa[0][0], xa[0][1], xa[1][0], xa[1][1]]);
    let r = fastmath::atan2_lanes(yv, xv).to_array();
    let phi = if frenet {
        fastmath::atan2_lanes(y[2], x[2])
    } else {
        T::zero()
    };
    [isa::pair(r[0], r[1]), isa::pair(r[2], r[3]), phi]
}

impl ReferenceGenerator {
    /// The angles and their jets at the `W` times `t_s` (trajectory `ds` there) on lanes `T`
    /// (`T::LANES >= W`), with the four-lane `atan2` of build `I`; the comments give the
    /// formulas (docs/model.md section 4).
    #[inline(always)]
    fn angles<I: Isa, T: Lane4, const W: usize>(
        &self,
        t_s: [f64; W],
        psi_hint_rad: f64,
        ds: &[Derivs; W],
    ) -> Result<Angles<T>, Fail> {
        let t0 = t_s[0];
        if !psi_hint_rad.is_finite() {
            return Err(if W == 1 {
                let state = "psi hint for the reference yaw (rad)".into();
                Fail::Err(non_finite(t0, state, psi_hint_rad))
            } else {
                Fail::Slow
            });
        }
        // All trajectory numbers finite (an overflowing sum of finite ones only sends two
        // times to the slow path; one time sorts it out in `check_derivs`).
        if W == 1 {
            check_derivs(t0, &ds[0]).map_err(Fail::Err)?;
        } else if !(derivs_sum(&ds[0]) + derivs_sum(&ds[W - 1]))
            .sum()
            .is_finite()
        {
            return Err(Fail::Slow);
        }
        // (No closures in this function: they would not get the AVX2 build's target features.)
        let [x, y, z] = gather::<T, W>(ds, 1);
        // In air mode the attitude follows zd_air = zd - w_mean (zdd, zddd are unchanged:
        // the wind is constant); `x - 0` is `x`, so a zero wind gives level mode's bits.
        let (x, y, z, air) = match self.mode {
            AttitudeMode::Air { w_mean_m_s: w } => (x - w.x, y - w.y, z - w.z, true),
            _ => (x, y, z, false),
        };
        let [x1, y1, z1] = gather::<T, W>(ds, 2);
        let [x2, y2, z2] = gather::<T, W>(ds, 3);
        // speed s = |zd| (as Vec3::norm: sqrt((x^2 + y^2) + z^2)), horizontal speed
        // h = hypot(x, y) (on two lanes its fast path sqrt(x^2 + y^2), which holds where the
        // result is in [MIN_HORIZONTAL_SPEED_M_S, f64::MAX]).
        let h2 = x * x + y * y;
        let speed = (h2 + z * z).sqrt();
        require::<T, W>(speed.ge_mask(T::splat(MIN_SPEED_M_S)), || {
            let what = if air {
                "air-relative speed |zeta_c' - w_mean| (m/s)"
            } else {
                "speed |zeta_c'| (m/s)"
            };
            degenerate(t0, what, lane0(speed))
        })?;
        let hspeed = if W == 1 {
            T::splat(fastmath::hypot(lane0(x), lane0(y)))
        } else {
            let h = h2.sqrt();
            if !h.le_mask(T::splat(f64::MAX)).all() {
                return Err(Fail::Slow);
            }
            h
        };
        require::<T, W>(hspeed.ge_mask(T::splat(MIN_HORIZONTAL_SPEED_M_S)), || {
            let what = if air {
                "horizontal air-relative speed (m/s) (desired pitch would be +-pi/2)"
            } else {
                "horizontal speed (m/s) (vertical path: desired pitch would be +-pi/2)"
            };
            degenerate(t0, what, lane0(hspeed))
        })?;
        // Jets in time, written out to share the pieces: h^2 = x^2 + y^2 with (h^2)' = 2 p,
        // (h^2)'' = 2 q, and (s^2)' = 2 (p + z z'), (s^2)'' = 2 (q + z'^2 + z z''), for
        // zd = [x, y, z]; h' = p / h, h'' = (q - h'^2) / h.
        let p = x * x1 + y * y1;
        let q = x1 * x1 + y1 * y1 + (x * x2 + y * y2);
        let ps = p + z * z1;
        let qs = q + z1 * z1 + z * z2;
        let h1 = p / hspeed;
        let hd2 = (q - h1 * h1) / hspeed;

        // phi = atan2(r32, r33). In level and air modes phi = 0 (on one time its atan2 lane computes
        // it exactly from (0, 1)).
        let (phi_y, phi_x, phi_jets) = match self.mode {
            AttitudeMode::Level | AttitudeMode::Air { .. } => (T::zero(), T::splat(1.0), None),
            AttitudeMode::Frenet => {
                // e_b3 = c_3 / |c| for c = zd x zdd (nalgebra's cross and norm), with the
                // curvature |c| / s^3, |e_b3| and sgn(e_b3) = sigma checks.
                let cx = y * z1 - z * y1;
                let cy = z * x1 - x * z1;
                let cz = x * y1 - y * x1;
                let cn = (cx * cx + cy * cy + cz * cz).sqrt();
                let kappa = cn / (speed * speed * speed);
                require::<T, W>(kappa.ge_mask(T::splat(MIN_CURVATURE_1_M)), || {
                    degenerate(t0, "curvature (1/m)", lane0(kappa))
                })?;
                let eb3 = cz / cn;
                require::<T, W>(eb3.abs().ge_mask(T::splat(MIN_ABS_EB3)), || {
                    degenerate(t0, "e_b3", lane0(eb3))
                })?;
                let sigma = T::splat(self.sigma);
                // The sign bit set where sgn(e_b3) = sigma (e_b3 is not NaN here).
                let same_sign = eb3.xor(sigma).xor(T::splat(-0.0));
                require::<T, W>(same_sign, || flip(t0, lane0(eb3), self.sigma))?;
                // r32 = sigma e_n3 = sigma (c x zd)_3 / (|c| |zd|), r33 = sigma e_b3
                // = sigma c_3 / |c|; multiply both by |c| |zd| > 0. For c = zd x zdd,
                // (c x zd)_3 = z' h^2 - z p and c_3 = x y' - y x' (psi's numerator); with p' = q
                // and q' = 3 (x' x'' + y' y'') + x x''' + y y''' their jets need no cross product.
                let [x3, y3, z3] = gather::<T, W>(ds, 4);
                let q1 = (x1 * x2 + y1 * y2) * 3.0 + (x * x3 + y * y3);
                let n3 = [
                    z1 * h2 - z * p,
                    z2 * h2 + z1 * p - z * q,
                    z3 * h2 + z2 * 3.0 * p - z * q1,
                ];
                let c3 = [cz, x * y2 - y * x2, x1 * y2 - y1 * x2 + (x * y3 - y * x3)];
                let s1 = ps / speed;
                let s = [speed, s1, (qs - s1 * s1) / speed];
                // The jet product s * c3 (as `Jet2`'s).
                let r33 = [
                    s[0] * c3[0],
                    s[1] * c3[0] + s[0] * c3[1],
                    s[2] * c3[0] + s[1] * 2.0 * c3[1] + s[0] * c3[2],
                ];
                let m = n3[0] * n3[0] + r33[0] * r33[0];
                let pm = n3[0] * n3[1] + r33[0] * r33[1];
                // The derivatives of atan2 are even in (y, x) -> (-y, -x): sigma only enters
                // the value.
                (
                    n3[0] * sigma,
                    r33[0] * sigma,
                    Some(atan2_jet(n3, r33, m, pm)),
                )
            }
        };
        // psi = atan2(e_t2, e_t1), theta = atan2(-e_t3, hypot(e_t1, e_t2)) (the positive factor
        // 1/|zd| cancels inside atan2).
        let (mz, mz1, mz2) = (-z, -z1, -z2);
        let [v_psi, v_theta, v_phi] =
            atan2_angles::<I, T, W>([y, mz, phi_y], [x, hspeed, phi_x], phi_jets.is_some());
        let (psi1, psi2) = atan2_jet([y, y1, y2], [x, x1, x2], h2, p);
        let (theta1, theta2) = atan2_jet([mz, mz1, mz2], [hspeed, h1, hd2], h2 + z * z, ps);
        let (phi1, phi2) = phi_jets.unwrap_or((T::zero(), T::zero()));
        // psi on the 2 pi branch nearest the hint.
        let turns = fastmath::round_lanes((T::splat(psi_hint_rad) - v_psi) / TAU);
        Ok(Angles {
            phi: [v_phi, phi1, phi2],
            theta: [v_theta, theta1, theta2],
            psi: [v_psi + turns * TAU, psi1, psi2],
        })
    }
}

/// The `XRef` of lane `lane`, `d` its trajectory.
#[inline(always)]
fn xref<T: Lane4>(a: &Angles<T>, d: &Derivs, lane: usize) -> XRef {
    let at = |j: [T; 3]| {
        [
            j[0].to_array()[lane],
            j[1].to_array()[lane],
            j[2].to_array()[lane],
        ]
    };
    let v = [at(a.phi), at(a.theta), at(a.psi)];
    let [phi, theta, psi] = v;
    let d = &d.d;
    XRef {
        x_c: Vec6::new(phi[0], theta[0], psi[0], d[0].x, d[0].y, d[0].z),
        xdot_c: Vec6::new(phi[1], theta[1], psi[1], d[1].x, d[1].y, d[1].z),
        xddot_c: Vec6::new(phi[2], theta[2], psi[2], d[2].x, d[2].y, d[2].z),
    }
}

/// [`ReferenceGenerator::eval_x`] as a kernel of an instruction-set build.
pub(super) struct EvalX<'a> {
    pub gen: &'a ReferenceGenerator,
    pub t_s: f64,
    pub psi_hint_rad: f64,
}

impl Kernel for EvalX<'_> {
    type Output = Result<XRef, SimError>;
    #[inline(always)]
    fn run<I: Isa>(self, _: I) -> Self::Output {
        let ds = [self.gen.traj.eval(self.t_s)];
        match self
            .gen
            .angles::<I, f64, 1>([self.t_s], self.psi_hint_rad, &ds)
        {
            Ok(a) => Ok(xref(&a, &ds[0], 0)),
            Err(Fail::Err(e)) => Err(e),
            Err(Fail::Slow) => unreachable!("one lane reports each failed check as its error"),
        }
    }
}

/// [`ReferenceGenerator::eval_x2`] as a kernel of an instruction-set build.
pub(super) struct EvalX2<'a> {
    pub gen: &'a ReferenceGenerator,
    pub t_s: [f64; 2],
    pub psi_hint_rad: f64,
}

impl Kernel for EvalX2<'_> {
    type Output = Result<(XRef, XRef), SimError>;
    #[inline(always)]
    fn run<I: Isa>(self, isa: I) -> Self::Output {
        let ds = self.gen.traj.eval2(self.t_s);
        match self
            .gen
            .angles::<I, I::L2, 2>(self.t_s, self.psi_hint_rad, &ds)
        {
            Ok(a) => Ok((xref(&a, &ds[0], 0), xref(&a, &ds[1], 1))),
            Err(_) => self.sequential(isa),
        }
    }
}

impl EvalX2<'_> {
    /// The two sequential `eval_x` calls in build `isa` (the slow path, and the definition of
    /// `eval_x2`).
    #[cold]
    #[inline(never)]
    pub(super) fn sequential<I: Isa>(self, isa: I) -> Result<(XRef, XRef), SimError> {
        let one = |t_s| EvalX {
            gen: self.gen,
            t_s,
            psi_hint_rad: self.psi_hint_rad,
        };
        Ok((isa.run(one(self.t_s[0]))?, isa.run(one(self.t_s[1]))?))
    }
}
