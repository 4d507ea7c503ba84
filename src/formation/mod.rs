//! The formation method (see `docs/formation-method.md`) as a tested,
//! deterministic core: mission model and validation, planning, the IMC plans per
//! vehicle and the sans-IO controller. No IO, no clock, no ROS: the
//! `formation_coordinator` node wires it to topics and services.
//!
//! * [`mission`]: what the operator gives (YAML, `deny_unknown_fields`).
//! * [`validate`]: method section 7.
//! * [`plan`]: slave paths, lead-in points, path collision check, duration.
//! * [`error_stats`]: running TC1 error figures (mean, RMS, max) for summaries.
//! * [`progress`]: progress along a path, continuous through corners.
//! * [`request`]: the PlanControl requests the method sends, in domain form.
//! * [`controller`]: the state machine (phases, behaviours, TC1/TC2, CS1-CS5,
//!   faults, link loss, team changes, infeasibility, speed synchronisation).
//!
//! The scenario harness (the controller on the simulator's sans-IO vehicles and
//! a virtual clock), the comparison report and the test-only IMC plan builders live
//! in the dev crate `imc_ros2_dev` (`crates/imc_ros2_dev`): test rig, not product.

pub mod controller;
mod error;
pub mod error_stats;
pub mod mission;
pub mod plan;
pub mod progress;
pub mod request;
pub mod validate;

pub use controller::Controller;
pub use error::{FormationError, Invalid};
pub use mission::Mission;
