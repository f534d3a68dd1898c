//! Angle wrapping and the vectoring arc's clamp (docs/model.md section 10).
//!
//! Angles in rad. `wrap_pi` maps into (-pi, pi]; [`Arc::clamp`] keeps an angle that lies in the
//! arc (modulo 2 pi) and otherwise returns the bound nearer by angular distance.

use std::f64::consts::{PI, TAU};

/// `x` wrapped into (-pi, pi] (for finite `x`; NaN stays NaN).
#[inline]
pub fn wrap_pi(x: f64) -> f64 {
    if -PI < x && x <= PI {
        return x;
    }
    let y = x - TAU * crate::fastmath::round(x / TAU);
    if y <= -PI {
        y + TAU
    } else if y > PI {
        y - TAU
    } else {
        y
    }
}

/// A limited vectoring arc `[lo, hi]` (rad) with the sines and cosines of its bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arc {
    pub lo: f64,
    pub hi: f64,
    /// `(sin lo, cos lo)`.
    pub sc_lo: (f64, f64),
    /// `(sin hi, cos hi)`.
    pub sc_hi: (f64, f64),
}

/// Which bound an angle was clamped to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clamped {
    Inside,
    Lo,
    Hi,
}

impl Arc {
    /// The arc of validated bounds (`lo <= hi`, `hi - lo <= 2 pi`, both in `[-2 pi, 2 pi]`).
    pub fn new(lo: f64, hi: f64) -> Arc {
        Arc {
            lo,
            hi,
            sc_lo: lo.sin_cos(),
            sc_hi: hi.sin_cos(),
        }
    }

    #[inline]
    fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// An angle `mu` in [-pi, pi] (an `atan2` result) clamped to the arc: `(mu', how)` with
    /// `mu'` the representative of `mu` in `[lo, hi]` (`mu` itself, or `mu +- 2 pi`, when it
    /// lies in the arc) or the nearer bound by angular distance (`lo` on a tie). NaN stays NaN
    /// and counts as inside.
    #[inline]
    pub fn clamp(&self, mu: f64) -> (f64, Clamped) {
        if self.contains(mu) || mu.is_nan() {
            return (mu, Clamped::Inside);
        }
        let up = mu + TAU;
        if self.contains(up) {
            return (up, Clamped::Inside);
        }
        let dn = mu - TAU;
        if self.contains(dn) {
            return (dn, Clamped::Inside);
        }
        let d_lo = wrap_pi(mu - self.lo).abs();
        let d_hi = wrap_pi(mu - self.hi).abs();
        if d_lo <= d_hi {
            (self.lo, Clamped::Lo)
        } else {
            (self.hi, Clamped::Hi)
        }
    }

    /// `(sin, cos)` of a clamped bound.
    #[inline]
    pub fn bound_sin_cos(&self, how: Clamped) -> (f64, f64) {
        match how {
            Clamped::Hi => self.sc_hi,
            _ => self.sc_lo,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_into_half_open_interval() {
        assert_eq!(wrap_pi(0.3), 0.3);
        assert_eq!(wrap_pi(PI), PI);
        assert_eq!(wrap_pi(-PI), PI);
        assert!((wrap_pi(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert!((wrap_pi(-7.0) - (-7.0 + TAU)).abs() < 1e-15);
        assert!((wrap_pi(100.0) - (100.0 - 16.0 * TAU)).abs() < 1e-13);
        for k in -50..50 {
            let x = 0.37 * k as f64;
            let y = wrap_pi(x);
            assert!(-PI < y && y <= PI, "{x} -> {y}");
            let turns = (x - y) / TAU;
            assert!((turns - turns.round()).abs() < 1e-12, "{x} -> {y}");
        }
        assert!(wrap_pi(f64::NAN).is_nan());
    }

    #[test]
    fn arc_keeps_inside_angles_and_takes_the_nearer_bound() {
        let a = Arc::new(-0.5, 0.5);
        assert_eq!(a.clamp(0.2), (0.2, Clamped::Inside));
        assert_eq!(a.clamp(0.5), (0.5, Clamped::Inside));
        assert_eq!(a.clamp(2.0), (0.5, Clamped::Hi));
        assert_eq!(a.clamp(-2.0), (-0.5, Clamped::Lo));
        // Just short of pi: 2.63 rad from +0.5 against 2.65 from -0.5 (the other way round).
        assert_eq!(a.clamp(PI - 0.01), (0.5, Clamped::Hi));
        assert_eq!(a.clamp(-(PI - 0.01)), (-0.5, Clamped::Lo));

        // An arc across pi: [2.5, 3.8]; -3.0 rad is 3.283 rad, inside.
        let b = Arc::new(2.5, 3.8);
        let (m, how) = b.clamp(-3.0);
        assert_eq!(how, Clamped::Inside);
        assert_eq!(m, -3.0 + TAU);
        // -1.5 rad = 4.78: 0.98 from 3.8, 3.28 (the short way 3.0) from 2.5.
        assert_eq!(b.clamp(-1.5), (3.8, Clamped::Hi));
        assert_eq!(b.clamp(1.5), (2.5, Clamped::Lo));

        // The full range [-pi, pi] is an arc too, and every atan2 result lies in it.
        let c = Arc::new(-PI, PI);
        for mu in [-PI, -1.0, 0.0, 3.0, PI] {
            assert_eq!(c.clamp(mu), (mu, Clamped::Inside));
        }
        assert_eq!(a.bound_sin_cos(Clamped::Hi), 0.5f64.sin_cos());
        assert_eq!(a.bound_sin_cos(Clamped::Lo), (-0.5f64).sin_cos());
    }
}
