//! IMC links to a vehicle (DUNE or `lauv_sim`) over TCP or UDP.
//!
//! # Layout
//!
//! Pure, sans-IO parts (time is an argument, unit-tested on a virtual clock):
//! [`url`] (link URLs), [`backoff`] (reconnect schedule), [`liveness`] (up/down from the
//! last receive time), [`tracker`] (requests matched with replies, resend, deadline),
//! [`identity`] (the vehicle's address and name, configured or learned).
//!
//! Errors: [`LinkError`]; its docs say which errors are per packet and which end a
//! connection.

pub mod backoff;
pub mod config;
pub mod error;
pub mod identity;
pub mod liveness;
pub mod state;
pub mod tracker;
pub mod url;

pub use backoff::Backoff;
pub use config::LinkConfig;
pub use error::{IoOp, LinkError, UrlPart};
pub use identity::{Identity, Observation};
pub use liveness::Liveness;
pub use state::{LinkCounters, LinkState};
pub use tracker::{ReplyClass, RequestTracker, TrackerEvent, Transmit};
pub use url::{LinkUrl, PortRange};
