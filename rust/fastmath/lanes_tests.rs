//! The lane forms of the fast functions ([`super::sin_cos_lanes`], [`super::round_lanes`],
//! [`super::atan2_lanes`]) against the scalar ones, bit for bit, on every lane type and in
//! both instruction-set builds, on ordinary values and on the inputs that take the slow paths
//! (NaN, infinities, zeros, huge and tiny values).

use super::{atan2, atan2_lanes, round, round_lanes, sin_cos, sin_cos_lanes};
use crate::simd::isa::{Avx2, Baseline, Isa, IsaLanes, Kernel};
use crate::simd::{Lane4, F4};

fn inputs() -> Vec<f64> {
    let mut xs: Vec<f64> = (-2000..=2000).map(|i| i as f64 * 0.0137).collect();
    xs.extend([
        0.0, -0.0, 0.5, -0.5, 2.5, -2.5, 1e-310, 1e5, -3e5, 2e9, 1e300, 5e15, 1.5e9, -7.25e8,
    ]);
    xs.extend([
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MAX,
        f64::MIN_POSITIVE,
    ]);
    xs
}

/// Same bits, or both NaN.
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// Every function on lanes `V` against the scalar one, lane by lane; the number of lane
/// values compared.
fn check<V: Lane4>(what: &str) -> usize {
    let xs = inputs();
    let n = xs.len();
    let mut compared = 0;
    for i in 0..n {
        let pick = |k: usize| -> [f64; 4] {
            [0, 1, 2, 3].map(|l| xs[(i * (k + 2 * l + 1) + 5 * l + k) % n])
        };
        let (a, y, x) = (pick(0), pick(7), pick(3));
        let (s, c) = sin_cos_lanes(V::from_array(a));
        let r = round_lanes(V::from_array(a)).to_array();
        let t = atan2_lanes(V::from_array(y), V::from_array(x)).to_array();
        let (s, c) = (s.to_array(), c.to_array());
        for l in 0..V::LANES {
            let (ws, wc) = sin_cos(a[l]);
            assert!(
                same(s[l], ws) && same(c[l], wc),
                "{what} sin_cos({:e})",
                a[l]
            );
            assert!(same(r[l], round(a[l])), "{what} round({:e})", a[l]);
            let w = atan2(y[l], x[l]);
            assert!(same(t[l], w), "{what} atan2({:e}, {:e})", y[l], x[l]);
            compared += 1;
        }
    }
    compared
}

/// [`check`] on both lane types of a build.
struct Check;
impl Kernel for Check {
    type Output = usize;
    #[inline(always)]
    fn run<I: Isa>(self, _: I) -> usize {
        check::<I::L4>("L4") + check::<I::L2>("L2")
    }
}

#[test]
fn lanes_equal_scalar_functions() {
    let n = inputs().len();
    assert_eq!(check::<f64>("f64"), n);
    assert_eq!(check::<F4>("F4"), 4 * n);
    assert!(Baseline.run(Check) >= 6 * n);
    if let Some(isa) = Avx2::detect() {
        assert!(isa.run(Check) >= 6 * n);
    }
}
