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
//!
//! # Honest fix status and covariance
//!
//! * Covariance: from the vehicle's NavigationUncertainty (IMC 354, variances of
//!   the same navigation filter) of about the same time ([`NavQuality::uncertainty`]):
//!   NavSatFix gets the ENU diagonal (east = `y`, north = `x`, up = `z`) with
//!   `COVARIANCE_TYPE_DIAGONAL_KNOWN`, Odometry the diagonals of its pose (x, y,
//!   z, roll, pitch, yaw) and twist (u, v, w, p, q, r) covariances. Without one
//!   (or with a negative or non-finite variance): `COVARIANCE_TYPE_UNKNOWN` and
//!   zero matrices (ROS's "unknown").
//! * Status: `STATUS_FIX` (`STATUS_GBAS_FIX` for a differential fix) only while
//!   the position rests on a GNSS fix ([`NavQuality::gnss`]: the vehicle's last
//!   GpsFix is recent, has a valid position, is a receiver's fix and the vehicle
//!   is at the surface); else `STATUS_NO_FIX`: the position is the vehicle's
//!   dead-reckoned estimate (submerged, or no GNSS heard), still its best one.

use crate::geo::{self, Ned, Wgs84};
use crate::imc;
use crate::ros::std_types::{
    NavSatFix, NavSatStatus, Odometry, Point, Pose, PoseWithCovariance, Quaternion, RosHeader,
    Twist, TwistWithCovariance, Vector3,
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
        Self::named(&crate::ros::tf::FrameNames::default(), vehicle)
    }

    /// The frames of `vehicle` with the prefix of `names`.
    pub fn named(names: &crate::ros::tf::FrameNames, vehicle: &str) -> FrameIds {
        FrameIds {
            odom: names.odom(vehicle),
            base_link: names.base_link(vehicle),
        }
    }
}

/// Kind of GNSS fix behind a position.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GnssFix {
    /// A receiver's own fix (also a simulated receiver's).
    Standalone,
    /// A differentially corrected fix (ground-based augmentation).
    Differential,
}

/// What the bridge knows about the quality of one EstimatedState.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NavQuality {
    /// Variances of the same navigation estimate, when the vehicle sends them.
    pub uncertainty: Option<imc::NavigationUncertainty>,
    /// The position rests on a GNSS fix now; `None`: dead-reckoned.
    pub gnss: Option<GnssFix>,
}

/// Deepest depth at which a GNSS fix still counts (DUNE's GPS simulator stops
/// giving valid fixes below 0.2 m), m.
pub const GNSS_MAX_DEPTH_M: f32 = 0.5;

impl NavQuality {
    /// The GNSS state from the vehicle's last GpsFix (`None`: none heard, or
    /// older than the caller's window) and the state's depth: a valid position
    /// from a receiver, at the surface.
    pub fn gnss_from(last: Option<&imc::GpsFix>, depth_m: f32) -> Option<GnssFix> {
        let g = last?;
        if !g.validity.contains(imc::GpsFixValidity::VALID_POS) || depth_m > GNSS_MAX_DEPTH_M {
            return None;
        }
        match g.r#type {
            imc::GpsFixType::DIFFERENTIAL => Some(GnssFix::Differential),
            imc::GpsFixType::STANDALONE | imc::GpsFixType::SIMULATION => Some(GnssFix::Standalone),
            // DEAD_RECKONING and MANUAL_INPUT (a position typed in) are no fix.
            _ => None,
        }
    }

    /// The variances as usable numbers (all finite and >= 0), else `None`.
    fn variances(&self) -> Option<[f64; 12]> {
        let u = self.uncertainty.as_ref()?;
        let v = [
            u.x, u.y, u.z, u.phi, u.theta, u.psi, u.u, u.v, u.w, u.p, u.q, u.r,
        ]
        .map(f64::from);
        v.iter().all(|x| x.is_finite() && *x >= 0.0).then_some(v)
    }
}

/// A 6x6 row-major matrix with `d` on its diagonal.
fn diagonal6(d: [f64; 6]) -> [f64; 36] {
    let mut m = [0.0; 36];
    for (i, v) in d.into_iter().enumerate() {
        m[i * 7] = v;
    }
    m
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
/// ellipsoid, status and covariance from `quality` (see the module docs).
/// `header` carries the IMC stamp and the `base_link` frame.
pub fn nav_sat_fix(m: &imc::EstimatedState, header: RosHeader, quality: &NavQuality) -> NavSatFix {
    let p = wgs84_position(m);
    let status = match quality.gnss {
        Some(GnssFix::Standalone) => NavSatStatus::STATUS_FIX,
        Some(GnssFix::Differential) => NavSatStatus::STATUS_GBAS_FIX,
        None => NavSatStatus::STATUS_NO_FIX,
    };
    let (position_covariance, position_covariance_type) = match quality.variances() {
        Some(v) => (
            [v[1], 0.0, 0.0, 0.0, v[0], 0.0, 0.0, 0.0, v[2]],
            NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN,
        ),
        None => ([0.0; 9], NavSatFix::COVARIANCE_TYPE_UNKNOWN),
    };
    NavSatFix {
        header,
        status: NavSatStatus {
            status,
            service: NavSatStatus::SERVICE_GPS,
        },
        latitude: p.lat_deg(),
        longitude: p.lon_deg(),
        altitude: p.height,
        position_covariance,
        position_covariance_type,
    }
}

/// `nav_msgs/Odometry` in ENU relative to `origin`, twist in the FLU body frame.
///
/// When the message's reference point is the origin (the usual case), the
/// position is the message's own NED offset turned into ENU, exactly; after the
/// vehicle moved its reference, it is the offset of the absolute position from
/// the origin (DUNE's `displacement`). Covariances from `quality` (zero when
/// unknown).
pub fn odometry(
    m: &imc::EstimatedState,
    origin: Wgs84,
    frames: &FrameIds,
    header: RosHeader,
    quality: &NavQuality,
) -> Odometry {
    let (pose_cov, twist_cov) = match quality.variances() {
        Some(v) => (
            diagonal6([v[1], v[0], v[2], v[3], v[4], v[5]]),
            diagonal6([v[6], v[7], v[8], v[9], v[10], v[11]]),
        ),
        None => ([0.0; 36], [0.0; 36]),
    };
    let ned = if reference(m) == origin {
        Ned::new(f64::from(m.x), f64::from(m.y), f64::from(m.z))
    } else {
        geo::displacement(origin, wgs84_position(m))
    };
    let enu = ned.to_enu();
    Odometry {
        header: RosHeader {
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
            covariance: pose_cov,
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
            covariance: twist_cov,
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
            RosHeader::default(),
            &NavQuality::default(),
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
            RosHeader::default(),
            &NavQuality::default(),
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
        let f = nav_sat_fix(&m, RosHeader::default(), &NavQuality::default());
        let p = wgs84_position(&m);
        assert_eq!(
            (f.latitude, f.longitude, f.altitude),
            (p.lat_deg(), p.lon_deg(), p.height)
        );
        assert!((f.latitude - 0.7188_f64.to_degrees()).abs() < 0.001);
    }

    fn uncertainty() -> imc::NavigationUncertainty {
        imc::NavigationUncertainty {
            x: 4.0,
            y: 9.0,
            z: 0.25,
            phi: 0.01,
            theta: 0.02,
            psi: 0.03,
            p: 0.1,
            q: 0.2,
            r: 0.3,
            u: 1.0,
            v: 2.0,
            w: 3.0,
            bias_psi: 0.0,
            bias_r: 0.0,
        }
    }

    #[test]
    fn without_uncertainty_or_gnss_the_fix_says_so() {
        let f = nav_sat_fix(&state(), RosHeader::default(), &NavQuality::default());
        assert_eq!(
            f.position_covariance_type,
            NavSatFix::COVARIANCE_TYPE_UNKNOWN
        );
        assert_eq!(f.position_covariance, [0.0; 9]);
        assert_eq!(f.status.status, NavSatStatus::STATUS_NO_FIX);
    }

    #[test]
    fn navigation_uncertainty_gives_the_enu_diagonal() {
        let q = NavQuality {
            uncertainty: Some(uncertainty()),
            gnss: Some(GnssFix::Standalone),
        };
        let f = nav_sat_fix(&state(), RosHeader::default(), &q);
        assert_eq!(
            f.position_covariance_type,
            NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN
        );
        assert_eq!(
            f.position_covariance,
            [9.0, 0.0, 0.0, 0.0, 4.0, 0.0, 0.0, 0.0, 0.25]
        );
        assert_eq!(f.status.status, NavSatStatus::STATUS_FIX);
        let o = odometry(
            &state(),
            reference(&state()),
            &FrameIds::for_vehicle("v"),
            RosHeader::default(),
            &q,
        );
        let c = o.pose.covariance;
        assert_eq!(
            (c[0], c[7], c[14], c[35]),
            (9.0, 4.0, 0.25, 0.03_f32 as f64)
        );
        assert_eq!(c.iter().filter(|v| **v != 0.0).count(), 6);
        let t = o.twist.covariance;
        assert_eq!((t[0], t[7], t[14], t[21]), (1.0, 2.0, 3.0, 0.1_f32 as f64));
        // A negative variance is not a known covariance.
        let mut bad = uncertainty();
        bad.y = -1.0;
        let q = NavQuality {
            uncertainty: Some(bad),
            gnss: None,
        };
        let f = nav_sat_fix(&state(), RosHeader::default(), &q);
        assert_eq!(
            f.position_covariance_type,
            NavSatFix::COVARIANCE_TYPE_UNKNOWN
        );
    }

    #[test]
    fn gnss_needs_a_valid_receiver_fix_at_the_surface() {
        let fix = |validity, r#type| imc::GpsFix {
            validity,
            r#type,
            ..Default::default()
        };
        let pos = imc::GpsFixValidity::VALID_POS;
        let ok = fix(pos, imc::GpsFixType::STANDALONE);
        assert_eq!(
            NavQuality::gnss_from(Some(&ok), 0.0),
            Some(GnssFix::Standalone)
        );
        assert_eq!(NavQuality::gnss_from(Some(&ok), 3.0), None, "submerged");
        assert_eq!(NavQuality::gnss_from(None, 0.0), None);
        let no_pos = fix(imc::GpsFixValidity::VALID_TIME, imc::GpsFixType::STANDALONE);
        assert_eq!(NavQuality::gnss_from(Some(&no_pos), 0.0), None);
        let manual = fix(pos, imc::GpsFixType::MANUAL_INPUT);
        assert_eq!(NavQuality::gnss_from(Some(&manual), 0.0), None);
        let dgps = fix(pos, imc::GpsFixType::DIFFERENTIAL);
        assert_eq!(
            NavQuality::gnss_from(Some(&dgps), 0.0),
            Some(GnssFix::Differential)
        );
        let q = NavQuality {
            uncertainty: None,
            gnss: Some(GnssFix::Differential),
        };
        let f = nav_sat_fix(&state(), RosHeader::default(), &q);
        assert_eq!(f.status.status, NavSatStatus::STATUS_GBAS_FIX);
    }
}
