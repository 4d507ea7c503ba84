//! Plans and plan control: `Goto`, `Loiter`, `StationKeeping`, `Maneuver`,
//! `PlanManeuver`, `PlanTransition`, `PlanSpecification`, `PlanControl`.

use serde::{Deserialize, Serialize};

use crate::ros::std_types::{RosHeader, ros_type};

/// `Z_UNITS_*` and `SPEED_UNITS_*` constants shared by the maneuver messages.
macro_rules! units_consts {
    ($t:ty) => {
        impl $t {
            /// z not controlled.
            pub const Z_UNITS_NONE: u8 = 0;
            /// z is a depth.
            pub const Z_UNITS_DEPTH: u8 = 1;
            /// z is an altitude above the seabed.
            pub const Z_UNITS_ALTITUDE: u8 = 2;
            /// z is a height above the ellipsoid.
            pub const Z_UNITS_HEIGHT: u8 = 3;
            /// Speed in m/s.
            pub const SPEED_UNITS_METERS_PS: u8 = 0;
            /// Speed in RPM.
            pub const SPEED_UNITS_RPM: u8 = 1;
            /// Speed in percent.
            pub const SPEED_UNITS_PERCENTAGE: u8 = 2;
        }
    };
}

/// `imc_ros_msgs/Goto`: IMC Goto (450).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Goto {
    /// s.
    pub timeout: u16,
    /// rad.
    pub lat: f64,
    /// rad.
    pub lon: f64,
    /// m, by `z_units`.
    pub z: f32,
    /// `Z_UNITS_*`.
    pub z_units: u8,
    /// By `speed_units`.
    pub speed: f32,
    /// `SPEED_UNITS_*`.
    pub speed_units: u8,
    /// rad (-1 = don't care).
    pub roll: f64,
    /// rad (-1 = don't care).
    pub pitch: f64,
    /// rad (-1 = don't care).
    pub yaw: f64,
    /// IMC TupleList.
    pub custom: String,
}
ros_type!(Goto, "imc_ros_msgs", "Goto");
units_consts!(Goto);

/// `imc_ros_msgs/Loiter`: IMC Loiter (453).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Loiter {
    /// s.
    pub timeout: u16,
    /// rad.
    pub lat: f64,
    /// rad.
    pub lon: f64,
    /// m, by `z_units`.
    pub z: f32,
    /// `Z_UNITS_*`.
    pub z_units: u8,
    /// s (0 = forever).
    pub duration: u16,
    /// By `speed_units`.
    pub speed: f32,
    /// `SPEED_UNITS_*`.
    pub speed_units: u8,
    /// `TYPE_*`.
    #[serde(rename = "type")]
    pub r#type: u8,
    /// m.
    pub radius: f32,
    /// m.
    pub length: f32,
    /// rad.
    pub bearing: f64,
    /// `DIRECTION_*`.
    pub direction: u8,
    /// IMC TupleList.
    pub custom: String,
}
ros_type!(Loiter, "imc_ros_msgs", "Loiter");
units_consts!(Loiter);

impl Loiter {
    /// Default pattern.
    pub const TYPE_DEFAULT: u8 = 0;
    /// Circle.
    pub const TYPE_CIRCULAR: u8 = 1;
    /// Racetrack.
    pub const TYPE_RACETRACK: u8 = 2;
    /// Figure eight.
    pub const TYPE_EIGHT: u8 = 3;
    /// Hover.
    pub const TYPE_HOVER: u8 = 4;
    /// Vehicle dependent.
    pub const DIRECTION_VDEP: u8 = 0;
    /// Clockwise.
    pub const DIRECTION_CLOCKW: u8 = 1;
    /// Counter-clockwise.
    pub const DIRECTION_CCLOCKW: u8 = 2;
    /// Into the wind / current.
    pub const DIRECTION_IWINDCURR: u8 = 3;
}

/// `imc_ros_msgs/StationKeeping`: IMC StationKeeping (461).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct StationKeeping {
    /// rad.
    pub lat: f64,
    /// rad.
    pub lon: f64,
    /// m, by `z_units`.
    pub z: f32,
    /// `Z_UNITS_*`.
    pub z_units: u8,
    /// m.
    pub radius: f32,
    /// s (0 = forever).
    pub duration: u16,
    /// By `speed_units`.
    pub speed: f32,
    /// `SPEED_UNITS_*`.
    pub speed_units: u8,
    /// IMC TupleList.
    pub custom: String,
}
ros_type!(StationKeeping, "imc_ros_msgs", "StationKeeping");
units_consts!(StationKeeping);

/// `imc_ros_msgs/Maneuver`: one maneuver; `maneuver_type` selects the field.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Maneuver {
    /// IMC id: [`Maneuver::GOTO`], [`Maneuver::LOITER`], [`Maneuver::STATION_KEEPING`].
    pub maneuver_type: u16,
    /// Used when `maneuver_type == GOTO`.
    pub goto_maneuver: Goto,
    /// Used when `maneuver_type == LOITER`.
    pub loiter: Loiter,
    /// Used when `maneuver_type == STATION_KEEPING`.
    pub station_keeping: StationKeeping,
}
ros_type!(Maneuver, "imc_ros_msgs", "Maneuver");

impl Maneuver {
    /// IMC Goto.
    pub const GOTO: u16 = 450;
    /// IMC Loiter.
    pub const LOITER: u16 = 453;
    /// IMC StationKeeping.
    pub const STATION_KEEPING: u16 = 461;

    /// A Goto maneuver.
    pub fn goto(goto_maneuver: Goto) -> Maneuver {
        Maneuver {
            maneuver_type: Self::GOTO,
            goto_maneuver,
            ..Maneuver::default()
        }
    }

    /// A Loiter maneuver.
    pub fn loiter(loiter: Loiter) -> Maneuver {
        Maneuver {
            maneuver_type: Self::LOITER,
            loiter,
            ..Maneuver::default()
        }
    }

    /// A StationKeeping maneuver.
    pub fn station_keeping(station_keeping: StationKeeping) -> Maneuver {
        Maneuver {
            maneuver_type: Self::STATION_KEEPING,
            station_keeping,
            ..Maneuver::default()
        }
    }
}

/// `imc_ros_msgs/PlanManeuver`: IMC PlanManeuver (552) without actions.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PlanManeuver {
    /// Unique within the plan.
    pub maneuver_id: String,
    /// The maneuver.
    pub data: Maneuver,
}
ros_type!(PlanManeuver, "imc_ros_msgs", "PlanManeuver");

/// `imc_ros_msgs/PlanTransition`: IMC PlanTransition (553) without actions.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlanTransition {
    /// Source maneuver id.
    pub source_man: String,
    /// Destination maneuver id (`_done_`, `_error_`).
    pub dest_man: String,
    /// Condition text.
    pub conditions: String,
}
ros_type!(PlanTransition, "imc_ros_msgs", "PlanTransition");

/// `imc_ros_msgs/PlanSpecification`: IMC PlanSpecification (551) without
/// variables and actions.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PlanSpecification {
    /// Plan id.
    pub plan_id: String,
    /// Description.
    pub description: String,
    /// First maneuver id.
    pub start_man_id: String,
    /// Maneuvers.
    pub maneuvers: Vec<PlanManeuver>,
    /// Transitions.
    pub transitions: Vec<PlanTransition>,
}
ros_type!(PlanSpecification, "imc_ros_msgs", "PlanSpecification");

/// `imc_ros_msgs/PlanControl`: IMC PlanControl (559), requests and replies.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PlanControl {
    /// IMC timestamp (replies) / send time (requests).
    pub header: RosHeader,
    /// `TYPE_*`.
    #[serde(rename = "type")]
    pub r#type: u8,
    /// `OP_*`.
    pub op: u8,
    /// Request id, echoed in replies.
    pub request_id: u16,
    /// Plan id.
    pub plan_id: String,
    /// `FLG_*` bits.
    pub flags: u16,
    /// arg as a PlanSpecification (at most one element).
    pub plan_specification: Vec<PlanSpecification>,
    /// arg as a single maneuver (at most one element).
    pub maneuver: Vec<Maneuver>,
    /// Abbreviation of the IMC message in arg (replies).
    pub arg_name: String,
    /// Human-readable text.
    pub info: String,
    /// Requests: the sender's name of its choosing; replies: the name of the client whose
    /// request they answer (see `docs/ros-interface.md`, "Request identity").
    pub client: String,
    /// Replies: DDS writer GUID (32 lowercase hex digits) of the request's publisher; empty
    /// for replies to requests that did not come from a ROS client. Ignored in requests.
    pub client_guid: String,
}
ros_type!(PlanControl, "imc_ros_msgs", "PlanControl");

impl PlanControl {
    /// Request.
    pub const TYPE_REQUEST: u8 = 0;
    /// Success reply.
    pub const TYPE_SUCCESS: u8 = 1;
    /// Failure reply.
    pub const TYPE_FAILURE: u8 = 2;
    /// In-progress reply.
    pub const TYPE_IN_PROGRESS: u8 = 3;
    /// Start a plan.
    pub const OP_START: u8 = 0;
    /// Stop the running plan.
    pub const OP_STOP: u8 = 1;
    /// Load a plan.
    pub const OP_LOAD: u8 = 2;
    /// Get the running plan.
    pub const OP_GET: u8 = 3;
    /// Calibrate before starting.
    pub const FLG_CALIBRATE: u16 = 1;
    /// Ignore entity errors.
    pub const FLG_IGNORE_ERRORS: u16 = 2;
}
