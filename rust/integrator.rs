//! Classic fixed-step fourth-order Runge-Kutta on fixed-size vectors (no allocation).
//!
//! The right-hand side takes a per-stage context `C` (for the closed loop: the reference
//! evaluated at the stage time). RK4 uses three distinct stage times, `t`, `t + h/2` (twice)
//! and `t + h`, so the caller evaluates the context three times per step and the `t + h`
//! context is reused as the `t` context of the next step.

use nalgebra::SVector;

/// One RK4 step of `x' = f(ctx, x)` with contexts at `t`, `t + h/2` and `t + h`.
#[inline]
pub fn rk4_step<const N: usize, C, E, F>(
    f: &F,
    x: &SVector<f64, N>,
    h: f64,
    c0: &C,
    c_half: &C,
    c1: &C,
) -> Result<SVector<f64, N>, E>
where
    F: Fn(&C, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
{
    let hh = 0.5 * h;
    let k1 = f(c0, x)?;
    let k2 = f(c_half, &(x + k1 * hh))?;
    let k3 = f(c_half, &(x + k2 * hh))?;
    let k4 = f(c1, &(x + k3 * h))?;
    Ok(x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// Non-autonomous linear test problem with a closed-form solution:
    /// x1' = x2, x2' = -x1 + cos(t)  (resonant forcing), x(0) = (1, 0):
    /// x1 = cos t + t sin t / 2.
    fn integrate(h: f64, t_end: f64) -> f64 {
        let f = |t: &f64, x: &Vector2<f64>| -> Result<Vector2<f64>, ()> {
            Ok(Vector2::new(x[1], -x[0] + t.cos()))
        };
        let n = (t_end / h).round() as usize;
        let mut x = Vector2::new(1.0, 0.0);
        for k in 0..n {
            let t = k as f64 * h;
            x = rk4_step(&f, &x, h, &t, &(t + 0.5 * h), &(t + h)).unwrap();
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
