//! Path geometry of the formation method: legs parametrised linearly in latitude and
//! longitude (`P(t) = A + t (B - A)`, method section 2), path length (haversine), the
//! lead-in point and the closest point of a path (for geometric progress).

use super::frames::Wgs84;
use super::sphere::{EARTH_RADIUS, haversine_distance, normalize_lon};

/// Point at parameter `t` of the leg `a -> b`, linear in latitude and longitude (the
/// longitude difference is taken the short way round, so legs may cross the dateline).
/// `t = 0` is `a`, `t = 1` is `b`; the height is interpolated the same way.
pub fn interpolate(a: Wgs84, b: Wgs84, t: f64) -> Wgs84 {
    let dlon = normalize_lon(b.lon - a.lon);
    Wgs84 {
        lat: a.lat + t * (b.lat - a.lat),
        lon: normalize_lon(a.lon + t * dlon),
        height: a.height + t * (b.height - a.height),
    }
}

/// The lead-in point `X`, `distance_m` metres (the method uses 20 m) before the first
/// waypoint `a` on the line `b -> a` extended past `a`:
/// `X = A - alpha (B - A)` with `alpha = distance_m / haversine(A, B)`.
///
/// Returns `a` itself when `a` and `b` coincide (validation rejects such legs).
pub fn lead_in_point(a: Wgs84, b: Wgs84, distance_m: f64) -> Wgs84 {
    let l = haversine_distance(a, b);
    if l <= 0.0 {
        return a;
    }
    interpolate(a, b, -distance_m / l)
}

/// Total length of the polyline through `waypoints`, metres (sum of haversine leg
/// lengths); 0 for fewer than two points.
pub fn path_length(waypoints: &[Wgs84]) -> f64 {
    waypoints
        .windows(2)
        .map(|w| haversine_distance(w[0], w[1]))
        .sum()
}

/// The point of a [`WaypointPath`] closest to a query position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosestPoint {
    /// Index of the leg (leg `k` goes from waypoint `k` to waypoint `k + 1`).
    pub leg: usize,
    /// Parameter along that leg, in `[0, 1]`.
    pub t: f64,
    /// The closest point itself.
    pub point: Wgs84,
    /// Haversine distance from the query position to `point`, metres.
    pub distance: f64,
    /// Arc length along the path from its first waypoint to `point`, metres.
    pub arc_length: f64,
}

/// A polyline of WGS-84 waypoints with its cumulative arc lengths precomputed, so
/// that closest-point queries allocate nothing.
#[derive(Debug, Clone, PartialEq)]
pub struct WaypointPath {
    waypoints: Vec<Wgs84>,
    /// `cumulative[k]` = arc length from waypoint 0 to waypoint k, metres.
    cumulative: Vec<f64>,
}

impl WaypointPath {
    /// Path through `waypoints` (kept in order).
    pub fn new(waypoints: Vec<Wgs84>) -> Self {
        let mut cumulative = Vec::with_capacity(waypoints.len());
        let mut acc = 0.0;
        for (i, w) in waypoints.iter().enumerate() {
            if let Some(prev) = i.checked_sub(1).and_then(|j| waypoints.get(j)) {
                acc += haversine_distance(*prev, *w);
            }
            cumulative.push(acc);
        }
        Self {
            waypoints,
            cumulative,
        }
    }

    /// The waypoints.
    pub fn waypoints(&self) -> &[Wgs84] {
        &self.waypoints
    }

    /// Total length, metres.
    pub fn length(&self) -> f64 {
        self.cumulative.last().copied().unwrap_or(0.0)
    }

    /// Arc length from the first waypoint to waypoint `k`, metres (`None` past the end).
    pub fn arc_length_at_waypoint(&self, k: usize) -> Option<f64> {
        self.cumulative.get(k).copied()
    }

    /// The closest point of the path to `p`: each leg is projected on a local
    /// tangent plane centred on its start (exact enough for legs of a few km), the
    /// nearest leg point wins (the first one on ties). `None` for an empty path.
    pub fn closest_point(&self, p: Wgs84) -> Option<ClosestPoint> {
        let first = *self.waypoints.first()?;
        let mut best = ClosestPoint {
            leg: 0,
            t: 0.0,
            point: first,
            distance: haversine_distance(p, first),
            arc_length: 0.0,
        };
        for (k, w) in self.waypoints.windows(2).enumerate() {
            let (a, b) = (w[0], w[1]);
            let t = project_on_leg(a, b, p);
            let point = interpolate(a, b, t);
            let distance = haversine_distance(p, point);
            if distance < best.distance {
                let start = self.cumulative.get(k).copied().unwrap_or(0.0);
                let end = self.cumulative.get(k + 1).copied().unwrap_or(start);
                best = ClosestPoint {
                    leg: k,
                    t,
                    point,
                    distance,
                    arc_length: start + t * (end - start),
                };
            }
        }
        Some(best)
    }

    /// Geometric progress of a vehicle at `p`: arc length of the closest point of
    /// the path divided by the path length, in `[0, 1]` (0 for a zero-length path).
    pub fn progress(&self, p: Wgs84) -> f64 {
        let len = self.length();
        match self.closest_point(p) {
            Some(c) if len > 0.0 => (c.arc_length / len).clamp(0.0, 1.0),
            _ => 0.0,
        }
    }
}

/// Parameter in `[0, 1]` of the orthogonal projection of `p` on the leg `a -> b`,
/// computed on the tangent plane at `a` (x east, y north, metres).
fn project_on_leg(a: Wgs84, b: Wgs84, p: Wgs84) -> f64 {
    let c = a.lat.cos();
    let bx = normalize_lon(b.lon - a.lon) * c * EARTH_RADIUS;
    let by = (b.lat - a.lat) * EARTH_RADIUS;
    let px = normalize_lon(p.lon - a.lon) * c * EARTH_RADIUS;
    let py = (p.lat - a.lat) * EARTH_RADIUS;
    let len2 = bx * bx + by * by;
    if len2 <= 0.0 {
        return 0.0;
    }
    ((px * bx + py * by) / len2).clamp(0.0, 1.0)
}
