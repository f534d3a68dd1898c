//! The physical actuators' discrete mode and their event functions (docs/model.md sections
//! 10 and 19).
//!
//! The right-hand side of the physical actuators has switches: a command entering or leaving
//! its position limit, a lag's rate entering or leaving its rate limit, the near-zero-thrust
//! weight `min(1, F_cmd / F_eps)` reaching 1, the vectoring lag's branch (the command passing
//! the point opposite the lag). A [`PhysMode`] fixes every one of these choices; evaluated
//! with a mode *held*, the right-hand side is smooth (a clipped channel takes the limit even
//! when the command came back inside, a free one the unclamped value even beyond the limit).
//! The *event functions* `g` ([`Guards`], [`NG`] numbers, indices below) are smooth functions
//! of the state whose signs say which mode the state is in; a step whose end state has a `g`
//! of the wrong sign for the mode held crossed a switch, which the integrator locates
//! (`crate::integrator::events`).
//!
//! [`PhysMode::AUTO`] (the default) is the mode that decides every switch from the signs at
//! each evaluation: the clamps as they were before events (used where no mode is carried).
//!
//! Event functions (channel order `[F_1, F_2, mu_1, mu_2, delta_R, delta_E]`, units of the
//! channel; positive = limited / saturated / side -1 expectations see [`PhysMode::expected`]):
//!
//! | index | `g` | positive means |
//! |---|---|---|
//! | `G_POS + j` | `F_cmd - F_max`; arc `|d| - h`; `|delta_cmd| - delta_max` | position limited |
//! | `G_RATE + j` | `|adot_raw| - r` (the unclamped lag rate, position mode held) | rate limited |
//! | `G_WEIGHT + i` | `F_cmd - F_eps` | weight saturated (`w = 1`) |
//! | `G_SIDE + i` | `F_cmd sin e` (whole circle) or `sin d` (arc, clipped) | side +1 |
//! | `G_COS + i` | `F_cmd cos e` (whole circle) or `cos d` (arc) | bookkeeping, no event |
//!
//! with `e` the vectoring lag's error, `d = wrap(mu_cmd - c)` the command's angle from the
//! arc's centre `c`, `h` the arc's half width. Components that a configuration does not have
//! are `-1` (never positive).

use std::fmt::Debug;

/// Number of event-function values of the physical actuators.
pub const NG: usize = 30;
/// First index of the position functions (six channels).
pub const G_POS: usize = 0;
/// First index of the rate functions (six channels).
pub const G_RATE: usize = 6;
/// First index of the weight functions (two propellers).
pub const G_WEIGHT: usize = 12;
/// First index of the side functions (two propellers).
pub const G_SIDE: usize = 14;
/// First index of the side's cosines (two propellers; bookkeeping only).
pub const G_COS: usize = 16;
/// First index of the position directions (six channels: the sign says which limit).
pub const G_DIR: usize = 18;
/// First index of the rate directions (six channels: the unclamped rate itself).
pub const G_RDIR: usize = 24;
/// Number of event-function components that can switch (the cosines are not events).
pub const NG_EVENTS: usize = 16;

/// The physical actuators' event-function values.
pub type Guards = [f64; NG];

/// A channel's position state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Pos {
    #[default]
    Free,
    /// At the lower limit (thrust: not used; surfaces: `-delta_max`; arc: `lo`).
    Low,
    /// At the upper limit (thrust: `F_max`; surfaces: `+delta_max`; arc: `hi`).
    High,
}

/// A lagged channel's rate state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Rate {
    #[default]
    Free,
    /// At `+r`.
    Up,
    /// At `-r`.
    Down,
}

/// Every switch of the physical actuators fixed (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PhysMode {
    /// Whether the mode is held; `false` is [`PhysMode::AUTO`] (each switch from its sign).
    pub held: bool,
    pub pos: [Pos; 6],
    pub rate: [Rate; 6],
    /// Per propeller: the vectoring weight at 1 (`F_cmd >= F_eps`).
    pub weight_sat: [bool; 2],
    /// Per propeller: the vectoring branch's side, `+1` or `-1` (the sign of `sin e`).
    pub side: [i8; 2],
}

impl Default for PhysMode {
    fn default() -> Self {
        PhysMode::AUTO
    }
}

impl PhysMode {
    /// Each switch decided from its sign at every evaluation.
    pub const AUTO: PhysMode = PhysMode {
        held: false,
        pos: [Pos::Free; 6],
        rate: [Rate::Free; 6],
        weight_sat: [false; 2],
        side: [1; 2],
    };

    /// The held mode of the sign pattern of `g` (the mode the state is in), for `g`
    /// evaluated in the position mode it gives (e.g. with [`PhysMode::AUTO`]).
    pub fn from_guards(g: &Guards) -> PhysMode {
        let mut m = PhysMode {
            held: true,
            ..PhysMode::AUTO
        };
        for j in 0..6 {
            let up = g[G_DIR + j] >= 0.0;
            m.pos[j] = match (g[G_POS + j] > 0.0, up) {
                (false, _) => Pos::Free,
                (true, true) => Pos::High,
                (true, false) => Pos::Low,
            };
            m.rate[j] = match (g[G_RATE + j] > 0.0, g[G_RDIR + j] >= 0.0) {
                (false, _) => Rate::Free,
                (true, true) => Rate::Up,
                (true, false) => Rate::Down,
            };
        }
        for i in 0..2 {
            m.weight_sat[i] = g[G_WEIGHT + i] >= 0.0;
            m.side[i] = if g[G_SIDE + i] < 0.0 { -1 } else { 1 };
        }
        m
    }

    /// Position bits (as [`super::Flags::position`]).
    #[inline(always)]
    pub fn position_bits(&self) -> u8 {
        let mut b = 0u8;
        for j in 0..6 {
            if self.pos[j] != Pos::Free {
                b |= 1 << j;
            }
        }
        b
    }

    /// Rate bits (as [`super::Flags::rate`]).
    #[inline(always)]
    pub fn rate_bits(&self) -> u8 {
        let mut b = 0u8;
        for j in 0..6 {
            if self.rate[j] != Rate::Free {
                b |= 1 << j;
            }
        }
        b
    }

    /// Any channel at a position or rate limit (what `adapt_when_saturated = "freeze"` reads).
    #[inline(always)]
    pub fn any_limited(&self) -> bool {
        (self.position_bits() | self.rate_bits()) != 0
    }
}

#[inline]
pub(super) fn sign_of(positive: bool) -> f64 {
    if positive {
        1.0
    } else {
        -1.0
    }
}

/// The kind of a switch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum EventKind {
    PositionEntered = 0,
    PositionLeft = 1,
    RateEntered = 2,
    RateLeft = 3,
    /// The vectoring weight reached 1 (`F_cmd` rose through `F_eps`).
    WeightSaturated = 4,
    /// The vectoring weight left 1 (`F_cmd` fell through `F_eps`).
    WeightLinear = 5,
    /// The vectoring lag's branch changed sides (the command passed opposite the lag), or
    /// a clipped arc's nearer end changed (the command passed the gap's middle).
    BranchFlip = 6,
    /// `adapt_when_saturated = "freeze"` started holding the estimate.
    FreezeOn = 7,
    /// ... and released it.
    FreezeOff = 8,
}

/// Number of [`EventKind`]s.
pub const N_EVENT_KINDS: usize = 9;

impl EventKind {
    /// Every kind, in discriminant order.
    pub const ALL: [EventKind; N_EVENT_KINDS] = [
        EventKind::PositionEntered,
        EventKind::PositionLeft,
        EventKind::RateEntered,
        EventKind::RateLeft,
        EventKind::WeightSaturated,
        EventKind::WeightLinear,
        EventKind::BranchFlip,
        EventKind::FreezeOn,
        EventKind::FreezeOff,
    ];

    /// Its name (snake case, as in the Python result's `events.counts`).
    pub fn name(self) -> &'static str {
        match self {
            EventKind::PositionEntered => "position_entered",
            EventKind::PositionLeft => "position_left",
            EventKind::RateEntered => "rate_entered",
            EventKind::RateLeft => "rate_left",
            EventKind::WeightSaturated => "weight_saturated",
            EventKind::WeightLinear => "weight_linear",
            EventKind::BranchFlip => "branch_flip",
            EventKind::FreezeOn => "freeze_on",
            EventKind::FreezeOff => "freeze_off",
        }
    }
}

/// One located switch: time (s), kind, channel (`0..6` in channel order; 6 for the freeze)
/// and direction (`+1` upper limit / `+r` / side +1, `-1` lower / `-r` / side -1, `0` none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    pub t_s: f64,
    pub kind: EventKind,
    pub channel: u8,
    pub direction: i8,
}

/// What a mode without switches needs to be ([`super::Ideal`]'s): nothing.
pub trait ModeLike: Copy + Debug + PartialEq + Default + Send + Sync {}
impl<T: Copy + Debug + PartialEq + Default + Send + Sync> ModeLike for T {}
