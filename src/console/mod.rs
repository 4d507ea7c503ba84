//! `formation_console`: the operator console in the browser (the thesis's
//! mission control station). A ROS 2 peer of the coordinator and the bridges
//! (the node is [`crate::ros::console`]) that serves one page over HTTP and a
//! live state over a WebSocket.
//!
//! * [`state`]: what the console knows (vehicles, status, events, trails), pure.
//! * [`actions`]: when each operator action makes sense, pure.
//! * [`preview`]: the mission preview (the coordinator's validation, paths,
//!   lead-in points), YAML import/export, pure.
//! * [`api`]: JSON request/reply types and what a command does, pure.
//! * [`auth`]: loopback or access token.
//! * [`web`]: the HTTP/WebSocket server (axum) and the embedded page.

pub mod actions;
pub mod api;
pub mod auth;
pub mod preview;
pub mod state;
pub mod web;
