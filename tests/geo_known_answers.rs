//! Known-answer, dateline and pole tests of `geo`.
#![allow(clippy::unwrap_used)]

use std::f64::consts::{FRAC_PI_2, PI};

use imc_ros2::geo::{
    EARTH_RADIUS, Enu, Ned, WaypointPath, Wgs84, bearing, destination, displace, displacement,
    haversine_distance, interpolate, lead_in_point, normalize_lon, offset_ellipsoidal, path_length,
};

const ONE_DEG_M: f64 = EARTH_RADIUS * PI / 180.0;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn dune_displace_vector_from_imc_protocol_section_11() {
    let origin = Wgs84::from_degrees(41.1850, -8.7062, 0.0);
    let p = displace(origin, Ned::new(100.0, -50.0, 2.0));
    assert!(close(p.lat_deg(), 41.185_900_488, 5e-10), "{}", p.lat_deg());
    assert!(close(p.lon_deg(), -8.706_795_959, 5e-10), "{}", p.lon_deg());
    assert!(close(p.height, -1.666, 5e-4), "{}", p.height);
}

#[test]
fn dune_displace_height_drifts_with_north_offset_as_documented() {
    // Geocentric rotation latitude: about +0.33 m of height per 100 m north at 41 N.
    let origin = Wgs84::from_degrees(41.1850, -8.7062, 0.0);
    let p = displace(origin, Ned::new(100.0, 0.0, 0.0));
    assert!(close(p.height, 0.33, 0.03), "{}", p.height);
}

#[test]
fn displacement_is_geodetic_and_exact_for_pure_vertical() {
    let origin = Wgs84::from_degrees(41.1850, -8.7062, 10.0);
    let up = Wgs84::from_degrees(41.1850, -8.7062, 30.0);
    let d = displacement(origin, up);
    assert!(close(d.down, -20.0, 1e-6));
    assert!(close(d.north, 0.0, 1e-6) && close(d.east, 0.0, 1e-6));
}

#[test]
fn haversine_one_degree_on_the_equator() {
    let a = Wgs84::from_degrees(0.0, 0.0, 0.0);
    let b = Wgs84::from_degrees(0.0, 1.0, 0.0);
    assert!(close(haversine_distance(a, b), ONE_DEG_M, 1e-6));
    assert!(close(ONE_DEG_M, 111_194.93, 0.01));
}

#[test]
fn haversine_lands_end_to_john_o_groats() {
    // Classic textbook pair: 968.9 km, initial bearing 009 deg 07 min.
    let a = Wgs84::from_degrees(50.0664, -5.7147, 0.0);
    let b = Wgs84::from_degrees(58.6439, -3.0700, 0.0);
    assert!(close(haversine_distance(a, b) / 1000.0, 968.9, 0.1));
    let brg = bearing(a, b).to_degrees();
    assert!(close(brg, 9.0 + 7.0 / 60.0, 0.02), "{brg}");
}

#[test]
fn bearings_of_the_cardinal_directions() {
    let o = Wgs84::from_degrees(0.0, 0.0, 0.0);
    let n = Wgs84::from_degrees(0.01, 0.0, 0.0);
    let e = Wgs84::from_degrees(0.0, 0.01, 0.0);
    let s = Wgs84::from_degrees(-0.01, 0.0, 0.0);
    let w = Wgs84::from_degrees(0.0, -0.01, 0.0);
    assert!(close(bearing(o, n), 0.0, 1e-12));
    assert!(close(bearing(o, e), FRAC_PI_2, 1e-9));
    assert!(close(bearing(o, s).abs(), PI, 1e-9));
    assert!(close(bearing(o, w), -FRAC_PI_2, 1e-9));
}

#[test]
fn destination_one_degree_east_on_the_equator() {
    let a = Wgs84::from_degrees(0.0, 0.0, 5.0);
    let p = destination(a, FRAC_PI_2, ONE_DEG_M);
    assert!(close(p.lat_deg(), 0.0, 1e-9));
    assert!(close(p.lon_deg(), 1.0, 1e-9));
    assert_eq!(p.height, 5.0);
}

#[test]
fn dateline_distance_destination_and_bearing() {
    let a = Wgs84::from_degrees(0.0, 179.5, 0.0);
    let b = Wgs84::from_degrees(0.0, -179.5, 0.0);
    assert!(close(haversine_distance(a, b), ONE_DEG_M, 1e-6));
    assert!(close(bearing(a, b), FRAC_PI_2, 1e-9));
    let p = destination(a, FRAC_PI_2, ONE_DEG_M);
    assert!(close(p.lon_deg(), -179.5, 1e-9), "{}", p.lon_deg());
    assert!(p.is_valid());
    // Leg interpolation goes the short way across the dateline.
    let mid = interpolate(a, b, 0.5);
    assert!(close(mid.lon.abs(), PI, 1e-12));
    assert!(close(normalize_lon(3.0 * PI), PI, 1e-12));
    assert!(close(normalize_lon(-3.5 * PI), 0.5 * PI, 1e-12));
}

#[test]
fn pole_cases() {
    let pole = Wgs84::from_degrees(90.0, 0.0, 0.0);
    let eq = Wgs84::from_degrees(0.0, 40.0, 0.0);
    assert!(close(
        haversine_distance(pole, eq),
        EARTH_RADIUS * FRAC_PI_2,
        1e-6
    ));
    // From the north pole every direction is south; bearing PI reaches lon 0.
    let p = destination(pole, PI, EARTH_RADIUS * FRAC_PI_2);
    assert!(close(p.lat_deg(), 0.0, 1e-9));
    // Crossing the pole: 2 degrees north from 89 N on meridian 0 arrives at 89 N, lon 180.
    let q = destination(Wgs84::from_degrees(89.0, 0.0, 0.0), 0.0, 2.0 * ONE_DEG_M);
    assert!(close(q.lat_deg(), 89.0, 1e-9), "{}", q.lat_deg());
    assert!(close(q.lon_deg().abs(), 180.0, 1e-9), "{}", q.lon_deg());
    // DUNE's displace stays finite near the pole.
    let r = displace(
        Wgs84::from_degrees(89.999, 10.0, 0.0),
        Ned::new(50.0, 50.0, 0.0),
    );
    assert!(r.lat.is_finite() && r.lon.is_finite());
    assert!(r.lat_deg() <= 90.0);
}

#[test]
fn validated_construction_names_the_bad_field() {
    assert!(Wgs84::try_from_degrees(41.0, -8.0, 0.0).is_ok());
    assert!(Wgs84::try_from_degrees(90.5, 0.0, 0.0).is_err());
    assert!(Wgs84::try_from_degrees(f64::NAN, 0.0, 0.0).is_err());
    assert!(Wgs84::try_from_degrees(0.0, 180.5, 0.0).is_err());
    assert!(Wgs84::try_from_degrees(0.0, 0.0, f64::INFINITY).is_err());
    let msg = Wgs84::try_from_degrees(0.0, 200.0, 0.0)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("longitude"), "{msg}");
}

#[test]
fn ned_enu_conversions() {
    let n = Ned::new(1.0, 2.0, 3.0);
    let e: Enu = n.into();
    assert_eq!(e, Enu::new(2.0, 1.0, -3.0));
    assert_eq!(Ned::from(e), n);
    assert!(close(Ned::new(3.0, 4.0, 9.0).horizontal_norm(), 5.0, 1e-12));
}

#[test]
fn spherical_and_ellipsoidal_offsets_agree_to_centimetres_at_formation_ranges() {
    // Method section 2: both displacement models are offered and agree closely.
    let m = Wgs84::from_degrees(41.1850, -8.7062, 0.0);
    for (east, north) in [(20.0, -20.0), (-20.0, -20.0), (50.0, 0.0), (20.0, 20.0)] {
        let d: f64 = f64::hypot(east, north);
        let s = destination(m, f64::atan2(east, north), d);
        let e = offset_ellipsoidal(m, north, east);
        let gap = haversine_distance(s, e);
        assert!(gap < 0.003 * d, "({east}, {north}): {gap} m");
        assert!(gap < 0.15, "({east}, {north}): {gap} m");
    }
}

#[test]
fn lead_in_point_is_20_m_before_a_on_the_extended_leg() {
    let a = Wgs84::from_degrees(41.1850, -8.7062, 0.0);
    let b = destination(a, 0.7, 300.0);
    let x = lead_in_point(a, b, 20.0);
    assert!(close(haversine_distance(x, a), 20.0, 0.05));
    assert!(close(haversine_distance(x, b), 320.0, 0.05));
    assert!(close(bearing(x, a), bearing(a, b), 1e-3));
    // Degenerate leg: X = A.
    assert_eq!(lead_in_point(a, a, 20.0), a);
}

#[test]
fn path_length_and_closest_point() {
    let a = Wgs84::from_degrees(41.1850, -8.7062, 0.0);
    let b = destination(a, 0.0, 200.0);
    let c = destination(b, FRAC_PI_2, 100.0);
    let wps = vec![a, b, c];
    assert!(close(path_length(&wps), 300.0, 0.01));
    let path = WaypointPath::new(wps);
    assert!(close(path.length(), 300.0, 0.01));
    assert!(close(path.arc_length_at_waypoint(1).unwrap(), 200.0, 0.01));
    assert!(path.arc_length_at_waypoint(3).is_none());

    // 10 m west of the first leg's midpoint.
    let q = destination(destination(a, 0.0, 100.0), -FRAC_PI_2, 10.0);
    let cp = path.closest_point(q).unwrap();
    assert_eq!(cp.leg, 0);
    assert!(close(cp.t, 0.5, 1e-3));
    assert!(close(cp.distance, 10.0, 0.01));
    assert!(close(cp.arc_length, 100.0, 0.1));
    assert!(close(path.progress(q), 1.0 / 3.0, 1e-3));

    // On the second leg, 50 m along it, 5 m north.
    let r = destination(destination(b, FRAC_PI_2, 50.0), 0.0, 5.0);
    let cp = path.closest_point(r).unwrap();
    assert_eq!(cp.leg, 1);
    assert!(close(cp.arc_length, 250.0, 0.1));
    // Before the start and past the end clamp to 0 and 1.
    assert_eq!(path.progress(destination(a, PI, 50.0)), 0.0);
    assert!(close(
        path.progress(destination(c, FRAC_PI_2, 50.0)),
        1.0,
        1e-12
    ));
    assert!(WaypointPath::new(vec![]).closest_point(a).is_none());
}
