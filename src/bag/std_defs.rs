//! ros2msg definitions of the standard ROS 2 types this project publishes,
//! written from the ROS message definitions (fields in wire order; comments
//! left out, constants kept because they are part of the definition).

/// `builtin_interfaces/msg/Time`
pub const TIME: &str = "int32 sec\nuint32 nanosec\n";

/// `builtin_interfaces/msg/Duration`
pub const DURATION: &str = "int32 sec\nuint32 nanosec\n";

/// `std_msgs/msg/Header`
pub const HEADER: &str = "builtin_interfaces/Time stamp\nstring frame_id\n";

/// `std_msgs/msg/String`
pub const STRING: &str = "string data\n";

/// `sensor_msgs/msg/NavSatStatus`
pub const NAV_SAT_STATUS: &str = "\
int8 STATUS_NO_FIX = -1
int8 STATUS_FIX = 0
int8 STATUS_SBAS_FIX = 1
int8 STATUS_GBAS_FIX = 2
int8 status
uint16 SERVICE_GPS = 1
uint16 SERVICE_GLONASS = 2
uint16 SERVICE_COMPASS = 4
uint16 SERVICE_GALILEO = 8
uint16 service
";

/// `sensor_msgs/msg/NavSatFix`
pub const NAV_SAT_FIX: &str = "\
std_msgs/Header header
NavSatStatus status
float64 latitude
float64 longitude
float64 altitude
float64[9] position_covariance
uint8 COVARIANCE_TYPE_UNKNOWN = 0
uint8 COVARIANCE_TYPE_APPROXIMATED = 1
uint8 COVARIANCE_TYPE_DIAGONAL_KNOWN = 2
uint8 COVARIANCE_TYPE_KNOWN = 3
uint8 position_covariance_type
";

/// `geometry_msgs/msg/Point`
pub const POINT: &str = "float64 x\nfloat64 y\nfloat64 z\n";

/// `geometry_msgs/msg/Vector3`
pub const VECTOR3: &str = "float64 x\nfloat64 y\nfloat64 z\n";

/// `geometry_msgs/msg/Quaternion`
pub const QUATERNION: &str = "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n";

/// `geometry_msgs/msg/Pose`
pub const POSE: &str = "Point position\nQuaternion orientation\n";

/// `geometry_msgs/msg/PoseStamped`
pub const POSE_STAMPED: &str = "std_msgs/Header header\nPose pose\n";

/// `geometry_msgs/msg/PoseWithCovariance`
pub const POSE_WITH_COVARIANCE: &str = "Pose pose\nfloat64[36] covariance\n";

/// `geometry_msgs/msg/Twist`
pub const TWIST: &str = "Vector3 linear\nVector3 angular\n";

/// `geometry_msgs/msg/TwistWithCovariance`
pub const TWIST_WITH_COVARIANCE: &str = "Twist twist\nfloat64[36] covariance\n";

/// `nav_msgs/msg/Odometry`
pub const ODOMETRY: &str = "\
std_msgs/Header header
string child_frame_id
geometry_msgs/PoseWithCovariance pose
geometry_msgs/TwistWithCovariance twist
";

/// `nav_msgs/msg/Path`
pub const PATH: &str = "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n";

/// `diagnostic_msgs/msg/KeyValue`
pub const KEY_VALUE: &str = "string key\nstring value\n";

/// `diagnostic_msgs/msg/DiagnosticStatus`
pub const DIAGNOSTIC_STATUS: &str = "\
byte OK=0
byte WARN=1
byte ERROR=2
byte STALE=3
byte level
string name
string message
string hardware_id
KeyValue[] values
";

/// `diagnostic_msgs/msg/DiagnosticArray`
pub const DIAGNOSTIC_ARRAY: &str = "std_msgs/Header header\nDiagnosticStatus[] status\n";

/// `rcl_interfaces/msg/Log` (`/rosout`)
pub const LOG: &str = "\
byte DEBUG=10
byte INFO=20
byte WARN=30
byte ERROR=40
byte FATAL=50
builtin_interfaces/Time stamp
uint8 level
string name
string msg
string file
string function
uint32 line
";

/// Every standard type above, by full name.
pub const STANDARD_TYPES: &[(&str, &str)] = &[
    ("builtin_interfaces/msg/Time", TIME),
    ("builtin_interfaces/msg/Duration", DURATION),
    ("std_msgs/msg/Header", HEADER),
    ("std_msgs/msg/String", STRING),
    ("sensor_msgs/msg/NavSatStatus", NAV_SAT_STATUS),
    ("sensor_msgs/msg/NavSatFix", NAV_SAT_FIX),
    ("geometry_msgs/msg/Point", POINT),
    ("geometry_msgs/msg/Vector3", VECTOR3),
    ("geometry_msgs/msg/Quaternion", QUATERNION),
    ("geometry_msgs/msg/Pose", POSE),
    ("geometry_msgs/msg/PoseStamped", POSE_STAMPED),
    ("geometry_msgs/msg/PoseWithCovariance", POSE_WITH_COVARIANCE),
    ("geometry_msgs/msg/Twist", TWIST),
    (
        "geometry_msgs/msg/TwistWithCovariance",
        TWIST_WITH_COVARIANCE,
    ),
    ("nav_msgs/msg/Odometry", ODOMETRY),
    ("nav_msgs/msg/Path", PATH),
    ("diagnostic_msgs/msg/KeyValue", KEY_VALUE),
    ("diagnostic_msgs/msg/DiagnosticStatus", DIAGNOSTIC_STATUS),
    ("diagnostic_msgs/msg/DiagnosticArray", DIAGNOSTIC_ARRAY),
    ("rcl_interfaces/msg/Log", LOG),
];
