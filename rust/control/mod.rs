//! Controllers: the non-certainty-equivalence adaptive controller of spec section 6 and the PID
//! baseline of spec section 7, both built on the tracking-error context of spec section 5.

pub mod adaptive;
pub mod pid;
pub mod regressor;
pub mod rows;
pub mod tracking;

pub use adaptive::{AdaptiveGains, AdaptiveOutput, AdaptiveState};
pub use pid::{PidGains, PidMode};
pub use regressor::Reg;
pub use tracking::TrackingContext;
