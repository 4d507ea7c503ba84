//! The `formation_coordinator` node: the team in one ROS node, driven by
//! services. It subscribes to every member's bridge topics, runs the formation
//! controller ([`crate::formation::Controller`]) at a fixed rate, publishes its
//! PlanControl requests back through the bridges (`/<vehicle>/imc/plan_control_request`,
//! so every command is in every bag), follows each to its outcome on
//! `/<vehicle>/imc/plan_control_reply`, and publishes status, events and paths.
//!
//! * [`core`]: the logic without IO (mission loading, actions, request follow-up,
//!   link supervision, journal); time is an argument.
//! * [`formation_msgs`]: domain types <-> ROS messages (commands, inputs, status, paths).
//! * [`mission_log`]: events as `FormationEvent`, with the operator's log text.
//! * [`journal`]: the headless summary (JSON).
//! * [`markers`]: `/formation/markers` for RViz / Foxglove.
//! * [`envelope`]: missions checked against the bridges' limits and fences.
//! * [`autostart`]: the headless driver (prepare, start, end).
//! * [`mission_action`]: the `run_mission` action's decisions (one goal at a time,
//!   feedback, result).
//! * [`scenario`]: mission files with an optional `faults:` section.
//! * [`timing`]: control-loop tick durations for the summary.
//! * the node's time is [`crate::clock`]'s [`MonotonicClock`](crate::clock::MonotonicClock):
//!   monotonic, on the epoch scale read once at start.
//! * [`params`]: its declared ROS parameters (the flags), some settable at run time.
//! * [`node`]: the ROS node (DDS IO around the core).
//!
//! # Heartbeat
//! `/formation/status` is published at the loop rate from the node's start, with
//! or without a mission: it is the heartbeat the bridges' watchdog relies on. A
//! bridge whose vehicle runs a coordinator plan parks it when the status stops
//! for longer than its timeout.

pub mod autostart;
pub mod core;
pub mod envelope;
pub mod formation_msgs;
pub mod inbox;
pub mod journal;
pub mod markers;
pub mod mission_action;
pub mod mission_log;
pub mod node;
pub mod params;
pub mod scenario;
pub mod simulate;
pub mod timing;

pub use self::core::{Core, CoreOptions};
pub use autostart::{AutoAction, Autostart, AutostartOptions};
pub use envelope::{Envelope, Envelopes, envelopes_of};
pub use journal::{Outcome, Summary};
pub use node::{Coordinator, CoordinatorError, CoordinatorOptions, RunResult};
pub use scenario::{
    MissionFile, ScenarioFault, check_mission_file, parse_mission_file, parse_mission_syntax,
};
pub use simulate::{SimulateError, SimulatedTeam};
