//! Progress along a member's path that is continuous through corners.
//!
//! The closest point of a polyline jumps when the closest leg changes: a vehicle
//! inside a corner at distance `d` from both legs is at arc `L1 - d` on the first
//! leg and `L1 + d` on the second, so its progress jumps by `2 d` in one tick, and a
//! vehicle swinging wide outside a corner sits on a plateau at the corner. Both
//! fire the wrong TC1 case. Here, on the inside of a corner, each leg owns the
//! region up to the corner's bisector and a point's position is interpolated
//! between the leg's two boundary lines: on the bisector of corner `k` every
//! vehicle has exactly the arc length of waypoint `k`, whichever leg it is
//! measured on, so progress is continuous across the change of leg; on the leg
//! line itself it is the plain arc length; outside a corner it is the plain
//! projection (already continuous there: a vehicle swinging wide stays at the
//! corner's arc until it comes back, as far behind as it really is). Paths displaced by a fixed offset have the same
//! legs and corners, so the values of different vehicles are comparable.
//!
//! Pure: flat local coordinates (equirectangular about the first waypoint, exact
//! enough for missions of a few km), no allocation per query.

use crate::geo::{EARTH_RADIUS, WaypointPath, Wgs84, normalize_lon};

/// One leg in local coordinates with its two bisector boundaries.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Leg {
    start: [f64; 2],
    /// Unit direction (east, north).
    dir: [f64; 2],
    /// Planar length, m.
    len: f64,
    /// Arc length of the leg's first and last waypoint along the path, m.
    arc0: f64,
    arc1: f64,
    /// The start boundary is `x = k0 * y` (x along the leg, y to its left).
    k0: f64,
    /// The end boundary is `x = len + k1 * y`.
    k1: f64,
    /// Side of the inside of the turn at the start / end corner: +1 left, -1
    /// right, 0 straight or no corner.
    turn0: f64,
    turn1: f64,
}

/// Where a position is along the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPosition {
    /// Leg (leg `k` goes from waypoint `k` to `k + 1`).
    pub leg: usize,
    /// Arc length along the path, m, at most the path length; negative before
    /// the first waypoint.
    pub arc: f64,
    /// Signed distance to the left of the leg line, m.
    pub cross: f64,
}

/// A path prepared for continuous progress queries.
#[derive(Debug, Clone, PartialEq)]
pub struct CornerProgress {
    origin: Wgs84,
    cos0: f64,
    legs: Vec<Leg>,
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// Left normal of a unit direction (east, north).
fn left(d: [f64; 2]) -> [f64; 2] {
    [-d[1], d[0]]
}

/// Slope of a boundary through a corner between unit directions `a` (in) and
/// `b` (out), in the coordinates of `leg` (one of the two): the boundary is the
/// line through the corner perpendicular to `a + b`, i.e. `x = slope * y`. A
/// reversal (`a + b` = 0) or a missing neighbour gives the perpendicular (0).
fn boundary_slope(a: [f64; 2], b: [f64; 2], leg: [f64; 2]) -> f64 {
    let s = [a[0] + b[0], a[1] + b[1]];
    let n = s[0].hypot(s[1]);
    if n < 1e-6 {
        return 0.0;
    }
    let bis = [s[0] / n, s[1] / n];
    let along = dot(leg, bis);
    if along.abs() < 1e-6 {
        return 0.0;
    }
    // Points x d + y l on the line: x (d.bis) + y (l.bis) = 0.
    -dot(left(leg), bis) / along
}

impl CornerProgress {
    /// Prepare `path` (its own arc lengths are kept for the results).
    pub fn new(path: &WaypointPath) -> Self {
        let w = path.waypoints();
        let origin = w.first().copied().unwrap_or_default();
        let cos0 = origin.lat.cos();
        let xy = |p: Wgs84| {
            [
                normalize_lon(p.lon - origin.lon) * cos0 * EARTH_RADIUS,
                (p.lat - origin.lat) * EARTH_RADIUS,
            ]
        };
        let pts: Vec<[f64; 2]> = w.iter().map(|&p| xy(p)).collect();
        let mut dirs = Vec::with_capacity(pts.len().saturating_sub(1));
        let mut lens = Vec::with_capacity(dirs.capacity());
        for p in pts.windows(2) {
            let d = sub(p[1], p[0]);
            let len = d[0].hypot(d[1]);
            lens.push(len);
            dirs.push(if len > 0.0 {
                [d[0] / len, d[1] / len]
            } else {
                [0.0, 1.0]
            });
        }
        let legs = (0..dirs.len())
            .map(|k| {
                let d = dirs[k];
                let k0 = if k > 0 {
                    boundary_slope(dirs[k - 1], d, d)
                } else {
                    0.0
                };
                let k1 = match dirs.get(k + 1) {
                    Some(&next) => boundary_slope(d, next, d),
                    None => 0.0,
                };
                let cross = |a: [f64; 2], b: [f64; 2]| a[0] * b[1] - a[1] * b[0];
                let side = |x: f64| {
                    if x.abs() < 1e-9 { 0.0 } else { x.signum() }
                };
                let turn0 = if k > 0 {
                    side(cross(dirs[k - 1], d))
                } else {
                    0.0
                };
                let turn1 = dirs.get(k + 1).map_or(0.0, |&next| side(cross(d, next)));
                let arc0 = path.arc_length_at_waypoint(k).unwrap_or(0.0);
                Leg {
                    start: pts[k],
                    dir: d,
                    len: lens[k],
                    arc0,
                    arc1: path.arc_length_at_waypoint(k + 1).unwrap_or(arc0),
                    k0,
                    k1,
                    turn0,
                    turn1,
                }
            })
            .collect();
        Self { origin, cos0, legs }
    }

    /// Number of legs.
    pub fn legs(&self) -> usize {
        self.legs.len()
    }

    /// Where `p` is along the path. `hint` is the leg of the previous query: the
    /// legs next to it are preferred, so a path that comes back near itself (a U)
    /// does not make the vehicle jump to the far leg. `None` for a path without legs.
    pub fn locate(&self, p: Wgs84, hint: usize) -> Option<PathPosition> {
        let q = [
            normalize_lon(p.lon - self.origin.lon) * self.cos0 * EARTH_RADIUS,
            (p.lat - self.origin.lat) * EARTH_RADIUS,
        ];
        let last = self.legs.len().checked_sub(1)?;
        // Per leg: (inside its region, |cross|, position).
        let eval = |k: usize| {
            let leg = &self.legs[k];
            let r = sub(q, leg.start);
            let x = dot(r, leg.dir);
            let y = dot(r, left(leg.dir));
            // Inside a corner the bisector interpolation; outside it the plain
            // projection (continuous there: a vehicle swinging wide stays at
            // the corner's arc until it turns back, it is not credited with
            // progress along the next leg).
            let x0 = if leg.turn0 * y > 0.0 { leg.k0 * y } else { 0.0 };
            let x1 = if leg.turn1 * y > 0.0 {
                leg.len + leg.k1 * y
            } else {
                leg.len
            };
            // Far inside a sharp corner the two boundaries cross; keep the
            // interpolation defined (the vehicle is then far off the path anyway).
            let span = (x1 - x0).max(0.1 * leg.len).max(1e-6);
            let t_raw = (x - x0) / span;
            let inside = (k == 0 || t_raw >= 0.0) && (k == last || t_raw <= 1.0);
            // Before the first waypoint (on the lead-in) the arc is negative, the
            // distance still to go to it: vehicles approaching together are
            // ordered too. Past the last waypoint it stays at the end.
            let t = if k == 0 {
                t_raw.min(1.0)
            } else {
                t_raw.clamp(0.0, 1.0)
            };
            let pos = PathPosition {
                leg: k,
                arc: leg.arc0 + t * (leg.arc1 - leg.arc0),
                cross: y,
            };
            // Distance to the leg segment (for the fallback).
            let xs = x.clamp(0.0, leg.len);
            let dist = (x - xs).hypot(y);
            (inside, dist, pos)
        };
        let pick = |ks: &mut dyn Iterator<Item = usize>| {
            let mut best: Option<(f64, PathPosition)> = None;
            for k in ks {
                let (inside, dist, pos) = eval(k);
                if inside && best.is_none_or(|(d, _)| dist < d) {
                    best = Some((dist, pos));
                }
            }
            best.map(|(_, p)| p)
        };
        let hint = hint.min(last);
        let near = hint.saturating_sub(1)..=(hint + 1).min(last);
        if let Some(p) = pick(&mut near.clone()) {
            return Some(p);
        }
        if let Some(p) = pick(&mut (0..=last)) {
            return Some(p);
        }
        // In no region (far off a sharp corner): the nearest leg, clamped.
        (0..=last)
            .map(eval)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(_, _, p)| p)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::geo::{Ned, displace};

    fn l_path() -> (Wgs84, WaypointPath) {
        let a = Wgs84::from_degrees(41.185, -8.706, 0.0);
        let b = displace(a, Ned::new(100.0, 0.0, 0.0));
        let c = displace(b, Ned::new(0.0, 80.0, 0.0));
        (a, WaypointPath::new(vec![a, b, c]))
    }

    #[test]
    fn on_the_leg_line_it_is_the_arc_length() {
        let (a, path) = l_path();
        let cp = CornerProgress::new(&path);
        for n in [-20.0, 0.0, 25.0, 50.0, 99.0] {
            let p = displace(a, Ned::new(n, 0.0, 0.0));
            let got = cp.locate(p, 0).unwrap();
            // displace is ellipsoidal, the path spherical: 0.2 % apart.
            assert!(
                (got.arc - n).abs() < 0.05 + 0.002 * f64::abs(n),
                "{n}: {got:?}"
            );
        }
    }

    #[test]
    fn inside_the_corner_both_legs_agree_at_the_bisector() {
        let (a, path) = l_path();
        let cp = CornerProgress::new(&path);
        // 5 m inside the corner (north 100, east 0 is the corner; inside = south-east).
        let p = displace(a, Ned::new(95.0, 5.0, 0.0));
        let got = cp.locate(p, 0).unwrap();
        let corner = path.arc_length_at_waypoint(1).unwrap();
        assert!((got.arc - corner).abs() < 0.1, "{got:?} vs {corner}");
        // The closest point says 95 or 105 depending on the leg.
        let cl = path.closest_point(p).unwrap().arc_length;
        assert!((cl - corner).abs() > 4.0);
    }

    #[test]
    fn swinging_wide_outside_the_corner_stays_at_the_corner() {
        let (a, path) = l_path();
        let cp = CornerProgress::new(&path);
        let corner = path.arc_length_at_waypoint(1).unwrap();
        // 8 m past the corner to the north (overshoot), then 8 m west of it.
        for p in [
            displace(a, Ned::new(108.0, 0.0, 0.0)),
            displace(a, Ned::new(100.0, -8.0, 0.0)),
            displace(a, Ned::new(106.0, -6.0, 0.0)),
        ] {
            let got = cp.locate(p, 0).unwrap();
            assert!((got.arc - corner).abs() < 0.3, "{got:?} vs {corner}");
        }
    }
}
