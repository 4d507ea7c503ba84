//! `team_view`: a live terminal view of the formation coordinator
//! (`/formation/status`, `/formation/events`).
//!
//! * [`mod@render`]: pure text rendering of a [`StatusSnapshot`] and the last
//!   [`ViewEvent`]s (unit-tested, no IO, no clock).
//! * [`node`]: the ROS side - subscriptions that feed a [`ViewState`].

pub mod node;
pub mod render;

pub use node::{ViewNode, ViewState};
pub use render::{MAX_EVENTS, StatusSnapshot, ViewEvent, render};
