//! Standard navigation types from EstimatedState: `sensor_msgs/NavSatFix` and
//! `nav_msgs/Odometry`.
//!
//! # Frames (REP-103/105)
//!
//! * IMC: position as NED offsets from a reference point, attitude as SNAME Euler
//!   angles (roll `phi`, pitch `theta`, yaw `psi`) of the body frame FRD (x
//!   forward, y right, z down) relative to NED.
//! * ROS `odom`: ENU (x east, y north, z up) with origin at a fixed WGS-84 point
//!   (the bridge's configured `odom_origin`, else the first reference point it
//!   received); the body frame `base_link` is FLU (x forward, y left, z up).
//! * Orientation NED/FRD -> ENU/FLU: roll stays, pitch changes sign, yaw becomes
//!   `pi/2 - psi` (ENU yaw is counter-clockwise from east).
//! * Body velocities FRD -> FLU: (u, -v, -w); body rates: (p, -q, -r).

use crate::geo::{self, Ned, Wgs84};
use crate::imc;
use crate::ros::std_types::{
    Header, NavSatFix, NavSatStatus, Odometry, Point, Pose, PoseWithCovariance, Quaternion, Twist,
    TwistWithCovariance, Vector3,
};

/// Frame ids of the standard messages of one vehicle.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FrameIds {
    /// `Odometry.header.frame_id` (ENU, fixed origin), e.g. `lauv_1/odom`.
    pub odom: String,
    /// `Odometry.child_frame_id` and `NavSatFix.header.frame_id` (FLU body), e.g.
    /// `lauv_1/base_link`.
    pub base_link: String,
}

impl FrameIds {
    /// `<vehicle>/odom` and `<vehicle>/base_link`.
    pub fn for_vehicle(vehicle: &str) -> FrameIds {
        FrameIds {
            odom: format!("{vehicle}/odom"),
            base_link: format!("{vehicle}/base_link"),
        }
    }
}

/// The reference point of an EstimatedState (radians, metres).
pub fn reference(m: &imc::EstimatedState) -> Wgs84 {
    Wgs84::new(m.lat, m.lon, f64::from(m.height))
}

/// The vehicle's absolute position: the message's reference point displaced by its
/// NED offset with DUNE's `WGS84::displace` (radians, metres above the ellipsoid).
pub fn wgs84_position(m: &imc::EstimatedState) -> Wgs84 {
    geo::displace(
        reference(m),
        Ned::new(f64::from(m.x), f64::from(m.y), f64::from(m.z)),
    )
}

/// ENU/FLU orientation quaternion from IMC's NED/FRD Euler angles (radians).
pub fn enu_quaternion_from_ned_euler(phi: f64, theta: f64, psi: f64) -> Quaternion {
    let roll = phi;
    let pitch = -theta;
    let yaw = std::f64::consts::FRAC_PI_2 - psi;
    let (sr, cr) = (roll / 2.0).sin_cos();
    let (sp, cp) = (pitch / 2.0).sin_cos();
    let (sy, cy) = (yaw / 2.0).sin_cos();
    Quaternion {
        w: cr * cp * cy + sr * sp * sy,
        x: sr * cp * cy - cr * sp * sy,
        y: cr * sp * cy + sr * cp * sy,
        z: cr * cp * sy - sr * sp * cy,
    }
}

/// `sensor_msgs/NavSatFix` of the absolute position: degrees, height above the
/// ellipsoid, covariance unknown. `header` carries the IMC stamp and the
/// `base_link` frame.
pub fn nav_sat_fix(m: &imc::EstimatedState, header: Header) -> NavSatFix {
    let p = wgs84_position(m);
    NavSatFix {
        header,
        status: NavSatStatus {
            status: NavSatStatus::STATUS_FIX,
            service: NavSatStatus::SERVICE_GPS,
        },
        latitude: p.lat_deg(),
        longitude: p.lon_deg(),
        altitude: p.height,
        position_covariance: [0.0; 9],
        position_covariance_type: NavSatFix::COVARIANCE_TYPE_UNKNOWN,
    }
}

/// `nav_msgs/Odometry` in ENU relative to `origin`, twist in the FLU body frame.
///
/// When the message's reference point is the origin (the usual case), the
/// position is the message's own NED offset turned into ENU, exactly; after the
/// vehicle moved its reference, it is the offset of the absolute position from
/// the origin (DUNE's `displacement`). Covariances are unknown (zero).
pub fn odometry(
    m: &imc::EstimatedState,
    origin: Wgs84,
    frames: &FrameIds,
    header: Header,
) -> Odometry {
    let ned = if reference(m) == origin {
        Ned::new(f64::from(m.x), f64::from(m.y), f64::from(m.z))
    } else {
        geo::displacement(origin, wgs84_position(m))
    };
    let enu = ned.to_enu();
    Odometry {
        header: Header {
            frame_id: frames.odom.clone(),
            ..header
        },
        child_frame_id: frames.base_link.clone(),
        pose: PoseWithCovariance {
            pose: Pose {
                position: Point {
                    x: enu.east,
                    y: enu.north,
                    z: enu.up,
                },
                orientation: enu_quaternion_from_ned_euler(
                    f64::from(m.phi),
                    f64::from(m.theta),
                    f64::from(m.psi),
                ),
            },
            covariance: [0.0; 36],
        },
        twist: TwistWithCovariance {
            twist: Twist {
                linear: Vector3 {
                    x: f64::from(m.u),
                    y: -f64::from(m.v),
                    z: -f64::from(m.w),
                },
                angular: Vector3 {
                    x: f64::from(m.p),
                    y: -f64::from(m.q),
                    z: -f64::from(m.r),
                },
            },
            covariance: [0.0; 36],
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Quaternion as NQ, Rotation3, UnitQuaternion};

    /// R_ned_frd from SNAME Euler angles (ZYX).
    fn r_ned_frd(phi: f64, theta: f64, psi: f64) -> Matrix3<f64> {
        *Rotation3::from_euler_angles(phi, theta, psi).matrix()
    }

    #[test]
    fn orientation_matches_the_frame_change_matrices() {
        let ned_to_enu = Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0);
        let frd_to_flu = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
        for &(phi, theta, psi) in &[
            (0.0, 0.0, 0.0),
            (0.1, -0.2, 1.0),
            (-0.5, 0.3, -2.5),
            (0.0, 0.0, 3.1),
            (0.7, 1.2, -0.1),
        ] {
            let want = ned_to_enu * r_ned_frd(phi, theta, psi) * frd_to_flu;
            let q = enu_quaternion_from_ned_euler(phi, theta, psi);
            let got = UnitQuaternion::from_quaternion(NQ::new(q.w, q.x, q.y, q.z));
            let diff = (got.to_rotation_matrix().matrix() - want).abs().max();
            assert!(diff < 1e-12, "({phi}, {theta}, {psi}): {diff}");
            assert!((q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn heading_north_is_enu_yaw_90_degrees() {
        let q = enu_quaternion_from_ned_euler(0.0, 0.0, 0.0);
        let s = std::f64::consts::FRAC_1_SQRT_2;
        assert!((q.w - s).abs() < 1e-12 && (q.z - s).abs() < 1e-12);
    }

    fn state() -> imc::EstimatedState {
        imc::EstimatedState {
            lat: 0.7188,
            lon: -0.1519,
            height: 1.0,
            x: 10.0,
            y: 20.0,
            z: 3.0,
            u: 1.0,
            v: 0.5,
            w: 0.25,
            p: 0.1,
            q: 0.2,
            r: 0.3,
            ..Default::default()
        }
    }

    #[test]
    fn odometry_is_enu_flu() {
        let m = state();
        let o = odometry(
            &m,
            reference(&m),
            &FrameIds::for_vehicle("v"),
            Header::default(),
        );
        assert_eq!(o.header.frame_id, "v/odom");
        assert_eq!(o.child_frame_id, "v/base_link");
        let p = o.pose.pose.position;
        assert_eq!((p.x, p.y, p.z), (20.0, 10.0, -3.0));
        let t = o.twist.twist;
        assert_eq!((t.linear.x, t.linear.y, t.linear.z), (1.0, -0.5, -0.25));
        assert!((t.angular.y + 0.2).abs() < 1e-7 && (t.angular.z + 0.3).abs() < 1e-7);
    }

    #[test]
    fn odometry_after_a_reference_change_keeps_the_origin() {
        let m = state();
        let origin = reference(&m);
        // The vehicle moved its reference to its current position and reset x/y.
        let abs = wgs84_position(&m);
        let moved = imc::EstimatedState {
            lat: abs.lat,
            lon: abs.lon,
            height: abs.height as f32,
            x: 0.0,
            y: 0.0,
            z: 0.0,
            ..m.clone()
        };
        let o = odometry(
            &moved,
            origin,
            &FrameIds::for_vehicle("v"),
            Header::default(),
        );
        let p = o.pose.pose.position;
        assert!(
            (p.x - 20.0).abs() < 0.01 && (p.y - 10.0).abs() < 0.01,
            "{p:?}"
        );
    }

    #[test]
    fn fix_is_in_degrees() {
        let m = state();
        let f = nav_sat_fix(&m, Header::default());
        let p = wgs84_position(&m);
        assert_eq!(
            (f.latitude, f.longitude, f.altitude),
            (p.lat_deg(), p.lon_deg(), p.height)
        );
        assert!((f.latitude - 0.7188_f64.to_degrees()).abs() < 0.001);
    }
}
