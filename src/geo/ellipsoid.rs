//! WGS-84 ellipsoid: DUNE's `displace` / `displacement` pair, restated from
//! `docs/imc-protocol.md` section 3.

use super::frames::{Ned, Wgs84};

/// WGS-84 semi-major axis, metres.
const A: f64 = 6_378_137.0;
/// WGS-84 semi-minor axis, metres (the value DUNE uses).
const B: f64 = 6_356_752.314_2;
/// First eccentricity squared (DUNE's constant).
const E2: f64 = 0.006_694_379_990_13;
/// Second eccentricity squared (DUNE's constant).
const EP2: f64 = 0.006_739_496_742_28;

/// Prime-vertical radius of curvature N(lat), metres.
fn prime_vertical_radius(lat: f64) -> f64 {
    let s = lat.sin();
    A / (1.0 - E2 * s * s).sqrt()
}

/// Earth-centred Earth-fixed coordinates `[x, y, z]` of a position, metres.
pub fn ecef(p: Wgs84) -> [f64; 3] {
    let n = prime_vertical_radius(p.lat);
    let (slat, clat) = p.lat.sin_cos();
    let (slon, clon) = p.lon.sin_cos();
    [
        (n + p.height) * clat * clon,
        (n + p.height) * clat * slon,
        ((1.0 - E2) * n + p.height) * slat,
    ]
}

/// ECEF back to geodetic with Bowring's closed form (DUNE's method).
fn from_ecef(x: f64, y: f64, z: f64) -> Wgs84 {
    let p = x.hypot(y);
    let lon = y.atan2(x);
    let theta = (A * z).atan2(p * B);
    let (st, ct) = theta.sin_cos();
    let lat = (z + EP2 * B * st * st * st).atan2(p - E2 * A * ct * ct * ct);
    let height = p / lat.cos() - prime_vertical_radius(lat);
    Wgs84 { lat, lon, height }
}

/// DUNE's `WGS84::displace`: the position reached from `origin` by the local offset
/// `offset` (north, east, down metres), exactly as DUNE computes a vehicle's position
/// from an EstimatedState (reference lat/lon/height plus x/y/z).
///
/// The NED-to-ECEF rotation uses the **geocentric** latitude of the origin, as DUNE
/// does, so the height drifts slightly with the north offset (about +0.33 m per
/// 100 m north at 41 deg N). Returned latitude/longitude in radians, height in metres.
///
/// Near the poles (`cos(lat)` of the result tends to 0) the height loses precision,
/// as in DUNE.
pub fn displace(origin: Wgs84, offset: Ned) -> Wgs84 {
    let [x, y, z] = ecef(origin);
    // Geocentric latitude of the origin: DUNE's rotation latitude.
    let psi = z.atan2(x.hypot(y));
    let (spsi, cpsi) = psi.sin_cos();
    let (slon, clon) = origin.lon.sin_cos();
    let (n, e, d) = (offset.north, offset.east, offset.down);
    let dx = -slon * e - clon * spsi * n - clon * cpsi * d;
    let dy = clon * e - slon * spsi * n - slon * cpsi * d;
    let dz = cpsi * n - spsi * d;
    from_ecef(x + dx, y + dy, z + dz)
}

/// DUNE's `WGS84::displacement`: the NED offset (metres) of `point` seen from
/// `origin`, using the **geodetic** latitude of the origin for the rotation.
///
/// This is not the exact inverse of [`displace`] (which rotates with the geocentric
/// latitude): the two differ by sub-millimetre to centimetre amounts at ranges of
/// up to a few kilometres, as in DUNE.
pub fn displacement(origin: Wgs84, point: Wgs84) -> Ned {
    let [x1, y1, z1] = ecef(origin);
    let [x2, y2, z2] = ecef(point);
    let (ox, oy, oz) = (x2 - x1, y2 - y1, z2 - z1);
    let (slat, clat) = origin.lat.sin_cos();
    let (slon, clon) = origin.lon.sin_cos();
    Ned {
        north: -slat * clon * ox - slat * slon * oy + clat * oz,
        east: -slon * ox + clon * oy,
        down: -clat * clon * ox - clat * slon * oy - slat * oz,
    }
}

/// Horizontal ellipsoidal offset: `origin` moved `north`/`east` metres with
/// [`displace`], keeping the origin's height (used to displace a path on the
/// ellipsoid, the [beyond the thesis] alternative to the spherical destination point).
pub fn offset_ellipsoidal(origin: Wgs84, north: f64, east: f64) -> Wgs84 {
    let mut p = displace(origin, Ned::new(north, east, 0.0));
    p.height = origin.height;
    p
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// The test vector of imc-protocol.md section 11 (DUNE toWGS84 of an EstimatedState).
    #[test]
    fn displace_matches_dune_vector() {
        let origin = Wgs84::from_degrees(41.1850, -8.7062, 0.0);
        let p = displace(origin, Ned::new(100.0, -50.0, 2.0));
        assert!(
            (p.lat_deg() - 41.185_900_488).abs() < 1e-9,
            "{}",
            p.lat_deg()
        );
        assert!(
            (p.lon_deg() - -8.706_795_959).abs() < 1e-9,
            "{}",
            p.lon_deg()
        );
        assert!((p.height - -1.666).abs() < 1e-3, "{}", p.height);
    }

    #[test]
    fn ecef_round_trip_is_exact_to_micrometres() {
        let p = Wgs84::from_degrees(-33.9, 151.2, 42.0);
        let [x, y, z] = ecef(p);
        let q = from_ecef(x, y, z);
        assert!((p.lat - q.lat).abs() < 1e-12);
        assert!((p.lon - q.lon).abs() < 1e-12);
        assert!((p.height - q.height).abs() < 1e-5);
    }

    #[test]
    fn displacement_of_a_displaced_point_is_close_to_the_offset() {
        let origin = Wgs84::from_degrees(41.1850, -8.7062, 0.0);
        let off = Ned::new(100.0, -50.0, 2.0);
        let back = displacement(origin, displace(origin, off));
        // Not an exact inverse (geocentric vs geodetic rotation), but close.
        assert!((back.north - off.north).abs() < 0.01);
        assert!((back.east - off.east).abs() < 0.01);
        assert!((back.down - off.down).abs() < 0.5);
    }
}
