//! Typed conversions between IMC messages and their ROS mirrors, one per message
//! and direction: IMC -> ROS with `From` (total: every IMC value has a ROS
//! representation), ROS -> IMC with `TryFrom` (a ROS request may be malformed;
//! the error says which field and why). Headers (stamp, frame id) are filled by
//! the caller, which knows the IMC header and the vehicle.
//!
//! Pure functions: no IO, no clock.

mod nav;
mod plan;
mod telemetry;

pub use nav::{
    FrameIds, GnssFix, NavQuality, enu_quaternion_from_ned_euler, nav_sat_fix, odometry,
    wgs84_position,
};
pub use plan::{RequestError, maneuver_name};

use crate::ros::std_types::{RosHeader, Time};

/// A ROS header stamped with an IMC timestamp (s since the Unix epoch).
pub fn imc_header(timestamp: f64, frame_id: &str) -> RosHeader {
    RosHeader {
        stamp: Time::from_secs_f64(timestamp),
        frame_id: frame_id.to_string(),
    }
}
