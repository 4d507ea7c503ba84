//! The `imc_bridge` node: one ROS 2 node per vehicle, in namespace `/<vehicle>`,
//! translating IMC telemetry into ROS topics and ROS requests into IMC commands
//! with acknowledgement. See `docs/ros-interface.md` for the topics, services,
//! frames and QoS.
//!
//! * [`submission`]: the decisions of the one command entry point (what may reach the
//!   vehicle, how a request ended, its audit record), pure.
//! * [`answers`]: what each interface (topic, services) answers, pure.
//! * [`park`]: how the bridge parks its vehicle on its own (watchdog, breach), pure.
//! * [`audit`]: the audit trail (JSON Lines journal and `/<v>/imc/audit`).
//! * [`config`]: YAML configuration and CLI-resolved node settings.
//! * [`validate`]: pure request validation.
//! * [`fence`]: the geofence and envelope (operating area, first-waypoint
//!   distance, breach monitor), pure.
//! * [`watchdog`]: the coordinator watchdog state machine.
//! * [`freshness`]: stale coordinator requests (replayed by DDS to a restarted
//!   bridge) judged on the coordinator's clock.
//! * [`requests`]: request identity - the vehicle's IMC request-id space, replies routed
//!   to the client that sent the request, the in-flight limit.
//! * [`status`]: LinkState / diagnostics messages from the link state.
//! * [`translate`]: pure IMC packet -> published messages (also used offline).
//! * [`node`]: the async node (publishers, services, loops): wiring only.

pub mod answers;
pub mod audit;
pub mod config;
pub mod fence;
pub mod freshness;
pub mod node;
pub mod params;
pub mod park;
pub mod requests;
pub mod status;
pub mod submission;
pub mod translate;
pub mod validate;
pub mod watchdog;

pub use config::{BridgeFile, NodeSettings};
pub use node::{BridgeError, BridgeNode};
pub use translate::{Output, Translator};
