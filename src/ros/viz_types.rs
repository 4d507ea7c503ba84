//! Standard ROS 2 types for TF and visualisation, mirrored field for field (CDR
//! order): `geometry_msgs/Transform(Stamped)`, `tf2_msgs/TFMessage`,
//! `std_msgs/ColorRGBA`, `sensor_msgs/CompressedImage` and the Jazzy
//! `visualization_msgs/Marker(Array)` (with its texture / mesh-file fields,
//! left empty by this crate).

use serde::{Deserialize, Serialize};

use crate::ros::std_types::{Duration, Point, Pose, Quaternion, RosHeader, Vector3, ros_type};

/// `geometry_msgs/Transform`: the pose of a child frame in its parent frame.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    /// m, the child's origin in the parent frame.
    pub translation: Vector3,
    /// The child's axes in the parent frame.
    pub rotation: Quaternion,
}
ros_type!(Transform, "geometry_msgs", "Transform");

/// `geometry_msgs/TransformStamped`: `header.frame_id` is the parent frame.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped {
    /// Stamp and parent frame.
    pub header: RosHeader,
    /// Child frame.
    pub child_frame_id: String,
    /// The transform parent <- child.
    pub transform: Transform,
}
ros_type!(TransformStamped, "geometry_msgs", "TransformStamped");

/// `tf2_msgs/TFMessage`, the type of `/tf` and `/tf_static`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TFMessage {
    /// Transforms.
    pub transforms: Vec<TransformStamped>,
}
ros_type!(TFMessage, "tf2_msgs", "TFMessage");

/// `std_msgs/ColorRGBA`, components in 0..1.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ColorRGBA {
    /// Red.
    pub r: f32,
    /// Green.
    pub g: f32,
    /// Blue.
    pub b: f32,
    /// Opacity (0 invisible).
    pub a: f32,
}
ros_type!(ColorRGBA, "std_msgs", "ColorRGBA");

/// `sensor_msgs/CompressedImage` (part of Marker; always empty here).
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct CompressedImage {
    /// Stamp and frame.
    pub header: RosHeader,
    /// `jpeg` or `png`.
    pub format: String,
    /// Image bytes.
    pub data: Vec<u8>,
}
ros_type!(CompressedImage, "sensor_msgs", "CompressedImage");

/// `visualization_msgs/UVCoordinate` (texture mapping of a Marker).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct UVCoordinate {
    /// u.
    pub u: f32,
    /// v.
    pub v: f32,
}
ros_type!(UVCoordinate, "visualization_msgs", "UVCoordinate");

/// `visualization_msgs/MeshFile` (an embedded mesh of a Marker).
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct MeshFile {
    /// File name (its extension tells the format).
    pub filename: String,
    /// File contents.
    pub data: Vec<u8>,
}
ros_type!(MeshFile, "visualization_msgs", "MeshFile");

/// `visualization_msgs/Marker` (Jazzy layout).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Marker {
    /// Stamp and frame of `pose` and `points`.
    pub header: RosHeader,
    /// Namespace: (ns, id) identifies the marker.
    pub ns: String,
    /// Id within `ns`.
    pub id: i32,
    /// Shape (`ARROW`, `SPHERE`, `LINE_STRIP`, ...).
    pub r#type: i32,
    /// `ADD`, `DELETE`, `DELETEALL`.
    pub action: i32,
    /// Pose of the shape.
    pub pose: Pose,
    /// m, size (meaning per type).
    pub scale: Vector3,
    /// Colour.
    pub color: ColorRGBA,
    /// How long the marker lives (0 = until replaced).
    pub lifetime: Duration,
    /// Re-transform into the fixed frame at every frame.
    pub frame_locked: bool,
    /// Points of line / list types, in `header.frame_id` (relative to `pose`).
    pub points: Vec<Point>,
    /// Per-point colours (empty = `color`).
    pub colors: Vec<ColorRGBA>,
    /// Texture resource URI (unused).
    pub texture_resource: String,
    /// Embedded texture (unused).
    pub texture: CompressedImage,
    /// Texture coordinates (unused).
    pub uv_coordinates: Vec<UVCoordinate>,
    /// Text of `TEXT_VIEW_FACING`.
    pub text: String,
    /// Mesh resource URI (unused).
    pub mesh_resource: String,
    /// Embedded mesh (unused).
    pub mesh_file: MeshFile,
    /// Use the mesh's own materials.
    pub mesh_use_embedded_materials: bool,
}
ros_type!(Marker, "visualization_msgs", "Marker");

impl Marker {
    /// An arrow along +x of `pose`.
    pub const ARROW: i32 = 0;
    /// A cube.
    pub const CUBE: i32 = 1;
    /// A sphere (ellipsoid by `scale`).
    pub const SPHERE: i32 = 2;
    /// A cylinder along z.
    pub const CYLINDER: i32 = 3;
    /// A polyline through `points`.
    pub const LINE_STRIP: i32 = 4;
    /// Segments between pairs of `points`.
    pub const LINE_LIST: i32 = 5;
    /// One sphere per point.
    pub const SPHERE_LIST: i32 = 7;
    /// Text facing the viewer.
    pub const TEXT_VIEW_FACING: i32 = 9;
    /// Add or replace.
    pub const ADD: i32 = 0;
    /// Delete (ns, id).
    pub const DELETE: i32 = 2;
    /// Delete every marker of the publisher (`ns` empty) or of `ns`.
    pub const DELETEALL: i32 = 3;
}

/// `visualization_msgs/MarkerArray`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MarkerArray {
    /// Markers, applied in order.
    pub markers: Vec<Marker>,
}
ros_type!(MarkerArray, "visualization_msgs", "MarkerArray");
