//! The ROS side of `formation_console` (node `/formation_console`): it finds the
//! vehicles in the graph (every bridge's `/<vehicle>/link` topic), subscribes to
//! their telemetry and to the coordinator's `/formation/status` and
//! `/formation/events`, feeds a [`ConsoleState`](crate::console::state::ConsoleState),
//! and carries out the operator's commands through the coordinator's services
//! (`load_mission`, `prepare`, `start`, `abort`, `replan`, `detach`, `attach`).
//! It never talks IMC nor to a bridge's command topics.

pub mod node;

pub use node::{ConsoleNode, ConsoleNodeError, vehicle_of_link_topic};
