//! Controllers: the non-certainty-equivalence adaptive controller of spec section 6, the PID
//! baseline of spec section 7 and the certainty-equivalence (Slotine-Li) adaptive baseline of
//! section 13, all built on the tracking-error context of spec section 5.

pub mod adaptive;
pub mod ce;
pub mod pid;
pub mod regressor;
pub mod rows;
pub mod tracking;

pub use adaptive::{AdaptiveGains, AdaptiveOutput, AdaptiveState};
pub use ce::{CeDamping, CeGains, CeScaled};
pub use pid::{PidGains, PidMode};
pub use regressor::Reg;
pub use tracking::TrackingContext;
