//! Controllers (each a [`Controller`], see [`controller`]): the non-certainty-equivalence
//! adaptive controller of docs/model.md section 6, the PID baseline of section 7, the
//! certainty-equivalence (Slotine-Li) adaptive baseline of section 13, the LQR baseline of section 18, the open loop and the external (held) command, all built on the tracking-error context of section 5.

pub mod adaptive;
pub mod ce;
pub mod ce_controller;
pub mod controller;
pub mod external;
pub mod lqr;
pub mod open_loop;
pub mod pid;
pub mod row_products;
pub mod tracking;

pub use adaptive::{AdaptiveController, AdaptiveGains, AdaptiveOutput, AdaptiveState};
pub use ce::{CeDamping, CeGains, CeScaled};
pub use ce_controller::CeController;
pub use controller::{Command, ControlOutputs, Controller};
pub use external::{External, ExternalOutput};
pub use lqr::{LqrController, LqrGains};
pub use open_loop::OpenLoop;
pub use pid::{PidController, PidGains, PidMode};
pub use tracking::TrackingContext;
