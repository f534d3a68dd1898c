//! The Tsitouras 5(4) embedded explicit Runge-Kutta pair with step-size control and dense
//! output, on fixed-size vectors (no allocation per step).
//!
//! Coefficients: Ch. Tsitouras, "Runge-Kutta pairs of order 5(4) satisfying only the first
//! column simplifying assumption", Computers & Mathematics with Applications 62 (2011)
//! 770-775, table 1 (the pair) and its free 4th-order interpolant, in the 16-digit form also
//! used by OrdinaryDiffEq.jl's `Tsit5`. `tsit5_tests.rs` checks every order condition.
//!
//! * Seven stages, FSAL: the seventh stage is `f(t + h, y_new)`, the first stage of the next
//!   step, so an accepted step costs six right-hand-side evaluations.
//! * Error: `e = h * sum_i (b_i - bhat_i) k_i` (the difference of the 5th- and 4th-order
//!   solutions), measured in the scaled RMS norm
//!   `sqrt(mean((e_i / (atol_i + rtol * max(|y_i|, |y_new,i|)))^2))`; a step is accepted when
//!   the norm is <= 1.
//! * Step size: the PI controller of Gustafsson (Hairer & Wanner, Solving ODEs II, section
//!   IV.2, eq. 2.43c): `h_new = h * clamp(safety * err^-alpha * err_prev^beta, fac_min,
//!   fac_max)` with `alpha = 0.7 / k`, `beta = 0.4 / k`, `k = 5` (error estimator of order 4);
//!   after a rejection the elementary controller `h * max(fac_min, safety * err^(-1/k))`
//!   (Hairer & Wanner II, IV.2), and no growth on the step that follows a rejection. Below `h_min_s` the integration stops ([`StepError::StepTooSmall`]).
//! * Starting step: Hairer's heuristic (Hairer, Norsett & Wanner, Solving ODEs I, section
//!   II.4), one extra evaluation.
//! * Dense output: the pair's free interpolant `y(t + theta h) = y + h sum_i b_i(theta) k_i`,
//!   of order 4 (local error O(h^5)), on the last accepted step.
//!
//! Time is in seconds (`t_s`, `h_s`), the state in whatever units the right-hand side uses;
//! the absolute tolerances carry those units.

use nalgebra::SVector;

use super::StageRhs;

/// Nodes `c_i` (`c_7 = 1`: the FSAL stage).
pub const C: [f64; 7] = [0.0, 0.161, 0.327, 0.9, 0.980_025_540_904_509_7, 1.0, 1.0];

/// Runge-Kutta matrix, row `i` = stage `i` (lower triangular; row 7 = the weights `b`).
pub const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.161, 0.0, 0.0, 0.0, 0.0, 0.0],
    [
        -0.008_480_655_492_356_989,
        0.335_480_655_492_357,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        2.897_153_057_105_493_5,
        -6.359_448_489_975_075,
        4.362_295_432_869_581_5,
        0.0,
        0.0,
        0.0,
    ],
    [
        5.325_864_828_439_257,
        -11.748_883_564_062_828,
        7.495_539_342_889_836_5,
        -0.092_495_066_361_755_25,
        0.0,
        0.0,
    ],
    [
        5.861_455_442_946_42,
        -12.920_969_317_847_11,
        8.159_367_898_576_159,
        -0.071_584_973_281_401,
        -0.028_269_050_394_068_383,
        0.0,
    ],
    [
        0.096_460_766_818_065_23,
        0.01,
        0.479_889_650_414_499_6,
        1.379_008_574_103_742,
        -3.290_069_515_436_081,
        2.324_710_524_099_774,
    ],
];

/// Weights of the 5th-order solution (the last row of [`A`], and 0 for the FSAL stage).
pub const B: [f64; 7] = [A[6][0], A[6][1], A[6][2], A[6][3], A[6][4], A[6][5], 0.0];

/// `b_i - bhat_i`: weights of the error estimate (5th minus embedded 4th-order solution).
pub const BTILDE: [f64; 7] = [
    -0.001_780_011_052_225_777,
    -0.000_816_434_459_656_746_9,
    0.007_880_878_010_261_995,
    -0.144_711_007_173_262_9,
    0.582_357_165_452_555_2,
    -0.458_082_105_929_186_97,
    1.0 / 66.0,
];

/// Free interpolant: `b_i(theta) = sum_j R[i][j] theta^(j + 1)` (j = 0..3), `b_i(1) = b_i`.
pub const R: [[f64; 4]; 7] = [
    [
        1.0,
        -2.763_706_197_274_826,
        2.913_255_461_821_912_6,
        -1.053_088_497_729_021_6,
    ],
    [0.0, 0.131_7, -0.223_4, 0.101_7],
    [
        0.0,
        3.930_296_236_894_751_6,
        -5.941_033_872_131_505,
        2.490_627_285_651_253,
    ],
    [
        0.0,
        -12.411_077_166_933_676,
        30.338_188_630_282_32,
        -16.548_102_889_244_902,
    ],
    [
        0.0,
        37.509_313_416_511_04,
        -88.178_904_894_766_4,
        47.379_521_962_819_28,
    ],
    [
        0.0,
        -27.896_526_289_197_286,
        65.091_894_674_793_66,
        -34.870_657_861_496_61,
    ],
    [0.0, 1.5, -4.0, 2.5],
];

/// Order of the error estimator plus one: the exponent base of the controller.
const K_CONTROL: f64 = 5.0;

/// The interpolant's weights `b_i(theta)`.
#[inline(always)]
pub fn dense_weights(theta: f64) -> [f64; 7] {
    let mut w = [0.0; 7];
    for (wi, r) in w.iter_mut().zip(R.iter()) {
        *wi = theta * (r[0] + theta * (r[1] + theta * (r[2] + theta * r[3])));
    }
    w
}

/// Step-size controller settings (see the module doc for the formulas).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepControl {
    /// Safety factor on the predicted optimal step.
    pub safety: f64,
    /// Smallest and largest ratio `h_new / h` of one step.
    pub fac_min: f64,
    pub fac_max: f64,
    /// Exponents of the current and the previous error norm.
    pub alpha: f64,
    pub beta: f64,
    /// Steps below this stop the integration (also never below 16 ulp of `t`).
    pub h_min_s: f64,
    /// Largest step.
    pub h_max_s: f64,
    /// First step; `None`: Hairer's heuristic.
    pub h0_s: Option<f64>,
}

impl Default for StepControl {
    fn default() -> Self {
        StepControl {
            safety: 0.9,
            fac_min: 0.2,
            fac_max: 10.0,
            alpha: 0.7 / K_CONTROL,
            beta: 0.4 / K_CONTROL,
            h_min_s: 1e-10,
            h_max_s: f64::INFINITY,
            h0_s: None,
        }
    }
}

/// Scalar relative and per-component absolute tolerance (`atol` in the state's units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances<const N: usize> {
    pub rtol: f64,
    pub atol: SVector<f64, N>,
}

/// Work counters of one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StepStats {
    pub accepted: u64,
    pub rejected: u64,
    /// Right-hand-side evaluations (including the starting-step heuristic's).
    pub rhs_evals: u64,
}

/// Why an adaptive step failed.
#[derive(Debug, Clone, PartialEq)]
pub enum StepError<E> {
    /// The right-hand side (or a stage context) failed.
    Rhs(E),
    /// The controller asked for a step below the minimum at `t_s`.
    StepTooSmall { t_s: f64, h_s: f64, h_min_s: f64 },
}

impl<E> From<E> for StepError<E> {
    fn from(e: E) -> Self {
        StepError::Rhs(e)
    }
}

/// An adaptive Tsit5 integration in progress: the state `y` at `t` (context `ctx`), the stage
/// derivatives of the last accepted step (for dense output) and the controller's memory.
#[derive(Debug, Clone)]
pub struct Tsit5<const N: usize, Ctx> {
    t: f64,
    y: SVector<f64, N>,
    ctx: Ctx,
    /// Stage derivatives of the last accepted step; `k[6] = f(t, y)` (FSAL).
    k: [SVector<f64, N>; 7],
    y_new: SVector<f64, N>,
    stage: SVector<f64, N>,
    /// Start and size of the last accepted step.
    y_old: SVector<f64, N>,
    t_old: f64,
    h_old: f64,
    /// Proposed next step.
    h: f64,
    err_prev: f64,
    tol: Tolerances<N>,
    ctl: StepControl,
    stats: StepStats,
}

/// `sqrt(mean((e_i / (atol_i + rtol max(|a_i|, |b_i|)))^2))`. The quotients first (one
/// element-wise loop, vectorised), then their squares summed in index order (the same
/// operations in the same order as one loop: bit-identical).
#[inline(always)]
fn scaled_rms<const N: usize>(
    e: &SVector<f64, N>,
    a: &SVector<f64, N>,
    b: &SVector<f64, N>,
    tol: &Tolerances<N>,
) -> f64 {
    let mut q = [0.0; N];
    for i in 0..N {
        let sc = tol.atol[i] + tol.rtol * a[i].abs().max(b[i].abs());
        q[i] = e[i] / sc;
    }
    let mut acc = 0.0;
    for qi in q {
        acc += qi * qi;
    }
    (acc / N as f64).sqrt()
}

/// `out = y + h sum_{j < J} a_j k_j`, the sum from `0.0` in the order of `j`, element by
/// element. `J` is a constant, so the sum unrolls and the loop over the elements vectorises
/// (the same operations per element as a loop over `j` inside one over the elements).
#[inline(always)]
fn combine<const N: usize, const J: usize>(
    out: &mut SVector<f64, N>,
    y: &SVector<f64, N>,
    h: f64,
    a: &[f64; 6],
    k: &[SVector<f64, N>; 7],
) {
    let (o, y) = (out.as_mut_slice(), y.as_slice());
    for n in 0..N {
        let mut acc = 0.0;
        for j in 0..J {
            acc += a[j] * k[j].as_slice()[n];
        }
        o[n] = y[n] + h * acc;
    }
}

impl<const N: usize, Ctx: Clone> Tsit5<N, Ctx> {
    /// Start at `(t0_s, y0)` with context `ctx0` (at `t0_s`), integrating towards `t_end_s`.
    /// Tolerances and controller settings must be valid (finite, `rtol > 0`, `atol >= 0`);
    /// the caller checks them.
    pub fn new<F: StageRhs<N, Ctx = Ctx>>(
        f: &F,
        t0_s: f64,
        y0: SVector<f64, N>,
        ctx0: Ctx,
        tol: Tolerances<N>,
        ctl: StepControl,
        t_end_s: f64,
    ) -> Result<Self, StepError<F::Error>> {
        let mut me = Tsit5 {
            t: t0_s,
            y: y0,
            ctx: ctx0,
            k: [SVector::zeros(); 7],
            y_new: SVector::zeros(),
            stage: SVector::zeros(),
            y_old: y0,
            t_old: t0_s,
            h_old: 0.0,
            h: 0.0,
            err_prev: 1e-4,
            tol,
            ctl,
            stats: StepStats::default(),
        };
        f.eval_fsal(&me.ctx, &me.y, &mut me.k[6])?;
        me.stats.rhs_evals = 1;
        let span = t_end_s - t0_s;
        me.h = match ctl.h0_s {
            Some(h) => h,
            None if span > 0.0 => me.starting_step(f)?,
            None => 0.0,
        }
        .min(ctl.h_max_s)
        .min(span.max(0.0));
        Ok(me)
    }

    /// Hairer's starting step: `h0 = 0.01 |y0| / |f0|`, refined with the second derivative
    /// estimated from one Euler step, `h = min(100 h0, (0.01 / max(|f0|, |f'|))^(1/6))`.
    fn starting_step<F: StageRhs<N, Ctx = Ctx>>(&mut self, f: &F) -> Result<f64, F::Error> {
        let zero = SVector::<f64, N>::zeros();
        let f0 = self.k[6];
        let d0 = scaled_rms(&self.y, &self.y, &zero, &self.tol);
        let d1 = scaled_rms(&f0, &self.y, &zero, &self.tol);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        for i in 0..N {
            self.stage[i] = self.y[i] + h0 * f0[i];
        }
        let c1 = f.context_at(self.t + h0, &self.ctx)?;
        f.eval(&c1, &self.stage, &mut self.y_new)?;
        self.stats.rhs_evals += 1;
        let df = self.y_new - f0;
        let d2 = scaled_rms(&df, &self.y, &zero, &self.tol) / h0;
        let dm = d1.max(d2);
        let h1 = if dm <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / dm).powf(1.0 / (K_CONTROL + 1.0))
        };
        Ok((100.0 * h0).min(h1))
    }

    pub fn t(&self) -> f64 {
        self.t
    }
    pub fn y(&self) -> &SVector<f64, N> {
        &self.y
    }
    pub fn ctx(&self) -> &Ctx {
        &self.ctx
    }
    pub fn stats(&self) -> StepStats {
        self.stats
    }
    /// Size of the last accepted step (0 before the first).
    pub fn last_step_s(&self) -> f64 {
        self.h_old
    }
    /// Start of the last accepted step.
    pub fn last_step_start_s(&self) -> f64 {
        self.t_old
    }

    /// Take one accepted step (retrying with smaller steps after rejections), never past
    /// `t_end_s`; a step that would end within 1% of a step before `t_end_s` is stretched to
    /// end on it exactly. On an error the state stays at the start of the step. Inlined so
    /// that it is compiled with the caller's instruction set (the simulator's AVX2 build).
    #[inline(always)]
    pub fn step<F: StageRhs<N, Ctx = Ctx>>(
        &mut self,
        f: &F,
        t_end_s: f64,
    ) -> Result<(), StepError<F::Error>> {
        // FSAL: the last stage of the previous step is the first of this one.
        self.k.swap(0, 6);
        let mut after_reject = false;
        let h_min = self.ctl.h_min_s.max(16.0 * f64::EPSILON * self.t.abs());
        loop {
            let h_proposed = self.h.min(self.ctl.h_max_s);
            let mut h = h_proposed;
            let mut t_new = self.t + h;
            if t_new >= t_end_s - 0.01 * h {
                t_new = t_end_s;
                h = t_end_s - self.t;
            }
            if h < h_min && t_new < t_end_s {
                self.k.swap(0, 6);
                return Err(StepError::StepTooSmall {
                    t_s: self.t,
                    h_s: h,
                    h_min_s: h_min,
                });
            }
            let err = match self.attempt(f, h, t_new) {
                Ok((err, ctx_new)) if err <= 1.0 => {
                    let mut fac = self.ctl.safety
                        * err.max(1e-10).powf(-self.ctl.alpha)
                        * self.err_prev.powf(self.ctl.beta);
                    fac = fac.clamp(self.ctl.fac_min, self.ctl.fac_max);
                    if after_reject {
                        fac = fac.min(1.0);
                    }
                    self.err_prev = err.max(1e-4);
                    self.y_old.copy_from(&self.y);
                    std::mem::swap(&mut self.y, &mut self.y_new);
                    self.t_old = self.t;
                    self.h_old = h;
                    self.t = t_new;
                    self.ctx = ctx_new;
                    // A step cut short to end on `t_end_s` (a time event, the run's end)
                    // says nothing against the step proposed before the cut: keep that.
                    self.h = (h * fac).max(if h < h_proposed { h_proposed } else { 0.0 });
                    self.stats.accepted += 1;
                    return Ok(());
                }
                Ok((err, _)) => err,
                Err(e) => {
                    self.k.swap(0, 6);
                    return Err(StepError::Rhs(e));
                }
            };
            // Rejected (a NaN norm counts as infinitely large).
            let fac = if err.is_finite() {
                (self.ctl.safety * err.powf(-1.0 / K_CONTROL)).max(self.ctl.fac_min)
            } else {
                self.ctl.fac_min
            };
            self.h = h * fac.min(1.0);
            self.stats.rejected += 1;
            after_reject = true;
        }
    }

    /// Restart at the current time from the state `y` (a jump of the state at a time event
    /// or a switch of the right-hand side at a state event): the first stage is evaluated
    /// anew (FSAL invalidated), the proposed step and the controller's memory are kept, and
    /// the dense output of the step before is gone (it returns `y` until the next step).
    pub fn restart<F: StageRhs<N, Ctx = Ctx>>(
        &mut self,
        f: &F,
        y: SVector<f64, N>,
    ) -> Result<(), StepError<F::Error>> {
        f.eval_fsal(&self.ctx, &y, &mut self.k[6])?;
        self.stats.rhs_evals += 1;
        self.y = y;
        self.h_old = 0.0;
        Ok(())
    }

    /// End the last accepted step early, at `t_s` in `[t_old, t]` (a located state event):
    /// the state there from the dense output, its context; the dense output stays valid on
    /// `[t_old, t_s]`. A [`Tsit5::restart`] follows (the FSAL stage is the old end's).
    pub fn cut_to<F: StageRhs<N, Ctx = Ctx>>(
        &mut self,
        f: &F,
        t_s: f64,
    ) -> Result<(), StepError<F::Error>> {
        let mut y = SVector::<f64, N>::zeros();
        self.dense_into(t_s, &mut y);
        self.ctx = f.context_at(t_s, &self.ctx)?;
        self.y = y;
        self.t = t_s;
        Ok(())
    }

    /// Counted evaluations outside the steps (the location of state events).
    pub fn count_evals(&mut self, n: u64) {
        self.stats.rhs_evals += n;
    }

    /// Stages 2..7 of a trial step of size `h` (stage 1 is in `k[0]`): the candidate in
    /// `y_new`, its error norm and its context at `t_new`.
    #[inline(always)]
    fn attempt<F: StageRhs<N, Ctx = Ctx>>(
        &mut self,
        f: &F,
        h: f64,
        t_new: f64,
    ) -> Result<(f64, Ctx), F::Error> {
        let t = self.t;
        let (c2, c3) = f.context_pair(t + C[1] * h, t + C[2] * h, &self.ctx)?;
        let (c4, c5) = f.context_pair(t + C[3] * h, t + C[4] * h, &self.ctx)?;
        let c6 = f.context_at(t_new, &self.ctx)?;
        // Stages 2..6 and the 5th-order solution (`combine`, see there for the order).
        combine::<N, 1>(&mut self.stage, &self.y, h, &A[1], &self.k);
        f.eval(&c2, &self.stage, &mut self.k[1])?;
        combine::<N, 2>(&mut self.stage, &self.y, h, &A[2], &self.k);
        f.eval(&c3, &self.stage, &mut self.k[2])?;
        combine::<N, 3>(&mut self.stage, &self.y, h, &A[3], &self.k);
        f.eval(&c4, &self.stage, &mut self.k[3])?;
        combine::<N, 4>(&mut self.stage, &self.y, h, &A[4], &self.k);
        f.eval(&c5, &self.stage, &mut self.k[4])?;
        combine::<N, 5>(&mut self.stage, &self.y, h, &A[5], &self.k);
        f.eval(&c6, &self.stage, &mut self.k[5])?;
        combine::<N, 6>(&mut self.y_new, &self.y, h, &A[6], &self.k);
        f.eval_fsal(&c6, &self.y_new, &mut self.k[6])?;
        self.stats.rhs_evals += 6;
        // The error estimate h sum_j btilde_j k_j (over all seven stages, from 0.0 in order).
        let st = self.stage.as_mut_slice();
        for (n, sn) in st.iter_mut().enumerate() {
            let mut acc = 0.0;
            for (ej, kj) in BTILDE.iter().zip(&self.k) {
                acc += ej * kj.as_slice()[n];
            }
            *sn = h * acc;
        }
        let err = scaled_rms(&self.stage, &self.y, &self.y_new, &self.tol);
        Ok((if err.is_nan() { f64::INFINITY } else { err }, c6))
    }

    /// The dense output at `t_s` in the last accepted step `[t_old, t]` (the free interpolant;
    /// exact end values at its two ends up to round-off) into `out`.
    #[inline(always)]
    pub fn dense_into(&self, t_s: f64, out: &mut SVector<f64, N>) {
        if self.h_old == 0.0 {
            out.copy_from(&self.y);
            return;
        }
        let w = dense_weights((t_s - self.t_old) / self.h_old);
        for n in 0..N {
            let mut acc = 0.0;
            for (wj, kj) in w.iter().zip(&self.k) {
                acc += wj * kj[n];
            }
            out[n] = self.y_old[n] + self.h_old * acc;
        }
    }
}

#[cfg(test)]
#[path = "tsit5_tests.rs"]
mod tests;
