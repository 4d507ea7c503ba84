//! The plain data a run's figures are drawn from. A bag reader
//! ([`super::from_bag`]) and a JSON summary both fill it, so the drawing
//! code knows nothing about bags or ROS types.
//!
//! # Units
//! Times in seconds since the start of the run; positions in metres east and
//! north of one common origin for every vehicle and path; speeds in m/s;
//! progress in percent.

use serde::{Deserialize, Serialize};

/// Everything the figures show.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunData {
    /// Common origin of the east/north coordinates (degrees), if known.
    #[serde(default)]
    pub origin_deg: Option<[f64; 2]>,
    /// One track per vehicle.
    #[serde(default)]
    pub vehicles: Vec<Track>,
    /// Planned paths.
    #[serde(default)]
    pub paths: Vec<PlannedPath>,
    /// Formation events.
    #[serde(default)]
    pub events: Vec<RunEvent>,
    /// Formation status per member.
    #[serde(default)]
    pub members: Vec<MemberSeries>,
}

/// Where a vehicle went.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Track {
    /// ROS vehicle name.
    pub vehicle: String,
    /// Samples in time order.
    pub samples: Vec<TrackSample>,
}

/// One navigation sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSample {
    /// s since the run start.
    pub t: f64,
    /// m east of the origin.
    pub east: f64,
    /// m north of the origin.
    pub north: f64,
    /// Speed over ground, m/s, if measured.
    #[serde(default)]
    pub speed: Option<f64>,
}

/// A vehicle's planned path.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannedPath {
    /// ROS vehicle name.
    pub vehicle: String,
    /// Waypoints, `[east, north]` metres.
    pub points: Vec<[f64; 2]>,
}

/// A formation event.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunEvent {
    /// s since the run start.
    pub t: f64,
    /// Kind, e.g. `STRATEGY_CS1` (short label derived from it).
    pub kind: String,
    /// Vehicles concerned.
    #[serde(default)]
    pub vehicles: Vec<String>,
    /// Description.
    #[serde(default)]
    pub text: String,
}

/// Formation status of one member over time.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MemberSeries {
    /// ROS vehicle name.
    pub vehicle: String,
    /// Whether it is the master.
    #[serde(default)]
    pub master: bool,
    /// Samples in time order.
    pub samples: Vec<StatusSample>,
}

/// One status sample of a member.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StatusSample {
    /// s since the run start.
    pub t: f64,
    /// %, 0..100 (negative: unknown).
    pub progress: f64,
    /// m.
    pub distance_to_master: f64,
    /// m.
    pub desired_distance: f64,
    /// m, allowed deviation.
    pub epsilon: f64,
    /// m, the TC1 error the coordinator checks against `epsilon` (with
    /// `tc1_check: position_error`, the distance to the slave's formation
    /// position, which can exceed epsilon while the distance to the master is
    /// inside its band); NaN when unknown (older files).
    #[serde(default = "unknown")]
    pub error: f64,
}

fn unknown() -> f64 {
    f64::NAN
}

impl RunEvent {
    /// Short label for a marker: `CS1` for `STRATEGY_CS1`, else the kind.
    pub fn label(&self) -> String {
        match self.kind.as_str() {
            "CONSTRAINT_VIOLATION" => "TC1!".to_string(),
            k => k.strip_prefix("STRATEGY_").unwrap_or(k).to_string(),
        }
    }
}

impl Track {
    /// Position at time `t` (the last sample at or before it, else the first).
    pub fn position_at(&self, t: f64) -> Option<(f64, f64)> {
        let before = self.samples.iter().rev().find(|s| s.t <= t);
        before
            .or_else(|| self.samples.first())
            .map(|s| (s.east, s.north))
    }
}

impl RunData {
    /// Whether there is nothing to draw.
    pub fn is_empty(&self) -> bool {
        self.vehicles.iter().all(|v| v.samples.is_empty())
            && self.paths.is_empty()
            && self.members.iter().all(|m| m.samples.is_empty())
    }

    /// The track of `vehicle`.
    pub fn track(&self, vehicle: &str) -> Option<&Track> {
        self.vehicles.iter().find(|t| t.vehicle == vehicle)
    }
}
