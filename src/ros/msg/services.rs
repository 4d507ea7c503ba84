//! Service request/response pairs: `srv/PlanControl`, `srv/LoadMission`.

use serde::{Deserialize, Serialize};

use super::plan::{Maneuver, PlanControl, PlanSpecification};

/// `imc_ros_msgs/srv/PlanControl` request.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PlanControlRequest {
    /// `OP_*` (as [`PlanControl`]).
    pub op: u8,
    /// Plan id.
    pub plan_id: String,
    /// `FLG_*` bits.
    pub flags: u16,
    /// Optional PlanSpecification argument (at most one element).
    pub plan_specification: Vec<PlanSpecification>,
    /// Optional single-maneuver argument (at most one element).
    pub maneuver: Vec<Maneuver>,
    /// s, how long to wait for the vehicle (0 = bridge default).
    pub timeout: f64,
}
impl ros2_client::Message for PlanControlRequest {}

/// `imc_ros_msgs/srv/PlanControl` response.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PlanControlResponse {
    /// The vehicle replied SUCCESS.
    pub success: bool,
    /// `ERROR_*`.
    pub error: u8,
    /// PlanControl `TYPE_*` of the reply.
    #[serde(rename = "type")]
    pub r#type: u8,
    /// Vehicle text or the bridge's reason.
    pub info: String,
    /// IMC request id used.
    pub request_id: u16,
    /// Transmissions.
    pub attempts: u32,
    /// Every reply received, in order.
    pub replies: Vec<PlanControl>,
}
impl ros2_client::Message for PlanControlResponse {}

impl PlanControlResponse {
    /// The vehicle replied.
    pub const ERROR_NONE: u8 = 0;
    /// Invalid request, not sent.
    pub const ERROR_REJECTED: u8 = 1;
    /// No reply after all retries.
    pub const ERROR_TIMEOUT: u8 = 2;
    /// Link down.
    pub const ERROR_LINK: u8 = 3;
}

/// `imc_ros_msgs/srv/LoadMission` request.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct LoadMissionRequest {
    /// The mission in the coordinator's YAML format.
    pub mission_yaml: String,
}
impl ros2_client::Message for LoadMissionRequest {}

/// `imc_ros_msgs/srv/LoadMission` response.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct LoadMissionResponse {
    /// Loaded.
    pub success: bool,
    /// One line per problem.
    pub errors: Vec<String>,
}
impl ros2_client::Message for LoadMissionResponse {}

/// `imc_ros_msgs/srv/TeamMember` request (`/formation/detach`, `/formation/attach`).
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct TeamMemberRequest {
    /// ROS vehicle name of the member.
    pub vehicle: String,
}
impl ros2_client::Message for TeamMemberRequest {}

/// `imc_ros_msgs/srv/TeamMember` response.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct TeamMemberResponse {
    /// The change was made.
    pub success: bool,
    /// What was done, or why not.
    pub message: String,
}
impl ros2_client::Message for TeamMemberResponse {}
