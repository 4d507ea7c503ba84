//! Derived quantities of each tick (progress, TC1 error) and the status snapshot.

use super::Controller;
use super::types::{MemberStatus, Status, Time};
use crate::formation::mission::{PathModel, ProgressSource, Role, Tc1Check};
use crate::geo::{
    EARTH_RADIUS, destination, haversine_distance, normalize_lon, offset_ellipsoidal,
};

/// Recompute per-member derived values from the latest observations.
pub(super) fn derive(c: &mut Controller, _now: Time) {
    let source = c.mission.method.progress_source;
    let (lat0, lon0, cos0) = (c.origin.lat, c.origin.lon, c.cos_origin);
    for m in c.members.iter_mut() {
        let Some(p) = m.position else { continue };
        m.xy = [
            normalize_lon(p.lon - lon0) * cos0 * EARTH_RADIUS,
            (p.lat - lat0) * EARTH_RADIUS,
        ];
        let (s, co) = m.course.sin_cos();
        m.vxy = [m.speed * s, m.speed * co];
        let len = m.plan.path.length();
        let last = m.plan.path.waypoints().len().saturating_sub(1);
        if source == ProgressSource::Continuous {
            if let Some(pp) = m.track.locate(p, m.leg) {
                m.leg = pp.leg;
                m.next_wp = (pp.leg + 1).min(last);
                m.arc = pp.arc;
            }
        } else if let Some(cp) = m.plan.path.closest_point(p) {
            m.next_wp = (cp.leg + 1).min(last);
            let geometric = cp.arc_length;
            m.arc = match source {
                ProgressSource::Vehicle => vehicle_arc(m).unwrap_or(m.arc),
                _ => geometric,
            };
        }
        // Negative on the lead-in (continuous progress): orders the approach.
        m.progress = if len > 0.0 {
            (100.0 * m.arc / len).clamp(-100.0, 100.0)
        } else {
            0.0
        };
    }
    let master = c.master;
    let Some(mp) = c.members.get(master).and_then(|m| m.position) else {
        return;
    };
    let check = c.mission.method.tc1_check;
    let model = c.mission.method.path_model;
    for (i, m) in c.members.iter_mut().enumerate() {
        if i == master || m.plan.role != Role::Slave {
            continue;
        }
        let Some(sp) = m.position else {
            m.tc1_known = false;
            continue;
        };
        let d = haversine_distance(mp, sp);
        let d_ms = m.plan.desired_distance;
        m.distance_to_master = d;
        m.too_far = d > d_ms;
        m.error = match check {
            Tc1Check::DistanceBand => (d - d_ms).abs(),
            Tc1Check::PositionError => {
                let desired = match model {
                    PathModel::Spherical => destination(mp, m.plan.east.atan2(m.plan.north), d_ms),
                    PathModel::Ellipsoidal => offset_ellipsoidal(mp, m.plan.north, m.plan.east),
                };
                haversine_distance(sp, desired)
            }
        };
        m.tc1_known = true;
    }
}

/// Vehicle-reported progress of the current path plan, mapped onto the full path
/// (a resumed plan "from WP k" reports 0-100 % of the remaining part only).
fn vehicle_arc(m: &super::member::Member) -> Option<f64> {
    let cur = m.path_plan()?;
    if m.vehicle_progress < 0.0 {
        return None;
    }
    let start = m.plan.path.arc_length_at_waypoint(cur.from_wp)?;
    let len = m.plan.path.length();
    Some(start + (m.vehicle_progress / 100.0).clamp(0.0, 1.0) * (len - start))
}

/// Rewrite the status snapshot in place (no allocation once the rows exist).
pub(super) fn refresh_status(c: &mut Controller, now: Time) {
    let speed = c.mission.speed;
    let source = c.mission.method.progress_source;
    let st: &mut Status = &mut c.status;
    st.time = now;
    st.phase = c.phase;
    let mut team_progress = f64::INFINITY;
    let mut team_eta: f64 = 0.0;
    while st.members.len() < c.members.len() {
        let m = &c.members[st.members.len()];
        st.members.push(MemberStatus {
            name: m.plan.name.clone(),
            role: m.plan.role,
            active: m.active,
            behaviour: m.behaviour,
            progress: 0.0,
            distance_to_master: f64::NAN,
            desired_distance: m.plan.desired_distance,
            error: f64::NAN,
            epsilon: m.plan.epsilon,
            link_ok: m.link_up,
            finished: m.finished,
            speed: m.plan_speed,
        });
    }
    for (row, m) in st.members.iter_mut().zip(&c.members) {
        row.active = m.active;
        row.behaviour = m.behaviour;
        row.progress = m.progress.max(0.0);
        row.link_ok = m.link_up;
        row.finished = m.finished;
        row.speed = m.plan_speed;
        if m.plan.role == Role::Slave {
            row.distance_to_master = m.distance_to_master;
            row.error = if m.tc1_known { m.error } else { f64::NAN };
        } else {
            row.distance_to_master = 0.0;
            row.error = 0.0;
        }
        if m.active {
            team_progress = team_progress.min(m.progress.max(0.0));
            let eta = match source {
                ProgressSource::Vehicle if m.vehicle_eta >= 0.0 => m.vehicle_eta,
                _ => (m.plan.path.length() - m.arc).max(0.0) / m.plan_speed.max(speed * 0.1),
            };
            team_eta = team_eta.max(eta);
        }
    }
    st.team_progress = if team_progress.is_finite() {
        team_progress
    } else {
        0.0
    };
    st.team_eta = team_eta;
}
