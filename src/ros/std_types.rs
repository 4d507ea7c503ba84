//! Standard ROS 2 message types the bridge publishes, mirrored field for field
//! (CDR order): `builtin_interfaces`, `std_msgs`, `geometry_msgs`, `sensor_msgs`,
//! `nav_msgs`, `diagnostic_msgs` and `std_srvs`.
//!
//! Only the types this crate needs are defined. Constants are associated consts,
//! named as in the `.msg` files.

use serde::{Deserialize, Serialize};
use serde_big_array::BigArray;

/// Implements [`RosType`] and `ros2_client::Message` for a message struct.
macro_rules! ros_type {
    ($t:ty, $pkg:literal, $name:literal) => {
        impl $crate::ros::RosType for $t {
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = $name;
        }
        impl ros2_client::Message for $t {}
    };
}
pub(crate) use ros_type;

/// `builtin_interfaces/Time`: seconds and nanoseconds since the Unix epoch.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Time {
    /// s, whole seconds since the Unix epoch.
    pub sec: i32,
    /// ns, fractional part, 0..1e9.
    pub nanosec: u32,
}
ros_type!(Time, "builtin_interfaces", "Time");

impl Time {
    /// Converts seconds since the Unix epoch (as IMC timestamps are) to a ROS
    /// time. Non-finite or out-of-range values (beyond i32 seconds) saturate,
    /// NaN gives zero; sub-nanosecond digits are rounded.
    pub fn from_secs_f64(secs: f64) -> Time {
        if !secs.is_finite() {
            return if secs > 0.0 {
                Time {
                    sec: i32::MAX,
                    nanosec: 999_999_999,
                }
            } else if secs < 0.0 {
                Time {
                    sec: i32::MIN,
                    nanosec: 0,
                }
            } else {
                Time::default()
            };
        }
        let whole = secs.floor();
        if whole >= f64::from(i32::MAX) {
            return Time {
                sec: i32::MAX,
                nanosec: 999_999_999,
            };
        }
        if whole < f64::from(i32::MIN) {
            return Time {
                sec: i32::MIN,
                nanosec: 0,
            };
        }
        // Both values are in range by the checks above.
        let mut sec = whole as i32;
        let mut nanosec = ((secs - whole) * 1e9).round() as u32;
        if nanosec >= 1_000_000_000 {
            nanosec -= 1_000_000_000;
            sec = sec.saturating_add(1);
        }
        Time { sec, nanosec }
    }

    /// Seconds since the Unix epoch as a float.
    pub fn as_secs_f64(&self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }
}

/// `builtin_interfaces/Duration`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Duration {
    /// s.
    pub sec: i32,
    /// ns, 0..1e9.
    pub nanosec: u32,
}
ros_type!(Duration, "builtin_interfaces", "Duration");

/// `std_msgs/Header`.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RosHeader {
    /// Time of the data.
    pub stamp: Time,
    /// Coordinate frame of the data.
    pub frame_id: String,
}
ros_type!(RosHeader, "std_msgs", "Header");

/// `geometry_msgs/Point`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// m.
    pub x: f64,
    /// m.
    pub y: f64,
    /// m.
    pub z: f64,
}
ros_type!(Point, "geometry_msgs", "Point");

/// `geometry_msgs/Vector3`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    /// x component.
    pub x: f64,
    /// y component.
    pub y: f64,
    /// z component.
    pub z: f64,
}
ros_type!(Vector3, "geometry_msgs", "Vector3");

/// `geometry_msgs/Quaternion` (x, y, z, w).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}
ros_type!(Quaternion, "geometry_msgs", "Quaternion");

impl Default for Quaternion {
    /// The identity rotation, as ROS defines the default.
    fn default() -> Self {
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

/// `geometry_msgs/Pose`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position, m.
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}
ros_type!(Pose, "geometry_msgs", "Pose");

/// `geometry_msgs/PoseWithCovariance`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    /// The pose.
    pub pose: Pose,
    /// Row-major 6x6 covariance (x, y, z, rot x, rot y, rot z).
    #[serde(with = "BigArray")]
    pub covariance: [f64; 36],
}
ros_type!(PoseWithCovariance, "geometry_msgs", "PoseWithCovariance");

impl Default for PoseWithCovariance {
    fn default() -> Self {
        PoseWithCovariance {
            pose: Pose::default(),
            covariance: [0.0; 36],
        }
    }
}

/// `geometry_msgs/Twist`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    /// m/s.
    pub linear: Vector3,
    /// rad/s.
    pub angular: Vector3,
}
ros_type!(Twist, "geometry_msgs", "Twist");

/// `geometry_msgs/TwistWithCovariance`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    /// The twist.
    pub twist: Twist,
    /// Row-major 6x6 covariance.
    #[serde(with = "BigArray")]
    pub covariance: [f64; 36],
}
ros_type!(TwistWithCovariance, "geometry_msgs", "TwistWithCovariance");

impl Default for TwistWithCovariance {
    fn default() -> Self {
        TwistWithCovariance {
            twist: Twist::default(),
            covariance: [0.0; 36],
        }
    }
}

/// `geometry_msgs/PoseStamped`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Stamp and frame.
    pub header: RosHeader,
    /// The pose.
    pub pose: Pose,
}
ros_type!(PoseStamped, "geometry_msgs", "PoseStamped");

/// `nav_msgs/Odometry`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Odometry {
    /// Stamp and frame of the pose.
    pub header: RosHeader,
    /// Frame of the twist.
    pub child_frame_id: String,
    /// Pose in `header.frame_id`.
    pub pose: PoseWithCovariance,
    /// Twist in `child_frame_id`.
    pub twist: TwistWithCovariance,
}
ros_type!(Odometry, "nav_msgs", "Odometry");

/// `nav_msgs/Path`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Path {
    /// Stamp and frame.
    pub header: RosHeader,
    /// Poses along the path.
    pub poses: Vec<PoseStamped>,
}
ros_type!(Path, "nav_msgs", "Path");

/// `sensor_msgs/NavSatStatus`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct NavSatStatus {
    /// Fix status (`STATUS_*`).
    pub status: i8,
    /// Satellite systems used (`SERVICE_*` bits).
    pub service: u16,
}
ros_type!(NavSatStatus, "sensor_msgs", "NavSatStatus");

impl NavSatStatus {
    /// Unable to fix position.
    pub const STATUS_NO_FIX: i8 = -1;
    /// Unaugmented fix.
    pub const STATUS_FIX: i8 = 0;
    /// Satellite-based augmentation.
    pub const STATUS_SBAS_FIX: i8 = 1;
    /// Ground-based augmentation.
    pub const STATUS_GBAS_FIX: i8 = 2;
    /// GPS.
    pub const SERVICE_GPS: u16 = 1;
    /// GLONASS.
    pub const SERVICE_GLONASS: u16 = 2;
    /// COMPASS / BeiDou.
    pub const SERVICE_COMPASS: u16 = 4;
    /// Galileo.
    pub const SERVICE_GALILEO: u16 = 8;
}

/// `sensor_msgs/NavSatFix`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct NavSatFix {
    /// Stamp and frame.
    pub header: RosHeader,
    /// Fix status.
    pub status: NavSatStatus,
    /// deg, WGS-84 latitude, positive north.
    pub latitude: f64,
    /// deg, WGS-84 longitude, positive east.
    pub longitude: f64,
    /// m, above the WGS-84 ellipsoid.
    pub altitude: f64,
    /// m², row-major ENU covariance.
    pub position_covariance: [f64; 9],
    /// How the covariance was obtained (`COVARIANCE_TYPE_*`).
    pub position_covariance_type: u8,
}
ros_type!(NavSatFix, "sensor_msgs", "NavSatFix");

impl NavSatFix {
    /// Covariance unknown.
    pub const COVARIANCE_TYPE_UNKNOWN: u8 = 0;
    /// Approximated.
    pub const COVARIANCE_TYPE_APPROXIMATED: u8 = 1;
    /// Only the diagonal is known.
    pub const COVARIANCE_TYPE_DIAGONAL_KNOWN: u8 = 2;
    /// Fully known.
    pub const COVARIANCE_TYPE_KNOWN: u8 = 3;
}

/// `diagnostic_msgs/KeyValue`.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct KeyValue {
    /// Key.
    pub key: String,
    /// Value.
    pub value: String,
}
ros_type!(KeyValue, "diagnostic_msgs", "KeyValue");

/// `diagnostic_msgs/DiagnosticStatus`.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    /// Level (`OK`, `WARN`, `ERROR`, `STALE`). ROS defines it as a `byte`.
    pub level: u8,
    /// Name of the component.
    pub name: String,
    /// Human-readable status.
    pub message: String,
    /// Hardware id of the component.
    pub hardware_id: String,
    /// Values.
    pub values: Vec<KeyValue>,
}
ros_type!(DiagnosticStatus, "diagnostic_msgs", "DiagnosticStatus");

impl DiagnosticStatus {
    /// Fine.
    pub const OK: u8 = 0;
    /// Warning.
    pub const WARN: u8 = 1;
    /// Error.
    pub const ERROR: u8 = 2;
    /// No data.
    pub const STALE: u8 = 3;
}

/// `diagnostic_msgs/DiagnosticArray`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticArray {
    /// Stamp.
    pub header: RosHeader,
    /// One status per component.
    pub status: Vec<DiagnosticStatus>,
}
ros_type!(DiagnosticArray, "diagnostic_msgs", "DiagnosticArray");

/// `std_msgs/String` (the audit trail's lines on `/<v>/imc/audit`).
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct StdString {
    /// The text.
    pub data: String,
}
ros_type!(StdString, "std_msgs", "String");

/// `std_srvs/Trigger` request. ROS sends an empty request structure as one
/// `uint8 structure_needs_at_least_one_member`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct TriggerRequest {
    /// Placeholder byte of an empty ROS structure.
    pub structure_needs_at_least_one_member: u8,
}
impl ros2_client::Message for TriggerRequest {}

/// `std_srvs/Trigger` response.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct TriggerResponse {
    /// The action succeeded.
    pub success: bool,
    /// Informational text (error text on failure).
    pub message: String,
}
impl ros2_client::Message for TriggerResponse {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_from_imc_timestamp() {
        assert_eq!(
            Time::from_secs_f64(1.5),
            Time {
                sec: 1,
                nanosec: 500_000_000
            }
        );
        assert_eq!(
            Time::from_secs_f64(-1.25),
            Time {
                sec: -2,
                nanosec: 750_000_000
            }
        );
        assert_eq!(
            Time::from_secs_f64(0.999_999_999_9),
            Time { sec: 1, nanosec: 0 }
        );
        assert_eq!(Time::from_secs_f64(f64::NAN), Time::default());
        assert_eq!(Time::from_secs_f64(1e12).sec, i32::MAX);
        assert_eq!(Time::from_secs_f64(f64::NEG_INFINITY).sec, i32::MIN);
        let t = Time::from_secs_f64(1_765_500_000.123_456);
        assert!((t.as_secs_f64() - 1_765_500_000.123_456).abs() < 1e-6);
    }
}
