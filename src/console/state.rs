//! What the console knows about the team, fed by the ROS side and read by the
//! web side. Pure: every update takes the time (`now`, Unix seconds) as an
//! argument, nothing here reads a clock or does IO, so the whole state is
//! unit-tested. Several browsers read the same [`ConsoleState`], so they all see
//! the same team.

use std::collections::{BTreeMap, BTreeSet, VecDeque};

use serde::Serialize;

use crate::formation::Mission;
use crate::geo::{Ned, Wgs84, displace};
use crate::ros::msg::{
    EstimatedState, FormationEvent, FormationStatus, LinkState, PlanControlState, VehicleState,
};
use crate::ros::view::render::{behaviour_name, event_kind_name, phase_name};

use super::actions::{self, ActionInputs, Availability};

/// Telemetry older than this turns a vehicle's link light grey, s (the bridge
/// publishes EstimatedState at 2 Hz or more, its link state every second).
pub const TELEMETRY_STALE_S: f64 = 5.0;
/// The coordinator counts as present while its status is younger than this, s
/// (it publishes at its loop rate, 10 Hz by default, also when idle).
pub const COORDINATOR_STALE_S: f64 = 3.0;
/// Events kept for the log (and for a browser that connects late).
pub const MAX_EVENTS: usize = 500;
/// Trail points kept per vehicle.
pub const MAX_TRAIL: usize = 900;
/// A new trail point once a vehicle moved this far from the last one, m.
pub const TRAIL_STEP_M: f64 = 1.0;
/// Error samples kept per slave for the error-vs-epsilon chart.
pub const MAX_SERIES: usize = 600;
/// One error sample per slave at most this often, s.
pub const SERIES_STEP_S: f64 = 0.5;
/// Commands kept in the command log.
pub const MAX_COMMANDS: usize = 100;

/// The local metric frame of the map: east/north metres from an origin, with the
/// metres per degree at the origin (the page uses the same two factors, so a
/// click and a drawn path agree to the millimetre at a few km).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Projection {
    /// Origin latitude, degrees.
    pub lat0: f64,
    /// Origin longitude, degrees.
    pub lon0: f64,
    /// Metres per degree of latitude at the origin.
    pub m_per_deg_lat: f64,
    /// Metres per degree of longitude at the origin.
    pub m_per_deg_lon: f64,
}

impl Projection {
    /// The frame around (`lat0`, `lon0`) degrees; the factors come from the
    /// WGS-84 displacement of 100 m north and east (DUNE's displace).
    pub fn at(lat0: f64, lon0: f64) -> Projection {
        let lat0 = if lat0.is_finite() {
            lat0.clamp(-89.0, 89.0)
        } else {
            0.0
        };
        let lon0 = if lon0.is_finite() {
            lon0.clamp(-180.0, 180.0)
        } else {
            0.0
        };
        let o = Wgs84::from_degrees(lat0, lon0, 0.0);
        let n = displace(o, Ned::new(100.0, 0.0, 0.0));
        let e = displace(o, Ned::new(0.0, 100.0, 0.0));
        Projection {
            lat0,
            lon0,
            m_per_deg_lat: 100.0 / (n.lat_deg() - lat0),
            m_per_deg_lon: 100.0 / (e.lon_deg() - lon0),
        }
    }

    /// (east, north) metres of a position in degrees.
    pub fn to_local(&self, lat: f64, lon: f64) -> [f64; 2] {
        [
            (lon - self.lon0) * self.m_per_deg_lon,
            (lat - self.lat0) * self.m_per_deg_lat,
        ]
    }

    /// (lat, lon) degrees of a local (east, north) point.
    pub fn to_geo(&self, east: f64, north: f64) -> (f64, f64) {
        (
            self.lat0 + north / self.m_per_deg_lat,
            self.lon0 + east / self.m_per_deg_lon,
        )
    }
}

/// A link light: what the operator sees next to each vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Light {
    /// Nothing heard yet.
    Unknown,
    /// Link up and telemetry fresh.
    Green,
    /// Link down or telemetry stale.
    Grey,
}

/// One vehicle found in the ROS graph (a bridge node's namespace).
#[derive(Debug, Clone, Default)]
struct Vehicle {
    link: Option<LinkState>,
    link_at: f64,
    vehicle_state: Option<VehicleState>,
    plan_state: Option<PlanControlState>,
    position: Option<(f64, f64)>,
    heading_deg: f64,
    depth: f64,
    telemetry_at: Option<f64>,
    trail: VecDeque<[f64; 2]>,
    /// Last light reported as an event (lost/back transitions).
    announced: Option<Light>,
}

impl Vehicle {
    fn light(&self, now: f64) -> Light {
        let fresh = self
            .telemetry_at
            .is_some_and(|t| now - t <= TELEMETRY_STALE_S);
        match &self.link {
            None if self.telemetry_at.is_none() => Light::Unknown,
            Some(l) if l.up && fresh => Light::Green,
            None if fresh => Light::Green,
            _ => Light::Grey,
        }
    }
}

/// An entry of the event log: the coordinator's events and the console's own
/// (link lost/back, commands).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LogEvent {
    /// Increasing number (a browser asks for the events after the last it has).
    pub seq: u64,
    /// Unix time, s.
    pub t: f64,
    /// Kind (the coordinator's event kinds, or `LINK_LOST`, `LINK_BACK`, `COMMAND`).
    pub kind: String,
    /// Vehicles concerned.
    pub vehicles: Vec<String>,
    /// Description.
    pub text: String,
}

/// A command an operator sent, with who sent it and what came of it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CommandRecord {
    /// Unix time, s.
    pub t: f64,
    /// Client address (`ip:port`).
    pub client: String,
    /// Action name.
    pub action: String,
    /// Whether it succeeded.
    pub ok: bool,
    /// The outcome text.
    pub message: String,
}

/// Per-vehicle row of a [`Snapshot`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VehicleRow {
    /// ROS vehicle name.
    pub name: String,
    /// Link light.
    pub light: Light,
    /// IMC id of the vehicle (None = unknown).
    pub imc_id: Option<u16>,
    /// IMC system name learnt by the bridge.
    pub imc_name: String,
    /// Link URL.
    pub url: String,
    /// Operation mode (SERVICE, MANEUVER, ...), "" = unknown.
    pub op_mode: String,
    /// Plan state (BLOCKED, READY, INITIALIZING, EXECUTING), "" = unknown.
    pub plan_state: String,
    /// Plan id being run.
    pub plan_id: String,
    /// Plan progress the vehicle reports, % (negative = unknown).
    pub plan_progress: f32,
    /// Position, degrees (None = no telemetry yet).
    pub lat: Option<f64>,
    /// Longitude, degrees.
    pub lon: Option<f64>,
    /// Position in the map frame, (east, north) m.
    pub pos: Option<[f64; 2]>,
    /// Heading, degrees from north.
    pub heading_deg: f64,
    /// Depth, m.
    pub depth: f64,
    /// Age of the last telemetry, s (None = never).
    pub telemetry_age: Option<f64>,
    /// Detached from the formation through this console.
    pub detached: bool,
}

/// One member of the coordinator's status, as the page shows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MemberRow {
    /// Vehicle name.
    pub name: String,
    /// `master` or `slave`.
    pub role: &'static str,
    /// Behaviour (PATH_FOLLOWING, ...).
    pub behaviour: &'static str,
    /// Progress, % (negative = unknown).
    pub progress: f32,
    /// Distance to the master, m.
    pub distance_to_master: f64,
    /// Desired distance to the master, m.
    pub desired_distance: f64,
    /// TC1 error, m.
    pub error: f64,
    /// TC1 epsilon, m.
    pub epsilon: f64,
    /// The coordinator sees the member's link up.
    pub link_ok: bool,
}

/// The coordinator's last status.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StatusView {
    /// Phase name (IDLE, LOADED, PREPARING, PREPARED, RUNNING, DONE, ABORTED).
    pub phase: &'static str,
    /// Phase code of FormationStatus.
    pub phase_code: u8,
    /// Mission id.
    pub mission_id: String,
    /// Members.
    pub members: Vec<MemberRow>,
    /// Team progress, % (negative = unknown).
    pub team_progress: f32,
    /// Team ETA, s (negative = unknown).
    pub team_eta: f64,
    /// Age of the status, s.
    pub age: f64,
}

/// What every browser is sent at each update.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Snapshot {
    /// Unix time of the snapshot, s.
    pub t: f64,
    /// The map frame.
    pub origin: Projection,
    /// The coordinator's status is fresh.
    pub coordinator_present: bool,
    /// Its last status (None = never heard).
    pub status: Option<StatusView>,
    /// Vehicles found in the graph, by name.
    pub vehicles: Vec<VehicleRow>,
    /// Warnings for the banner (one per lost link).
    pub banner: Vec<String>,
    /// Which operator actions are possible now, and why not.
    pub actions: BTreeMap<&'static str, Availability>,
    /// Number of the newest event.
    pub last_event: u64,
    /// The last commands (newest last).
    pub commands: Vec<CommandRecord>,
}

/// What a browser gets once when it connects: the history a later update
/// does not repeat.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConsoleHistory {
    /// Trails, (east, north) m, per vehicle.
    pub trails: BTreeMap<String, Vec<[f64; 2]>>,
    /// Error samples `[t, error, epsilon]` per slave.
    pub series: BTreeMap<String, Vec<[f64; 3]>>,
    /// The event log.
    pub events: Vec<LogEvent>,
    /// The last mission loaded through a console (for Replan), if any.
    pub last_mission: Option<Mission>,
}

/// The console's whole state.
#[derive(Debug, Clone)]
pub struct ConsoleState {
    origin: Projection,
    origin_fixed: bool,
    vehicles: BTreeMap<String, Vehicle>,
    status: Option<(FormationStatus, f64)>,
    events: VecDeque<LogEvent>,
    next_seq: u64,
    series: BTreeMap<String, VecDeque<[f64; 3]>>,
    commands: VecDeque<CommandRecord>,
    detached: BTreeSet<String>,
    last_mission: Option<Mission>,
}

impl ConsoleState {
    /// An empty state whose map is centred on `origin` until the first vehicle
    /// reports a position (then the map stays centred on that one).
    pub fn new(origin: Projection) -> ConsoleState {
        ConsoleState {
            origin,
            origin_fixed: false,
            vehicles: BTreeMap::new(),
            status: None,
            events: VecDeque::new(),
            next_seq: 1,
            series: BTreeMap::new(),
            commands: VecDeque::new(),
            detached: BTreeSet::new(),
            last_mission: None,
        }
    }

    /// The map frame.
    pub fn origin(&self) -> Projection {
        self.origin
    }

    /// A vehicle found in the graph (its bridge's topics). Known names are kept.
    pub fn add_vehicle(&mut self, name: &str) -> bool {
        if self.vehicles.contains_key(name) {
            return false;
        }
        self.vehicles.insert(name.to_owned(), Vehicle::default());
        true
    }

    /// Names of the vehicles found so far.
    pub fn vehicle_names(&self) -> Vec<String> {
        self.vehicles.keys().cloned().collect()
    }

    /// A bridge's `link` message.
    pub fn on_link(&mut self, vehicle: &str, l: &LinkState, now: f64) {
        let v = self.vehicles.entry(vehicle.to_owned()).or_default();
        v.link = Some(l.clone());
        v.link_at = now;
    }

    /// A bridge's `imc/vehicle_state`.
    pub fn on_vehicle_state(&mut self, vehicle: &str, s: &VehicleState) {
        self.vehicles
            .entry(vehicle.to_owned())
            .or_default()
            .vehicle_state = Some(s.clone());
    }

    /// A bridge's `imc/plan_control_state`.
    pub fn on_plan_state(&mut self, vehicle: &str, s: &PlanControlState) {
        self.vehicles
            .entry(vehicle.to_owned())
            .or_default()
            .plan_state = Some(s.clone());
    }

    /// A bridge's `imc/estimated_state` (its absolute `latitude`/`longitude`
    /// in degrees, which the bridge computes with DUNE's displace).
    /// Positions that are not finite or out of range are ignored.
    pub fn on_estimated_state(&mut self, vehicle: &str, es: &EstimatedState, now: f64) {
        let (lat, lon) = (es.latitude, es.longitude);
        if !(lat.is_finite()
            && lon.is_finite()
            && (-90.0..=90.0).contains(&lat)
            && (-180.0..=180.0).contains(&lon))
        {
            return;
        }
        if !self.origin_fixed {
            self.origin = Projection::at(lat, lon);
            self.origin_fixed = true;
        }
        let p = self.origin.to_local(lat, lon);
        let v = self.vehicles.entry(vehicle.to_owned()).or_default();
        v.position = Some((lat, lon));
        v.heading_deg = f64::from(es.psi).to_degrees().rem_euclid(360.0);
        v.depth = f64::from(es.depth);
        v.telemetry_at = Some(now);
        let moved = v
            .trail
            .back()
            .is_none_or(|q| (q[0] - p[0]).hypot(q[1] - p[1]) >= TRAIL_STEP_M);
        if moved {
            v.trail.push_back(p);
            while v.trail.len() > MAX_TRAIL {
                v.trail.pop_front();
            }
        }
    }

    /// The coordinator's status. The error series are kept for the slaves of the
    /// current mission only (a status without members - no mission loaded - keeps the
    /// last mission's), so memory stays bounded however many missions are flown.
    pub fn on_status(&mut self, s: FormationStatus, now: f64) {
        if !s.members.is_empty() {
            self.series.retain(|name, _| {
                s.members.iter().any(|m| {
                    &m.name == name && m.role == crate::ros::msg::FormationMember::ROLE_SLAVE
                })
            });
        }
        for m in &s.members {
            if m.role == crate::ros::msg::FormationMember::ROLE_SLAVE {
                let series = self.series.entry(m.name.clone()).or_default();
                if series.back().is_none_or(|q| now - q[0] >= SERIES_STEP_S) {
                    series.push_back([now, m.error, m.epsilon]);
                    while series.len() > MAX_SERIES {
                        series.pop_front();
                    }
                }
            }
        }
        self.status = Some((s, now));
    }

    /// A coordinator (or bridge) event on `/formation/events`.
    pub fn on_event(&mut self, e: &FormationEvent, now: f64) {
        self.push_event(
            now,
            event_kind_name(e.kind).to_owned(),
            e.vehicles.clone(),
            e.text.clone(),
        );
    }

    fn push_event(&mut self, now: f64, kind: String, vehicles: Vec<String>, text: String) {
        self.events.push_back(LogEvent {
            seq: self.next_seq,
            t: now,
            kind,
            vehicles,
            text,
        });
        self.next_seq += 1;
        while self.events.len() > MAX_EVENTS {
            self.events.pop_front();
        }
    }

    /// Detects link lights that changed since the last call and logs them as
    /// `LINK_LOST` / `LINK_BACK` events. Call it periodically.
    pub fn update(&mut self, now: f64) {
        let mut changes = Vec::new();
        for (name, v) in &mut self.vehicles {
            let light = v.light(now);
            if light == Light::Unknown || v.announced == Some(light) {
                continue;
            }
            let before = v.announced.replace(light);
            match (before, light) {
                (Some(Light::Green), Light::Grey) => {
                    changes.push(("LINK_LOST", name.clone(), format!("link to {name} lost")))
                }
                (Some(Light::Grey), Light::Green) => {
                    changes.push(("LINK_BACK", name.clone(), format!("link to {name} is back")))
                }
                (None, Light::Grey) => {
                    changes.push(("LINK_LOST", name.clone(), format!("link to {name} is down")))
                }
                _ => {}
            }
        }
        for (kind, name, text) in changes {
            self.push_event(now, kind.to_owned(), vec![name], text);
        }
    }

    /// Records a command and its outcome (also as an event of the log).
    pub fn record_command(&mut self, rec: CommandRecord) {
        let text = format!(
            "{} from {}: {}{}",
            rec.action,
            rec.client,
            if rec.ok { "" } else { "FAILED: " },
            rec.message
        );
        self.push_event(rec.t, "COMMAND".into(), Vec::new(), text);
        self.commands.push_back(rec);
        while self.commands.len() > MAX_COMMANDS {
            self.commands.pop_front();
        }
    }

    /// A member detached (true) or attached again (false) through the console.
    pub fn set_detached(&mut self, vehicle: &str, detached: bool) {
        if detached {
            self.detached.insert(vehicle.to_owned());
        } else {
            self.detached.remove(vehicle);
        }
    }

    /// The mission last loaded through a console.
    pub fn set_last_mission(&mut self, m: Mission) {
        self.detached.clear();
        self.last_mission = Some(m);
    }

    /// The mission last loaded through a console, if any.
    pub fn last_mission(&self) -> Option<&Mission> {
        self.last_mission.as_ref()
    }

    /// Link light of a vehicle at `now` (Unknown for a vehicle never found).
    pub fn light(&self, vehicle: &str, now: f64) -> Light {
        self.vehicles
            .get(vehicle)
            .map_or(Light::Unknown, |v| v.light(now))
    }

    /// The coordinator's phase code, if its status is fresh.
    pub fn phase(&self, now: f64) -> Option<u8> {
        self.status
            .as_ref()
            .filter(|(_, at)| now - at <= COORDINATOR_STALE_S)
            .map(|(s, _)| s.phase)
    }

    /// Inputs of the action rules at `now`.
    pub fn action_inputs(&self, now: f64) -> ActionInputs {
        let phase = self.phase(now);
        let members: Vec<String> = self
            .status
            .as_ref()
            .map(|(s, _)| s.members.iter().map(|m| m.name.clone()).collect())
            .unwrap_or_default();
        let links_down = members
            .iter()
            .filter(|m| {
                let coordinator_ok = self
                    .status
                    .as_ref()
                    .and_then(|(s, _)| s.members.iter().find(|x| &x.name == *m))
                    .is_some_and(|x| x.link_ok);
                !self.detached.contains(*m)
                    && (!coordinator_ok || self.light(m, now) != Light::Green)
            })
            .cloned()
            .collect();
        ActionInputs { phase, links_down }
    }

    /// Links of `names` that are not green at `now`.
    pub fn links_not_up(&self, names: &[String], now: f64) -> Vec<String> {
        names
            .iter()
            .filter(|n| self.light(n, now) != Light::Green)
            .cloned()
            .collect()
    }

    /// Events newer than `after` (by sequence number).
    pub fn events_after(&self, after: u64) -> Vec<LogEvent> {
        self.events
            .iter()
            .filter(|e| e.seq > after)
            .cloned()
            .collect()
    }

    /// The history for a browser that just connected.
    pub fn history(&self) -> ConsoleHistory {
        ConsoleHistory {
            trails: self
                .vehicles
                .iter()
                .map(|(n, v)| (n.clone(), v.trail.iter().copied().collect()))
                .collect(),
            series: self
                .series
                .iter()
                .map(|(n, s)| (n.clone(), s.iter().copied().collect()))
                .collect(),
            events: self.events.iter().cloned().collect(),
            last_mission: self.last_mission.clone(),
        }
    }

    /// What every browser sees at `now`.
    pub fn snapshot(&self, now: f64) -> Snapshot {
        let vehicles: Vec<VehicleRow> = self
            .vehicles
            .iter()
            .map(|(name, v)| {
                let link = v.link.as_ref();
                VehicleRow {
                    name: name.clone(),
                    light: v.light(now),
                    imc_id: link.map(|l| l.vehicle_imc_id).filter(|&id| id != u16::MAX),
                    imc_name: link.map(|l| l.vehicle_name.clone()).unwrap_or_default(),
                    url: link.map(|l| l.url.clone()).unwrap_or_default(),
                    op_mode: v
                        .vehicle_state
                        .as_ref()
                        .map(|s| op_mode_name(s.op_mode).to_owned())
                        .unwrap_or_default(),
                    plan_state: v
                        .plan_state
                        .as_ref()
                        .map(|s| plan_state_name(s.state).to_owned())
                        .unwrap_or_default(),
                    plan_id: v
                        .plan_state
                        .as_ref()
                        .map(|s| s.plan_id.clone())
                        .unwrap_or_default(),
                    plan_progress: v.plan_state.as_ref().map_or(-1.0, |s| s.plan_progress),
                    lat: v.position.map(|p| p.0),
                    lon: v.position.map(|p| p.1),
                    pos: v.position.map(|(la, lo)| self.origin.to_local(la, lo)),
                    heading_deg: v.heading_deg,
                    depth: v.depth,
                    telemetry_age: v.telemetry_at.map(|t| (now - t).max(0.0)),
                    detached: self.detached.contains(name),
                }
            })
            .collect();
        let banner = vehicles
            .iter()
            .filter(|v| v.light == Light::Grey)
            .map(|v| {
                format!(
                    "LINK LOST: {} ({})",
                    v.name,
                    v.telemetry_age.map_or("no telemetry yet".to_owned(), |a| {
                        format!("no telemetry for {a:.0} s")
                    })
                )
            })
            .collect();
        let status = self.status.as_ref().map(|(s, at)| StatusView {
            phase: phase_name(s.phase),
            phase_code: s.phase,
            mission_id: s.mission_id.clone(),
            members: s
                .members
                .iter()
                .map(|m| MemberRow {
                    name: m.name.clone(),
                    role: if m.role == crate::ros::msg::FormationMember::ROLE_MASTER {
                        "master"
                    } else {
                        "slave"
                    },
                    behaviour: behaviour_name(m.behaviour),
                    progress: m.progress,
                    distance_to_master: m.distance_to_master,
                    desired_distance: m.desired_distance,
                    error: m.error,
                    epsilon: m.epsilon,
                    link_ok: m.link_ok,
                })
                .collect(),
            team_progress: s.team_progress,
            team_eta: s.team_eta,
            age: (now - at).max(0.0),
        });
        Snapshot {
            t: now,
            origin: self.origin,
            coordinator_present: self.phase(now).is_some(),
            status,
            vehicles,
            banner,
            actions: actions::availability(&self.action_inputs(now)),
            last_event: self.next_seq - 1,
            commands: self.commands.iter().rev().take(10).rev().cloned().collect(),
        }
    }
}

/// Name of a VehicleState op mode.
pub fn op_mode_name(m: u8) -> &'static str {
    match m {
        VehicleState::OP_MODE_SERVICE => "SERVICE",
        VehicleState::OP_MODE_CALIBRATION => "CALIBRATION",
        VehicleState::OP_MODE_ERROR => "ERROR",
        VehicleState::OP_MODE_MANEUVER => "MANEUVER",
        VehicleState::OP_MODE_EXTERNAL => "EXTERNAL",
        VehicleState::OP_MODE_BOOT => "BOOT",
        _ => "?",
    }
}

/// Name of a PlanControlState state.
pub fn plan_state_name(s: u8) -> &'static str {
    match s {
        PlanControlState::STATE_BLOCKED => "BLOCKED",
        PlanControlState::STATE_READY => "READY",
        PlanControlState::STATE_INITIALIZING => "INITIALIZING",
        PlanControlState::STATE_EXECUTING => "EXECUTING",
        _ => "?",
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::ros::msg::FormationMember;

    const T0: f64 = 1_000_000.0;

    fn es(lat: f64, lon: f64) -> EstimatedState {
        EstimatedState {
            latitude: lat,
            longitude: lon,
            ..EstimatedState::default()
        }
    }

    fn link(up: bool) -> LinkState {
        LinkState {
            up,
            connected: up,
            vehicle_imc_id: 0x0c01,
            vehicle_name: "lauv-sim-1".into(),
            ..LinkState::default()
        }
    }

    fn status(phase: u8, link_ok: bool) -> FormationStatus {
        FormationStatus {
            phase,
            mission_id: "m".into(),
            members: vec![
                FormationMember {
                    name: "a".into(),
                    role: FormationMember::ROLE_MASTER,
                    link_ok: true,
                    ..FormationMember::default()
                },
                FormationMember {
                    name: "b".into(),
                    role: FormationMember::ROLE_SLAVE,
                    error: 1.5,
                    epsilon: 6.0,
                    link_ok,
                    ..FormationMember::default()
                },
            ],
            ..FormationStatus::default()
        }
    }

    #[test]
    fn projection_round_trips_and_has_earth_sized_factors() {
        let p = Projection::at(41.185, -8.7062);
        assert!((p.m_per_deg_lat - 111_100.0).abs() < 200.0, "{p:?}");
        assert!((p.m_per_deg_lon - 83_900.0).abs() < 300.0, "{p:?}");
        let [e, n] = p.to_local(41.186, -8.705);
        let (lat, lon) = p.to_geo(e, n);
        assert!((lat - 41.186).abs() < 1e-12 && (lon + 8.705).abs() < 1e-12);
        // Non-finite input gives a usable frame, never NaN factors.
        let q = Projection::at(f64::NAN, f64::INFINITY);
        assert!(q.m_per_deg_lat.is_finite() && q.m_per_deg_lon.is_finite());
    }

    #[test]
    fn first_position_fixes_the_origin_and_trails_grow_by_distance() {
        let mut st = ConsoleState::new(Projection::at(0.0, 0.0));
        st.on_estimated_state("a", &es(41.185, -8.7062), T0);
        assert_eq!(st.origin().lat0, 41.185);
        // 0.2 m further: no new trail point; 11 m further: one.
        st.on_estimated_state("a", &es(41.185_001_8, -8.7062), T0 + 0.1);
        st.on_estimated_state("a", &es(41.185_1, -8.7062), T0 + 0.2);
        let h = st.history();
        assert_eq!(h.trails["a"].len(), 2);
        assert!((h.trails["a"][1][1] - 11.1).abs() < 0.1);
        // A garbage position changes nothing.
        st.on_estimated_state("a", &es(f64::NAN, 500.0), T0 + 0.3);
        let s = st.snapshot(T0 + 0.3);
        assert_eq!(s.vehicles[0].lat, Some(41.185_1));
        assert_eq!(s.origin.lat0, 41.185);
    }

    #[test]
    fn lights_follow_link_and_telemetry_age_and_transitions_are_logged_once() {
        let mut st = ConsoleState::new(Projection::at(41.0, -8.0));
        st.add_vehicle("a");
        assert_eq!(st.light("a", T0), Light::Unknown);
        st.on_link("a", &link(true), T0);
        st.on_estimated_state("a", &es(41.0, -8.0), T0);
        assert_eq!(st.light("a", T0), Light::Green);
        st.update(T0);
        st.update(T0 + 1.0);
        assert!(st.events_after(0).is_empty(), "green at first is no event");
        // Telemetry stops: grey after the stale time, one LINK_LOST event.
        st.update(T0 + TELEMETRY_STALE_S + 0.5);
        st.update(T0 + TELEMETRY_STALE_S + 1.0);
        let ev = st.events_after(0);
        assert_eq!(ev.len(), 1, "{ev:?}");
        assert_eq!(ev[0].kind, "LINK_LOST");
        let snap = st.snapshot(T0 + 6.0);
        assert_eq!(snap.vehicles[0].light, Light::Grey);
        assert_eq!(snap.banner.len(), 1);
        assert!(snap.banner[0].contains('a'));
        // Back: one LINK_BACK.
        st.on_estimated_state("a", &es(41.0, -8.0), T0 + 7.0);
        st.update(T0 + 7.0);
        let ev = st.events_after(ev[0].seq);
        assert_eq!(ev.len(), 1);
        assert_eq!(ev[0].kind, "LINK_BACK");
        assert!(st.snapshot(T0 + 7.0).banner.is_empty());
        // A bridge reporting the link down turns it grey at once.
        st.on_link("a", &link(false), T0 + 7.1);
        assert_eq!(st.light("a", T0 + 7.1), Light::Grey);
    }

    #[test]
    fn snapshot_carries_status_members_and_the_error_series() {
        let mut st = ConsoleState::new(Projection::at(41.0, -8.0));
        st.on_status(status(FormationStatus::PHASE_RUNNING, true), T0);
        st.on_status(status(FormationStatus::PHASE_RUNNING, true), T0 + 0.1);
        st.on_status(status(FormationStatus::PHASE_RUNNING, true), T0 + 0.6);
        let s = st.snapshot(T0 + 0.7);
        let sv = s.status.unwrap();
        assert_eq!(sv.phase, "RUNNING");
        assert_eq!(sv.members[1].role, "slave");
        assert!(s.coordinator_present);
        let h = st.history();
        assert_eq!(h.series["b"].len(), 2, "one sample per {SERIES_STEP_S} s");
        assert_eq!(h.series["b"][0], [T0, 1.5, 6.0]);
        assert!(!h.series.contains_key("a"), "no series for the master");
        // An old status: the coordinator counts as gone.
        assert!(!st.snapshot(T0 + 10.0).coordinator_present);
        assert_eq!(st.phase(T0 + 10.0), None);
    }

    #[test]
    fn error_series_follow_the_current_mission() {
        let mut st = ConsoleState::new(Projection::at(41.0, -8.0));
        st.on_status(status(FormationStatus::PHASE_RUNNING, true), T0);
        assert!(st.history().series.contains_key("b"));
        // Another mission, whose slave is "c": "b"'s series goes.
        let mut other = status(FormationStatus::PHASE_LOADED, true);
        for m in other.members.iter_mut() {
            if m.name == "b" {
                m.name = "c".into();
            }
        }
        st.on_status(other, T0 + 1.0);
        let h = st.history();
        assert!(!h.series.contains_key("b"), "{:?}", h.series.keys());
        assert_eq!(h.series["c"].len(), 1);
        // No mission at all: the last mission's plot stays.
        let mut empty = status(FormationStatus::PHASE_LOADED, true);
        empty.members.clear();
        st.on_status(empty, T0 + 2.0);
        assert!(st.history().series.contains_key("c"));
    }

    #[test]
    fn events_are_numbered_bounded_and_commands_logged() {
        let mut st = ConsoleState::new(Projection::at(41.0, -8.0));
        for i in 0..(MAX_EVENTS + 10) {
            st.on_event(
                &FormationEvent {
                    kind: FormationEvent::STRATEGY_CS1,
                    text: format!("e{i}"),
                    ..FormationEvent::default()
                },
                T0,
            );
        }
        let all = st.events_after(0);
        assert_eq!(all.len(), MAX_EVENTS);
        assert_eq!(all[0].text, "e10");
        assert_eq!(all[0].kind, "CS1");
        assert_eq!(st.events_after(all[MAX_EVENTS - 2].seq).len(), 1);
        st.record_command(CommandRecord {
            t: T0,
            client: "127.0.0.1:5000".into(),
            action: "abort".into(),
            ok: true,
            message: "done".into(),
        });
        let last = st.events_after(0).pop().unwrap();
        assert_eq!(last.kind, "COMMAND");
        assert!(last.text.contains("127.0.0.1:5000"), "{}", last.text);
        assert_eq!(st.snapshot(T0).commands.len(), 1);
    }

    #[test]
    fn a_member_with_a_lost_link_is_in_the_action_inputs() {
        let mut st = ConsoleState::new(Projection::at(41.0, -8.0));
        for v in ["a", "b"] {
            st.on_link(v, &link(true), T0);
            st.on_estimated_state(v, &es(41.0, -8.0), T0);
        }
        st.on_status(status(FormationStatus::PHASE_LOADED, true), T0);
        assert!(st.action_inputs(T0).links_down.is_empty());
        st.on_status(status(FormationStatus::PHASE_LOADED, false), T0);
        assert_eq!(st.action_inputs(T0).links_down, vec!["b".to_owned()]);
        // Detached members do not hold the team back.
        st.set_detached("b", true);
        assert!(st.action_inputs(T0).links_down.is_empty());
    }
}
