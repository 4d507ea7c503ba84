//! The team's TF tree (REP 105 / REP 103), as pure frame maths and frame names.
//!
//! ```text
//! map                      ENU, origin = the bridge process's odom origin
//!  ├─ <v>/odom             /tf_static (identity when the odom origin is the map's)
//!  │   └─ <v>/base_link    /tf, at the telemetry rate (= the `odom` message)
//!  └─ formation            /tf_static (the coordinator; ENU at the master's first waypoint)
//! ```
//!
//! Every frame id gets the configured prefix (`""` by default; e.g. `team_a/`
//! gives `team_a/map`, `team_a/lauv_1/odom`).
//!
//! Local ENU frames at two WGS-84 origins differ by a translation *and* a small
//! rotation (their "up" axes point along different ellipsoid normals):
//! [`enu_frame_transform`] gives the exact rigid transform, so a point placed
//! with [`crate::geo::displacement`] from one origin lands, through the
//! transform, where `displacement` from the other origin puts it.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3 as V3};

use crate::geo::{Wgs84, displacement};
use crate::ros::std_types::{Odometry, Point, Quaternion, RosHeader, Vector3};
use crate::ros::viz_types::{Transform, TransformStamped};

/// Frame ids of the tree, with the configured prefix.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct FrameNames {
    /// Prepended to every frame id (e.g. `team_a/`; empty by default).
    pub prefix: String,
}

impl FrameNames {
    /// Names with `prefix`.
    pub fn new(prefix: &str) -> FrameNames {
        FrameNames {
            prefix: prefix.to_owned(),
        }
    }

    /// The team-wide fixed frame, `<prefix>map`.
    pub fn map(&self) -> String {
        format!("{}map", self.prefix)
    }

    /// The coordinator's path frame, `<prefix>formation`.
    pub fn formation(&self) -> String {
        format!("{}formation", self.prefix)
    }

    /// A vehicle's odom frame, `<prefix><v>/odom`.
    pub fn odom(&self, vehicle: &str) -> String {
        format!("{}{vehicle}/odom", self.prefix)
    }

    /// A vehicle's body frame (FLU), `<prefix><v>/base_link`.
    pub fn base_link(&self, vehicle: &str) -> String {
        format!("{}{vehicle}/base_link", self.prefix)
    }

    /// The frame of a vehicle's raw IMC NED offsets, `<prefix><v>/ned`.
    pub fn ned(&self, vehicle: &str) -> String {
        format!("{}{vehicle}/ned", self.prefix)
    }
}

/// Checks a frame prefix: empty, or ROS-name characters ending in `/`.
pub fn check_prefix(prefix: &str) -> Result<(), String> {
    if prefix.is_empty() {
        return Ok(());
    }
    let ok = prefix.len() <= 64
        && prefix.ends_with('/')
        && !prefix.starts_with('/')
        && !prefix.contains("//")
        && prefix
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '/');
    if ok {
        Ok(())
    } else {
        Err(format!(
            "{prefix:?}: a frame prefix is empty or letters, digits, '_' and '/' ending in '/', \
             not starting with '/'"
        ))
    }
}

/// Rows: the east, north and up unit vectors of the ENU frame at `p`, in ECEF
/// (geodetic latitude, as [`displacement`] uses).
fn ecef_to_enu(p: Wgs84) -> Matrix3<f64> {
    let (slat, clat) = p.lat.sin_cos();
    let (slon, clon) = p.lon.sin_cos();
    Matrix3::new(
        -slon,
        clon,
        0.0,
        -slat * clon,
        -slat * slon,
        clat,
        clat * clon,
        clat * slon,
        slat,
    )
}

/// The transform `parent <- child` between the ENU frames at two WGS-84
/// origins (metres, exact): translation = the child's origin in the parent
/// frame, rotation = the child's axes in the parent frame. Identity when the
/// origins are equal.
pub fn enu_frame_transform(parent: Wgs84, child: Wgs84) -> Transform {
    let t = displacement(parent, child).to_enu();
    let r = ecef_to_enu(parent) * ecef_to_enu(child).transpose();
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Transform {
        translation: Vector3 {
            x: t.east,
            y: t.north,
            z: t.up,
        },
        rotation: Quaternion {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        },
    }
}

/// `t` applied to a point of the child frame: the same point in the parent frame.
pub fn transform_point(t: &Transform, p: Point) -> Point {
    let r = &t.rotation;
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(r.w, r.x, r.y, r.z));
    let v = q * V3::new(p.x, p.y, p.z);
    Point {
        x: v.x + t.translation.x,
        y: v.y + t.translation.y,
        z: v.z + t.translation.z,
    }
}

/// The `<v>/odom -> <v>/base_link` transform of an Odometry message: the same
/// stamp, frames and pose (REP 105).
pub fn odom_transform(odom: &Odometry) -> TransformStamped {
    let p = odom.pose.pose.position;
    TransformStamped {
        header: odom.header.clone(),
        child_frame_id: odom.child_frame_id.clone(),
        transform: Transform {
            translation: Vector3 {
                x: p.x,
                y: p.y,
                z: p.z,
            },
            rotation: odom.pose.pose.orientation,
        },
    }
}

/// A static transform `parent <- child` between ENU frames at two origins,
/// stamped `header.stamp`.
pub fn static_transform(
    stamp: crate::ros::std_types::Time,
    parent_frame: &str,
    parent: Wgs84,
    child_frame: &str,
    child: Wgs84,
) -> TransformStamped {
    TransformStamped {
        header: RosHeader {
            stamp,
            frame_id: parent_frame.to_owned(),
        },
        child_frame_id: child_frame.to_owned(),
        transform: enu_frame_transform(parent, child),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::displace;
    use crate::geo::{Ned, offset_ellipsoidal};

    fn enu_point(origin: Wgs84, p: Wgs84) -> Point {
        let e = displacement(origin, p).to_enu();
        Point {
            x: e.east,
            y: e.north,
            z: e.up,
        }
    }

    fn dist(a: Point, b: Point) -> f64 {
        ((a.x - b.x).powi(2) + (a.y - b.y).powi(2) + (a.z - b.z).powi(2)).sqrt()
    }

    #[test]
    fn equal_origins_give_the_identity() {
        let o = Wgs84::from_degrees(41.185, -8.706, 0.0);
        let t = enu_frame_transform(o, o);
        assert_eq!(t.translation, Vector3::default());
        assert!((t.rotation.w.abs() - 1.0).abs() < 1e-15, "{t:?}");
    }

    /// A planned path point in the `formation` frame (ENU at the master's first
    /// waypoint), carried into `map` through the static transform, equals the
    /// same point computed from its latitude/longitude in `map` (< 1 mm, also
    /// kilometres apart; a pure translation would be off by decimetres).
    #[test]
    fn a_path_point_through_the_static_transform_equals_its_lat_lon() {
        let map = Wgs84::from_degrees(41.185, -8.706, 0.0);
        let a = offset_ellipsoidal(map, 1200.0, -2500.0);
        let t = enu_frame_transform(map, a);
        for (n, e) in [(0.0, 0.0), (350.0, 120.0), (-2000.0, 3000.0), (5.0, -7.5)] {
            let wp = offset_ellipsoidal(a, n, e);
            let in_formation = enu_point(a, wp);
            let through_tf = transform_point(&t, in_formation);
            let from_lat_lon = enu_point(map, wp);
            let d = dist(through_tf, from_lat_lon);
            assert!(d < 1e-3, "({n}, {e}): {d} m");
            let naive = Point {
                x: in_formation.x + t.translation.x,
                y: in_formation.y + t.translation.y,
                z: in_formation.z + t.translation.z,
            };
            if n != 0.0 || e != 0.0 {
                assert!(dist(naive, from_lat_lon) > d, "the rotation matters");
            }
        }
    }

    #[test]
    fn a_vehicle_pose_through_map_odom_base_link_equals_its_fix() {
        // A vehicle whose odom origin is not the map's: its base_link origin
        // composed through map <- odom <- base_link lands at its absolute position.
        let map = Wgs84::from_degrees(41.185, -8.706, 0.0);
        let odom_origin = offset_ellipsoidal(map, -300.0, 450.0);
        let vehicle = displace(odom_origin, Ned::new(80.0, -40.0, 0.0));
        let t = enu_frame_transform(map, odom_origin);
        let in_odom = enu_point(odom_origin, vehicle);
        let d = dist(transform_point(&t, in_odom), enu_point(map, vehicle));
        assert!(d < 1e-3, "{d} m");
    }

    #[test]
    fn odom_transform_mirrors_the_message() {
        let mut o = Odometry::default();
        o.header.frame_id = "v/odom".into();
        o.header.stamp.sec = 7;
        o.child_frame_id = "v/base_link".into();
        o.pose.pose.position = Point {
            x: 1.0,
            y: 2.0,
            z: -3.0,
        };
        o.pose.pose.orientation.z = 0.6;
        o.pose.pose.orientation.w = 0.8;
        let t = odom_transform(&o);
        assert_eq!(t.header, o.header);
        assert_eq!(t.child_frame_id, "v/base_link");
        assert_eq!(
            (t.transform.translation.x, t.transform.translation.z),
            (1.0, -3.0)
        );
        assert_eq!(t.transform.rotation, o.pose.pose.orientation);
    }

    #[test]
    fn names_and_prefixes() {
        let n = FrameNames::new("team_a/");
        assert_eq!(n.map(), "team_a/map");
        assert_eq!(n.odom("lauv_1"), "team_a/lauv_1/odom");
        assert_eq!(FrameNames::default().base_link("v"), "v/base_link");
        for ok in ["", "a/", "team_a/sub/"] {
            assert!(check_prefix(ok).is_ok(), "{ok}");
        }
        for bad in ["a", "/a/", "a//", "a b/", "a-b/"] {
            assert!(check_prefix(bad).is_err(), "{bad}");
        }
    }
}
