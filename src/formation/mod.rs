//! The formation method (see `docs/formation-method.md`) as a tested,
//! deterministic core: mission model and validation, planning, the IMC plans per
//! vehicle and the sans-IO controller. No IO, no clock, no ROS: the
//! `formation_coordinator` node wires it to topics and services.
//!
//! * [`mission`]: what the operator gives (YAML, `deny_unknown_fields`).
//! * [`validate`]: method section 7.
//! * [`plan`]: slave paths, lead-in points, path collision check, duration.
//! * [`progress`]: progress along a path, continuous through corners.
//! * [`request`]: the PlanControl requests the method sends, in domain form.
//! * [`imc_plan`]: those requests as IMC messages, IMC observations as inputs.
//! * [`controller`]: the state machine (phases, behaviours, TC1/TC2, CS1-CS5,
//!   faults, link loss, team changes, infeasibility, speed synchronisation).
//! * [`harness`]: scenarios on the simulator's sans-IO vehicles and a virtual
//!   clock, the comparison report and synthetic teams for benchmarks (the only
//!   part that uses `sim`).

pub mod controller;
mod error;
pub mod harness;
pub mod imc_plan;
pub mod mission;
pub mod plan;
pub mod progress;
pub mod request;
pub mod validate;

pub use controller::Controller;
pub use error::{FormationError, Invalid};
pub use mission::Mission;
