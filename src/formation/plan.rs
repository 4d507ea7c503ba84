//! Planning (method section 2): slave paths by displacement, lead-in points, the
//! path collision check and the estimated duration.

use super::error::FormationError;
use super::mission::{Mission, PathModel, Role};
use crate::geo::{
    WaypointPath, Wgs84, destination, haversine_distance, interpolate, lead_in_point,
    offset_ellipsoidal,
};

/// Sampling step of the path collision check along the longest leg, m.
const COLLISION_SAMPLE_STEP: f64 = 0.5;
/// Most samples per leg (bounds the work for very long legs).
const MAX_SAMPLES_PER_LEG: usize = 4000;

/// The plan of one member.
#[derive(Debug, Clone, PartialEq)]
pub struct MemberPlan {
    /// Vehicle name.
    pub name: String,
    /// Role.
    pub role: Role,
    /// Offset from the master, metres east.
    pub east: f64,
    /// Offset from the master, metres north.
    pub north: f64,
    /// Desired master-slave distance `d_ms`, m (0 for the master).
    pub desired_distance: f64,
    /// TC1 epsilon of this member, m (0 for the master).
    pub epsilon: f64,
    /// Lead-in point X before the first waypoint.
    pub lead_in: Wgs84,
    /// The member's full path (its waypoints A..Z).
    pub path: WaypointPath,
}

/// The plans of the whole team.
#[derive(Debug, Clone, PartialEq)]
pub struct TeamPlan {
    /// One plan per member, in team order.
    pub members: Vec<MemberPlan>,
    /// Index of the master in `members`.
    pub master: usize,
    /// Estimated mission duration = master path length / speed, s.
    pub estimated_duration: f64,
}

/// Waypoints of a slave: each master waypoint displaced by (east, north) metres,
/// with the spherical destination point (bearing `atan2(east, north)`, distance
/// `hypot(east, north)`) or the WGS-84 ellipsoid.
pub fn displaced_waypoints(
    master: &[Wgs84],
    east: f64,
    north: f64,
    model: PathModel,
) -> Vec<Wgs84> {
    master
        .iter()
        .map(|&w| match model {
            PathModel::Spherical => destination(w, east.atan2(north), east.hypot(north)),
            PathModel::Ellipsoidal => offset_ellipsoidal(w, north, east),
        })
        .collect()
}

/// Plan the team of a mission that passed [`Mission::validate`]: paths, lead-in
/// points, epsilons, the collision check and the estimated duration.
pub fn plan_team(mission: &Mission) -> Result<TeamPlan, FormationError> {
    let members = plan_members(mission);
    check_path_collisions(&members, mission.constraints.d_min)?;
    let master = mission.master_index().unwrap_or(0);
    let length = members.get(master).map_or(0.0, |m| m.path.length());
    Ok(TeamPlan {
        members,
        master,
        estimated_duration: length / mission.speed,
    })
}

/// Each member's path, lead-in point and epsilon, without the collision check
/// (what [`plan_team`] builds before checking; the operator console draws it
/// while a mission is still being edited).
pub fn plan_members(mission: &Mission) -> Vec<MemberPlan> {
    let master_wps: Vec<Wgs84> = mission
        .waypoints
        .iter()
        .map(|w| Wgs84::from_degrees(w.lat, w.lon, 0.0))
        .collect();
    let lead = mission.method.lead_in;
    mission
        .team
        .iter()
        .map(|m| {
            let wps = match m.role {
                Role::Master => master_wps.clone(),
                Role::Slave => {
                    displaced_waypoints(&master_wps, m.east, m.north, mission.method.path_model)
                }
            };
            let lead_in = match (wps.first(), wps.get(1)) {
                (Some(&a), Some(&b)) => lead_in_point(a, b, lead),
                _ => Wgs84::default(),
            };
            let d_ms = m.desired_distance();
            MemberPlan {
                name: m.name.clone(),
                role: m.role,
                east: m.east,
                north: m.north,
                desired_distance: d_ms,
                epsilon: match m.role {
                    Role::Master => 0.0,
                    Role::Slave => mission.constraints.epsilon.metres_for(d_ms),
                },
                lead_in,
                path: WaypointPath::new(wps),
            }
        })
        .collect()
}

/// The path collision check: every leg `P(t) = A + t (B - A)` of every member is
/// sampled at the same parameters `t`, and every pair must stay more than `d_min`
/// apart (haversine). On failure, the first leg with a violation is reported with
/// the pair and the closest distance found on that leg.
pub fn check_path_collisions(members: &[MemberPlan], d_min: f64) -> Result<(), FormationError> {
    let legs = members
        .iter()
        .map(|m| m.path.waypoints().len().saturating_sub(1))
        .min()
        .unwrap_or(0);
    let mut positions = vec![Wgs84::default(); members.len()];
    for leg in 0..legs {
        let longest = members
            .iter()
            .filter_map(|m| {
                let w = m.path.waypoints();
                Some(haversine_distance(*w.get(leg)?, *w.get(leg + 1)?))
            })
            .fold(0.0, f64::max);
        let samples =
            ((longest / COLLISION_SAMPLE_STEP).ceil() as usize).clamp(1, MAX_SAMPLES_PER_LEG);
        let mut worst: Option<(usize, usize, f64)> = None;
        for s in 0..=samples {
            let t = s as f64 / samples as f64;
            for (p, m) in positions.iter_mut().zip(members) {
                let w = m.path.waypoints();
                if let (Some(&a), Some(&b)) = (w.get(leg), w.get(leg + 1)) {
                    *p = interpolate(a, b, t);
                }
            }
            for i in 0..positions.len() {
                for j in i + 1..positions.len() {
                    let d = haversine_distance(positions[i], positions[j]);
                    if d <= d_min && worst.is_none_or(|(_, _, w)| d < w) {
                        worst = Some((i, j, d));
                    }
                }
            }
        }
        if let Some((i, j, closest)) = worst {
            return Err(FormationError::PathCollision {
                a: members[i].name.clone(),
                b: members[j].name.clone(),
                leg,
                closest,
                d_min,
            });
        }
    }
    Ok(())
}
