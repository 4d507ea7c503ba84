//! Vehicle telemetry: `EstimatedState`, `VehicleState`, `PlanControlState`,
//! `LinkState`, `ImcRaw`.

use serde::{Deserialize, Serialize};

use crate::ros::std_types::{RosHeader, ros_type};

/// `imc_ros_msgs/EstimatedState`: IMC EstimatedState (350) plus the absolute
/// position computed with DUNE's displace. Units as IMC: rad, m, m/s, rad/s.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EstimatedState {
    /// `stamp` = IMC timestamp, `frame_id` = `<vehicle>/ned`.
    pub header: RosHeader,
    /// rad, reference latitude.
    pub lat: f64,
    /// rad, reference longitude.
    pub lon: f64,
    /// m, reference height above the ellipsoid.
    pub height: f32,
    /// m, north offset.
    pub x: f32,
    /// m, east offset.
    pub y: f32,
    /// m, down offset.
    pub z: f32,
    /// rad, roll.
    pub phi: f32,
    /// rad, pitch.
    pub theta: f32,
    /// rad, yaw.
    pub psi: f32,
    /// m/s, surge.
    pub u: f32,
    /// m/s, sway.
    pub v: f32,
    /// m/s, heave.
    pub w: f32,
    /// m/s, north ground velocity.
    pub vx: f32,
    /// m/s, east ground velocity.
    pub vy: f32,
    /// m/s, down ground velocity.
    pub vz: f32,
    /// rad/s, roll rate.
    pub p: f32,
    /// rad/s, pitch rate.
    pub q: f32,
    /// rad/s, yaw rate.
    pub r: f32,
    /// m, depth (negative = invalid).
    pub depth: f32,
    /// m, altitude above the seabed (negative = invalid).
    pub alt: f32,
    /// deg, absolute latitude (displace).
    pub latitude: f64,
    /// deg, absolute longitude (displace).
    pub longitude: f64,
    /// m, absolute height above the ellipsoid (displace).
    pub absolute_height: f64,
}
ros_type!(EstimatedState, "imc_ros_msgs", "EstimatedState");

/// `imc_ros_msgs/VehicleState`: IMC VehicleState (500).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct VehicleState {
    /// `stamp` = IMC timestamp.
    pub header: RosHeader,
    /// Operation mode (`OP_MODE_*`).
    pub op_mode: u8,
    /// Number of entities in error.
    pub error_count: u8,
    /// Comma-separated entity labels in error.
    pub error_ents: String,
    /// IMC id of the running maneuver (65535 = none).
    pub maneuver_type: u16,
    /// s, maneuver start (Unix epoch, -1 = none).
    pub maneuver_stime: f64,
    /// s, maneuver ETA (65535 = unknown).
    pub maneuver_eta: u16,
    /// Enabled control loops (`CL_*` bits).
    pub control_loops: u32,
    /// `VFLG_*` bits.
    pub flags: u8,
    /// Last error text.
    pub last_error: String,
    /// s, Unix epoch of the last error.
    pub last_error_time: f64,
}
ros_type!(VehicleState, "imc_ros_msgs", "VehicleState");

impl VehicleState {
    /// Idle, ready for a plan.
    pub const OP_MODE_SERVICE: u8 = 0;
    /// Calibrating.
    pub const OP_MODE_CALIBRATION: u8 = 1;
    /// Error (or right after an Abort).
    pub const OP_MODE_ERROR: u8 = 2;
    /// Executing a maneuver.
    pub const OP_MODE_MANEUVER: u8 = 3;
    /// External control.
    pub const OP_MODE_EXTERNAL: u8 = 4;
    /// Booting.
    pub const OP_MODE_BOOT: u8 = 5;
    /// No maneuver.
    pub const MANEUVER_TYPE_NONE: u16 = 65535;
    /// ETA unknown.
    pub const MANEUVER_ETA_UNKNOWN: u16 = 65535;
    /// Maneuver done flag.
    pub const VFLG_MANEUVER_DONE: u8 = 1;
}

/// `imc_ros_msgs/PlanControlState`: IMC PlanControlState (560).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PlanControlState {
    /// `stamp` = IMC timestamp.
    pub header: RosHeader,
    /// `STATE_*`.
    pub state: u8,
    /// Loaded or running plan.
    pub plan_id: String,
    /// s, plan ETA (-1 = unknown).
    pub plan_eta: i32,
    /// %, plan progress (negative = unknown).
    pub plan_progress: f32,
    /// Current PlanManeuver id.
    pub man_id: String,
    /// IMC id of the current maneuver (65535 = none).
    pub man_type: u16,
    /// s, maneuver ETA (65535 = unknown in DUNE).
    pub man_eta: i32,
    /// `LPO_*`.
    pub last_outcome: u8,
}
ros_type!(PlanControlState, "imc_ros_msgs", "PlanControlState");

impl PlanControlState {
    /// Cannot execute plans.
    pub const STATE_BLOCKED: u8 = 0;
    /// Ready.
    pub const STATE_READY: u8 = 1;
    /// Loading / calibrating.
    pub const STATE_INITIALIZING: u8 = 2;
    /// Executing.
    pub const STATE_EXECUTING: u8 = 3;
    /// No maneuver.
    pub const MAN_TYPE_NONE: u16 = 65535;
    /// No outcome yet.
    pub const LPO_NONE: u8 = 0;
    /// Last plan succeeded.
    pub const LPO_SUCCESS: u8 = 1;
    /// Last plan failed or was stopped.
    pub const LPO_FAILURE: u8 = 2;
}

/// `imc_ros_msgs/LinkState`: the bridge's IMC link to one vehicle.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct LinkState {
    /// `stamp` = bridge time.
    pub header: RosHeader,
    /// ROS vehicle name.
    pub vehicle: String,
    /// Link URL.
    pub url: String,
    /// Transport connected.
    pub connected: bool,
    /// Data received recently.
    pub up: bool,
    /// IMC system name learnt from the vehicle.
    pub vehicle_name: String,
    /// IMC address of the vehicle (65535 = unknown).
    pub vehicle_imc_id: u16,
    /// The bridge's IMC address.
    pub bridge_imc_id: u16,
    /// s since the last packet (negative = never).
    pub last_rx_age: f64,
    /// Packets received.
    pub rx_packets: u64,
    /// Packets sent.
    pub tx_packets: u64,
    /// Frames dropped for a bad CRC.
    pub crc_errors: u64,
    /// Bytes skipped to resynchronise.
    pub resync_bytes: u64,
    /// Reconnections.
    pub reconnects: u64,
    /// PlanControl retransmissions.
    pub retries: u64,
}
ros_type!(LinkState, "imc_ros_msgs", "LinkState");

/// `imc_ros_msgs/ImcRaw`: one IMC frame for full-fidelity recording.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ImcRaw {
    /// `stamp` = IMC timestamp.
    pub header: RosHeader,
    /// IMC message id.
    pub mgid: u16,
    /// s, IMC timestamp (full precision).
    pub timestamp: f64,
    /// Source address.
    pub src: u16,
    /// Source entity.
    pub src_ent: u8,
    /// Destination address.
    pub dst: u16,
    /// Destination entity.
    pub dst_ent: u8,
    /// Payload bytes (little-endian).
    pub payload: Vec<u8>,
}
ros_type!(ImcRaw, "imc_ros_msgs", "ImcRaw");
