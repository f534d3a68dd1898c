//! Tests of the generic plant and its Jacobians: the f64 instantiation against the hot loop's
//! `plant_rhs`, the dual-number Jacobians against central finite differences of `plant_rhs`
//! and against complex-step derivatives, in still air and in wind (mean, shear, turbulence).

use super::*;
use crate::dynamics::Plant;
use crate::environment::plant_rhs::plant_rhs;
use crate::environment::{DrydenConfig, Environment, StillAir, Turbulence, Wind, WindConfig};
use crate::params::AirshipParams;
use crate::test_util::lcg;
use crate::{Vec3, Vec6};

/// The stratosphere's wind: mean, shear, Dryden turbulence (docs/model.md section 14).
fn wind() -> Wind {
    Wind::new(&WindConfig {
        mean_m_s: Vec3::new(1.0, 3.0, -0.2),
        shear_per_m: Vec3::new(1e-3, 2e-3, 1e-4),
        h_ref_m: 20_000.0,
        turbulence: Turbulence::Dryden(DrydenConfig::stratosphere(8.0)),
    })
    .unwrap()
}

/// A random plant state `x`, air-relative velocity `y`, input `u` and time.
fn random_point(s: &mut u64) -> (Vec6, Vec6, Vec6, f64) {
    let mut r = || lcg(s);
    let x = Vec6::new(
        0.5 * r(),
        0.6 * r(),
        3.0 * r(),
        1e3 * r(),
        1e3 * r(),
        -2e4 + 1e3 * r(),
    );
    let y = Vec6::new(
        0.05 * r(),
        0.05 * r(),
        0.05 * r(),
        11.0 + 8.0 * r(),
        2.0 * r(),
        2.0 * r(),
    );
    let u = Vec6::new(
        5e3 * r(),
        5e3 * r(),
        2e3 * r(),
        2e3 * r(),
        0.3 * r(),
        0.3 * r(),
    );
    (x, y, u, 50.0 * (r() + 1.0))
}

fn plants() -> Vec<Plant> {
    let prm = AirshipParams::default();
    let strato = AirshipParams { x_g_m: 0.0, ..prm };
    vec![
        Plant::new(prm, prm, false).unwrap(),
        Plant::new(prm, prm, true).unwrap(),
        Plant::new(strato, strato, false).unwrap(),
    ]
}

/// The hot loop's `(xdot, ydot)` as one 12-vector.
fn hot(plant: &Plant, w: Option<&Wind>, t: f64, x: &Vec6, y: &Vec6, u: &Vec6) -> Vec12 {
    let (xd, yd) = match w {
        None => plant_rhs(plant, &StillAir, &(), x, y, u),
        Some(w) => plant_rhs(plant, w, &w.stage_at(t), x, y, u),
    };
    Vec12::from_fn(|i, _| if i < 6 { xd[i] } else { yd[i - 6] })
}

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let err = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
    if scale == 0.0 {
        err
    } else {
        err / scale
    }
}

/// The generic plant's f64 instantiation is the hot loop's `plant_rhs` to 1e-14 relative
/// (xdot and ydot each, by max norm), still air and wind, 200 random points each.
#[test]
fn f64_instantiation_equals_plant_rhs() {
    let w = wind();
    let mut s = 5u64;
    let mut worst = 0.0f64;
    for plant in plants() {
        for wind in [None, Some(&w)] {
            for _ in 0..200 {
                let (x, y, u, t) = random_point(&mut s);
                let g = GenericPlant::new(&plant, wind, t);
                let (xd, yd) = rhs_f64(&g, &x, &y, &u);
                let want = hot(&plant, wind, t, &x, &y, &u);
                let ex = rel(xd.as_slice(), &want.as_slice()[..6]);
                let ey = rel(yd.as_slice(), &want.as_slice()[6..]);
                worst = worst.max(ex).max(ey);
                assert!(ex <= 1e-14 && ey <= 1e-14, "{ex:e} {ey:e} at {x} {y} {u}");
            }
        }
    }
    eprintln!("worst relative difference {worst:e}");
}

/// Column `j` of the Jacobians (states 0..12, inputs 12..18) by `f` at the point moved by
/// `h` along `j`.
fn moved(x: &Vec6, y: &Vec6, u: &Vec6, j: usize, h: f64) -> (Vec6, Vec6, Vec6) {
    let (mut x, mut y, mut u) = (*x, *y, *u);
    match j {
        0..=5 => x[j] += h,
        6..=11 => y[j - 6] += h,
        _ => u[j - 12] += h,
    }
    (x, y, u)
}

/// A typical size of input `j` (for the finite-difference step).
fn scale(j: usize) -> f64 {
    match j {
        0..=2 => 1.0,
        3..=5 => 1e4,
        6..=8 => 0.05,
        9..=11 => 10.0,
        12..=15 => 1e3,
        _ => 0.3,
    }
}

/// Check `got` (columns 0..18 of [A B]) against `want` column by column: per column and per
/// row block (xdot, ydot; different units), `max |got - want| <= tol max |want|` (an
/// identically zero column must be zero to `tol` times the block's scale).
fn check_columns(jac: &PlantJacobian, want: &[Vec12], tol: f64, what: &str) -> f64 {
    let mut worst = 0.0f64;
    for (j, w) in want.iter().enumerate() {
        let got = if j < 12 {
            jac.a.column(j).into_owned()
        } else {
            jac.b.column(j - 12).into_owned()
        };
        for blk in [0..6, 6..12] {
            let g = &got.as_slice()[blk.clone()];
            let wv = &w.as_slice()[blk.clone()];
            let scale = wv.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let err = g
                .iter()
                .zip(wv)
                .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
            let e = if scale > 0.0 { err / scale } else { err };
            worst = worst.max(e);
            assert!(
                e <= tol,
                "{what}: column {j} rows {blk:?}: {e:e}\n{got}\n{w}"
            );
        }
    }
    worst
}

/// The dual-number Jacobians equal central differences of the hot loop's `plant_rhs` to 1e-6
/// relative (step 1e-5 of each input's typical size), still air and wind.
#[test]
fn jacobian_matches_central_differences_of_plant_rhs() {
    let w = wind();
    let mut s = 17u64;
    let mut worst = 0.0f64;
    for plant in plants() {
        for wind in [None, Some(&w)] {
            for _ in 0..50 {
                let (x, y, u, t) = random_point(&mut s);
                let jac = plant_jacobian(&GenericPlant::new(&plant, wind, t), &x, &y, &u);
                let fd: Vec<Vec12> = (0..18)
                    .map(|j| {
                        let h = 1e-5 * scale(j);
                        let (xp, yp, up) = moved(&x, &y, &u, j, h);
                        let (xm, ym, um) = moved(&x, &y, &u, j, -h);
                        (hot(&plant, wind, t, &xp, &yp, &up) - hot(&plant, wind, t, &xm, &ym, &um))
                            / (2.0 * h)
                    })
                    .collect();
                worst = worst.max(check_columns(&jac, &fd, 1e-6, "central differences"));
            }
        }
    }
    eprintln!("worst relative difference to central differences {worst:e}");
}

/// The dual-number Jacobians equal complex-step derivatives (`h = 1e-30`) of the generic
/// plant to 1e-12 relative, still air and wind.
#[test]
fn jacobian_matches_complex_step() {
    let w = wind();
    let mut s = 23u64;
    let mut worst = 0.0f64;
    for plant in plants() {
        for wind in [None, Some(&w)] {
            for _ in 0..50 {
                let (x, y, u, t) = random_point(&mut s);
                let g = GenericPlant::new(&plant, wind, t);
                let jac = plant_jacobian(&g, &x, &y, &u);
                let h = 1e-30;
                let cs: Vec<Vec12> = (0..18)
                    .map(|j| {
                        let c = |v: &Vec6, off: usize| -> [Complex; 6] {
                            std::array::from_fn(|i| {
                                Complex::new(v[i], if off + i == j { h } else { 0.0 })
                            })
                        };
                        let (xd, yd) = g.rhs(&c(&x, 0), &c(&y, 6), &c(&u, 12));
                        Vec12::from_fn(|i, _| if i < 6 { xd[i].im } else { yd[i - 6].im } / h)
                    })
                    .collect();
                worst = worst.max(check_columns(&jac, &cs, 1e-12, "complex step"));
            }
        }
    }
    eprintln!("worst relative difference to the complex step {worst:e}");
}

/// The value part of the dual evaluation is the f64 evaluation bit for bit.
#[test]
fn dual_value_is_the_f64_evaluation() {
    let w = wind();
    let mut s = 31u64;
    for plant in plants() {
        for wind in [None, Some(&w)] {
            let (x, y, u, t) = random_point(&mut s);
            let g = GenericPlant::new(&plant, wind, t);
            let (xd, yd) = rhs_f64(&g, &x, &y, &u);
            let jac = plant_jacobian(&g, &x, &y, &u);
            assert_eq!(jac.f.as_slice()[..6], *xd.as_slice());
            assert_eq!(jac.f.as_slice()[6..], *yd.as_slice());
        }
    }
}

/// The AVX2 and the baseline builds of the Jacobian give the same bits (the same IEEE
/// operations, no FMA), where the CPU has AVX2.
#[test]
fn avx2_and_baseline_builds_are_bit_identical() {
    use crate::simd::isa::{Avx2, Baseline, Isa};
    let Some(avx2) = Avx2::detect() else {
        eprintln!("no AVX2 on this CPU: nothing to compare");
        return;
    };
    let w = wind();
    let mut s = 41u64;
    for plant in plants() {
        for wind in [None, Some(&w)] {
            for _ in 0..20 {
                let (x, y, u, t) = random_point(&mut s);
                let g = GenericPlant::new(&plant, wind, t);
                let a = plant_jacobian_in(avx2, &g, &x, &y, &u);
                let b = plant_jacobian_in(Baseline, &g, &x, &y, &u);
                assert_eq!(a, b);
            }
        }
    }
}
