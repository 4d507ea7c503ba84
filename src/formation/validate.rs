//! Mission validation (method section 7): nothing reaches a vehicle unless every
//! check passes. Each failure names the field.

use super::error::{FormationError, Invalid};
use super::mission::{Epsilon, Mission, Role};
use crate::geo::{Wgs84, haversine_distance};

/// Most waypoints a mission may have (bounds every allocation made from it).
pub const MAX_WAYPOINTS: usize = 1000;
/// Most members a team may have.
pub const MAX_MEMBERS: usize = 200;
/// Deepest plan depth, m (DUNE's Absolute Maximum Depth on the LAUV simulator).
pub const MAX_DEPTH: f64 = 100.0;

/// Collects every failure: a check that fails records its error and the
/// validation goes on, so the operator sees all the problems of a mission at once.
#[derive(Debug, Default)]
struct Checks {
    errors: Vec<FormationError>,
}

impl Checks {
    fn fail(&mut self, field: impl Into<String>, reason: Invalid) -> bool {
        self.errors.push(FormationError::field(field, reason));
        false
    }

    fn finite(&mut self, field: &str, v: f64) -> bool {
        v.is_finite() || self.fail(field, Invalid::NotFinite { value: v })
    }

    fn positive(&mut self, field: &str, v: f64) -> bool {
        self.finite(field, v) && (v > 0.0 || self.fail(field, Invalid::NotPositive { value: v }))
    }

    fn in_range(&mut self, field: &str, v: f64, min: f64, max: f64) -> bool {
        self.finite(field, v)
            && ((min..=max).contains(&v)
                || self.fail(field, Invalid::OutOfRange { value: v, min, max }))
    }
}

/// Longest mission or member name.
pub const MAX_NAME_LEN: usize = 64;

/// A mission name: the base of every IMC plan id sent to the vehicles
/// (`<mission>_<vehicle>`, see [`crate::formation::request::mission_plan_id`])
/// and nothing else (it names no ROS entity), so it may hold what DUNE and
/// Neptus accept in plan ids: ASCII letters, digits, `_`, `-` and `.`,
/// starting with a letter or digit, at most [`MAX_NAME_LEN`] characters (e.g.
/// `thesis-2018-U`, `survey.v2`).
pub fn is_valid_mission_name(name: &str) -> bool {
    mission_name_problem(name).is_none()
}

/// Why `name` is not a valid mission name, or `None` when it is.
pub fn mission_name_problem(name: &str) -> Option<String> {
    let Some(first) = name.chars().next() else {
        return Some("it is empty".to_owned());
    };
    if name.len() > MAX_NAME_LEN {
        return Some(format!("it is longer than {MAX_NAME_LEN} characters"));
    }
    if !first.is_ascii_alphanumeric() {
        return Some(format!("it starts with {first:?}, not a letter or digit"));
    }
    name.chars()
        .find(|&c| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.')))
        .map(|c| format!("{c:?} is not a letter, digit, '_', '-' or '.'"))
}

/// A name usable as a ROS namespace and inside an IMC plan id (member names).
pub fn is_valid_name(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic())
        && name.len() <= MAX_NAME_LEN
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

impl Mission {
    /// Check every field (method section 7 plus the option ranges). The first
    /// failure is returned (in the order of [`Mission::validate_all`]); nothing
    /// is changed.
    pub fn validate(&self) -> Result<(), FormationError> {
        match self.validate_all().into_iter().next() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Every failure of every check, in field order (empty = valid). A check
    /// that depends on another field (the speed within the limits, `d_min`
    /// against the offsets, a leg's length) runs only when that field is valid,
    /// so one mistake is reported once. Per-entry checks are skipped when a
    /// list holds more entries than allowed (its count is the error).
    pub fn validate_all(&self) -> Vec<FormationError> {
        let mut c = Checks::default();
        if let Some(reason) = mission_name_problem(&self.name) {
            c.fail(
                "name",
                Invalid::BadMissionName {
                    name: self.name.clone(),
                    reason,
                },
            );
        }
        self.validate_team(&mut c);
        self.validate_waypoints(&mut c);
        let lim = self.speed_limits;
        let min_ok = c.positive("speed_limits.min", lim.min);
        let limits_ok = if min_ok {
            c.in_range("speed_limits.max", lim.max, lim.min, f64::MAX)
        } else {
            c.positive("speed_limits.max", lim.max);
            false
        };
        if c.finite("speed", self.speed) && limits_ok && !(lim.min..=lim.max).contains(&self.speed)
        {
            c.fail(
                "speed",
                Invalid::SpeedOutsideLimits {
                    speed: self.speed,
                    min: lim.min,
                    max: lim.max,
                },
            );
        }
        c.in_range("depth", self.depth, 0.0, MAX_DEPTH);
        self.validate_constraints(&mut c);
        self.validate_method(&mut c);
        c.errors
    }

    fn validate_team(&self, c: &mut Checks) {
        let n = self.team.len();
        if !(2..=MAX_MEMBERS).contains(&n) {
            c.fail(
                "team",
                Invalid::Count {
                    count: n,
                    min: 2,
                    max: MAX_MEMBERS,
                },
            );
            if n > MAX_MEMBERS {
                return;
            }
        }
        let masters = self.team.iter().filter(|m| m.role == Role::Master).count();
        if masters != 1 && n > 0 {
            c.fail("team", Invalid::MasterCount { count: masters });
        }
        for (i, m) in self.team.iter().enumerate() {
            if !is_valid_name(&m.name) {
                c.fail(
                    format!("team[{i}].name"),
                    Invalid::BadName {
                        name: m.name.clone(),
                    },
                );
            } else if self.team[..i].iter().any(|o| o.name == m.name) {
                c.fail(
                    format!("team[{i}].name"),
                    Invalid::Duplicate {
                        name: m.name.clone(),
                    },
                );
            }
            let east = c.finite(&format!("team[{i}].east"), m.east);
            let north = c.finite(&format!("team[{i}].north"), m.north);
            if !(east && north) {
                continue;
            }
            match m.role {
                Role::Master if m.east != 0.0 || m.north != 0.0 => {
                    c.fail(format!("team[{i}]"), Invalid::MasterOffset);
                }
                Role::Slave if m.east == 0.0 && m.north == 0.0 => {
                    c.fail(format!("team[{i}]"), Invalid::ZeroOffset);
                }
                _ => {}
            }
        }
    }

    fn validate_waypoints(&self, c: &mut Checks) {
        let n = self.waypoints.len();
        if !(2..=MAX_WAYPOINTS).contains(&n) {
            c.fail(
                "waypoints",
                Invalid::Count {
                    count: n,
                    min: 2,
                    max: MAX_WAYPOINTS,
                },
            );
            if n > MAX_WAYPOINTS {
                return;
            }
        }
        let mut prev: Option<Wgs84> = None;
        for (i, w) in self.waypoints.iter().enumerate() {
            let lat = c.in_range(&format!("waypoints[{i}].lat"), w.lat, -90.0, 90.0);
            let lon = c.in_range(&format!("waypoints[{i}].lon"), w.lon, -180.0, 180.0);
            if !(lat && lon) {
                prev = None;
                continue;
            }
            let p = Wgs84::from_degrees(w.lat, w.lon, 0.0);
            // Below a centimetre a leg has no direction for the lead-in or guidance.
            if let Some(q) = prev
                && haversine_distance(p, q) < 0.01
            {
                c.fail(format!("waypoints[{i}]"), Invalid::ZeroLengthLeg);
            }
            prev = Some(p);
        }
    }

    fn validate_constraints(&self, c: &mut Checks) {
        let k = &self.constraints;
        match k.epsilon {
            Epsilon::Percent(l) => {
                if c.positive("constraints.epsilon.percent", l) {
                    c.in_range("constraints.epsilon.percent", l, 0.0, 100.0);
                }
            }
            Epsilon::Metres(m) => {
                c.positive("constraints.epsilon.metres", m);
            }
        }
        // d_min must be below every desired pairwise distance (master-slave and
        // slave-slave, from the offsets); the first pair it is not below is named.
        if c.in_range("constraints.d_min", k.d_min, 0.0, f64::MAX) && self.team.len() <= MAX_MEMBERS
        {
            let too_close = self.team.iter().enumerate().find_map(|(i, a)| {
                self.team.iter().skip(i + 1).find_map(|b| {
                    let distance = (a.east - b.east).hypot(a.north - b.north);
                    (k.d_min >= distance).then(|| Invalid::DminTooLarge {
                        d_min: k.d_min,
                        distance,
                        a: a.name.clone(),
                        b: b.name.clone(),
                    })
                })
            });
            if let Some(reason) = too_close {
                c.fail("constraints.d_min", reason);
            }
        }
        c.positive("constraints.master_wait_max", k.master_wait_max);
        if c.positive("constraints.restore_fraction", k.restore_fraction) {
            c.in_range("constraints.restore_fraction", k.restore_fraction, 0.0, 1.0);
        }
        if c.positive("constraints.resume_fraction", k.resume_fraction) {
            c.in_range("constraints.resume_fraction", k.resume_fraction, 0.0, 1.0);
        }
        c.positive("constraints.infeasible_duration", k.infeasible_duration);
        c.positive("constraints.link_timeout", k.link_timeout);
    }

    fn validate_method(&self, c: &mut Checks) {
        let m = &self.method;
        c.in_range(
            "method.prediction_horizon",
            m.prediction_horizon,
            0.0,
            600.0,
        );
        if c.finite("method.retreat_factor", m.retreat_factor) && m.retreat_factor <= 1.0 {
            c.fail(
                "method.retreat_factor",
                Invalid::OutOfRange {
                    value: m.retreat_factor,
                    min: 1.0,
                    max: f64::MAX,
                },
            );
        }
        c.in_range("method.tc2_guard_time", m.tc2_guard_time, 0.0, 600.0);
        c.in_range("method.lead_in", m.lead_in, 0.0, 10_000.0);
        c.positive("method.station_keeping_radius", m.station_keeping_radius);
        c.in_range("method.goto_tolerance", m.goto_tolerance, 0.0, 1000.0);
        c.in_range(
            "method.hold_radius_fraction",
            m.hold_radius_fraction,
            0.0,
            10.0,
        );
        c.in_range("method.release_fraction", m.release_fraction, 0.05, 1.0);
        c.in_range("method.release_timeout", m.release_timeout, 0.0, 3600.0);
        let s = &m.speed_sync;
        c.in_range("method.speed_sync.gain", s.gain, 0.0, 1000.0);
        c.in_range(
            "method.speed_sync.speed_threshold",
            s.speed_threshold,
            0.0,
            10.0,
        );
        c.in_range(
            "method.speed_sync.min_interval",
            s.min_interval,
            0.0,
            3600.0,
        );
    }
}
