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

fn finite(field: &str, v: f64) -> Result<f64, FormationError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(FormationError::field(
            field,
            Invalid::NotFinite { value: v },
        ))
    }
}

fn positive(field: &str, v: f64) -> Result<f64, FormationError> {
    finite(field, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(FormationError::field(
            field,
            Invalid::NotPositive { value: v },
        ))
    }
}

fn in_range(field: &str, v: f64, min: f64, max: f64) -> Result<f64, FormationError> {
    finite(field, v)?;
    if (min..=max).contains(&v) {
        Ok(v)
    } else {
        Err(FormationError::field(
            field,
            Invalid::OutOfRange { value: v, min, max },
        ))
    }
}

/// A name usable as a ROS namespace and inside an IMC plan id.
pub fn is_valid_name(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic())
        && name.len() <= 64
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

impl Mission {
    /// Check every field (method section 7 plus the option ranges). The first
    /// failure is returned; nothing is changed.
    pub fn validate(&self) -> Result<(), FormationError> {
        if !is_valid_name(&self.name) {
            return Err(FormationError::field(
                "name",
                Invalid::BadName {
                    name: self.name.clone(),
                },
            ));
        }
        self.validate_team()?;
        self.validate_waypoints()?;
        let lim = self.speed_limits;
        positive("speed_limits.min", lim.min)?;
        in_range("speed_limits.max", lim.max, lim.min, f64::MAX)?;
        finite("speed", self.speed)?;
        if !(lim.min..=lim.max).contains(&self.speed) {
            return Err(FormationError::field(
                "speed",
                Invalid::SpeedOutsideLimits {
                    speed: self.speed,
                    min: lim.min,
                    max: lim.max,
                },
            ));
        }
        in_range("depth", self.depth, 0.0, MAX_DEPTH)?;
        self.validate_constraints()?;
        self.validate_method()
    }

    fn validate_team(&self) -> Result<(), FormationError> {
        let n = self.team.len();
        if !(2..=MAX_MEMBERS).contains(&n) {
            return Err(FormationError::field(
                "team",
                Invalid::Count {
                    count: n,
                    min: 2,
                    max: MAX_MEMBERS,
                },
            ));
        }
        let masters = self.team.iter().filter(|m| m.role == Role::Master).count();
        if masters != 1 {
            return Err(FormationError::field(
                "team",
                Invalid::MasterCount { count: masters },
            ));
        }
        for (i, m) in self.team.iter().enumerate() {
            if !is_valid_name(&m.name) {
                return Err(FormationError::field(
                    format!("team[{i}].name"),
                    Invalid::BadName {
                        name: m.name.clone(),
                    },
                ));
            }
            if self.team[..i].iter().any(|o| o.name == m.name) {
                return Err(FormationError::field(
                    format!("team[{i}].name"),
                    Invalid::Duplicate {
                        name: m.name.clone(),
                    },
                ));
            }
            finite(&format!("team[{i}].east"), m.east)?;
            finite(&format!("team[{i}].north"), m.north)?;
            match m.role {
                Role::Master if m.east != 0.0 || m.north != 0.0 => {
                    return Err(FormationError::field(
                        format!("team[{i}]"),
                        Invalid::MasterOffset,
                    ));
                }
                Role::Slave if m.east == 0.0 && m.north == 0.0 => {
                    return Err(FormationError::field(
                        format!("team[{i}]"),
                        Invalid::ZeroOffset,
                    ));
                }
                _ => {}
            }
        }
        Ok(())
    }

    fn validate_waypoints(&self) -> Result<(), FormationError> {
        let n = self.waypoints.len();
        if !(2..=MAX_WAYPOINTS).contains(&n) {
            return Err(FormationError::field(
                "waypoints",
                Invalid::Count {
                    count: n,
                    min: 2,
                    max: MAX_WAYPOINTS,
                },
            ));
        }
        let mut prev: Option<Wgs84> = None;
        for (i, w) in self.waypoints.iter().enumerate() {
            in_range(&format!("waypoints[{i}].lat"), w.lat, -90.0, 90.0)?;
            in_range(&format!("waypoints[{i}].lon"), w.lon, -180.0, 180.0)?;
            let p = Wgs84::from_degrees(w.lat, w.lon, 0.0);
            if let Some(q) = prev {
                // Below a centimetre a leg has no direction for the lead-in or guidance.
                if haversine_distance(p, q) < 0.01 {
                    return Err(FormationError::field(
                        format!("waypoints[{i}]"),
                        Invalid::ZeroLengthLeg,
                    ));
                }
            }
            prev = Some(p);
        }
        Ok(())
    }

    fn validate_constraints(&self) -> Result<(), FormationError> {
        let c = &self.constraints;
        match c.epsilon {
            Epsilon::Percent(l) => {
                positive("constraints.epsilon.percent", l)?;
                in_range("constraints.epsilon.percent", l, 0.0, 100.0)?;
            }
            Epsilon::Metres(m) => {
                positive("constraints.epsilon.metres", m)?;
            }
        }
        in_range("constraints.d_min", c.d_min, 0.0, f64::MAX)?;
        // d_min must be below every desired pairwise distance (master-slave and
        // slave-slave, from the offsets).
        for (i, a) in self.team.iter().enumerate() {
            for b in self.team.iter().skip(i + 1) {
                let distance = (a.east - b.east).hypot(a.north - b.north);
                if c.d_min >= distance {
                    return Err(FormationError::field(
                        "constraints.d_min",
                        Invalid::DminTooLarge {
                            d_min: c.d_min,
                            distance,
                            a: a.name.clone(),
                            b: b.name.clone(),
                        },
                    ));
                }
            }
        }
        positive("constraints.master_wait_max", c.master_wait_max)?;
        positive("constraints.resume_fraction", c.resume_fraction)?;
        in_range("constraints.resume_fraction", c.resume_fraction, 0.0, 1.0)?;
        positive("constraints.infeasible_duration", c.infeasible_duration)?;
        positive("constraints.link_timeout", c.link_timeout)?;
        Ok(())
    }

    fn validate_method(&self) -> Result<(), FormationError> {
        let m = &self.method;
        in_range(
            "method.prediction_horizon",
            m.prediction_horizon,
            0.0,
            600.0,
        )?;
        finite("method.retreat_factor", m.retreat_factor)?;
        if m.retreat_factor <= 1.0 {
            return Err(FormationError::field(
                "method.retreat_factor",
                Invalid::OutOfRange {
                    value: m.retreat_factor,
                    min: 1.0,
                    max: f64::MAX,
                },
            ));
        }
        in_range("method.lead_in", m.lead_in, 0.0, 10_000.0)?;
        positive("method.station_keeping_radius", m.station_keeping_radius)?;
        in_range("method.goto_tolerance", m.goto_tolerance, 0.0, 1000.0)?;
        let s = &m.speed_sync;
        in_range("method.speed_sync.gain", s.gain, 0.0, 1000.0)?;
        in_range(
            "method.speed_sync.speed_threshold",
            s.speed_threshold,
            0.0,
            10.0,
        )?;
        in_range(
            "method.speed_sync.min_interval",
            s.min_interval,
            0.0,
            3600.0,
        )?;
        Ok(())
    }
}
