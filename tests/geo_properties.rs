//! Round-trip property tests of `geo`.
#![allow(clippy::unwrap_used)]

use imc_ros2::geo::{
    Ned, WaypointPath, Wgs84, bearing, destination, displace, displacement, haversine_distance,
};
use proptest::prelude::*;

fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d)
}

proptest! {
    #[test]
    fn destination_then_distance_and_bearing(
        lat in -80.0f64..80.0, lon in -180.0f64..180.0,
        brg in -3.1f64..3.1, d in 1.0f64..100_000.0,
    ) {
        let a = Wgs84::from_degrees(lat, lon, 0.0);
        let b = destination(a, brg, d);
        prop_assert!(b.is_valid());
        prop_assert!((haversine_distance(a, b) - d).abs() < 1e-6 * d + 1e-6);
        prop_assert!(angle_diff(bearing(a, b), brg) < 1e-6);
    }

    #[test]
    fn displace_then_displacement_is_close_horizontally(
        lat in -85.0f64..85.0, lon in -180.0f64..180.0, h in -100.0f64..100.0,
        n in -2000.0f64..2000.0, e in -2000.0f64..2000.0, dn in -100.0f64..100.0,
    ) {
        let origin = Wgs84::from_degrees(lat, lon, h);
        let p = displace(origin, Ned::new(n, e, dn));
        prop_assert!(p.is_valid());
        let back = displacement(origin, p);
        // Geocentric vs geodetic rotation: horizontal error stays at the cm level
        // at these ranges (imc-protocol.md section 3), plus the tilt of "down"
        // (at most ~0.19 deg) applied to the vertical offset.
        let tol = 0.05 + 0.0035 * dn.abs();
        prop_assert!((back.north - n).abs() < tol, "north {} vs {}", back.north, n);
        prop_assert!((back.east - e).abs() < tol, "east {} vs {}", back.east, e);
    }

    #[test]
    fn degrees_and_frames_round_trip(
        lat in -90.0f64..90.0, lon in -180.0f64..180.0,
        n in -1e4f64..1e4, e in -1e4f64..1e4, d in -1e4f64..1e4,
    ) {
        let p = Wgs84::try_from_degrees(lat, lon, 0.0).unwrap();
        prop_assert!((p.lat_deg() - lat).abs() < 1e-12 && (p.lon_deg() - lon).abs() < 1e-12);
        let ned = Ned::new(n, e, d);
        prop_assert_eq!(ned.to_enu().to_ned(), ned);
    }

    #[test]
    fn progress_is_within_0_1_and_monotonic_along_a_straight_path(
        lat in -60.0f64..60.0, lon in -179.0f64..179.0, brg in -3.1f64..3.1,
        s1 in 0.0f64..1000.0, s2 in 0.0f64..1000.0,
    ) {
        let a = Wgs84::from_degrees(lat, lon, 0.0);
        let b = destination(a, brg, 1000.0);
        let path = WaypointPath::new(vec![a, b]);
        let p1 = path.progress(destination(a, brg, s1));
        let p2 = path.progress(destination(a, brg, s2));
        prop_assert!((0.0..=1.0).contains(&p1));
        prop_assert!((p1 - s1 / 1000.0).abs() < 1e-3);
        if s1 < s2 { prop_assert!(p1 <= p2 + 1e-9); }
    }
}
