//! Tests of the held mode (docs/model.md section 19): with the mode the state is in, the held
//! evaluation is the sign-decided one bit for bit (fast path and general code); a held mode
//! keeps a clipped channel at its limit and a free one unclamped beyond it; the event
//! functions' signs give the mode; a switch changes exactly the crossed component.

use std::f64::consts::PI;

use super::mode::{Pos, Rate, G_POS, G_RATE, G_SIDE};
use super::*;
use crate::Vec6;

fn lagged(tau: f64, rate: f64) -> ChannelDynamics {
    ChannelDynamics {
        lag_s: Some(tau),
        rate: Some(rate),
    }
}

/// Limits on everything; every channel lagged (`all`) or only some; the whole circle or an arc.
fn model(all: bool, vectoring: VectoringRange) -> Actuators {
    Actuators::new(ActuatorConfig {
        thrust_max_n: Some(3000.0),
        vectoring,
        rudder_max_rad: Some(0.3),
        elevator_max_rad: Some(0.3),
        thrust: lagged(1.0, 2000.0),
        vectoring_dynamics: lagged(2.0, 0.5),
        rudder: if all {
            lagged(0.5, 0.4)
        } else {
            ChannelDynamics::default()
        },
        elevator: lagged(0.5, 0.4),
        adapt_when_saturated: AdaptWhenSaturated::Freeze,
    })
    .unwrap()
}

/// A pseudo-random sweep of commands and lag states through every region.
fn cases() -> impl Iterator<Item = (Vec6, [f64; 6])> {
    (0..400).map(|k| {
        let x = k as f64;
        let f = 4000.0 * (0.37 * x).sin().abs() + 5.0 * (0.11 * x).cos();
        let th = 7.0 * (0.13 * x).sin();
        let u = input_of(&Vec6::new(
            f,
            0.6 * f + 10.0,
            th,
            -th + 0.4,
            0.5 * (0.29 * x).sin(),
            0.45 * (0.31 * x).cos(),
        ));
        let lag = [
            2500.0 + 900.0 * (0.7 * x).cos(),
            1500.0,
            th + 3.5 * (0.23 * x).sin(),
            -th,
            0.2 * (0.19 * x).cos(),
            -0.1,
        ];
        (u, lag)
    })
}

#[test]
fn held_mode_of_the_state_is_bit_identical_to_the_clamps() {
    let arcs = [
        VectoringRange::WholeCircle,
        VectoringRange::Arc {
            min_rad: -0.5,
            max_rad: 1.5,
        },
    ];
    let mut seen = [false; 4];
    for all in [true, false] {
        for vr in arcs {
            let m = model(all, vr);
            for (u, lag) in cases() {
                let mode = m.mode_at(&u, &lag);
                assert!(mode.held);
                let (mut d_auto, mut d_held) = ([0.0; 6], [0.0; 6]);
                let (ua, fa) = m.eval(&u, &lag, &mut d_auto);
                let (uh, fh) = m.eval_mode(&mode, &u, &lag, &mut d_held);
                assert_eq!((ua, fa), (uh, fh), "{u:?} {lag:?}");
                assert_eq!(d_auto.map(f64::to_bits), d_held.map(f64::to_bits));
                let fl = m.lag_derivs_mode(&mode, &u, &lag, &mut d_held);
                let fl_auto = m.lag_derivs(&u, &lag, &mut d_auto);
                assert_eq!(fl, fl_auto);
                assert_eq!(d_auto.map(f64::to_bits), d_held.map(f64::to_bits));
                assert_eq!(fa.position, mode.position_bits());
                assert_eq!(fa.rate, mode.rate_bits());
                seen[0] |= fa.position != 0;
                seen[1] |= fa.rate != 0;
                seen[2] |= mode.side.contains(&-1);
                seen[3] |= mode.pos.contains(&Pos::Low);
            }
        }
    }
    assert_eq!(seen, [true; 4], "the sweep reaches every region");
}

#[test]
fn a_held_mode_holds_beyond_the_switch() {
    let m = model(false, VectoringRange::WholeCircle);
    let lag = [1000.0, 1000.0, 0.0, 0.0, 0.0, 0.0];
    // Thrust 3500 N: clipped to 3000 N when the mode says so, even held "free" after it.
    let u = input_of(&Vec6::new(3500.0, 1000.0, 0.2, 0.0, 0.35, 0.0));
    let mut mode = m.mode_at(&u, &lag);
    assert_eq!(mode.pos[F1], Pos::High);
    assert_eq!(mode.pos[RUDDER], Pos::High);
    let mut d = [0.0; 6];
    m.eval_mode(&mode, &u, &lag, &mut d);
    assert_eq!(
        d[F1], 2000.0,
        "(3000 - 1000) / 1 s = 2000 N/s = the rate limit"
    );
    mode.pos[F1] = Pos::Free;
    mode.rate[F1] = Rate::Free;
    m.eval_mode(&mode, &u, &lag, &mut d);
    assert!(
        (d[F1] - 2500.0).abs() < 1e-9,
        "held free: (3500 - 1000) / 1 s, unclamped"
    );
    // And clipped held while the command is back inside: the limit.
    let inside = input_of(&Vec6::new(2000.0, 1000.0, 0.2, 0.0, 0.1, 0.0));
    mode.pos[F1] = Pos::High;
    let (u_app, flags) = m.eval_mode(&mode, &inside, &lag, &mut d);
    assert!((d[F1] - 2000.0).abs() < 1e-9 && flags.at_position_limit(F1));
    assert_eq!(
        u_app[RUDDER], 0.3,
        "the rudder (algebraic) at its held limit"
    );
}

#[test]
fn the_side_interval_continues_the_error_through_pi() {
    let m = model(false, VectoringRange::WholeCircle);
    // Command at angle 3.0, lag at -0.1: e = 3.1 < pi on side +1.
    let lag = [1000.0, 1000.0, -0.1, 0.0, 0.0, 0.0];
    let u = input_of(&Vec6::new(1000.0, 1000.0, 3.0, 0.0, 0.0, 0.0));
    let mode = m.mode_at(&u, &lag);
    assert_eq!(mode.side[0], 1);
    // The command moves on to 3.3 (e = 3.4 > pi): held, the error continues to 3.4.
    let u2 = input_of(&Vec6::new(1000.0, 1000.0, 3.3, 0.0, 0.0, 0.0));
    let mut held = mode;
    held.rate = [Rate::Free; 6];
    let mut d = [0.0; 6];
    m.eval_mode(&held, &u2, &lag, &mut d);
    let w_over_tau = 1.0 / 2.0; // w = 1 (1000 N > F_eps = 30 N), tau = 2 s
    assert!((d[MU1] - 3.4 * w_over_tau).abs() < 1e-12, "{}", d[MU1]);
    // The side function says the state is on side -1 now: a real switch (cos e < 0).
    let g = m.guards(&held, &u2, &lag);
    assert!(g[G_SIDE] < 0.0);
    assert!(!m.bookkeeping(G_SIDE, &g));
    let (flipped, kind, ch, dir) = m.switch(&held, G_SIDE, &g);
    assert_eq!((kind, ch, dir), (EventKind::BranchFlip, MU1 as u8, -1));
    m.eval_mode(&flipped, &u2, &lag, &mut d);
    assert!((d[MU1] - (3.4 - 2.0 * PI) * w_over_tau).abs() < 1e-12);
}

#[test]
fn switches_change_one_component_and_name_the_event() {
    let m = model(true, VectoringRange::WholeCircle);
    let lag = [1000.0, 1000.0, 0.0, 0.0, 0.0, 0.0];
    let u = input_of(&Vec6::new(3500.0, 1000.0, 0.0, 0.0, -0.35, 0.0));
    let g = m.guards(&PhysMode::AUTO, &u, &lag);
    let free = PhysMode {
        held: true,
        ..PhysMode::AUTO
    };
    let (m1, k1, c1, d1) = m.switch(&free, G_POS + RUDDER, &g);
    assert_eq!(m1.pos[RUDDER], Pos::Low);
    assert_eq!((k1, c1, d1), (EventKind::PositionEntered, RUDDER as u8, -1));
    let (m2, k2, _, _) = m.switch(&m1, G_POS + RUDDER, &g);
    assert_eq!((m2, k2), (free, EventKind::PositionLeft));
    let (m3, k3, c3, d3) = m.switch(&free, G_RATE + F1, &g);
    assert_eq!(m3.rate[F1], Rate::Up);
    assert_eq!((k3, c3, d3), (EventKind::RateEntered, F1 as u8, 1));
    assert!(m3.any_limited() && !free.any_limited());
}
