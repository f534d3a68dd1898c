//! Tests of the desired-state generator (docs/model.md section 4 and identity 7 of section 9).
//! NED Earth frame, body x fwd / y right / z down, SI units.

use super::*;
use crate::kinematics::Kinematics;
use crate::reference::{Helix, Line};
use crate::{Mat3, Mat6};
use std::f64::consts::{FRAC_PI_2, PI};
use std::ops::{Add, Mul, Sub};

/// Test-only trajectory: per axis `offset + slope t + sum a sin(w t + p)`, exact derivatives.
#[derive(Debug)]
pub(super) struct Sines {
    offset: Vec3,
    slope: Vec3,
    terms: [[(f64, f64, f64); 2]; 3],
}

#[allow(clippy::needless_range_loop)]
impl Trajectory for Sines {
    fn eval(&self, t: f64) -> Derivs {
        let mut d = [Vec3::zeros(); 5];
        for ax in 0..3 {
            d[0][ax] = self.offset[ax] + self.slope[ax] * t;
            d[1][ax] = self.slope[ax];
            for &(a, w, p) in &self.terms[ax] {
                let (s, c) = (w * t + p).sin_cos();
                d[0][ax] += a * s;
                d[1][ax] += a * w * c;
                d[2][ax] -= a * w * w * s;
                d[3][ax] -= a * w * w * w * c;
                d[4][ax] += a * w * w * w * w * s;
            }
        }
        Derivs { d }
    }
}

/// Time-varying curvature and torsion; e_b3 in [-0.963, -0.205] on [0, 300] s (sigma = -1).
pub(super) fn wavy() -> Sines {
    Sines {
        offset: Vec3::new(0.0, 0.0, -20000.0),
        slope: Vec3::new(0.0, 0.0, -3.0),
        terms: [
            [(300.0, 0.02, 0.0), (50.0, 0.05, 0.0)],
            [(300.0, 0.02, FRAC_PI_2), (40.0, 0.045, 0.3 + FRAC_PI_2)],
            [(20.0, 0.03, 0.0), (0.0, 0.0, 0.0)],
        ],
    }
}

/// `[10 t, 100 sin(0.01 t + 1), -t + 50 cos(0.02 t)]`: e_b3 = 0 (with nonzero curvature) at
/// `t* = 100 (pi - 1)`, negative before, positive after.
fn s_curve() -> Sines {
    Sines {
        offset: Vec3::zeros(),
        slope: Vec3::new(10.0, 0.0, -1.0),
        terms: [
            [(0.0, 0.0, 0.0); 2],
            [(100.0, 0.01, 1.0), (0.0, 0.0, 0.0)],
            [(50.0, 0.02, FRAC_PI_2), (0.0, 0.0, 0.0)],
        ],
    }
}

pub(super) fn gen(traj: impl Trajectory + 'static, mode: AttitudeMode) -> ReferenceGenerator {
    ReferenceGenerator::new(Arc::new(traj), mode).unwrap()
}

pub(super) fn top(v: &Vec6) -> Vec3 {
    Vec3::new(v[0], v[1], v[2])
}
pub(super) fn bot(v: &Vec6) -> Vec3 {
    Vec3::new(v[3], v[4], v[5])
}

/// 8th-order central difference of `f` at `t` with step `h`.
fn fd8<T, F>(f: F, t: f64, h: f64) -> T
where
    T: Copy + Add<Output = T> + Sub<Output = T> + Mul<f64, Output = T>,
    F: Fn(f64) -> T,
{
    let c = [4.0 / 5.0, -1.0 / 5.0, 4.0 / 105.0, -1.0 / 280.0];
    let mut acc = (f(t + h) - f(t - h)) * (c[0] / h);
    for (k, ck) in c.iter().enumerate().skip(1) {
        let s = (k + 1) as f64 * h;
        acc = acc + (f(t + s) - f(t - s)) * (ck / h);
    }
    acc
}

fn rel3(a: &Vec3, b: &Vec3) -> f64 {
    (a - b).amax() / b.amax()
}

/// The Frenet frame matrix `[e_t, sigma e_n, sigma e_b]` straight from the derivatives.
fn frenet_matrix(d: &Derivs, sigma: f64) -> Mat3 {
    let e_t = d.d[1].normalize();
    let e_b = d.d[1].cross(&d.d[2]).normalize();
    let e_n = e_b.cross(&e_t);
    Mat3::from_columns(&[e_t, e_n * sigma, e_b * sigma])
}

#[test]
fn paper_helix_closed_form() {
    let g = gen(Helix::paper(), AttitudeMode::Frenet);
    assert_eq!(g.sigma(), -1.0);
    assert_eq!(g.mode(), AttitudeMode::Frenet);
    let s29 = 29f64.sqrt();
    // s tau = sqrt(29) / 1450, s kappa = 1 / (20 sqrt(29)) (docs/model.md section 4: 0.0037139, -0.0092848).
    let omega = Vec3::new(s29 / 1450.0, 0.0, -1.0 / (20.0 * s29));
    assert!((omega.x - 0.0037139).abs() < 5e-8 && (omega.z + 0.0092848).abs() < 5e-8);
    let theta = 0.4f64.atan();
    let mut psi = 0.0;
    for i in 0..=2000 {
        let t = 0.5 * i as f64; // psi = -0.01 t passes -pi, -2 pi, -3 pi
        let dz = g.eval(t, psi).unwrap();
        psi = dz.x_c[2];
        let gam = top(&dz.x_c);
        assert!(
            (gam - Vec3::new(0.0, theta, -0.01 * t)).amax() < 1e-12,
            "t={t}: {gam}"
        );
        assert!((bot(&dz.x_c) - g.trajectory().eval(t).d[0]).amax() == 0.0);
        assert!(
            (top(&dz.y_c) - omega).amax() < 1e-15,
            "t={t}: omega {}",
            top(&dz.y_c)
        );
        assert!((bot(&dz.y_c) - Vec3::new(s29, 0.0, 0.0)).amax() < 1e-12 * s29);
        assert!(dz.ydot_c.amax() < 1e-14, "t={t}: ydot_c {}", dz.ydot_c);
        assert!((dz.gammadot_c - Vec3::new(0.0, 0.0, -0.01)).amax() < 1e-16);
        assert!(dz.gammaddot_c.amax() < 1e-18);
        let fm = frenet_matrix(&g.trajectory().eval(t), -1.0);
        assert!((dz.r_c.g - fm).amax() < 1e-14);
    }
    assert!((psi + 10.0).abs() < 1e-12);
}

#[test]
fn frenet_serret_form_on_wavy_path() {
    let g = gen(wavy(), AttitudeMode::Frenet);
    assert_eq!(g.sigma(), -1.0);
    let mut psi = 0.0;
    let mut min_eb3 = f64::INFINITY;
    let mut max_roll = 0.0f64;
    for i in 0..=300 {
        let t = i as f64;
        let dz = g.eval(t, psi).unwrap();
        psi = dz.x_c[2];
        let d = g.trajectory().eval(t).d;
        let c = d[1].cross(&d[2]);
        let s = d[1].norm();
        let kappa = c.norm() / (s * s * s);
        let tau = c.dot(&d[3]) / c.norm_squared();
        let sdot = d[1].dot(&d[2]) / s;
        min_eb3 = min_eb3.min((c.z / c.norm()).abs());
        let omega_fs = Vec3::new(s * tau, 0.0, -s * kappa);
        let omega = top(&dz.y_c);
        assert!(
            (omega - omega_fs).amax() < 1e-12 * omega_fs.amax(),
            "t={t}: {omega} vs {omega_fs}"
        );
        assert!(
            (bot(&dz.y_c) - Vec3::new(s, 0.0, 0.0)).amax() < 1e-13 * s,
            "t={t}"
        );
        let vdot = bot(&dz.ydot_c);
        assert!(
            (vdot - Vec3::new(sdot, 0.0, 0.0)).amax() < 1e-12 * d[2].norm(),
            "t={t}: {vdot}"
        );
        assert!((dz.r_c.g - frenet_matrix(&g.trajectory().eval(t), -1.0)).amax() < 1e-14);
        // Rdot_c is Kinematics' Rdot at (gamma_c, omega_c).
        let k = Kinematics::new(&top(&dz.x_c), &omega);
        assert!(
            (k.rdot.to_mat6() - dz.rdot_c.to_mat6()).amax() < 1e-15,
            "t={t}"
        );
        assert!((k.r.to_mat6() - dz.r_c.to_mat6()).amax() == 0.0);
        max_roll = max_roll.max(dz.x_c[0].abs());
    }
    assert!(min_eb3 > 0.2, "|e_b3| min {min_eb3}");
    assert!(
        max_roll > 0.05,
        "the test path must exercise roll: max |phi_c| = {max_roll}"
    );
}

pub(super) fn check_against_finite_differences(mode: AttitudeMode) {
    let g = gen(wavy(), mode);
    let h = 0.25; // observed worst rel. error ~1.4e-12 (truncation ~ h^8)
    let mut worst = [0.0f64; 6];
    for t in [2.0, 37.7, 88.8, 151.3, 230.0, 297.0] {
        let psi0 = g.eval(t, 0.0).unwrap().x_c[2];
        let at = |s: f64| g.eval(s, psi0).unwrap();
        let dz = at(t);
        let errs = [
            rel3(&fd8(|s| top(&at(s).x_c), t, h), &dz.gammadot_c),
            rel3(&fd8(|s| at(s).gammadot_c, t, h), &dz.gammaddot_c),
            rel3(&fd8(|s| top(&at(s).y_c), t, h), &top(&dz.ydot_c)),
            rel3(&fd8(|s| bot(&at(s).y_c), t, h), &bot(&dz.ydot_c)),
            (fd8(|s| at(s).r_c.to_mat6(), t, h) - dz.rdot_c.to_mat6()).amax()
                / dz.rdot_c.to_mat6().amax(),
            rel3(&fd8(|s| bot(&at(s).x_c), t, h), &(dz.r_c.g * bot(&dz.y_c))),
        ];
        for k in 0..6 {
            worst[k] = worst[k].max(errs[k]);
        }
    }
    let names = [
        "gammadot",
        "gammaddot",
        "omegadot",
        "vdot",
        "rdot",
        "zetadot",
    ];
    for k in 0..6 {
        assert!(
            worst[k] < 2e-11,
            "{mode:?}: {} rel err {:e}",
            names[k],
            worst[k]
        );
    }
}

#[test]
fn derivatives_match_finite_differences_frenet() {
    check_against_finite_differences(AttitudeMode::Frenet);
}

#[test]
fn derivatives_match_finite_differences_level() {
    check_against_finite_differences(AttitudeMode::Level);
}

#[test]
fn level_mode_on_line_and_helix() {
    let v = Vec3::new(3.0, 4.0, -1.0);
    let g = gen(
        Line::new(Vec3::new(1.0, 2.0, -20000.0), v).unwrap(),
        AttitudeMode::Level,
    );
    assert_eq!(g.sigma(), 1.0);
    let s = v.norm();
    for t in [0.0, 10.0, 1e4] {
        let dz = g.eval(t, 0.0).unwrap();
        let want = Vec3::new(0.0, (1.0 / s).asin(), 4f64.atan2(3.0));
        assert!((top(&dz.x_c) - want).amax() < 1e-15);
        assert!(dz.y_c.amax() > 0.0 && top(&dz.y_c).amax() == 0.0);
        assert!((bot(&dz.y_c) - Vec3::new(s, 0.0, 0.0)).amax() < 1e-14 * s);
        assert!(dz.ydot_c.amax() == 0.0 && dz.rdot_c.to_mat6().amax() == 0.0);
        assert!((dz.r_c.g * Vec3::x() - v / s).amax() < 1e-15);
        assert!(
            (dz.r_c.g * Vec3::y()).z.abs() < 1e-16,
            "level: body y horizontal"
        );
    }
    // On the paper's helix phi_c = 0 already, so Level and Frenet agree.
    let gl = gen(Helix::paper(), AttitudeMode::Level);
    let gf = gen(Helix::paper(), AttitudeMode::Frenet);
    for t in [0.0, 123.0, 777.0] {
        let (a, b) = (gl.eval(t, 0.0).unwrap(), gf.eval(t, 0.0).unwrap());
        assert!((a.x_c - b.x_c).amax() < 1e-13);
        assert!((a.y_c - b.y_c).amax() < 1e-13 && (a.ydot_c - b.ydot_c).amax() < 1e-15);
    }
}

#[test]
fn psi_branch_follows_hint() {
    let g = gen(Helix::paper(), AttitudeMode::Frenet);
    let base = g.eval(50.0, 0.0).unwrap().x_c[2];
    assert!((base + 0.5).abs() < 1e-14);
    for k in [-3.0, -1.0, 2.0, 5.0] {
        for off in [-3.0, 0.0, 3.0] {
            let hint = base + k * TAU + off;
            let psi = g.eval(50.0, hint).unwrap().x_c[2];
            assert!(
                (psi - (base + k * TAU)).abs() < 1e-12,
                "hint {hint}: psi {psi}"
            );
        }
    }
}

#[test]
fn degenerate_cases_are_errors() {
    // A line has no Frenet frame.
    let line = Arc::new(Line::new(Vec3::zeros(), Vec3::new(5.0, 0.0, 0.0)).unwrap());
    match ReferenceGenerator::new(line, AttitudeMode::Frenet) {
        Err(SimError::FrenetDegenerate { t_s, what, value }) => {
            assert_eq!((t_s, what.as_str(), value), (0.0, "curvature (1/m)", 0.0));
        }
        other => panic!("expected FrenetDegenerate, got {other:?}"),
    }
    // Zero velocity (an unvalidated Line) in both modes.
    for mode in [AttitudeMode::Level, AttitudeMode::Frenet] {
        let rest = Arc::new(Line {
            start_m: Vec3::zeros(),
            velocity_m_s: Vec3::zeros(),
        });
        match ReferenceGenerator::new(rest, mode) {
            Err(SimError::FrenetDegenerate { what, value, .. }) => {
                assert_eq!((what.as_str(), value), ("speed |zeta_c'| (m/s)", 0.0));
            }
            other => panic!("expected FrenetDegenerate, got {other:?}"),
        }
    }
    // Vertical line: desired pitch would be +-pi/2.
    let up = Arc::new(Line::new(Vec3::zeros(), Vec3::new(0.0, 0.0, -2.0)).unwrap());
    let err = ReferenceGenerator::new(up, AttitudeMode::Level).unwrap_err();
    assert!(
        matches!(err, SimError::FrenetDegenerate { ref what, .. } if what.starts_with("horizontal speed"))
    );
    // Non-finite trajectory and hint.
    let nan = Arc::new(Line {
        start_m: Vec3::new(0.0, f64::NAN, 0.0),
        velocity_m_s: Vec3::x(),
    });
    let err = ReferenceGenerator::new(nan, AttitudeMode::Level).unwrap_err();
    assert!(
        matches!(err, SimError::NonFinite { t_s, .. } if t_s == 0.0),
        "{err}"
    );
    let g = gen(Helix::paper(), AttitudeMode::Frenet);
    assert!(matches!(
        g.eval(1.0, f64::NAN),
        Err(SimError::NonFinite { .. })
    ));
    assert!(g.eval(f64::NAN, 0.0).is_err());
}

#[test]
fn sign_change_of_e_b3_is_a_flip() {
    let g = gen(s_curve(), AttitudeMode::Frenet);
    assert_eq!(g.sigma(), -1.0);
    let t_star = 100.0 * (PI - 1.0);
    let mut psi = 0.0;
    let mut first_err = None;
    for i in 0..=1000 {
        let t = 0.5 * i as f64;
        match g.eval(t, psi) {
            Ok(dz) => psi = dz.x_c[2],
            Err(e) => {
                first_err = Some((t, e));
                break;
            }
        }
    }
    let (t, e) = first_err.expect("the frame must flip");
    assert_eq!(t, 214.5, "t* = {t_star}");
    match e {
        SimError::FrenetFlip { t_s, e_b3, sigma } => {
            assert_eq!((t_s, sigma), (214.5, -1.0));
            assert!(e_b3 > 1e-4 && e_b3 < 1e-2, "e_b3 = {e_b3}");
            let msg = SimError::FrenetFlip { t_s, e_b3, sigma }.to_string();
            assert!(msg.contains("214.5") && msg.contains("flips"), "{msg}");
        }
        other => panic!("expected FrenetFlip, got {other:?}"),
    }
    // Exactly at t*, e_b3 vanishes (curvature does not).
    match g.eval(t_star, 0.0) {
        Err(SimError::FrenetDegenerate { what, value, .. }) => {
            assert_eq!(what, "e_b3");
            assert!(value.abs() < 1e-6);
        }
        other => panic!("expected FrenetDegenerate e_b3, got {other:?}"),
    }
    // The same path is fine in level mode.
    let gl = gen(s_curve(), AttitudeMode::Level);
    assert!(gl.eval(t_star, 0.0).is_ok() && gl.eval(214.5, 0.0).is_ok());
}

#[test]
fn generator_is_send_sync_and_cheap_to_clone() {
    fn assert_send_sync<T: Send + Sync + Clone>() {}
    assert_send_sync::<ReferenceGenerator>();
    let _m: Mat6 = gen(Helix::paper(), AttitudeMode::Frenet)
        .eval(0.0, 0.0)
        .unwrap()
        .rdot_c
        .to_mat6();
}
