//! The mission model: what the operator gives (team, waypoints, speed, depth,
//! constraints, method and its options). Deserialised from YAML with
//! `deny_unknown_fields`; every option has its default in one place (the
//! `Default` impls below). Validation is in [`super::validate`].

use serde::{Deserialize, Serialize};

/// A formation mission as loaded from `config/missions/*.yaml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mission {
    /// Mission name; the base of every IMC plan id sent to the vehicles.
    pub name: String,
    /// Team members in priority order (the master first in priority whatever its
    /// position, then the slaves in this order).
    pub team: Vec<MemberSpec>,
    /// The master's waypoints, degrees (at least two).
    pub waypoints: Vec<Waypoint>,
    /// Plan speed, m/s (thesis: 1 m/s).
    pub speed: f64,
    /// Plan depth, m (thesis: 0, surface).
    #[serde(default)]
    pub depth: f64,
    /// Speed limits of the vehicles, m/s (LAUV 0.5-2).
    #[serde(default)]
    pub speed_limits: SpeedLimits,
    /// The formation constraints and supervision thresholds.
    pub constraints: Constraints,
    /// The control method and its options.
    #[serde(default)]
    pub method: MethodOptions,
}

/// A team member.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MemberSpec {
    /// Vehicle name (ROS-safe: letters, digits, `_`; starts with a letter).
    pub name: String,
    /// Master or slave.
    pub role: Role,
    /// Offset from the master, metres east (slaves only; the master has none).
    #[serde(default)]
    pub east: f64,
    /// Offset from the master, metres north (slaves only).
    #[serde(default)]
    pub north: f64,
}

impl MemberSpec {
    /// Desired master-slave distance `d_ms = sqrt(east^2 + north^2)`, metres.
    pub fn desired_distance(&self) -> f64 {
        self.east.hypot(self.north)
    }
}

/// Role of a member in the team.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// The reference vehicle (exactly one).
    Master,
    /// Keeps a fixed east/north offset from the master.
    Slave,
}

/// A waypoint in degrees (the operator's edge; radians inside).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Waypoint {
    /// Latitude, degrees.
    pub lat: f64,
    /// Longitude, degrees.
    pub lon: f64,
}

/// Vehicle speed limits, m/s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedLimits {
    /// Lowest plan speed, m/s.
    pub min: f64,
    /// Highest plan speed, m/s.
    pub max: f64,
}

impl Default for SpeedLimits {
    fn default() -> Self {
        Self { min: 0.5, max: 2.0 }
    }
}

/// Allowed deviation of a slave (TC1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum Epsilon {
    /// Percentage `l` of the desired distance: `epsilon = d_ms * l / 100` (the thesis rules).
    Percent(f64),
    /// Directly in metres, the same for every slave ([beyond the thesis]).
    Metres(f64),
}

impl Epsilon {
    /// Epsilon in metres for a slave at desired distance `d_ms`.
    pub fn metres_for(&self, d_ms: f64) -> f64 {
        match *self {
            Epsilon::Percent(l) => d_ms * l / 100.0,
            Epsilon::Metres(m) => m,
        }
    }
}

/// Constraints and supervision thresholds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Constraints {
    /// TC1 deviation: `{ percent: l }` or `{ metres: m }`.
    #[serde(with = "serde_yaml::with::singleton_map")]
    pub epsilon: Epsilon,
    /// TC2 minimum distance between any two vehicles, m.
    pub d_min: f64,
    /// Longest master wait (CS1/CS4), s (thesis: 30).
    #[serde(default = "defaults::master_wait_max")]
    pub master_wait_max: f64,
    /// How many times the master waits for one slave ([beyond the thesis]
    /// default 3; the thesis: once, then the slave is left behind).
    #[serde(default = "defaults::master_waits_per_slave")]
    pub master_waits_per_slave: u32,
    /// Hysteresis: a waiting vehicle resumes when the error is within
    /// `resume_fraction * epsilon` (1.0 = the thesis rules, no hysteresis).
    #[serde(default = "defaults::resume_fraction")]
    pub resume_fraction: f64,
    /// Debounce of TC1 itself: a violation (error above epsilon) counts as
    /// restored only once the error is back below `restore_fraction * epsilon`, so
    /// an error hovering at the bound is one violation, not dozens (1.0 = the thesis rules).
    #[serde(default = "defaults::restore_fraction")]
    pub restore_fraction: f64,
    /// Infeasibility: more than this many TC1 violations of one slave.
    #[serde(default = "defaults::infeasible_violations")]
    pub infeasible_violations: u32,
    /// Infeasibility: a slave violating TC1 continuously for longer than this, s.
    #[serde(default = "defaults::infeasible_duration")]
    pub infeasible_duration: f64,
    /// A member whose link is down longer than this is faulty, s.
    #[serde(default = "defaults::link_timeout")]
    pub link_timeout: f64,
}

/// Which method keeps the formation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The thesis method: cooperative strategies CS1-CS5 (the faster vehicle waits).
    #[default]
    StopAndWait,
    /// [beyond the thesis] every vehicle keeps moving, plan speeds nudged by progress error.
    SpeedSync,
}

/// Where mission progress comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ProgressSource {
    /// [beyond the thesis] arc length along the vehicle's full path, continuous through
    /// corners: each leg owns the region between the bisectors of its corners and
    /// a position is interpolated between them (`formation::progress`).
    #[default]
    Continuous,
    /// [ours, earlier] arc length of the closest point of the vehicle's full path
    /// (jumps when the closest leg changes at a corner).
    Geometric,
    /// Seed: `PlanControlState.plan_progress` as the vehicle reports it.
    Vehicle,
}

/// How a waiting vehicle waits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum WaitBehaviour {
    /// [beyond the thesis] a StationKeeping maneuver at the current position.
    #[default]
    StationKeeping,
    /// Seed: PlanControl STOP (the vehicle drifts).
    Stop,
}

/// When the prepared team is released (phase Preparing -> Ready).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Release {
    /// [beyond the thesis] each member comes to its lead-in point X along its first leg and
    /// holds there (StationKeeping, radius from epsilon); the team is ready once
    /// every member is at rest in its hold and every slave's TC1 error is within
    /// `release_fraction * epsilon`: it then leaves X together, in formation.
    Formation,
    /// Seed (and the default, measured better in the simulator's realistic
    /// preset, see the README's "Formation quality"): each member flies its
    /// prepare plan `[X, A]` to its end; ready when every member has arrived,
    /// wherever the others are.
    #[default]
    Arrived,
}

/// How TC1 is checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Tc1Check {
    /// [beyond the thesis] `|p_slave - (p_master + offset)|`.
    #[default]
    PositionError,
    /// Seed: `|d - d_ms|` (the master-slave distance band).
    DistanceBand,
}

/// How slave paths are displaced from the master's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PathModel {
    /// Seed: spherical destination point (R = 6 371 000 m).
    #[default]
    Spherical,
    /// [beyond the thesis] WGS-84 ellipsoid (DUNE's displace).
    Ellipsoidal,
}

/// Options of the speed-synchronisation method.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeedSyncOptions {
    /// Gain `k` of `u_i = u_0 (1 + k (s_master - s_i) / L)`, with `s` the arc
    /// length along the vehicle's own path and `L` that path's length.
    pub gain: f64,
    /// Re-send the remaining plan only when the speed changes by more than this, m/s.
    pub speed_threshold: f64,
    /// And at most this often, s.
    pub min_interval: f64,
}

impl Default for SpeedSyncOptions {
    fn default() -> Self {
        Self {
            gain: 20.0,
            speed_threshold: 0.05,
            min_interval: 3.0,
        }
    }
}

/// The method and its options.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MethodOptions {
    /// Stop-and-wait (thesis) or speed synchronisation ([beyond the thesis]).
    #[serde(default)]
    pub kind: Method,
    /// Progress source.
    #[serde(default)]
    pub progress_source: ProgressSource,
    /// Wait behaviour.
    #[serde(default)]
    pub wait_behaviour: WaitBehaviour,
    /// TC1 check kind.
    #[serde(default)]
    pub tc1_check: Tc1Check,
    /// TC2 prediction horizon, s (0 = off: only the current distance counts).
    #[serde(default)]
    pub prediction_horizon: f64,
    /// TC2 guard distance in units of `d_min` (> 1): a pair closer than
    /// `retreat_factor * d_min` (at most halfway to its desired distance), now or
    /// within the look-ahead, is in conflict; it is released past twice that margin.
    #[serde(default = "defaults::retreat_factor")]
    pub retreat_factor: f64,
    /// TC2 always looks this far ahead, s (the closest point of approach at the
    /// current velocities), whatever `prediction_horizon` says: a LAUV needs
    /// seconds to stop or turn. 0 = act on `prediction_horizon` only.
    #[serde(default = "defaults::tc2_guard_time")]
    pub tc2_guard_time: f64,
    /// Slave path displacement model.
    #[serde(default)]
    pub path_model: PathModel,
    /// Distance of the lead-in point X before the first waypoint, m (thesis: 20).
    #[serde(default = "defaults::lead_in")]
    pub lead_in: f64,
    /// Radius of the StationKeeping used for waiting, m, and the largest radius
    /// of the start hold (see `hold_radius_fraction`).
    #[serde(default = "defaults::station_keeping_radius")]
    pub station_keeping_radius: f64,
    /// [beyond the thesis] `release: formation`: the radius of the hold at the lead-in point
    /// follows the band: `hold_radius_fraction * epsilon` (the master: its
    /// slaves' smallest epsilon), at least [`defaults::MIN_HOLD_RADIUS`] and at
    /// most `station_keeping_radius`, so a vehicle holding there is never farther
    /// from its station than the band allows. 0 = `station_keeping_radius`.
    /// (Waits during the mission keep `station_keeping_radius`: a vehicle told to
    /// wait at cruise coasts further than a band-sized circle and would loop.)
    #[serde(default = "defaults::hold_radius_fraction")]
    pub hold_radius_fraction: f64,
    /// When the prepared team is released: `arrived` (seed, default) or `formation`.
    #[serde(default)]
    pub release: Release,
    /// `release: formation`: ready when every slave's TC1 error is within this
    /// fraction of epsilon.
    #[serde(default = "defaults::release_fraction")]
    pub release_fraction: f64,
    /// `release: formation`: ready anyway this long after every member arrived at
    /// its hold, s (the `Released` event says the formation was not reached);
    /// 0 = wait for the formation however long it takes.
    #[serde(default = "defaults::release_timeout")]
    pub release_timeout: f64,
    /// Completion radius of the vehicles' Goto, m (kept for older mission files:
    /// collision avoidance no longer aims a Goto at a nearby point).
    #[serde(default = "defaults::goto_tolerance")]
    pub goto_tolerance: f64,
    /// Speed-synchronisation options (used when `kind: speed_sync`).
    #[serde(default)]
    pub speed_sync: SpeedSyncOptions,
}

impl Default for MethodOptions {
    fn default() -> Self {
        Self {
            kind: Method::default(),
            progress_source: ProgressSource::default(),
            wait_behaviour: WaitBehaviour::default(),
            tc1_check: Tc1Check::default(),
            prediction_horizon: 0.0,
            retreat_factor: defaults::retreat_factor(),
            tc2_guard_time: defaults::tc2_guard_time(),
            path_model: PathModel::default(),
            lead_in: defaults::lead_in(),
            station_keeping_radius: defaults::station_keeping_radius(),
            hold_radius_fraction: defaults::hold_radius_fraction(),
            release: Release::default(),
            release_fraction: defaults::release_fraction(),
            release_timeout: defaults::release_timeout(),
            goto_tolerance: defaults::goto_tolerance(),
            speed_sync: SpeedSyncOptions::default(),
        }
    }
}

impl MethodOptions {
    /// The thesis' behaviour: stop-and-wait, vehicle progress, STOP to wait, the
    /// distance-band TC1 check, no prediction, spherical paths.
    pub fn thesis_rules() -> Self {
        Self {
            kind: Method::StopAndWait,
            progress_source: ProgressSource::Vehicle,
            wait_behaviour: WaitBehaviour::Stop,
            tc1_check: Tc1Check::DistanceBand,
            release: Release::Arrived,
            hold_radius_fraction: 0.0,
            ..Self::default()
        }
    }
}

/// The defaults of every optional field, in one place.
pub mod defaults {
    /// Master wait limit, s (thesis).
    pub fn master_wait_max() -> f64 {
        30.0
    }
    /// Master waits per slave ([beyond the thesis]; the thesis: once). On DUNE a
    /// master that resumes from a wait gets its speed controller's kick after a
    /// START (feed-forward plus an integrator wound up while it waited) and
    /// outruns the slave it waited for for about a minute: with one wait that slave
    /// is then left behind for good (field U, realistic preset: 35 % of the
    /// mission out of formation with 1, 11 % with 3).
    pub fn master_waits_per_slave() -> u32 {
        3
    }
    /// Hysteresis ([beyond the thesis]; 1.0 reproduces the thesis rules).
    pub fn resume_fraction() -> f64 {
        0.5
    }
    /// TC1 violation debounce ([beyond the thesis]; 1.0 reproduces the thesis rules).
    pub fn restore_fraction() -> f64 {
        0.9
    }
    /// Infeasibility after this many violations.
    pub fn infeasible_violations() -> u32 {
        5
    }
    /// Infeasibility after this long in violation, s.
    pub fn infeasible_duration() -> f64 {
        60.0
    }
    /// Link-loss timeout, s.
    pub fn link_timeout() -> f64 {
        10.0
    }
    /// Retreat factor (times d_min).
    pub fn retreat_factor() -> f64 {
        1.5
    }
    /// TC2 look-ahead that always applies, s: about the time a LAUV needs to
    /// get away after a PlanControl START (DUNE's speed loop restarts from the
    /// propeller's floor and builds thrust at ~0.1 m/s²: 0.24 to 1.5 m/s in 13 s;
    /// with 8 s, the TC2 tests on DUNE's speed model came to 4.85 m of d_min 5 m).
    pub fn tc2_guard_time() -> f64 {
        15.0
    }
    /// Lead-in distance, m (thesis).
    pub fn lead_in() -> f64 {
        20.0
    }
    /// StationKeeping radius for waits, m: larger than the distance a LAUV coasts
    /// after its propeller stops (about 8 m at 1 m/s), so that a waiting vehicle
    /// comes to rest inside the circle instead of looping back to its centre.
    pub fn station_keeping_radius() -> f64 {
        10.0
    }
    /// Smallest StationKeeping radius the band may ask for, m: a LAUV coasts and
    /// turns on a few metres, a tighter circle only makes it loop.
    pub const MIN_HOLD_RADIUS: f64 = 3.0;
    /// StationKeeping radius in units of epsilon ([beyond the thesis]; 0 = the fixed radius).
    pub fn hold_radius_fraction() -> f64 {
        0.5
    }
    /// Release when every slave is within this fraction of epsilon ([beyond the thesis]).
    pub fn release_fraction() -> f64 {
        0.5
    }
    /// Release anyway this long after every member reached its hold, s.
    pub fn release_timeout() -> f64 {
        120.0
    }
    /// Goto completion radius, m (the LAUV simulator completes a Goto within 4 m).
    pub fn goto_tolerance() -> f64 {
        5.0
    }
}

impl Mission {
    /// Parse a mission from YAML (unknown keys are errors). The result is not yet
    /// validated: call [`Mission::validate`].
    pub fn from_yaml(text: &str) -> Result<Self, super::FormationError> {
        serde_yaml::from_str(text).map_err(|e| super::FormationError::Yaml {
            message: e.to_string(),
        })
    }

    /// Index of the master in `team` (first one found).
    pub fn master_index(&self) -> Option<usize> {
        self.team.iter().position(|m| m.role == Role::Master)
    }
}
