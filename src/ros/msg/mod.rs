//! Rust mirrors of the `imc_ros_msgs` interface package (`msg/` at the crate
//! root), field for field in `.msg` order so the CDR encoding is identical to
//! rclpy's (proved by `tests/python/`). Constants are associated consts named
//! as in the `.msg` files.

mod actions;
mod formation;
mod plan;
mod services;
mod telemetry;

pub use actions::{
    ExecutePlanFeedback, ExecutePlanGoal, ExecutePlanResult, RunMissionFeedback, RunMissionGoal,
    RunMissionResult,
};
pub use formation::{FormationEvent, FormationMember, FormationStatus};
pub use plan::{
    Goto, Loiter, Maneuver, PlanControl, PlanManeuver, PlanSpecification, PlanTransition,
    StationKeeping,
};
pub use services::{
    LoadMissionRequest, LoadMissionResponse, PlanControlRequest, PlanControlResponse,
    TeamMemberRequest, TeamMemberResponse,
};
pub use telemetry::{EstimatedState, ImcRaw, LinkState, PlanControlState, VehicleState};

/// The ROS package all custom types belong to.
pub const PACKAGE: &str = "imc_ros_msgs";
