//! Bridge configuration (YAML, unknown keys rejected): the DDS settings, the
//! defaults of every bridge node and the team of vehicles. The commented example
//! is `config/vehicles.yaml`; `config/bridge.yaml` holds the defaults alone.
//!
//! Defaults live in the `Default` impls below and nowhere else.

use std::collections::HashSet;

use serde::{Deserialize, Serialize};

use crate::geo::Wgs84;
use crate::link::{LinkConfig, LinkTuning, LinkUrl};
use crate::ros::bridge::translate::SharedOrigin;
use crate::ros::tf::{FrameNames, check_prefix};

use super::fence::{Fence, FenceConfig};

pub use crate::config_error::ConfigError;

fn invalid(field: impl Into<String>, reason: impl Into<String>) -> ConfigError {
    ConfigError::invalid(field, reason)
}

/// A whole bridge process: DDS, node defaults, vehicles.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BridgeFile {
    /// DDS participant settings.
    pub dds: DdsConfig,
    /// Defaults for every bridge node.
    pub bridge: BridgeDefaults,
    /// The vehicles (one bridge node each).
    pub vehicles: Vec<BridgeVehicle>,
}

/// DDS participant settings (the environment is used when unset).
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DdsConfig {
    /// ROS domain id (default: `ROS_DOMAIN_ID`, else 0).
    pub domain_id: Option<u16>,
    /// Keep DDS on loopback (also on with `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`).
    pub localhost_only: bool,
}

/// Request limits: anything outside them is rejected before it reaches a vehicle.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Limits {
    /// Largest speed in m/s (SPEED_UNITS_METERS_PS).
    pub max_speed_mps: f32,
    /// Largest speed in RPM.
    pub max_speed_rpm: f32,
    /// Largest speed in percent.
    pub max_speed_percent: f32,
    /// Deepest z for Z_UNITS_DEPTH, m (DUNE's LAUV: 100).
    pub max_depth_m: f32,
    /// Largest z for Z_UNITS_ALTITUDE, m.
    pub max_altitude_m: f32,
    /// Largest loiter / station-keeping radius, m.
    pub max_radius_m: f32,
    /// Most maneuvers in one plan.
    pub max_maneuvers: usize,
    /// Longest id or text field, bytes.
    pub max_text_len: usize,
    /// The z references a maneuver may use. `height` (above the ellipsoid) is
    /// not in the default: no depth limit applies to it.
    pub z_units: Vec<ZUnitsName>,
}

/// A maneuver z reference (IMC `Z_UNITS_*`), by name in the config.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ZUnitsName {
    /// Z_UNITS_NONE: z is not used.
    None,
    /// Z_UNITS_DEPTH, checked against `max_depth_m`.
    Depth,
    /// Z_UNITS_ALTITUDE, checked against `max_altitude_m`.
    Altitude,
    /// Z_UNITS_HEIGHT (above the WGS-84 ellipsoid), unchecked.
    Height,
}

impl ZUnitsName {
    /// The IMC enumeration value.
    pub fn imc_value(self) -> u8 {
        match self {
            ZUnitsName::None => 0,
            ZUnitsName::Depth => 1,
            ZUnitsName::Altitude => 2,
            ZUnitsName::Height => 3,
        }
    }

    /// The config name.
    pub fn name(self) -> &'static str {
        match self {
            ZUnitsName::None => "none",
            ZUnitsName::Depth => "depth",
            ZUnitsName::Altitude => "altitude",
            ZUnitsName::Height => "height",
        }
    }
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_speed_mps: 3.0,
            max_speed_rpm: 2000.0,
            max_speed_percent: 100.0,
            max_depth_m: 100.0,
            max_altitude_m: 100.0,
            max_radius_m: 10_000.0,
            max_maneuvers: 500,
            max_text_len: 1024,
            z_units: vec![ZUnitsName::None, ZUnitsName::Depth, ZUnitsName::Altitude],
        }
    }
}

/// What the coordinator watchdog does with the vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ParkAction {
    /// StationKeeping at the vehicle's current position (surface).
    #[default]
    StationKeeping,
    /// PlanControl STOP (the vehicle drifts).
    Stop,
}

/// The coordinator watchdog (see `watchdog.rs` for the rule).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct WatchdogConfig {
    /// On/off.
    pub enabled: bool,
    /// Park after this long without `/formation/status`, s.
    pub timeout_s: f64,
    /// What to do.
    pub action: ParkAction,
    /// StationKeeping radius, m.
    pub radius_m: f32,
    /// StationKeeping speed, m/s.
    pub speed_mps: f32,
    /// The coordinator's status topic.
    pub status_topic: String,
}

impl Default for WatchdogConfig {
    fn default() -> Self {
        WatchdogConfig {
            enabled: true,
            timeout_s: 5.0,
            action: ParkAction::StationKeeping,
            radius_m: 15.0,
            speed_mps: 1.0,
            status_topic: "/formation/status".into(),
        }
    }
}

/// A WGS-84 point in degrees (config form).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GeoPoint {
    /// deg.
    pub lat_deg: f64,
    /// deg.
    pub lon_deg: f64,
    /// m above the ellipsoid.
    #[serde(default)]
    pub height_m: f64,
}

/// TF output (see `crate::ros::tf` for the tree).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct TfConfig {
    /// Publish `map -> <v>/odom` on `/tf_static` and `<v>/odom -> <v>/base_link`
    /// on `/tf`.
    pub enabled: bool,
    /// Prepended to every frame id (`map`, `<v>/odom`, `<v>/base_link`,
    /// `<v>/ned`): empty, or e.g. `team_a/`.
    pub frame_prefix: String,
}

impl Default for TfConfig {
    fn default() -> Self {
        TfConfig {
            enabled: true,
            frame_prefix: String::new(),
        }
    }
}

/// Settings shared by every bridge node (each vehicle may override some).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct BridgeDefaults {
    /// The bridge's IMC system name prefix (`<prefix>-<vehicle>` on each link).
    pub system_name: String,
    /// Default wait of the `plan_control` service, s (requests may ask for less or more).
    pub request_timeout_s: f64,
    /// Publish every frame on `imc/raw`.
    pub publish_raw: bool,
    /// Origin of the `map` frame and of every vehicle's `odom` frame (default:
    /// the first EstimatedState reference point any vehicle of this process
    /// sends). Give several bridge processes of one team the same value.
    pub odom_origin: Option<GeoPoint>,
    /// TF output.
    pub tf: TfConfig,
    /// The origin every node made from these defaults shares when
    /// `odom_origin` is unset (one per bridge process).
    #[serde(skip)]
    pub shared_origin: SharedOrigin,
    /// Request limits.
    pub limits: Limits,
    /// Coordinator watchdog.
    pub watchdog: WatchdogConfig,
    /// Link timing overrides.
    pub link: LinkTuning,
    /// Geofence and envelope (operating area, first-waypoint distance).
    pub fence: FenceConfig,
    /// Most PlanControl requests in flight per vehicle, from all clients together; beyond
    /// it a request gets a FAILURE reply at once.
    pub max_in_flight: usize,
    /// JSON Lines audit journal of every command the bridge receives (appended; `None`:
    /// the audit goes to `/<v>/imc/audit` only).
    pub audit_journal: Option<std::path::PathBuf>,
}

impl Default for BridgeDefaults {
    fn default() -> Self {
        BridgeDefaults {
            system_name: "imc-bridge".into(),
            request_timeout_s: 15.0,
            publish_raw: false,
            odom_origin: None,
            tf: TfConfig::default(),
            shared_origin: SharedOrigin::default(),
            limits: Limits::default(),
            watchdog: WatchdogConfig::default(),
            link: LinkTuning::default(),
            fence: FenceConfig::default(),
            max_in_flight: super::requests::DEFAULT_MAX_IN_FLIGHT,
            audit_journal: None,
        }
    }
}

/// One vehicle.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BridgeVehicle {
    /// ROS name (the node namespace): letters, digits, `_`, starting with a letter.
    pub name: String,
    /// IMC link URL, e.g. `tcp://127.0.0.1:6006`.
    pub link: String,
    /// The bridge's own IMC address on this link (CCU range 0x4000-0x5FFF).
    pub bridge_imc_id: u16,
    /// The vehicle's IMC address, if known (else learnt from its packets).
    #[serde(default)]
    pub vehicle_imc_id: Option<u16>,
    /// Limits for this vehicle (default: `bridge.limits`).
    #[serde(default)]
    pub limits: Option<Limits>,
    /// Publish `imc/raw` (default: `bridge.publish_raw`).
    #[serde(default)]
    pub publish_raw: Option<bool>,
    /// Geofence for this vehicle (default: `bridge.fence`; replaces it whole).
    #[serde(default)]
    pub fence: Option<FenceConfig>,
}

/// Everything one bridge node needs, resolved from the file or the CLI.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeSettings {
    /// ROS vehicle name.
    pub name: String,
    /// ROS node name (`imc_bridge` unless remapped with `-r __node:=`).
    pub node_name: String,
    /// Link configuration.
    pub link: LinkConfig,
    /// Limits.
    pub limits: Limits,
    /// Watchdog.
    pub watchdog: WatchdogConfig,
    /// Service default wait, s.
    pub request_timeout_s: f64,
    /// Publish `imc/raw`.
    pub publish_raw: bool,
    /// Fixed odom origin, if configured.
    pub odom_origin: Option<Wgs84>,
    /// The `map` / odom origin, shared with the process's other nodes (fixed
    /// when `odom_origin` is set).
    pub origin: SharedOrigin,
    /// Publish TF.
    pub publish_tf: bool,
    /// Frame ids (with the configured prefix).
    pub frames: FrameNames,
    /// Geofence and envelope.
    pub fence: Fence,
    /// Most PlanControl requests in flight.
    pub max_in_flight: usize,
    /// Audit journal file (JSON Lines, appended), if any.
    pub audit_journal: Option<std::path::PathBuf>,
}

/// Checks a ROS-safe vehicle name (also a valid namespace and frame prefix).
pub fn check_vehicle_name(name: &str) -> Result<(), ConfigError> {
    let ok = !name.is_empty()
        && name.len() <= 64
        && name.starts_with(|c: char| c.is_ascii_alphabetic())
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !name.contains("__");
    if ok {
        Ok(())
    } else {
        Err(invalid(
            "name",
            format!(
                "{name:?} is not a ROS name (letters, digits, single '_', starts with a letter, <= 64)"
            ),
        ))
    }
}

impl BridgeFile {
    /// Parses and checks a YAML file's text.
    pub fn from_yaml(text: &str) -> Result<BridgeFile, ConfigError> {
        let file: BridgeFile = serde_yaml::from_str(text)?;
        file.bridge.check()?;
        Ok(file)
    }

    /// One [`NodeSettings`] per vehicle; names and bridge IMC ids must be unique.
    pub fn node_settings(&self) -> Result<Vec<NodeSettings>, ConfigError> {
        if self.vehicles.is_empty() {
            return Err(invalid("vehicles", "at least one vehicle is needed"));
        }
        let mut names = HashSet::new();
        let mut ids = HashSet::new();
        self.vehicles
            .iter()
            .enumerate()
            .map(|(i, v)| {
                if !names.insert(v.name.clone()) {
                    return Err(invalid(
                        format!("vehicles[{i}].name"),
                        format!("{} appears twice", v.name),
                    ));
                }
                if !ids.insert(v.bridge_imc_id) {
                    return Err(invalid(
                        format!("vehicles[{i}].bridge_imc_id"),
                        format!("0x{:04X} appears twice", v.bridge_imc_id),
                    ));
                }
                self.bridge
                    .node_settings(v)
                    .map_err(|e| e.within(&format!("vehicles[{i}].")))
            })
            .collect()
    }
}

impl Limits {
    fn check(&self) -> Result<(), ConfigError> {
        for (field, v) in [
            ("max_speed_mps", self.max_speed_mps),
            ("max_speed_rpm", self.max_speed_rpm),
            ("max_speed_percent", self.max_speed_percent),
            ("max_depth_m", self.max_depth_m),
            ("max_altitude_m", self.max_altitude_m),
            ("max_radius_m", self.max_radius_m),
        ] {
            if !v.is_finite() || v < 0.0 {
                return Err(invalid(
                    format!("limits.{field}"),
                    format!("{v} must be finite and >= 0"),
                ));
            }
        }
        if self.max_maneuvers == 0 {
            return Err(invalid("limits.max_maneuvers", "must be >= 1"));
        }
        if self.z_units.is_empty() {
            return Err(invalid(
                "limits.z_units",
                "must allow at least one z reference",
            ));
        }
        Ok(())
    }
}

impl BridgeDefaults {
    /// These defaults with ROS parameters applied (`-p` / `--params-file`
    /// names are the YAML keys of `bridge:`, nested keys dotted:
    /// `watchdog.timeout_s`). An unknown name, a wrong type or a value the
    /// checks refuse is an error and changes nothing.
    pub fn with_parameters(
        &self,
        params: &[crate::ros::args::ParamAssign],
    ) -> Result<BridgeDefaults, ConfigError> {
        if params.is_empty() {
            return Ok(self.clone());
        }
        let base = serde_yaml::to_value(self)?;
        let merged = crate::ros::args::overlay(base, params)
            .map_err(|e| invalid("parameters", e.to_string()))?;
        let out: BridgeDefaults =
            serde_yaml::from_value(merged).map_err(|e| invalid("ROS parameters", e.to_string()))?;
        out.check()?;
        Ok(out)
    }

    fn check(&self) -> Result<(), ConfigError> {
        self.limits.check().map_err(|e| e.within("bridge."))?;
        if !(self.request_timeout_s.is_finite() && self.request_timeout_s > 0.0) {
            return Err(invalid("bridge.request_timeout_s", "must be > 0"));
        }
        if !(1..=1024).contains(&self.max_in_flight) {
            return Err(invalid("bridge.max_in_flight", "must be in [1, 1024]"));
        }
        let w = &self.watchdog;
        if !(w.timeout_s.is_finite() && w.timeout_s > 0.0) {
            return Err(invalid("bridge.watchdog.timeout_s", "must be > 0"));
        }
        if !(w.radius_m.is_finite()
            && w.radius_m > 0.0
            && w.speed_mps.is_finite()
            && w.speed_mps > 0.0)
        {
            return Err(invalid(
                "bridge.watchdog",
                "radius_m and speed_mps must be > 0",
            ));
        }
        if w.speed_mps > self.limits.max_speed_mps {
            return Err(invalid(
                "bridge.watchdog.speed_mps",
                "exceeds limits.max_speed_mps",
            ));
        }
        if !w.status_topic.starts_with('/') {
            return Err(invalid(
                "bridge.watchdog.status_topic",
                "must be an absolute topic name",
            ));
        }
        self.fence
            .resolve()
            .map_err(|e| invalid(format!("bridge.fence.{}", e.field), e.reason))?;
        if let Some(o) = self.odom_origin {
            Wgs84::try_from_degrees(o.lat_deg, o.lon_deg, o.height_m)
                .map_err(|e| invalid("bridge.odom_origin", e.to_string()))?;
        }
        check_prefix(&self.tf.frame_prefix).map_err(|e| invalid("bridge.tf.frame_prefix", e))?;
        if self.system_name.is_empty() || !self.system_name.chars().all(|c| c.is_ascii_graphic()) {
            return Err(invalid(
                "bridge.system_name",
                "must be printable ASCII without spaces",
            ));
        }
        Ok(())
    }

    /// The settings of one vehicle's node.
    pub fn node_settings(&self, v: &BridgeVehicle) -> Result<NodeSettings, ConfigError> {
        check_vehicle_name(&v.name)?;
        let url: LinkUrl = v
            .link
            .parse()
            .map_err(|e| invalid("link", format!("{e}")))?;
        let mut link = LinkConfig::new(
            url,
            v.bridge_imc_id,
            format!("{}-{}", self.system_name, v.name),
        );
        link.vehicle_imc_id = v.vehicle_imc_id;
        self.link
            .apply(&mut link)
            .map_err(|e| invalid("link", e.to_string()))?;
        link.validate()
            .map_err(|e| invalid("bridge_imc_id", e.to_string()))?;
        let limits = v.limits.clone().unwrap_or_else(|| self.limits.clone());
        limits.check()?;
        let odom_origin = self
            .odom_origin
            .map(|o| Wgs84::from_degrees(o.lat_deg, o.lon_deg, o.height_m));
        let fence = match &v.fence {
            Some(f) => f
                .resolve()
                .map_err(|e| invalid(format!("fence.{}", e.field), e.reason))?,
            None => self
                .fence
                .resolve()
                .map_err(|e| invalid(format!("bridge.fence.{}", e.field), e.reason))?,
        };
        Ok(NodeSettings {
            fence,
            name: v.name.clone(),
            node_name: "imc_bridge".into(),
            link,
            limits,
            watchdog: self.watchdog.clone(),
            request_timeout_s: self.request_timeout_s,
            publish_raw: v.publish_raw.unwrap_or(self.publish_raw),
            odom_origin,
            origin: match odom_origin {
                Some(o) => SharedOrigin::fixed(o),
                None => self.shared_origin.clone(),
            },
            publish_tf: self.tf.enabled,
            frames: FrameNames::new(&self.tf.frame_prefix),
            max_in_flight: self.max_in_flight,
            audit_journal: self.audit_journal.clone(),
        })
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    const ONE: &str =
        "vehicles:\n  - name: lauv_1\n    link: tcp://127.0.0.1:6006\n    bridge_imc_id: 0x4001\n";

    #[test]
    fn minimal_file_gets_the_defaults() {
        let f = BridgeFile::from_yaml(ONE).unwrap();
        let n = f.node_settings().unwrap();
        assert_eq!(n.len(), 1);
        assert_eq!(n[0].name, "lauv_1");
        assert_eq!(n[0].link.own_imc_id, 0x4001);
        assert_eq!(n[0].limits, Limits::default());
        assert!(n[0].watchdog.enabled && !n[0].publish_raw);
    }

    #[test]
    fn unknown_keys_and_bad_values_are_rejected() {
        assert!(BridgeFile::from_yaml(&format!("{ONE}    colour: red\n")).is_err());
        assert!(BridgeFile::from_yaml("bridge:\n  limits:\n    max_speed_mps: -1\n").is_err());
        assert!(BridgeFile::from_yaml("bridge:\n  watchdog:\n    timeout_s: 0\n").is_err());
        assert!(BridgeFile::from_yaml("bridge:\n  limits:\n    z_units: []\n").is_err());
        assert!(BridgeFile::from_yaml("bridge:\n  limits:\n    z_units: [up]\n").is_err());
        let e = BridgeFile::from_yaml("bridge:\n  fence:\n    area: {}\n").unwrap_err();
        assert!(e.to_string().contains("bridge.fence.area"), "{e}");
        let own = format!("{ONE}    fence:\n      breach_margin_m: -1\n");
        let e = BridgeFile::from_yaml(&own)
            .unwrap()
            .node_settings()
            .unwrap_err();
        assert!(
            e.to_string().contains("vehicles[0].fence.breach_margin_m"),
            "{e}"
        );
        let bad_name = ONE.replace("lauv_1", "1auv");
        assert!(
            BridgeFile::from_yaml(&bad_name)
                .unwrap()
                .node_settings()
                .is_err()
        );
        let bad_id = ONE.replace("0x4001", "0x00D1");
        assert!(
            BridgeFile::from_yaml(&bad_id)
                .unwrap()
                .node_settings()
                .is_err()
        );
        let bad_url = ONE.replace("tcp://", "http://");
        assert!(
            BridgeFile::from_yaml(&bad_url)
                .unwrap()
                .node_settings()
                .is_err()
        );
        let twice = format!(
            "{ONE}  - name: lauv_1\n    link: tcp://127.0.0.1:6007\n    bridge_imc_id: 0x4002\n"
        );
        assert!(
            BridgeFile::from_yaml(&twice)
                .unwrap()
                .node_settings()
                .is_err()
        );
        assert!(
            BridgeFile::from_yaml("vehicles: []\n")
                .unwrap()
                .node_settings()
                .is_err()
        );
    }

    #[test]
    fn tf_prefix_and_one_origin_per_file() {
        let bad = format!("bridge:\n  tf:\n    frame_prefix: team_a\n{ONE}");
        assert!(BridgeFile::from_yaml(&bad).is_err(), "a prefix ends in '/'");
        let two = format!(
            "bridge:\n  tf:\n    frame_prefix: team_a/\n{ONE}  - name: lauv_2\n    link: tcp://127.0.0.1:6007\n    bridge_imc_id: 0x4002\n"
        );
        let n = BridgeFile::from_yaml(&two)
            .unwrap()
            .node_settings()
            .unwrap();
        assert_eq!(n[1].frames.map(), "team_a/map");
        // Both nodes share the unset origin: the first to set it sets it for both.
        assert_eq!(n[0].origin.get(), None);
        let p = Wgs84::from_degrees(41.0, -8.0, 0.0);
        n[0].origin.get_or_set(p);
        assert_eq!(n[1].origin.get(), Some(p));
        // A configured origin is fixed from the start.
        let fixed = format!("bridge:\n  odom_origin: {{ lat_deg: 41.0, lon_deg: -8.0 }}\n{ONE}");
        let n = BridgeFile::from_yaml(&fixed)
            .unwrap()
            .node_settings()
            .unwrap();
        assert_eq!(n[0].origin.get(), Some(p));
    }

    #[test]
    fn names() {
        for ok in ["lauv_1", "a", "Lauv2_x"] {
            assert!(check_vehicle_name(ok).is_ok(), "{ok}");
        }
        for bad in ["", "_a", "1a", "a__b", "a-b", "a/b", "lauv 1"] {
            assert!(check_vehicle_name(bad).is_err(), "{bad}");
        }
    }
}

#[cfg(test)]
mod example_files {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn the_dune_simulators_team_file_parses() {
        let f = BridgeFile::from_yaml(include_str!("../../../config/dune_sims.yaml")).unwrap();
        assert!(f.dds.localhost_only);
        let nodes = f.node_settings().unwrap();
        let ids: Vec<_> = nodes.iter().map(|n| n.link.vehicle_imc_id).collect();
        assert_eq!(ids, vec![Some(0x00D1), Some(0x00D3), Some(0x00D4)]);
    }

    #[test]
    fn the_commented_team_example_parses() {
        let f = BridgeFile::from_yaml(include_str!("../../../config/vehicles.yaml")).unwrap();
        assert!(f.dds.localhost_only);
        let nodes = f.node_settings().unwrap();
        assert_eq!(nodes.len(), 3);
        assert_eq!(nodes[0].link.vehicle_imc_id, Some(0x00D1));
        assert_eq!(nodes[1].limits.max_speed_mps, 2.0);
        assert!(nodes[1].publish_raw && !nodes[0].publish_raw);
        assert_eq!(nodes[0].watchdog, WatchdogConfig::default());
        // The team fence, and lauv_2's own polygon without a distance check.
        use crate::ros::bridge::fence::Area;
        assert!(
            matches!(nodes[0].fence.area, Some(Area::Circle { radius_m, .. }) if radius_m == 2000.0)
        );
        assert_eq!(nodes[0].fence.max_first_waypoint_distance_m, Some(1000.0));
        assert!(
            matches!(&nodes[1].fence.area, Some(Area::Polygon { vertices, .. }) if vertices.len() == 4)
        );
        assert_eq!(nodes[1].fence.max_first_waypoint_distance_m, None);
        assert_eq!(nodes[2].fence, nodes[0].fence);
        assert_eq!(nodes[1].limits.z_units, vec![ZUnitsName::Depth]);
        assert!(nodes[0].publish_tf && nodes[0].frames.prefix.is_empty());
    }

    #[test]
    fn the_single_vehicle_defaults_parse() {
        let f = BridgeFile::from_yaml(include_str!("../../../config/bridge.yaml")).unwrap();
        assert!(f.vehicles.is_empty());
        assert_eq!(f.bridge.limits.max_depth_m, 100.0);
        assert_eq!(f.bridge.limits, Limits::default());
        assert_eq!(f.bridge.fence, FenceConfig::default());
    }
}
