//! The formation coordinator's messages: `FormationMember`, `FormationStatus`,
//! `FormationEvent`.

use serde::{Deserialize, Serialize};

use crate::ros::std_types::{RosHeader, ros_type};

/// `imc_ros_msgs/FormationMember`: one member in [`FormationStatus`].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FormationMember {
    /// ROS vehicle name.
    pub name: String,
    /// `ROLE_*`.
    pub role: u8,
    /// `BEHAVIOUR_*`.
    pub behaviour: u8,
    /// %, 0..100 (negative = unknown).
    pub progress: f32,
    /// m.
    pub distance_to_master: f64,
    /// m.
    pub desired_distance: f64,
    /// m, TC1 error.
    pub error: f64,
    /// m, allowed TC1 deviation.
    pub epsilon: f64,
    /// The member's link is up.
    pub link_ok: bool,
}
ros_type!(FormationMember, "imc_ros_msgs", "FormationMember");

impl FormationMember {
    /// The master.
    pub const ROLE_MASTER: u8 = 0;
    /// A slave.
    pub const ROLE_SLAVE: u8 = 1;
    /// Idle.
    pub const BEHAVIOUR_IDLE: u8 = 0;
    /// Following its path.
    pub const BEHAVIOUR_PATH_FOLLOWING: u8 = 1;
    /// Waiting for the formation.
    pub const BEHAVIOUR_FORMATION_PRESERVATION: u8 = 2;
    /// Avoiding a collision.
    pub const BEHAVIOUR_COLLISION_AVOIDANCE: u8 = 3;
    /// Finished.
    pub const BEHAVIOUR_DONE: u8 = 4;
}

/// `imc_ros_msgs/FormationStatus`: the coordinator's status.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FormationStatus {
    /// Coordinator time.
    pub header: RosHeader,
    /// `PHASE_*`.
    pub phase: u8,
    /// Mission id.
    pub mission_id: String,
    /// Members.
    pub members: Vec<FormationMember>,
    /// %, lowest member progress.
    pub team_progress: f32,
    /// s, highest member ETA.
    pub team_eta: f64,
}
ros_type!(FormationStatus, "imc_ros_msgs", "FormationStatus");

impl FormationStatus {
    /// No mission.
    pub const PHASE_IDLE: u8 = 0;
    /// Mission loaded.
    pub const PHASE_LOADED: u8 = 1;
    /// Getting in formation.
    pub const PHASE_PREPARING: u8 = 2;
    /// Ready to start.
    pub const PHASE_PREPARED: u8 = 3;
    /// Running.
    pub const PHASE_RUNNING: u8 = 4;
    /// Done.
    pub const PHASE_DONE: u8 = 5;
    /// Aborted.
    pub const PHASE_ABORTED: u8 = 6;
}

/// `imc_ros_msgs/FormationEvent`: an event for the operator.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FormationEvent {
    /// Time of the event.
    pub header: RosHeader,
    /// Kind (constants below).
    pub kind: u8,
    /// Vehicles concerned.
    pub vehicles: Vec<String>,
    /// Description.
    pub text: String,
}
ros_type!(FormationEvent, "imc_ros_msgs", "FormationEvent");

impl FormationEvent {
    /// TC1 violated.
    pub const CONSTRAINT_VIOLATION: u8 = 0;
    /// CS1.
    pub const STRATEGY_CS1: u8 = 1;
    /// CS2.
    pub const STRATEGY_CS2: u8 = 2;
    /// CS3.
    pub const STRATEGY_CS3: u8 = 3;
    /// CS4.
    pub const STRATEGY_CS4: u8 = 4;
    /// CS5.
    pub const STRATEGY_CS5: u8 = 5;
    /// TC2 collision avoidance.
    pub const STRATEGY_TC2: u8 = 6;
    /// A vehicle resumed.
    pub const RESUME: u8 = 7;
    /// Phase change.
    pub const PHASE_CHANGE: u8 = 8;
    /// Fault.
    pub const FAULT: u8 = 9;
    /// Infeasible mission.
    pub const INFEASIBLE: u8 = 10;
    /// A slave is left behind.
    pub const LAGGING: u8 = 11;
    /// A bridge parked its vehicle because the coordinator's status stopped.
    pub const COORDINATOR_LOST: u8 = 12;
    /// Anything else.
    pub const INFO: u8 = 13;
    /// A bridge parked its vehicle: seen outside its operating area while executing.
    pub const GEOFENCE_BREACH: u8 = 14;
}
