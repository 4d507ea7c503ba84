//! `lauv_sim` configuration: a team file (`config/team.yaml`) with one entry per
//! vehicle. Unknown keys are errors; every option is shown, commented, in
//! `config/sim-full.yaml`.

use std::net::{IpAddr, Ipv4Addr};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::geo::Wgs84;

use super::engine::SimVehicleConfig;
use super::faults::TimedFault;
use super::model::ModelParams;
use super::profile::VehicleProfile;

/// DUNE's discovery ports: the first free one is used when none is configured.
pub const DISCOVERY_PORTS: [u16; 5] = [30100, 30101, 30102, 30103, 30104];

pub use crate::config_error::ConfigError;

/// A team of simulated vehicles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TeamConfig {
    /// The vehicles (at least one).
    pub vehicles: Vec<SimTeamVehicle>,
    /// Write a `.lsf` log per vehicle under this directory.
    #[serde(default)]
    pub log_dir: Option<PathBuf>,
}

/// Water current, m/s (ground velocity of the water).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurrentConfig {
    /// Towards north, m/s.
    #[serde(default)]
    pub north_mps: f64,
    /// Towards east, m/s.
    #[serde(default)]
    pub east_mps: f64,
}

/// Model parameters that may be overridden (defaults: a LAUV).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelOverrides {
    /// Lowest commanded speed, m/s (0.5).
    pub min_speed_mps: Option<f64>,
    /// Highest commanded speed, m/s (2.0).
    pub max_speed_mps: Option<f64>,
    /// Speed response time constant, s (2).
    pub speed_time_constant_s: Option<f64>,
    /// Coasting time constant, s (8).
    pub coast_time_constant_s: Option<f64>,
    /// Yaw-rate limit, rad/s (0.35).
    pub max_yaw_rate_rad_s: Option<f64>,
    /// Smallest turning radius, m (12).
    pub min_turn_radius_m: Option<f64>,
    /// Waypoint acceptance radius, m (4).
    pub acceptance_radius_m: Option<f64>,
    /// A Goto also arrives this many seconds early at the current speed, s (5).
    pub arrival_time_s: Option<f64>,
    /// Line-of-sight look-ahead, m (15).
    pub lookahead_m: Option<f64>,
}

fn default_bind() -> IpAddr {
    IpAddr::V4(Ipv4Addr::LOCALHOST)
}
fn default_tcp_port() -> u16 {
    6006
}
fn default_udp_port() -> Option<u16> {
    Some(6002)
}
fn default_announce_ports() -> Vec<u16> {
    DISCOVERY_PORTS.to_vec()
}
fn default_boot_time() -> f64 {
    2.0
}
fn default_contact_refresh() -> f64 {
    5.0
}

/// One simulated vehicle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimTeamVehicle {
    /// System name (Announce sys_name).
    pub name: String,
    /// IMC address (YAML accepts hex: `0x00D1`).
    pub imc_id: u16,
    /// Start latitude, degrees.
    pub lat_deg: f64,
    /// Start longitude, degrees.
    pub lon_deg: f64,
    /// Start heading, degrees clockwise from north.
    #[serde(default)]
    pub heading_deg: f64,
    /// Address the servers bind (default 127.0.0.1).
    #[serde(default = "default_bind")]
    pub bind: IpAddr,
    /// TCP server port (DUNE BackSeat: 6006; 0 = any free port).
    #[serde(default = "default_tcp_port")]
    pub tcp_port: u16,
    /// UDP transport port (DUNE: 6002; 0 = any free port; null = no UDP).
    #[serde(default = "default_udp_port")]
    pub udp_port: Option<u16>,
    /// Discovery port where peers Announce themselves (default: the first free
    /// of `discovery_ports`; 0 = any free port). A port given here must be free.
    #[serde(default)]
    pub discovery_port: Option<u16>,
    /// Ports tried in order for discovery when `discovery_port` is unset
    /// (default 30100-30104). When none is free the vehicle runs without a
    /// discovery listener, as DUNE does: a warning, and TCP, the UDP transport
    /// and its own Announces still work.
    #[serde(default = "default_announce_ports")]
    pub discovery_ports: Vec<u16>,
    /// Ports on 127.0.0.1 the vehicle sends its Announce to (default 30100-30104).
    #[serde(default = "default_announce_ports")]
    pub announce_ports: Vec<u16>,
    /// How often UDP peers are (re)activated, s (DUNE: 5).
    #[serde(default = "default_contact_refresh")]
    pub udp_contact_refresh_s: f64,
    /// Time in BOOT before SERVICE, s.
    #[serde(default = "default_boot_time")]
    pub boot_time_s: f64,
    /// Initial water current.
    #[serde(default)]
    pub current: CurrentConfig,
    /// Which model the vehicle flies: `ideal` (default), `dune` (DUNE's simulated
    /// LAUV) or `realistic` (DUNE's with seeded imperfections and a current).
    #[serde(default)]
    pub profile: VehicleProfile,
    /// Model parameter overrides (applied on top of the profile's parameters).
    #[serde(default)]
    pub model: ModelOverrides,
    /// Faults at given times after start.
    #[serde(default)]
    pub faults: Vec<TimedFault>,
}

impl SimTeamVehicle {
    /// A vehicle with every default (DUNE ports, 127.0.0.1).
    pub fn new(name: &str, imc_id: u16, lat_deg: f64, lon_deg: f64) -> Self {
        SimTeamVehicle {
            name: name.to_owned(),
            imc_id,
            lat_deg,
            lon_deg,
            heading_deg: 0.0,
            bind: default_bind(),
            tcp_port: default_tcp_port(),
            udp_port: default_udp_port(),
            discovery_port: None,
            discovery_ports: default_announce_ports(),
            announce_ports: default_announce_ports(),
            udp_contact_refresh_s: default_contact_refresh(),
            boot_time_s: default_boot_time(),
            current: CurrentConfig::default(),
            profile: VehicleProfile::default(),
            model: ModelOverrides::default(),
            faults: Vec::new(),
        }
    }

    /// Checks ranges and builds the engine configuration.
    pub fn to_engine(&self) -> Result<SimVehicleConfig, ConfigError> {
        let bad = |what: String| ConfigError::invalid(format!("vehicle '{}'", self.name), what);
        if self.name.is_empty() || self.name.len() > 64 {
            return Err(bad("name must have 1 to 64 characters".into()));
        }
        if matches!(self.imc_id, 0x0000 | 0xFFF0 | 0xFFFF) {
            return Err(bad(format!(
                "imc_id 0x{:04X} is a reserved address",
                self.imc_id
            )));
        }
        let start = Wgs84::try_from_degrees(self.lat_deg, self.lon_deg, 0.0)
            .map_err(|e| bad(e.to_string()))?;
        let finite_pos = |name: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(v)
            } else {
                Err(bad(format!("{name} must be a finite value >= 0, got {v}")))
            }
        };
        finite_pos("boot_time_s", self.boot_time_s)?;
        let refresh = finite_pos("udp_contact_refresh_s", self.udp_contact_refresh_s)?;
        if !(0.01..=3600.0).contains(&refresh) {
            return Err(bad(format!(
                "udp_contact_refresh_s must be in [0.01, 3600], got {refresh}"
            )));
        }
        if !self.heading_deg.is_finite() {
            return Err(bad("heading_deg must be finite".into()));
        }
        let c = self.current;
        if !(c.north_mps.is_finite()
            && c.east_mps.is_finite()
            && c.north_mps.hypot(c.east_mps) <= 5.0)
        {
            return Err(bad("current must be finite and at most 5 m/s".into()));
        }
        if let VehicleProfile::Realistic(r) = &self.profile {
            r.validate().map_err(|e| bad(format!("profile: {e}")))?;
        }
        let mut model = ModelParams {
            current_north_mps: c.north_mps,
            current_east_mps: c.east_mps,
            ..self.profile.params()
        };
        let o = self.model;
        let fields: [(&str, Option<f64>, &mut f64); 9] = [
            ("min_speed_mps", o.min_speed_mps, &mut model.min_speed_mps),
            ("max_speed_mps", o.max_speed_mps, &mut model.max_speed_mps),
            (
                "speed_time_constant_s",
                o.speed_time_constant_s,
                &mut model.speed_time_constant_s,
            ),
            (
                "coast_time_constant_s",
                o.coast_time_constant_s,
                &mut model.coast_time_constant_s,
            ),
            (
                "max_yaw_rate_rad_s",
                o.max_yaw_rate_rad_s,
                &mut model.max_yaw_rate_rad_s,
            ),
            (
                "min_turn_radius_m",
                o.min_turn_radius_m,
                &mut model.min_turn_radius_m,
            ),
            (
                "acceptance_radius_m",
                o.acceptance_radius_m,
                &mut model.acceptance_radius_m,
            ),
            (
                "arrival_time_s",
                o.arrival_time_s,
                &mut model.arrival_time_s,
            ),
            ("lookahead_m", o.lookahead_m, &mut model.lookahead_m),
        ];
        for (name, value, slot) in fields {
            if let Some(v) = value {
                if !(v.is_finite() && v > 0.0 && v <= 1000.0) {
                    return Err(bad(format!("model.{name} must be in (0, 1000], got {v}")));
                }
                *slot = v;
            }
        }
        if model.min_speed_mps > model.max_speed_mps {
            return Err(bad("model.min_speed_mps exceeds model.max_speed_mps".into()));
        }
        for f in &self.faults {
            if !(f.at_s.is_finite() && f.at_s >= 0.0) {
                return Err(bad(format!("fault at_s must be >= 0, got {}", f.at_s)));
            }
            f.fault.validate().map_err(|e| {
                ConfigError::invalid(format!("vehicle '{}'", self.name), e.to_string())
            })?;
        }
        let mut cfg =
            SimVehicleConfig::new(&self.name, self.imc_id, start).with_profile(&self.profile);
        cfg.heading_rad = self.heading_deg.to_radians();
        cfg.model = model;
        cfg.boot_time_s = self.boot_time_s;
        Ok(cfg)
    }
}

impl TeamConfig {
    /// Parses YAML text and validates it.
    pub fn from_yaml(text: &str) -> Result<Self, ConfigError> {
        let cfg: TeamConfig = serde_yaml::from_str(text)?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Reads and validates a team file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.to_owned(),
            source,
        })?;
        Self::from_yaml(&text)
    }

    /// Every vehicle valid; names, IMC ids and fixed ports distinct.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.vehicles.is_empty() {
            return Err(ConfigError::invalid("vehicles", "no vehicles"));
        }
        for (i, v) in self.vehicles.iter().enumerate() {
            v.to_engine()?;
            for w in self.vehicles.iter().skip(i + 1) {
                let clash = |what: &str| {
                    ConfigError::invalid(
                        format!("vehicle '{}'", w.name),
                        format!("{what} also used by '{}'", v.name),
                    )
                };
                if w.name == v.name {
                    return Err(clash("name"));
                }
                if w.imc_id == v.imc_id {
                    return Err(clash("imc_id"));
                }
                let ports = |c: &SimTeamVehicle| {
                    [Some(c.tcp_port), c.udp_port, c.discovery_port]
                        .into_iter()
                        .flatten()
                        .filter(|&p| p != 0)
                        .collect::<Vec<_>>()
                };
                let (pv, pw) = (ports(v), ports(w));
                if v.bind == w.bind && pw.iter().any(|p| pv.contains(p)) {
                    return Err(clash("a port"));
                }
            }
        }
        Ok(())
    }
}
