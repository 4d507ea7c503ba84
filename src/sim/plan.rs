//! Plan parsing and validation, like DUNE's Plan.Engine does before executing.
//!
//! A [`PlanSpecification`] becomes a [`ParsedPlan`]: validated maneuvers converted to
//! simulator terms ([`ManeuverSpec`]) and the transition graph (only the **first**
//! outgoing transition of a maneuver is ever followed, its condition text ignored).
//! Every rejection is a [`PlanError`] whose text goes into the FAILURE reply.
//!
//! The model is a surface vehicle: `z` is checked (finite, not deeper than the
//! vehicle's maximum depth) but not followed.

use crate::geo::Wgs84;
use crate::imc::plan_graph::{PlanGraphError, check_plan_graph};
use crate::imc::{
    Goto, Loiter, LoiterDirection, LoiterType, Message, PlanManeuver, PlanSpecification,
    SpeedUnits, StationKeeping, ZUnits,
};

/// Why a plan (or a single maneuver) was refused. The `Display` text is the
/// `info` of the FAILURE reply.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// No maneuvers at all.
    #[error("plan has no maneuvers")]
    NoManeuvers,
    /// Two maneuvers share an id.
    #[error("maneuver id '{0}' is used twice")]
    DuplicateManeuver(String),
    /// A PlanManeuver without a maneuver message.
    #[error("maneuver '{0}' has no maneuver data")]
    MissingData(String),
    /// A maneuver type this simulator has no task for.
    #[error("maneuver '{id}': unsupported maneuver type {kind}")]
    UnsupportedManeuver {
        /// Maneuver id.
        id: String,
        /// Message name or id of the maneuver.
        kind: String,
    },
    /// A field out of range (NaN coordinates, negative speed...).
    #[error("maneuver '{id}': invalid {field}")]
    InvalidField {
        /// Maneuver id.
        id: String,
        /// Which field, with its value.
        field: String,
    },
    /// Deeper than the vehicle's absolute maximum depth.
    #[error("maneuver '{id}': depth {depth} m exceeds the maximum depth of {max} m")]
    TooDeep {
        /// Maneuver id.
        id: String,
        /// Requested depth, m.
        depth: f32,
        /// Limit, m.
        max: f64,
    },
    /// `start_man_id` names no maneuver.
    #[error("invalid start maneuver '{0}'")]
    InvalidStart(String),
    /// A transition from a maneuver that does not exist.
    #[error("transition from unknown maneuver '{0}'")]
    UnknownSource(String),
    /// A transition to a maneuver that does not exist.
    #[error("transition from '{from}' to unknown maneuver '{to}'")]
    UnknownDestination {
        /// Source maneuver.
        from: String,
        /// Missing destination.
        to: String,
    },
    /// A non-start maneuver nothing leads to.
    #[error("maneuver '{0}' is unreachable: no incoming transition")]
    Unreachable(String),
}

/// Speed conversion used when a maneuver gives RPM or percentage (ours, LAUV-like).
pub fn speed_to_mps(speed: f32, units: SpeedUnits) -> Option<f64> {
    let s = f64::from(speed);
    if !s.is_finite() || s <= 0.0 {
        return None;
    }
    match units {
        SpeedUnits::METERS_PS => Some(s),
        // About 1 m/s per 1000 RPM on a LAUV.
        SpeedUnits::RPM => Some(s / 1000.0),
        // 100 % = the LAUV's top speed of 2 m/s.
        SpeedUnits::PERCENTAGE => Some(s / 100.0 * 2.0),
        _ => None,
    }
}

/// A validated maneuver in simulator terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ManeuverSpec {
    /// Goto a point.
    Goto {
        /// Target (surface).
        target: Wgs84,
        /// Speed, m/s.
        speed_mps: f64,
        /// Timeout, s (0 = none).
        timeout_s: u16,
    },
    /// Stay within a radius of a point for a duration.
    StationKeeping {
        /// Centre.
        center: Wgs84,
        /// Radius, m.
        radius_m: f64,
        /// Duration, s (0 = forever).
        duration_s: u16,
        /// Transit speed, m/s.
        speed_mps: f64,
    },
    /// Circle a point for a duration.
    Loiter {
        /// Centre.
        center: Wgs84,
        /// Radius, m.
        radius_m: f64,
        /// Duration, s (0 = forever).
        duration_s: u16,
        /// Speed, m/s.
        speed_mps: f64,
        /// Clockwise.
        clockwise: bool,
        /// Timeout, s (0 = none).
        timeout_s: u16,
    },
}

impl ManeuverSpec {
    /// IMC id of the maneuver message (PlanControlState.man_type).
    pub fn imc_id(&self) -> u16 {
        match self {
            ManeuverSpec::Goto { .. } => Goto::ID,
            ManeuverSpec::StationKeeping { .. } => StationKeeping::ID,
            ManeuverSpec::Loiter { .. } => Loiter::ID,
        }
    }

    /// The point the maneuver goes to.
    pub fn waypoint(&self) -> Wgs84 {
        match *self {
            ManeuverSpec::Goto { target, .. } => target,
            ManeuverSpec::StationKeeping { center, .. } | ManeuverSpec::Loiter { center, .. } => {
                center
            }
        }
    }

    /// Speed, m/s.
    pub fn speed_mps(&self) -> f64 {
        match *self {
            ManeuverSpec::Goto { speed_mps, .. }
            | ManeuverSpec::StationKeeping { speed_mps, .. }
            | ManeuverSpec::Loiter { speed_mps, .. } => speed_mps,
        }
    }

    /// Time spent at the waypoint (station keeping, loiter), s; `None` = forever.
    pub fn dwell_s(&self) -> Option<f64> {
        match *self {
            ManeuverSpec::Goto { .. } => Some(0.0),
            ManeuverSpec::StationKeeping { duration_s, .. }
            | ManeuverSpec::Loiter { duration_s, .. } => {
                (duration_s > 0).then_some(f64::from(duration_s))
            }
        }
    }

    /// Distance from the waypoint at which the maneuver counts as "there", m.
    pub fn arrival_offset_m(&self) -> f64 {
        match *self {
            ManeuverSpec::Goto { .. } => 0.0,
            ManeuverSpec::StationKeeping { radius_m, .. }
            | ManeuverSpec::Loiter { radius_m, .. } => radius_m,
        }
    }
}

/// Where a maneuver leads when it is done (the shared plan structure check
/// computes it).
pub use crate::imc::plan_graph::Next;

/// One maneuver of a parsed plan.
#[derive(Debug, Clone, PartialEq)]
pub struct ParsedManeuver {
    /// PlanManeuver id.
    pub id: String,
    /// What to do.
    pub spec: ManeuverSpec,
    /// First outgoing transition.
    pub next: Next,
}

/// A validated plan.
#[derive(Debug, Clone, PartialEq)]
pub struct ParsedPlan {
    /// The specification as received.
    pub spec: PlanSpecification,
    /// Maneuvers in specification order.
    pub maneuvers: Vec<ParsedManeuver>,
    /// Index of the start maneuver.
    pub start: usize,
    /// Some maneuver has more than one outgoing transition.
    pub nonlinear: bool,
}

impl ParsedPlan {
    /// Maneuver indices in execution order following first transitions from the
    /// start, and whether that walk comes back to a maneuver already visited (cyclic).
    pub fn sequence(&self) -> (Vec<usize>, bool) {
        let mut seq = Vec::new();
        let mut visited = vec![false; self.maneuvers.len()];
        let mut cur = Some(self.start);
        while let Some(i) = cur {
            match visited.get_mut(i) {
                Some(v) if *v => return (seq, true),
                Some(v) => *v = true,
                None => break,
            }
            seq.push(i);
            cur = match self.maneuvers.get(i).map(|m| m.next) {
                Some(Next::Maneuver(j)) => Some(j),
                _ => None,
            };
        }
        (seq, false)
    }
}

/// The abbreviation DUNE uses as the single maneuver id of a one-maneuver plan.
pub fn maneuver_abbrev(m: &Message) -> String {
    m.name()
        .map(str::to_owned)
        .unwrap_or_else(|| m.id().to_string())
}

/// Wraps a single maneuver message into a plan named `plan_id` whose one maneuver is
/// named after the message (DUNE: "Goto", "Loiter", ...).
pub fn single_maneuver_plan(plan_id: &str, maneuver: &Message) -> PlanSpecification {
    let id = maneuver_abbrev(maneuver);
    PlanSpecification {
        plan_id: plan_id.into(),
        start_man_id: id.as_str().into(),
        maneuvers: vec![PlanManeuver {
            maneuver_id: id.as_str().into(),
            data: Some(Box::new(maneuver.clone())),
            ..Default::default()
        }],
        ..Default::default()
    }
}

/// True for the maneuver messages a PlanManeuver may carry (supported or not).
pub fn is_maneuver(m: &Message) -> bool {
    matches!(
        m,
        Message::Goto(_)
            | Message::Loiter(_)
            | Message::StationKeeping(_)
            | Message::FollowPath(_)
            | Message::FollowTrajectory(_)
            | Message::Teleoperation(_)
    )
}

fn position(id: &str, lat: f64, lon: f64) -> Result<Wgs84, PlanError> {
    let p = Wgs84 {
        lat,
        lon,
        height: 0.0,
    };
    if !p.is_valid() {
        return Err(PlanError::InvalidField {
            id: id.into(),
            field: format!("coordinates ({lat}, {lon})"),
        });
    }
    Ok(p)
}

fn speed(id: &str, s: f32, units: SpeedUnits) -> Result<f64, PlanError> {
    speed_to_mps(s, units).ok_or_else(|| PlanError::InvalidField {
        id: id.into(),
        field: format!("speed {s} (units {})", units.0),
    })
}

fn depth(id: &str, z: f32, units: ZUnits, max_depth_m: f64) -> Result<(), PlanError> {
    if !z.is_finite() {
        return Err(PlanError::InvalidField {
            id: id.into(),
            field: format!("z {z}"),
        });
    }
    if units == ZUnits::DEPTH && f64::from(z) > max_depth_m {
        return Err(PlanError::TooDeep {
            id: id.into(),
            depth: z,
            max: max_depth_m,
        });
    }
    Ok(())
}

fn radius(id: &str, r: f32) -> Result<f64, PlanError> {
    let r = f64::from(r);
    if !r.is_finite() || r <= 0.0 {
        return Err(PlanError::InvalidField {
            id: id.into(),
            field: format!("radius {r}"),
        });
    }
    Ok(r)
}

/// Converts one maneuver message (already known to be present) into simulator terms.
pub fn parse_maneuver(id: &str, m: &Message, max_depth_m: f64) -> Result<ManeuverSpec, PlanError> {
    match m {
        Message::Goto(g) => {
            depth(id, g.z, g.z_units, max_depth_m)?;
            Ok(ManeuverSpec::Goto {
                target: position(id, g.lat, g.lon)?,
                speed_mps: speed(id, g.speed, g.speed_units)?,
                timeout_s: g.timeout,
            })
        }
        Message::StationKeeping(s) => {
            depth(id, s.z, s.z_units, max_depth_m)?;
            Ok(ManeuverSpec::StationKeeping {
                center: position(id, s.lat, s.lon)?,
                radius_m: radius(id, s.radius)?,
                duration_s: s.duration,
                speed_mps: speed(id, s.speed, s.speed_units)?,
            })
        }
        Message::Loiter(l) => {
            depth(id, l.z, l.z_units, max_depth_m)?;
            let center = position(id, l.lat, l.lon)?;
            let speed_mps = speed(id, l.speed, l.speed_units)?;
            let clockwise = l.direction != LoiterDirection::CCLOCKW;
            let radius_m = match l.r#type {
                LoiterType::DEFAULT | LoiterType::CIRCULAR => radius(id, l.radius)?,
                // Hovering is station keeping on the spot: model it as a small circle.
                LoiterType::HOVER => radius(id, l.radius).unwrap_or(5.0),
                other => {
                    return Err(PlanError::UnsupportedManeuver {
                        id: id.into(),
                        kind: format!("Loiter type {}", other.name().unwrap_or("unknown")),
                    });
                }
            };
            Ok(ManeuverSpec::Loiter {
                center,
                radius_m,
                duration_s: l.duration,
                speed_mps,
                clockwise,
                timeout_s: l.timeout,
            })
        }
        other => Err(PlanError::UnsupportedManeuver {
            id: id.into(),
            kind: maneuver_abbrev(other),
        }),
    }
}

/// Validates `spec` with DUNE's parse rules and converts it. The maneuvers are
/// checked first, in order, then the plan's structure
/// ([`crate::imc::plan_graph`], the check the bridge makes too).
pub fn parse_plan(spec: &PlanSpecification, max_depth_m: f64) -> Result<ParsedPlan, PlanError> {
    if spec.maneuvers.is_empty() {
        return Err(PlanError::NoManeuvers);
    }
    let mut maneuvers: Vec<ParsedManeuver> = Vec::with_capacity(spec.maneuvers.len());
    for pm in &spec.maneuvers {
        let id = pm.maneuver_id.to_string_lossy().into_owned();
        let data = pm
            .data
            .as_deref()
            .ok_or_else(|| PlanError::MissingData(id.clone()))?;
        let parsed = parse_maneuver(&id, data, max_depth_m)?;
        maneuvers.push(ParsedManeuver {
            id,
            spec: parsed,
            next: Next::Done,
        });
    }
    let ids: Vec<&str> = maneuvers.iter().map(|m| m.id.as_str()).collect();
    let start_name = spec.start_man_id.to_string_lossy();
    let names: Vec<(String, String)> = spec
        .transitions
        .iter()
        .map(|t| {
            (
                t.source_man.to_string_lossy().into_owned(),
                t.dest_man.to_string_lossy().into_owned(),
            )
        })
        .collect();
    let edges: Vec<(&str, &str)> = names
        .iter()
        .map(|(a, b)| (a.as_str(), b.as_str()))
        .collect();
    let id_at = |i: usize| ids.get(i).map_or_else(String::new, |s| (*s).to_owned());
    let edge_at = |t: usize| names.get(t).cloned().unwrap_or_default();
    let graph = check_plan_graph(&ids, &start_name, &edges).map_err(|e| match e {
        PlanGraphError::DuplicateManeuver(i) => PlanError::DuplicateManeuver(id_at(i)),
        PlanGraphError::InvalidStart => PlanError::InvalidStart(start_name.clone().into_owned()),
        PlanGraphError::UnknownSource(t) => PlanError::UnknownSource(edge_at(t).0),
        PlanGraphError::UnknownDestination(t) => {
            let (from, to) = edge_at(t);
            PlanError::UnknownDestination { from, to }
        }
        PlanGraphError::Unreachable(i) => PlanError::Unreachable(id_at(i)),
    })?;
    for (m, next) in maneuvers.iter_mut().zip(&graph.next) {
        m.next = *next;
    }
    Ok(ParsedPlan {
        spec: spec.clone(),
        maneuvers,
        start: graph.start,
        nonlinear: graph.nonlinear,
    })
}
