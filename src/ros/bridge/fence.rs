//! Geofence and envelope of a vehicle: where it may go (an operating area, a
//! circle or a polygon in latitude/longitude) and how far a new plan may start
//! from where the vehicle is. Pure: the config is checked once
//! ([`FenceConfig::resolve`]) into a [`Fence`], which answers the questions of
//! the request path ([`check_plan_fence`]) and of the telemetry path
//! ([`BreachMonitor`]).
//!
//! # Geometry
//!
//! The area is projected once onto the local tangent plane (north/east metres,
//! WGS-84 [`displacement`]) at its first vertex or centre; every point is
//! projected the same way. An area may reach at most [`MAX_AREA_EXTENT_M`] from
//! that origin, where the plane's error stays below metres; a point farther than
//! twice that (great-circle) is outside without projecting it (the projection
//! folds over beyond a quarter of the globe). Polygons are simple (no edge
//! crosses another), at least 3 and at most [`MAX_VERTICES`] vertices, in any
//! winding order.
//!
//! # Rules
//!
//! * Every maneuver's position is inside the area, with its whole circle for a
//!   Loiter or StationKeeping (radius, plus the length of a racetrack or
//!   figure-eight), and every transition between two maneuvers is a straight leg
//!   that stays inside (a non-convex polygon can be left between two inside
//!   waypoints). The leg from the vehicle to the first maneuver is checked too
//!   while the vehicle is inside (a vehicle outside must be allowed a plan back).
//! * A START of a stored plan (no plan in the request) cannot be checked and is
//!   refused while an area is configured.
//! * The first maneuver is at most `max_first_waypoint_distance_m` from the
//!   vehicle's last position; without a position the plan is refused.

use serde::Deserialize;

use crate::geo::{Wgs84, displacement, haversine_distance};
use crate::ros::imc_mirror::RequestError;
use crate::ros::msg::{Loiter, Maneuver, PlanControl};

/// Largest distance of an area's points from its projection origin, m.
pub const MAX_AREA_EXTENT_M: f64 = 100_000.0;
/// Most vertices of a polygon area.
pub const MAX_VERTICES: usize = 1000;
/// A point this close to the boundary is on it (the projection round trip of
/// WGS-84 offsets differs by millimetres), m.
const BOUNDARY_TOL_M: f64 = 0.05;

/// A circular operating area (config form).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct CircleConfig {
    /// Centre latitude, deg.
    pub lat_deg: f64,
    /// Centre longitude, deg.
    pub lon_deg: f64,
    /// Radius, m.
    pub radius_m: f64,
}

/// An operating area (config form): exactly one of `circle` and `polygon`.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct AreaConfig {
    /// A circle.
    pub circle: Option<CircleConfig>,
    /// A polygon: `[lat_deg, lon_deg]` vertices in order (closed implicitly).
    pub polygon: Option<Vec<[f64; 2]>>,
}

/// The geofence and envelope section of a bridge (team default or per vehicle).
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct FenceConfig {
    /// The operating area (none: no area check).
    pub area: Option<AreaConfig>,
    /// Largest distance of a plan's first maneuver from the vehicle, m (none: no check).
    pub max_first_waypoint_distance_m: Option<f64>,
    /// Park the vehicle when it is seen this far outside the area while
    /// executing a plan, m (tracking error near the edge is not a breach).
    pub breach_margin_m: f64,
    /// Park a vehicle seen outside the area while executing.
    pub park_on_breach: bool,
}

impl Default for FenceConfig {
    fn default() -> Self {
        FenceConfig {
            area: None,
            max_first_waypoint_distance_m: None,
            breach_margin_m: 10.0,
            park_on_breach: true,
        }
    }
}

/// A resolved operating area.
#[derive(Debug, Clone, PartialEq)]
pub enum Area {
    /// Centre and radius, m.
    Circle {
        /// Centre.
        centre: Wgs84,
        /// m.
        radius_m: f64,
    },
    /// Vertices in the local plane (north, east metres from `origin`).
    Polygon {
        /// Projection origin (the first vertex).
        origin: Wgs84,
        /// `[north, east]` of every vertex, m.
        vertices: Vec<[f64; 2]>,
    },
}

/// A checked fence.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Fence {
    /// The operating area, if any.
    pub area: Option<Area>,
    /// Largest first-maneuver distance from the vehicle, m.
    pub max_first_waypoint_distance_m: Option<f64>,
    /// Breach tolerance, m.
    pub breach_margin_m: f64,
    /// Park on breach.
    pub park_on_breach: bool,
}

/// A fence config problem: the key path (below the fence section) and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {reason}")]
pub struct FenceConfigError {
    /// Key path, e.g. `area.polygon[3]`.
    pub field: String,
    /// Why.
    pub reason: String,
}

fn cfg_err(field: impl Into<String>, reason: impl Into<String>) -> FenceConfigError {
    FenceConfigError {
        field: field.into(),
        reason: reason.into(),
    }
}

fn point(field: &str, lat_deg: f64, lon_deg: f64) -> Result<Wgs84, FenceConfigError> {
    let p = Wgs84::try_from_degrees(lat_deg, lon_deg, 0.0)
        .map_err(|e| cfg_err(field, e.to_string()))?;
    // The tangent plane is meaningless at the poles.
    if lat_deg.abs() > 85.0 {
        return Err(cfg_err(field, "latitude beyond +-85 deg is not supported"));
    }
    Ok(p)
}

fn ne(origin: Wgs84, p: Wgs84) -> [f64; 2] {
    let d = displacement(origin, p);
    [d.north, d.east]
}

impl FenceConfig {
    /// Checks the config into a [`Fence`].
    pub fn resolve(&self) -> Result<Fence, FenceConfigError> {
        let area = match &self.area {
            None => None,
            Some(a) => Some(a.resolve()?),
        };
        if let Some(d) = self.max_first_waypoint_distance_m
            && !(d.is_finite() && d > 0.0)
        {
            return Err(cfg_err(
                "max_first_waypoint_distance_m",
                format!("{d} must be > 0"),
            ));
        }
        if !(self.breach_margin_m.is_finite() && self.breach_margin_m >= 0.0) {
            return Err(cfg_err(
                "breach_margin_m",
                format!("{} must be finite and >= 0", self.breach_margin_m),
            ));
        }
        Ok(Fence {
            area,
            max_first_waypoint_distance_m: self.max_first_waypoint_distance_m,
            breach_margin_m: self.breach_margin_m,
            park_on_breach: self.park_on_breach,
        })
    }
}

impl AreaConfig {
    fn resolve(&self) -> Result<Area, FenceConfigError> {
        match (&self.circle, &self.polygon) {
            (Some(c), None) => {
                let centre = point("area.circle", c.lat_deg, c.lon_deg)?;
                if !(c.radius_m.is_finite() && c.radius_m > 0.0 && c.radius_m <= MAX_AREA_EXTENT_M)
                {
                    return Err(cfg_err(
                        "area.circle.radius_m",
                        format!("{} outside (0, {MAX_AREA_EXTENT_M}] m", c.radius_m),
                    ));
                }
                Ok(Area::Circle {
                    centre,
                    radius_m: c.radius_m,
                })
            }
            (None, Some(vs)) => {
                if vs.len() < 3 || vs.len() > MAX_VERTICES {
                    return Err(cfg_err(
                        "area.polygon",
                        format!("{} vertices, need 3 to {MAX_VERTICES}", vs.len()),
                    ));
                }
                let mut geo = Vec::with_capacity(vs.len());
                for (i, [lat, lon]) in vs.iter().enumerate() {
                    geo.push(point(&format!("area.polygon[{i}]"), *lat, *lon)?);
                }
                let origin = geo[0];
                let mut vertices = Vec::with_capacity(geo.len());
                for (i, p) in geo.iter().enumerate() {
                    if haversine_distance(origin, *p) > MAX_AREA_EXTENT_M {
                        return Err(cfg_err(
                            format!("area.polygon[{i}]"),
                            format!("farther than {MAX_AREA_EXTENT_M} m from vertex 0"),
                        ));
                    }
                    vertices.push(ne(origin, *p));
                }
                check_simple(&vertices)?;
                Ok(Area::Polygon { origin, vertices })
            }
            _ => Err(cfg_err(
                "area",
                "give exactly one of `circle` and `polygon`",
            )),
        }
    }
}

/// Polygon edges `(i, i+1 mod n)`.
fn edges(v: &[[f64; 2]]) -> impl Iterator<Item = (usize, [f64; 2], [f64; 2])> + '_ {
    (0..v.len()).map(move |i| (i, v[i], v[(i + 1) % v.len()]))
}

fn check_simple(v: &[[f64; 2]]) -> Result<(), FenceConfigError> {
    let n = v.len();
    for (i, a, b) in edges(v) {
        if dist(a, b) < 1e-3 {
            return Err(cfg_err(
                format!("area.polygon[{}]", (i + 1) % n),
                format!("repeats vertex {i}"),
            ));
        }
    }
    for (i, a, b) in edges(v) {
        for (j, c, d) in edges(v).skip(i + 2) {
            // The last edge shares vertex 0 with the first.
            if i == 0 && j == n - 1 {
                continue;
            }
            if segments_intersect(a, b, c, d) {
                return Err(cfg_err(
                    "area.polygon",
                    format!("edge {i}-{} crosses edge {j}-{}", (i + 1) % n, (j + 1) % n),
                ));
            }
        }
    }
    let area2: f64 = edges(v).map(|(_, a, b)| a[0] * b[1] - b[0] * a[1]).sum();
    if area2.abs() < 1.0 {
        return Err(cfg_err("area.polygon", "the polygon has no area"));
    }
    Ok(())
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

fn on_segment(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> bool {
    p[0] >= a[0].min(b[0])
        && p[0] <= a[0].max(b[0])
        && p[1] >= a[1].min(b[1])
        && p[1] <= a[1].max(b[1])
}

/// Closed segments `ab` and `cd` share a point.
fn segments_intersect(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let (d1, d2) = (cross(c, d, a), cross(c, d, b));
    let (d3, d4) = (cross(a, b, c), cross(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on_segment(c, d, a))
        || (d2 == 0.0 && on_segment(c, d, b))
        || (d3 == 0.0 && on_segment(a, b, c))
        || (d4 == 0.0 && on_segment(a, b, d))
}

fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    dist(p, [a[0] + t * ab[0], a[1] + t * ab[1]])
}

impl Area {
    fn origin(&self) -> Wgs84 {
        match self {
            Area::Circle { centre, .. } => *centre,
            Area::Polygon { origin, .. } => *origin,
        }
    }

    /// The point in the local plane, or None when it is too far to project.
    fn project(&self, p: Wgs84) -> Option<[f64; 2]> {
        if !p.is_valid() || haversine_distance(self.origin(), p) > 2.0 * MAX_AREA_EXTENT_M {
            return None;
        }
        Some(ne(self.origin(), Wgs84 { height: 0.0, ..p }))
    }

    /// Signed distance of `p` from the boundary, m: positive inside, negative
    /// outside (`-inf` when too far to project).
    pub fn depth_inside(&self, p: Wgs84) -> f64 {
        let Some(q) = self.project(p) else {
            return f64::NEG_INFINITY;
        };
        match self {
            Area::Circle { radius_m, .. } => radius_m - q[0].hypot(q[1]),
            Area::Polygon { vertices, .. } => {
                let d = edges(vertices)
                    .map(|(_, a, b)| point_segment_distance(q, a, b))
                    .fold(f64::INFINITY, f64::min);
                if contains_plane(vertices, q) { d } else { -d }
            }
        }
    }

    /// `p` is inside (or on the boundary).
    pub fn contains(&self, p: Wgs84) -> bool {
        self.depth_inside(p) >= -BOUNDARY_TOL_M
    }

    /// The straight leg from `a` to `b` stays inside.
    pub fn leg_inside(&self, a: Wgs84, b: Wgs84) -> bool {
        if !(self.contains(a) && self.contains(b)) {
            return false;
        }
        match self {
            // A circle is convex: two inside ends keep the chord inside.
            Area::Circle { .. } => true,
            Area::Polygon { vertices, .. } => {
                let (Some(qa), Some(qb)) = (self.project(a), self.project(b)) else {
                    return false;
                };
                // A leg crossing an edge's interior leaves; touching a vertex
                // or running along an edge does not count as leaving, but the
                // midpoint must then still be inside (a leg across a notch).
                // Proper crossings only, each end clearly on its side.
                let side = |o: [f64; 2], e: [f64; 2], p: [f64; 2]| {
                    let d = cross(o, e, p) / dist(o, e).max(1e-9);
                    if d > BOUNDARY_TOL_M {
                        1
                    } else if d < -BOUNDARY_TOL_M {
                        -1
                    } else {
                        0
                    }
                };
                let crosses = edges(vertices).any(|(_, c, d)| {
                    side(c, d, qa) * side(c, d, qb) < 0 && side(qa, qb, c) * side(qa, qb, d) < 0
                });
                let touches: Vec<[f64; 2]> = vertices
                    .iter()
                    .copied()
                    .filter(|v| point_segment_distance(*v, qa, qb) < BOUNDARY_TOL_M)
                    .collect();
                if crosses {
                    return false;
                }
                // Through a vertex: check the leg's pieces between touches.
                let mut ts: Vec<f64> = touches
                    .iter()
                    .map(|v| {
                        let ab = [qb[0] - qa[0], qb[1] - qa[1]];
                        let len2 = (ab[0] * ab[0] + ab[1] * ab[1]).max(1e-12);
                        ((v[0] - qa[0]) * ab[0] + (v[1] - qa[1]) * ab[1]) / len2
                    })
                    .collect();
                ts.push(0.0);
                ts.push(1.0);
                ts.sort_by(f64::total_cmp);
                ts.windows(2).all(|w| {
                    let t = 0.5 * (w[0] + w[1]);
                    let m = [qa[0] + t * (qb[0] - qa[0]), qa[1] + t * (qb[1] - qa[1])];
                    contains_plane(vertices, m)
                        || edges(vertices)
                            .any(|(_, c, d)| point_segment_distance(m, c, d) < BOUNDARY_TOL_M)
                })
            }
        }
    }
}

/// Even-odd rule (points on the boundary count as inside).
fn contains_plane(v: &[[f64; 2]], p: [f64; 2]) -> bool {
    if edges(v).any(|(_, a, b)| point_segment_distance(p, a, b) < BOUNDARY_TOL_M) {
        return true;
    }
    let mut inside = false;
    for (_, a, b) in edges(v) {
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Where a maneuver puts the vehicle: its position and how far around it the
/// vehicle moves (loiter circles), m.
pub fn maneuver_footprint(m: &Maneuver) -> Option<(Wgs84, f64)> {
    let (lat, lon, reach) = match m.maneuver_type {
        Maneuver::GOTO => (m.goto_maneuver.lat, m.goto_maneuver.lon, 0.0),
        Maneuver::LOITER => {
            let l = &m.loiter;
            let extra = if matches!(l.r#type, Loiter::TYPE_RACETRACK | Loiter::TYPE_EIGHT) {
                l.length
            } else {
                0.0
            };
            (l.lat, l.lon, f64::from(l.radius) + f64::from(extra))
        }
        Maneuver::STATION_KEEPING => {
            let s = &m.station_keeping;
            (s.lat, s.lon, f64::from(s.radius))
        }
        _ => return None,
    };
    let p = Wgs84::new(lat, lon, 0.0);
    (p.is_valid() && reach.is_finite()).then_some((p, reach))
}

fn bad(field: String, reason: String) -> Result<(), RequestError> {
    Err(RequestError::Invalid { field, reason })
}

fn deg(p: Wgs84) -> String {
    format!("{:.6}, {:.6}", p.lat_deg(), p.lon_deg())
}

/// Checks a PlanControl request (already range-checked by
/// [`super::validate::check_plan_control`]) against the fence, given the
/// vehicle's last position. STOP and GET pass.
pub fn check_plan_fence(
    pc: &PlanControl,
    fence: &Fence,
    vehicle: Option<Wgs84>,
) -> Result<(), RequestError> {
    if !matches!(pc.op, PlanControl::OP_START | PlanControl::OP_LOAD) {
        return Ok(());
    }
    let no_fence = fence.area.is_none() && fence.max_first_waypoint_distance_m.is_none();
    if no_fence {
        return Ok(());
    }
    // (field prefix, maneuver id, maneuver) in order; the start maneuver first.
    let mut mans: Vec<(String, String, &Maneuver)> = Vec::new();
    let mut start: Option<usize> = None;
    let mut legs: Vec<(String, usize, usize)> = Vec::new();
    match (pc.plan_specification.as_slice(), pc.maneuver.as_slice()) {
        ([ps], []) => {
            for (i, pm) in ps.maneuvers.iter().enumerate() {
                mans.push((
                    format!("plan_specification[0].maneuvers[{i}]"),
                    pm.maneuver_id.clone(),
                    &pm.data,
                ));
                if pm.maneuver_id == ps.start_man_id {
                    start = Some(i);
                }
            }
            let index = |id: &str| ps.maneuvers.iter().position(|m| m.maneuver_id == id);
            for (k, t) in ps.transitions.iter().enumerate() {
                let field = format!("plan_specification[0].transitions[{k}]");
                match (index(&t.source_man), index(&t.dest_man)) {
                    (Some(a), Some(b)) => legs.push((field, a, b)),
                    // A leg the fence cannot place is not a leg it may let through.
                    _ => return bad(field, "names a maneuver the plan does not hold".into()),
                }
            }
        }
        ([], [m]) => {
            mans.push(("maneuver[0]".into(), String::new(), m));
            start = Some(0);
        }
        ([], []) if pc.op == PlanControl::OP_START => {
            return bad(
                "plan_specification".into(),
                "a START of a stored plan cannot be checked against the fence: send the plan"
                    .into(),
            );
        }
        // Anything else would pass unchecked: refuse it (validation refuses these shapes
        // too; this keeps the fence safe on its own).
        _ => {
            return bad(
                "plan_specification".into(),
                "the fence checks one plan specification or one maneuver per request".into(),
            );
        }
    }
    let mut points = Vec::with_capacity(mans.len());
    for (field, id, m) in &mans {
        let Some(fp) = maneuver_footprint(m) else {
            return bad(field.clone(), "maneuver has no position".into());
        };
        points.push(fp.0);
        if let Some(area) = &fence.area {
            let depth = area.depth_inside(fp.0);
            let name = if id.is_empty() {
                "the maneuver".to_string()
            } else {
                format!("maneuver {id:?}")
            };
            if depth < 0.0 {
                return bad(
                    field.clone(),
                    format!(
                        "{name} at {} is outside the operating area{}",
                        deg(fp.0),
                        if depth.is_finite() {
                            format!(" by {:.0} m", -depth)
                        } else {
                            String::new()
                        }
                    ),
                );
            }
            if depth < fp.1 {
                return bad(
                    field.clone(),
                    format!(
                        "{name} at {}: its {:.0} m circle leaves the operating area",
                        deg(fp.0),
                        fp.1
                    ),
                );
            }
        }
    }
    if let Some(area) = &fence.area {
        for (field, a, b) in &legs {
            if !area.leg_inside(points[*a], points[*b]) {
                return bad(
                    field.clone(),
                    format!(
                        "the leg from {:?} to {:?} leaves the operating area",
                        mans[*a].1, mans[*b].1
                    ),
                );
            }
        }
    }
    let Some(s) = start else {
        return Ok(());
    };
    let first = points[s];
    if let Some(max) = fence.max_first_waypoint_distance_m {
        let Some(v) = vehicle else {
            return bad(
                mans[s].0.clone(),
                "the vehicle's position is not known yet: the first maneuver's distance cannot \
                 be checked"
                    .into(),
            );
        };
        let d = haversine_distance(v, first);
        if d > max {
            return bad(
                mans[s].0.clone(),
                format!(
                    "first maneuver {:?} is {d:.0} m from the vehicle (at most {max:.0} m)",
                    mans[s].1
                ),
            );
        }
    }
    if let (Some(area), Some(v)) = (&fence.area, vehicle)
        && area.contains(v)
        && !area.leg_inside(v, first)
    {
        return bad(
            mans[s].0.clone(),
            format!(
                "the leg from the vehicle to the first maneuver {:?} leaves the operating area",
                mans[s].1
            ),
        );
    }
    Ok(())
}

/// The vehicle was seen outside its area while executing a plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Breach {
    /// Where.
    pub position: Wgs84,
    /// How far outside, m (infinite: far away).
    pub outside_by_m: f64,
}

/// Watches the vehicle's positions: [`BreachMonitor::on_position`] reports a
/// breach once per excursion (again only after the vehicle was seen back
/// inside), and never for the bridge's own park plan.
#[derive(Debug, Clone, Default)]
pub struct BreachMonitor {
    reported: bool,
}

impl BreachMonitor {
    /// A new EstimatedState position; `executing` is the vehicle's last
    /// PlanControlState (EXECUTING) and `plan_id` its plan.
    pub fn on_position(
        &mut self,
        fence: &Fence,
        p: Wgs84,
        executing: bool,
        plan_id: &str,
        park_plan_id: &str,
    ) -> Option<Breach> {
        let area = fence.area.as_ref()?;
        let depth = area.depth_inside(p);
        if depth >= 0.0 {
            self.reported = false;
            return None;
        }
        if self.reported
            || !fence.park_on_breach
            || !executing
            || plan_id == park_plan_id
            || -depth <= fence.breach_margin_m
        {
            return None;
        }
        self.reported = true;
        Some(Breach {
            position: p,
            outside_by_m: -depth,
        })
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::geo::offset_ellipsoidal;
    use crate::ros::msg::{Goto, PlanManeuver, PlanSpecification, PlanTransition, StationKeeping};

    const O: (f64, f64) = (41.185, -8.706);

    fn at(north: f64, east: f64) -> Wgs84 {
        offset_ellipsoidal(Wgs84::from_degrees(O.0, O.1, 0.0), north, east)
    }

    fn deg_of(p: Wgs84) -> [f64; 2] {
        [p.lat_deg(), p.lon_deg()]
    }

    /// An L-shaped polygon: 0..1000 m north and east, minus the square
    /// north 500..1000, east 500..1000.
    fn l_shape() -> Fence {
        let v = [
            at(0.0, 0.0),
            at(0.0, 1000.0),
            at(500.0, 1000.0),
            at(500.0, 500.0),
            at(1000.0, 500.0),
            at(1000.0, 0.0),
        ];
        FenceConfig {
            area: Some(AreaConfig {
                polygon: Some(v.iter().map(|p| deg_of(*p)).collect()),
                circle: None,
            }),
            ..Default::default()
        }
        .resolve()
        .unwrap()
    }

    fn circle(r: f64) -> Fence {
        FenceConfig {
            area: Some(AreaConfig {
                circle: Some(CircleConfig {
                    lat_deg: O.0,
                    lon_deg: O.1,
                    radius_m: r,
                }),
                polygon: None,
            }),
            ..Default::default()
        }
        .resolve()
        .unwrap()
    }

    fn goto(p: Wgs84) -> Maneuver {
        Maneuver::goto(Goto {
            lat: p.lat,
            lon: p.lon,
            z: 2.0,
            z_units: Goto::Z_UNITS_DEPTH,
            speed: 1.0,
            speed_units: Goto::SPEED_UNITS_METERS_PS,
            ..Default::default()
        })
    }

    fn plan(points: &[Wgs84]) -> PlanControl {
        let maneuvers: Vec<PlanManeuver> = points
            .iter()
            .enumerate()
            .map(|(i, p)| PlanManeuver {
                maneuver_id: format!("wp{i}"),
                data: goto(*p),
            })
            .collect();
        let transitions = (1..points.len())
            .map(|i| PlanTransition {
                source_man: format!("wp{}", i - 1),
                dest_man: format!("wp{i}"),
                conditions: "ManeuverIsDone".into(),
            })
            .collect();
        PlanControl {
            op: PlanControl::OP_START,
            plan_id: "p".into(),
            plan_specification: vec![PlanSpecification {
                plan_id: "p".into(),
                start_man_id: "wp0".into(),
                maneuvers,
                transitions,
                ..Default::default()
            }],
            ..Default::default()
        }
    }

    fn field(r: Result<(), RequestError>) -> String {
        match r {
            Err(RequestError::Invalid { field, reason }) => format!("{field}: {reason}"),
            other => format!("{other:?}"),
        }
    }

    #[test]
    fn polygon_contains_and_depth() {
        let f = l_shape();
        let a = f.area.as_ref().unwrap();
        assert!(a.contains(at(250.0, 250.0)));
        assert!(a.contains(at(750.0, 250.0)));
        assert!(!a.contains(at(750.0, 750.0)), "the notch is outside");
        assert!(!a.contains(at(-10.0, 250.0)));
        assert!((a.depth_inside(at(250.0, 100.0)) - 100.0).abs() < 0.5);
        assert!((a.depth_inside(at(-30.0, 250.0)) + 30.0).abs() < 0.5);
        // Far away (other hemisphere): outside, not a folded projection.
        assert_eq!(
            a.depth_inside(Wgs84::from_degrees(-41.185, 171.294, 0.0)),
            f64::NEG_INFINITY
        );
    }

    #[test]
    fn a_leg_across_the_notch_leaves_a_non_convex_area() {
        let f = l_shape();
        let a = f.area.as_ref().unwrap();
        assert!(a.leg_inside(at(250.0, 100.0), at(250.0, 900.0)));
        assert!(!a.leg_inside(at(250.0, 900.0), at(900.0, 250.0)));
        // Along an edge / through a vertex is still inside.
        assert!(a.leg_inside(at(0.0, 100.0), at(0.0, 900.0)));
        assert!(a.leg_inside(at(400.0, 400.0), at(600.0, 400.0)));
        let r = check_plan_fence(
            &plan(&[at(250.0, 100.0), at(250.0, 900.0), at(900.0, 250.0)]),
            &f,
            None,
        );
        assert_eq!(
            field(r),
            "plan_specification[0].transitions[1]: the leg from \"wp1\" to \"wp2\" leaves the \
             operating area"
        );
    }

    #[test]
    fn the_offending_waypoint_is_named() {
        let f = circle(500.0);
        let ok = plan(&[at(0.0, 0.0), at(400.0, 0.0)]);
        check_plan_fence(&ok, &f, Some(at(0.0, 0.0))).unwrap();
        let out = plan(&[at(0.0, 0.0), at(100.0, 0.0), at(600.0, 0.0)]);
        let e = field(check_plan_fence(&out, &f, Some(at(0.0, 0.0))));
        assert!(
            e.starts_with("plan_specification[0].maneuvers[2]: maneuver \"wp2\" at 41.190"),
            "{e}"
        );
        assert!(e.ends_with("is outside the operating area by 100 m"), "{e}");
        // A station keeping circle that pokes out.
        let mut sk = plan(&[at(0.0, 0.0)]);
        sk.plan_specification[0].maneuvers[0].data = Maneuver::station_keeping(StationKeeping {
            lat: at(450.0, 0.0).lat,
            lon: at(450.0, 0.0).lon,
            radius: 80.0,
            speed: 1.0,
            ..Default::default()
        });
        assert!(field(check_plan_fence(&sk, &f, None)).contains("circle leaves"));
    }

    #[test]
    fn first_waypoint_distance_from_the_vehicle() {
        let f = FenceConfig {
            max_first_waypoint_distance_m: Some(300.0),
            ..Default::default()
        }
        .resolve()
        .unwrap();
        let p = plan(&[at(200.0, 0.0), at(5000.0, 0.0)]);
        check_plan_fence(&p, &f, Some(at(0.0, 0.0))).unwrap();
        let e = field(check_plan_fence(&p, &f, Some(at(-200.0, 0.0))));
        assert!(
            e.contains("first maneuver \"wp0\" is 400 m from the vehicle"),
            "{e}"
        );
        let e = field(check_plan_fence(&p, &f, None));
        assert!(e.contains("position is not known"), "{e}");
        // STOP is never fenced.
        let stop = PlanControl {
            op: PlanControl::OP_STOP,
            ..Default::default()
        };
        check_plan_fence(&stop, &f, None).unwrap();
    }

    #[test]
    fn stored_plans_cannot_start_inside_a_fence_and_the_way_back_is_allowed() {
        let f = l_shape();
        let by_id = PlanControl {
            op: PlanControl::OP_START,
            plan_id: "stored".into(),
            ..Default::default()
        };
        assert!(field(check_plan_fence(&by_id, &f, None)).starts_with("plan_specification:"));
        // Vehicle in the notch (outside): a plan back inside is accepted.
        let back = plan(&[at(250.0, 250.0)]);
        check_plan_fence(&back, &f, Some(at(750.0, 750.0))).unwrap();
        // Vehicle inside: the leg to the first waypoint across the notch is not.
        let across = plan(&[at(900.0, 250.0)]);
        let e = field(check_plan_fence(&across, &f, Some(at(250.0, 900.0))));
        assert!(e.contains("from the vehicle"), "{e}");
        // Without a fence nothing is checked.
        check_plan_fence(&by_id, &Fence::default(), None).unwrap();
    }

    #[test]
    fn breach_is_reported_once_per_excursion() {
        let f = circle(500.0);
        let mut m = BreachMonitor::default();
        let park = "imc_bridge_park";
        assert_eq!(m.on_position(&f, at(0.0, 0.0), true, "p", park), None);
        // Within the margin: tracking error, not a breach.
        assert_eq!(m.on_position(&f, at(505.0, 0.0), true, "p", park), None);
        let b = m.on_position(&f, at(530.0, 0.0), true, "p", park).unwrap();
        assert!((b.outside_by_m - 30.0).abs() < 0.5);
        assert_eq!(m.on_position(&f, at(540.0, 0.0), true, "p", park), None);
        // Back inside re-arms it.
        assert_eq!(m.on_position(&f, at(100.0, 0.0), true, "p", park), None);
        assert!(m.on_position(&f, at(600.0, 0.0), true, "p", park).is_some());
        // Not executing, or the bridge's own park plan: nothing.
        let mut m = BreachMonitor::default();
        assert_eq!(m.on_position(&f, at(600.0, 0.0), false, "p", park), None);
        assert_eq!(m.on_position(&f, at(600.0, 0.0), true, park, park), None);
        assert!(m.on_position(&f, at(600.0, 0.0), true, "p", park).is_some());
    }

    #[test]
    fn bad_configs_are_rejected_with_the_key() {
        let err = |y: &str| {
            let c: FenceConfig = serde_yaml::from_str(y).unwrap();
            c.resolve().unwrap_err().field
        };
        assert_eq!(err("area: {}\n"), "area");
        assert_eq!(
            err("area: {circle: {lat_deg: 41, lon_deg: -8, radius_m: 0}}\n"),
            "area.circle.radius_m"
        );
        assert_eq!(
            err("area: {polygon: [[41, -8], [41.001, -8]]}\n"),
            "area.polygon"
        );
        assert_eq!(
            err("area: {polygon: [[41, -8], [91, -8], [41, -8.001]]}\n"),
            "area.polygon[1]"
        );
        assert_eq!(
            err("area: {polygon: [[41, -8], [41.01, -8.01], [41, -8.01], [41.01, -8]]}\n"),
            "area.polygon",
            "bow tie"
        );
        assert_eq!(
            err("area: {polygon: [[41, -8], [41, -8], [41.01, -8.01]]}\n"),
            "area.polygon[1]"
        );
        assert_eq!(
            err("area: {polygon: [[41, -8], [43, -8], [41, -8.01]]}\n"),
            "area.polygon[1]",
            "too large"
        );
        assert_eq!(
            err("max_first_waypoint_distance_m: -1\n"),
            "max_first_waypoint_distance_m"
        );
        assert_eq!(err("breach_margin_m: .nan\n"), "breach_margin_m");
        assert!(serde_yaml::from_str::<FenceConfig>("colour: red\n").is_err());
    }
}
