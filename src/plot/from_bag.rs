//! Filling [`RunData`] from a bag's decoded messages.
//!
//! Topics read (others are ignored):
//! * `/<vehicle>/odom` (`nav_msgs/msg/Odometry`): position x (east), y
//!   (north) and speed |twist.linear|. Odometry of every vehicle and the
//!   planned paths are taken to share one ENU frame.
//! * `/<vehicle>/fix` (`sensor_msgs/msg/NavSatFix`): used for a vehicle
//!   without odometry, projected about the first fix of the run (speed from
//!   successive fixes).
//! * `/formation/<vehicle>/path` (`nav_msgs/msg/Path`): the last one.
//! * `/formation/status` (`imc_ros_msgs/msg/FormationStatus`) and
//!   `/formation/events` (`imc_ros_msgs/msg/FormationEvent`).
//!
//! Times are the bag's receive times, relative to the earliest of them.

use std::collections::BTreeMap;
use std::path::Path;

use super::PlotError;
use super::model::{
    MemberSeries, PlannedPath, RunData, RunEvent, StatusSample, Track, TrackSample,
};
use crate::bag::msgdef::parse_constants;
use crate::bag::{BagReader, BagValue, DecodedMessage, SchemaRegistry};
use crate::geo::{Wgs84, displacement};

const ODOMETRY: &str = "nav_msgs/msg/Odometry";
const NAV_SAT_FIX: &str = "sensor_msgs/msg/NavSatFix";
const PATH: &str = "nav_msgs/msg/Path";
const FORMATION_STATUS: &str = "imc_ros_msgs/msg/FormationStatus";
const FORMATION_EVENT: &str = "imc_ros_msgs/msg/FormationEvent";

/// Reads a bag folder (or `.mcap` file) into [`RunData`].
pub fn load_bag(path: &Path) -> Result<RunData, PlotError> {
    let bag = BagReader::open(path)?;
    Ok(run_data(&bag.decoded_messages()?))
}

/// `/lauv_1/odom` -> `lauv_1` (everything between the first and last `/`).
fn vehicle_of(topic: &str, suffix: &str) -> Option<String> {
    let inner = topic
        .strip_prefix('/')?
        .strip_suffix(suffix)?
        .strip_suffix('/')?;
    (!inner.is_empty()).then(|| inner.to_string())
}

fn f(value: &BagValue, path: &str) -> Option<f64> {
    value
        .path(path)
        .and_then(BagValue::as_f64)
        .filter(|x| x.is_finite())
}

/// Names of the `FormationEvent` kinds, from its definition.
fn event_kind_names() -> BTreeMap<u64, String> {
    let registry = SchemaRegistry::with_known_types();
    registry
        .definition(FORMATION_EVENT)
        .map(parse_constants)
        .unwrap_or_default()
        .into_iter()
        .filter_map(|(name, value)| value.parse::<u64>().ok().map(|v| (v, name)))
        .collect()
}

/// Builds the figures' data from decoded messages (any order).
pub fn run_data(messages: &[DecodedMessage]) -> RunData {
    let t0 = messages.iter().map(|m| m.log_time_ns).min().unwrap_or(0);
    // Nanosecond offsets fit f64 exactly for any run shorter than ~100 days.
    let secs = |m: &DecodedMessage| m.log_time_ns.saturating_sub(t0) as f64 / 1e9;
    let mut sorted: Vec<&DecodedMessage> = messages.iter().collect();
    sorted.sort_by_key(|m| m.log_time_ns);

    let mut odom: BTreeMap<String, Vec<TrackSample>> = BTreeMap::new();
    let mut fixes: BTreeMap<String, Vec<(f64, Wgs84)>> = BTreeMap::new();
    let mut paths: BTreeMap<String, Vec<[f64; 2]>> = BTreeMap::new();
    let mut members: BTreeMap<String, MemberSeries> = BTreeMap::new();
    let mut events = Vec::new();
    let kinds = event_kind_names();

    for m in sorted {
        let t = secs(m);
        let v = &m.value;
        match m.type_name.as_str() {
            ODOMETRY => {
                let (Some(vehicle), Some(east), Some(north)) = (
                    vehicle_of(&m.topic, "odom"),
                    f(v, "pose.pose.position.x"),
                    f(v, "pose.pose.position.y"),
                ) else {
                    continue;
                };
                let speed = match (f(v, "twist.twist.linear.x"), f(v, "twist.twist.linear.y")) {
                    (Some(x), Some(y)) => Some(x.hypot(y)),
                    _ => None,
                };
                odom.entry(vehicle).or_default().push(TrackSample {
                    t,
                    east,
                    north,
                    speed,
                });
            }
            NAV_SAT_FIX => {
                let (Some(vehicle), Some(lat), Some(lon)) = (
                    vehicle_of(&m.topic, "fix"),
                    f(v, "latitude"),
                    f(v, "longitude"),
                ) else {
                    continue;
                };
                if let Ok(p) = Wgs84::try_from_degrees(lat, lon, 0.0) {
                    fixes.entry(vehicle).or_default().push((t, p));
                }
            }
            PATH => {
                let Some(vehicle) = m
                    .topic
                    .strip_prefix("/formation")
                    .and_then(|rest| vehicle_of(rest, "path"))
                else {
                    continue;
                };
                let points = v
                    .path("poses")
                    .and_then(BagValue::as_array)
                    .unwrap_or_default()
                    .iter()
                    .filter_map(|p| Some([f(p, "pose.position.x")?, f(p, "pose.position.y")?]))
                    .collect();
                paths.insert(vehicle, points);
            }
            FORMATION_STATUS => {
                for member in v
                    .path("members")
                    .and_then(BagValue::as_array)
                    .unwrap_or_default()
                {
                    let Some(name) = member.path("name").and_then(BagValue::as_str) else {
                        continue;
                    };
                    let series = members
                        .entry(name.to_string())
                        .or_insert_with(|| MemberSeries {
                            vehicle: name.to_string(),
                            ..MemberSeries::default()
                        });
                    series.master = member.path("role").and_then(BagValue::as_u64) == Some(0);
                    series.samples.push(StatusSample {
                        t,
                        progress: f(member, "progress").unwrap_or(-1.0),
                        distance_to_master: f(member, "distance_to_master").unwrap_or(f64::NAN),
                        desired_distance: f(member, "desired_distance").unwrap_or(f64::NAN),
                        epsilon: f(member, "epsilon").unwrap_or(f64::NAN),
                        error: f(member, "error").unwrap_or(f64::NAN),
                    });
                }
            }
            FORMATION_EVENT => {
                let kind = v
                    .path("kind")
                    .and_then(BagValue::as_u64)
                    .unwrap_or(u64::MAX);
                events.push(RunEvent {
                    t,
                    kind: kinds
                        .get(&kind)
                        .cloned()
                        .unwrap_or_else(|| format!("KIND_{kind}")),
                    vehicles: v
                        .path("vehicles")
                        .and_then(BagValue::as_array)
                        .unwrap_or_default()
                        .iter()
                        .filter_map(|s| s.as_str().map(str::to_string))
                        .collect(),
                    text: v
                        .path("text")
                        .and_then(BagValue::as_str)
                        .unwrap_or_default()
                        .to_string(),
                });
            }
            _ => {}
        }
    }

    let origin = fixes
        .values()
        .filter_map(|f| f.first())
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, p)| *p);
    let mut vehicles: Vec<Track> = odom
        .into_iter()
        .map(|(vehicle, samples)| Track { vehicle, samples })
        .collect();
    if let Some(origin) = origin {
        for (vehicle, list) in fixes {
            if vehicles.iter().any(|t| t.vehicle == vehicle) {
                continue;
            }
            vehicles.push(Track {
                vehicle,
                samples: fix_track(origin, &list),
            });
        }
    }
    vehicles.sort_by(|a, b| a.vehicle.cmp(&b.vehicle));
    RunData {
        origin_deg: origin.map(|o| [o.lat_deg(), o.lon_deg()]),
        vehicles,
        paths: paths
            .into_iter()
            .map(|(vehicle, points)| PlannedPath { vehicle, points })
            .collect(),
        events,
        members: members.into_values().collect(),
    }
}

/// East/north about `origin`, speed from successive fixes.
fn fix_track(origin: Wgs84, fixes: &[(f64, Wgs84)]) -> Vec<TrackSample> {
    let mut out: Vec<TrackSample> = Vec::with_capacity(fixes.len());
    for &(t, p) in fixes {
        let d = displacement(origin, p);
        let speed = out.last().and_then(|prev| {
            let dt = t - prev.t;
            (dt > 0.0).then(|| (d.east - prev.east).hypot(d.north - prev.north) / dt)
        });
        out.push(TrackSample {
            t,
            east: d.east,
            north: d.north,
            speed,
        });
    }
    out
}
