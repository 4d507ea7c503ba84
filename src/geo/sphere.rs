//! Spherical-Earth helpers (R = 6 371 000 m): the thesis path model of the formation method.

use std::f64::consts::{PI, TAU};

use super::frames::Wgs84;

/// Mean Earth radius used by the spherical formulas, metres.
pub const EARTH_RADIUS: f64 = 6_371_000.0;

/// Longitude normalised into `[-pi, pi]`, radians.
pub fn normalize_lon(lon: f64) -> f64 {
    if (-PI..=PI).contains(&lon) {
        return lon;
    }
    let r = (lon + PI).rem_euclid(TAU) - PI;
    // rem_euclid maps +pi to -pi; keep the sign the caller had at the boundary.
    if r == -PI && lon > 0.0 { PI } else { r }
}

/// Great-circle distance between `a` and `b` on the sphere (haversine), metres.
/// Heights are ignored.
pub fn haversine_distance(a: Wgs84, b: Wgs84) -> f64 {
    let dlat = b.lat - a.lat;
    let dlon = b.lon - a.lon;
    let s1 = (dlat / 2.0).sin();
    let s2 = (dlon / 2.0).sin();
    let h = s1 * s1 + a.lat.cos() * b.lat.cos() * s2 * s2;
    2.0 * EARTH_RADIUS * h.clamp(0.0, 1.0).sqrt().asin()
}

/// Spherical destination point: from `a`, travel `distance_m` metres along the great
/// circle with initial bearing `bearing_rad` (radians clockwise from north). The
/// height of `a` is kept; the longitude is normalised into `[-pi, pi]`.
///
/// This is the formula of the formation method (section 2) for displacing a slave's
/// waypoints by its offset.
pub fn destination(a: Wgs84, bearing_rad: f64, distance_m: f64) -> Wgs84 {
    let delta = distance_m / EARTH_RADIUS;
    let (sd, cd) = delta.sin_cos();
    let (sl, cl) = a.lat.sin_cos();
    let (sb, cb) = bearing_rad.sin_cos();
    let lat = (sl * cd + cl * sd * cb).clamp(-1.0, 1.0).asin();
    let lon = a.lon + (sb * sd * cl).atan2(cd - sl * lat.sin());
    Wgs84 {
        lat,
        lon: normalize_lon(lon),
        height: a.height,
    }
}

/// Initial great-circle bearing from `a` to `b`, radians clockwise from north in
/// `(-pi, pi]`. Undefined (returns 0 or the atan2 limit) when `a == b` or at a pole.
pub fn bearing(a: Wgs84, b: Wgs84) -> f64 {
    let dlon = b.lon - a.lon;
    let y = dlon.sin() * b.lat.cos();
    let x = a.lat.cos() * b.lat.sin() - a.lat.sin() * b.lat.cos() * dlon.cos();
    y.atan2(x)
}
