//! Action goal/result/feedback structs: `action/ExecutePlan`, `action/RunMission`.
//!
//! ros2-client wraps them in its own `SendGoalRequest`, `GetResultResponse` and
//! `FeedbackMessage` (the rosidl-generated `_SendGoal_Request` etc.), which add the
//! goal UUID and status fields in the same order as rosidl does.

use serde::{Deserialize, Serialize};

use super::formation::FormationMember;
use super::plan::PlanSpecification;

/// `imc_ros_msgs/action/ExecutePlan` goal.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ExecutePlanGoal {
    /// Id of a plan stored on the vehicle (ignored when a plan is given).
    pub plan_id: String,
    /// The plan to send and start (at most one element).
    pub plan_specification: Vec<PlanSpecification>,
    /// PlanControl `FLG_*` bits.
    pub flags: u16,
}
impl ros2_client::Message for ExecutePlanGoal {}

/// `imc_ros_msgs/action/ExecutePlan` result.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ExecutePlanResult {
    /// `OUTCOME_*`.
    pub outcome: u8,
    /// The vehicle's text, or the bridge's reason.
    pub info: String,
    /// The plan's id.
    pub plan_id: String,
    /// IMC request id of the START (0 = not sent).
    pub request_id: u16,
}
impl ros2_client::Message for ExecutePlanResult {}

impl ExecutePlanResult {
    /// The plan completed.
    pub const OUTCOME_SUCCEEDED: u8 = 0;
    /// The vehicle refused the plan, or the plan failed.
    pub const OUTCOME_FAILED: u8 = 1;
    /// Not sent: invalid, or over the bridge's limits.
    pub const OUTCOME_REJECTED: u8 = 2;
    /// Canceled: STOP confirmed by the vehicle.
    pub const OUTCOME_CANCELED: u8 = 3;
    /// No reply (timeout) or the link is down.
    pub const OUTCOME_LINK: u8 = 4;
    /// Another plan started on the vehicle.
    pub const OUTCOME_PREEMPTED: u8 = 5;
}

/// `imc_ros_msgs/action/ExecutePlan` feedback.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ExecutePlanFeedback {
    /// PlanControlState `STATE_*`.
    pub state: u8,
    /// The plan the vehicle reports.
    pub plan_id: String,
    /// %, 0..100 (negative = unknown).
    pub progress: f32,
    /// s, time to plan completion (-1 = unknown).
    pub eta: i32,
    /// Current maneuver id.
    pub man_id: String,
    /// IMC message id of the current maneuver (65535 = none).
    pub man_type: u16,
}
impl ros2_client::Message for ExecutePlanFeedback {}

/// `imc_ros_msgs/action/RunMission` goal.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunMissionGoal {
    /// The mission in the coordinator's YAML format.
    pub mission_yaml: String,
}
impl ros2_client::Message for RunMissionGoal {}

/// `imc_ros_msgs/action/RunMission` result.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunMissionResult {
    /// The mission completed.
    pub success: bool,
    /// `completed`, `aborted`, `failed`, `canceled` or `rejected`.
    pub outcome: String,
    /// The mission summary as `formation_coordinator --summary` writes it (JSON).
    pub summary_json: String,
    /// Validation errors (outcome `rejected`).
    pub errors: Vec<String>,
}
impl ros2_client::Message for RunMissionResult {}

/// `imc_ros_msgs/action/RunMission` feedback.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RunMissionFeedback {
    /// FormationStatus `PHASE_*`.
    pub phase: u8,
    /// %, lowest progress of the members (negative = unknown).
    pub team_progress: f32,
    /// s, highest ETA of the members (negative = unknown).
    pub team_eta: f64,
    /// Per member: behaviour, progress, TC1 error, link.
    pub members: Vec<FormationMember>,
}
impl ros2_client::Message for RunMissionFeedback {}
