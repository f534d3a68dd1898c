//! Classic fixed-step fourth-order Runge-Kutta on fixed-size vectors (no allocation).
//!
//! RK4 uses three distinct stage times, `t`, `t + h/2` (twice) and `t + h`, so the caller
//! evaluates the context three times per step and the `t + h` context is reused as the `t`
//! context of the next step ([`super::rk4_driver`] does so for the closed loop).

use nalgebra::SVector;

use super::{Rhs, RhsInfo};

/// Stage derivatives and the stage state of one RK4 step, reused from step to step so that a
/// step writes into memory it already owns (no large values are returned or copied).
#[derive(Debug, Clone)]
pub struct Rk4Work<const N: usize> {
    k: [SVector<f64, N>; 4],
    stage: SVector<f64, N>,
}

impl<const N: usize> Default for Rk4Work<N> {
    fn default() -> Self {
        Rk4Work {
            k: [SVector::zeros(); 4],
            stage: SVector::zeros(),
        }
    }
}

/// A right-hand side reporting nothing.
struct NoInfo<'a, F>(&'a F);

impl<const N: usize, F: Rhs<N>> Rhs<N> for NoInfo<'_, F> {
    type Ctx = F::Ctx;
    type Error = F::Error;
    #[inline(always)]
    fn eval(
        &self,
        c: &F::Ctx,
        x: &SVector<f64, N>,
        out: &mut SVector<f64, N>,
    ) -> Result<(), F::Error> {
        self.0.eval(c, x, out)
    }
}

impl<const N: usize, F: Rhs<N>> RhsInfo<N> for NoInfo<'_, F> {
    type Info = ();
    #[inline(always)]
    fn eval_info(
        &self,
        c: &F::Ctx,
        x: &SVector<f64, N>,
        out: &mut SVector<f64, N>,
    ) -> Result<(), F::Error> {
        self.0.eval(c, x, out)
    }
}

/// One RK4 step of `x' = f(ctx, x)` with contexts at `t`, `t + h/2` and `t + h`. `x` is
/// advanced in place, and only when all four stages succeeded (on an error it keeps the
/// state at `t`).
///
/// The arithmetic is the textbook one, element by element:
/// `x + (k1 + (k2 + k3) * 2 + k4) * (h / 6)` with stage states `x + k1 h/2`, `x + k2 h/2`,
/// `x + k3 h`.
#[inline(always)]
pub fn rk4_step<const N: usize, F: Rhs<N>>(
    f: &F,
    x: &mut SVector<f64, N>,
    h: f64,
    c0: &F::Ctx,
    c_half: &F::Ctx,
    c1: &F::Ctx,
    w: &mut Rk4Work<N>,
) -> Result<(), F::Error> {
    rk4_step_info(&NoInfo(f), x, h, c0, c_half, c1, w)
}

/// [`rk4_step`], returning what the first stage's evaluation reported.
#[inline(always)]
pub fn rk4_step_info<const N: usize, F: RhsInfo<N>>(
    f: &F,
    x: &mut SVector<f64, N>,
    h: f64,
    c0: &F::Ctx,
    c_half: &F::Ctx,
    c1: &F::Ctx,
    w: &mut Rk4Work<N>,
) -> Result<F::Info, F::Error> {
    let info = f.eval_info(c0, x, &mut w.k[0])?;
    rk4_rest(f, x, h, c_half, c1, w)?;
    Ok(info)
}

/// [`rk4_step`] from a first stage `k1 = f(c0, x)` already evaluated (the last stage of the
/// step before, evaluated at its end: the event-locating step loop does so). The same
/// arithmetic as [`rk4_step`].
#[inline(always)]
pub fn rk4_step_from<const N: usize, F: Rhs<N>>(
    f: &F,
    x: &mut SVector<f64, N>,
    h: f64,
    k1: &SVector<f64, N>,
    c_half: &F::Ctx,
    c1: &F::Ctx,
    w: &mut Rk4Work<N>,
) -> Result<(), F::Error> {
    w.k[0] = *k1;
    rk4_rest(f, x, h, c_half, c1, w)
}

/// Stages 2 to 4 and the update of an RK4 step whose first stage is in `w.k[0]`.
#[inline(always)]
fn rk4_rest<const N: usize, F: Rhs<N>>(
    f: &F,
    x: &mut SVector<f64, N>,
    h: f64,
    c_half: &F::Ctx,
    c1: &F::Ctx,
    w: &mut Rk4Work<N>,
) -> Result<(), F::Error> {
    let hh = 0.5 * h;
    let [k1, k2, k3, k4] = &mut w.k;
    let stage = &mut w.stage;
    axpy_into(stage, x, hh, k1);
    f.eval(c_half, stage, k2)?;
    axpy_into(stage, x, hh, k2);
    f.eval(c_half, stage, k3)?;
    axpy_into(stage, x, h, k3);
    f.eval(c1, stage, k4)?;
    let h6 = h / 6.0;
    for i in 0..N {
        x[i] += (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * h6;
    }
    Ok(())
}

/// `out = x + k a` (the stage state).
#[inline(always)]
fn axpy_into<const N: usize>(
    out: &mut SVector<f64, N>,
    x: &SVector<f64, N>,
    a: f64,
    k: &SVector<f64, N>,
) {
    for i in 0..N {
        out[i] = x[i] + k[i] * a;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// Non-autonomous linear test problem with a closed-form solution:
    /// x1' = x2, x2' = -x1 + cos(t)  (resonant forcing), x(0) = (1, 0):
    /// x1 = cos t + t sin t / 2.
    struct Resonant;
    impl Rhs<2> for Resonant {
        type Ctx = f64;
        type Error = ();
        fn eval(&self, t: &f64, x: &Vector2<f64>, out: &mut Vector2<f64>) -> Result<(), ()> {
            *out = Vector2::new(x[1], -x[0] + t.cos());
            Ok(())
        }
    }

    fn integrate(h: f64, t_end: f64) -> f64 {
        let f = Resonant;
        let n = (t_end / h).round() as usize;
        let mut x = Vector2::new(1.0, 0.0);
        let mut w = Rk4Work::default();
        for k in 0..n {
            let t = k as f64 * h;
            rk4_step(&f, &mut x, h, &t, &(t + 0.5 * h), &(t + h), &mut w).unwrap();
        }
        x[0]
    }

    #[test]
    fn fourth_order_convergence() {
        let t_end: f64 = 5.0;
        let exact = t_end.cos() + t_end * t_end.sin() / 2.0;
        let errs: Vec<f64> = [0.02, 0.01, 0.005, 0.0025]
            .iter()
            .map(|&h| (integrate(h, t_end) - exact).abs())
            .collect();
        for w in errs.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(
                (order - 4.0).abs() < 0.15,
                "observed order {order} (errors {errs:?})"
            );
        }
    }
}
