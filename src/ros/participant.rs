//! DDS participant and ROS context setup: the domain id and the loopback-only
//! switch that `ros2-client` does not read from the environment itself.
//!
//! * `ROS_DOMAIN_ID` (0..=232, default 0) selects the domain.
//! * `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST` (or the older
//!   `ROS_LOCALHOST_ONLY=1`) keeps DDS on loopback: the participant only
//!   advertises and joins multicast on 127.0.0.1, so no traffic leaves the host.
//!   `SUBNET` (the ROS default) and `SYSTEM_DEFAULT` use every interface; `OFF`
//!   is treated as LOCALHOST (the strictest choice RustDDS offers).
//!
//! Resolution ([`DdsSettings::resolve`]) is pure; [`create_context`] does the IO.

use std::net::{IpAddr, Ipv4Addr};

use ros2_client::Context;

use crate::ros::security::{self, SecurityEnv, SecurityPlan};
use rustdds::DomainParticipantBuilder;

/// Largest domain id ROS 2 allows (the RTPS port formula overflows beyond it).
pub const MAX_DOMAIN_ID: u16 = 232;

/// Errors of participant setup.
#[derive(Debug, thiserror::Error)]
pub enum ParticipantError {
    /// `ROS_DOMAIN_ID` is not a number in 0..=232.
    #[error("ROS_DOMAIN_ID must be an integer in 0..={MAX_DOMAIN_ID}, got {0:?}")]
    DomainId(String),
    /// `ROS_AUTOMATIC_DISCOVERY_RANGE` has an unknown value.
    #[error(
        "ROS_AUTOMATIC_DISCOVERY_RANGE must be SUBNET, LOCALHOST, OFF or SYSTEM_DEFAULT, got {0:?}"
    )]
    DiscoveryRange(String),
    /// RustDDS could not create the participant or the ROS context.
    #[error("cannot create the DDS participant: {0}")]
    Create(String),
    /// DDS Security asked for (SROS2 variables) and not possible.
    #[error("DDS Security: {0}")]
    Security(#[from] crate::ros::security::SecurityError),
}

/// Where DDS may talk.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DiscoveryRange {
    /// Every network interface (ROS default).
    #[default]
    Subnet,
    /// Loopback only.
    Localhost,
}

/// The DDS settings of one process: domain and discovery range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DdsSettings {
    /// ROS domain id.
    pub domain_id: u16,
    /// Loopback only or every interface.
    pub range: DiscoveryRange,
}

/// Values of the ROS environment variables that matter (None = unset).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RosEnv {
    /// `ROS_DOMAIN_ID`.
    pub domain_id: Option<String>,
    /// `ROS_AUTOMATIC_DISCOVERY_RANGE`.
    pub discovery_range: Option<String>,
    /// `ROS_LOCALHOST_ONLY` (pre-Jazzy).
    pub localhost_only: Option<String>,
}

impl RosEnv {
    /// Reads the variables from the process environment.
    pub fn from_process() -> RosEnv {
        let get = |k: &str| std::env::var(k).ok();
        RosEnv {
            domain_id: get("ROS_DOMAIN_ID"),
            discovery_range: get("ROS_AUTOMATIC_DISCOVERY_RANGE"),
            localhost_only: get("ROS_LOCALHOST_ONLY"),
        }
    }
}

impl DdsSettings {
    /// Loopback-only settings on `domain_id` (what tests use).
    pub fn localhost(domain_id: u16) -> DdsSettings {
        DdsSettings {
            domain_id,
            range: DiscoveryRange::Localhost,
        }
    }

    /// Resolves the settings from the environment and the command line:
    /// an explicit `domain_id` wins over `ROS_DOMAIN_ID`; `force_localhost`
    /// (a CLI/config switch) or the environment can each turn loopback on.
    /// Empty variables count as unset, as in ROS.
    pub fn resolve(
        env: &RosEnv,
        domain_id: Option<u16>,
        force_localhost: bool,
    ) -> Result<DdsSettings, ParticipantError> {
        let domain_id = match (domain_id, env.domain_id.as_deref().map(str::trim)) {
            (Some(d), _) => check_domain(d, &d.to_string())?,
            (None, None | Some("")) => 0,
            (None, Some(s)) => {
                let d = s
                    .parse::<u16>()
                    .map_err(|_| ParticipantError::DomainId(s.to_string()))?;
                check_domain(d, s)?
            }
        };
        let from_range = match env.discovery_range.as_deref().map(str::trim) {
            None | Some("") => None,
            Some(s) => match s.to_ascii_uppercase().as_str() {
                "LOCALHOST" | "OFF" => Some(DiscoveryRange::Localhost),
                "SUBNET" | "SYSTEM_DEFAULT" => Some(DiscoveryRange::Subnet),
                _ => return Err(ParticipantError::DiscoveryRange(s.to_string())),
            },
        };
        let legacy_localhost = env.localhost_only.as_deref().map(str::trim) == Some("1");
        let range = if force_localhost || legacy_localhost {
            DiscoveryRange::Localhost
        } else {
            from_range.unwrap_or_default()
        };
        Ok(DdsSettings { domain_id, range })
    }
}

fn check_domain(d: u16, text: &str) -> Result<u16, ParticipantError> {
    if d > MAX_DOMAIN_ID {
        return Err(ParticipantError::DomainId(text.to_string()));
    }
    Ok(d)
}

/// Creates the ROS context (one DDS participant) for `settings`, secured as the
/// SROS2 variables of this process say ([`crate::ros::security`]): with
/// `ROS_SECURITY_ENABLE=true` the participant uses its enclave's certificates,
/// governance and permissions; `Enforce` without a usable enclave is an error.
pub fn create_context(settings: DdsSettings) -> Result<Context, ParticipantError> {
    create_context_with(settings, &SecurityEnv::from_process())
}

/// [`create_context`] with the SROS2 variables given.
pub fn create_context_with(
    settings: DdsSettings,
    security: &SecurityEnv,
) -> Result<Context, ParticipantError> {
    let mut builder = DomainParticipantBuilder::new(settings.domain_id);
    if settings.range == DiscoveryRange::Localhost {
        builder = builder.with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)]);
    }
    match security::resolve(
        security,
        cfg!(feature = "security"),
        security::missing_files,
    )? {
        SecurityPlan::Off => {}
        SecurityPlan::Unsecured { why } => {
            tracing::warn!("DDS Security not used (ROS_SECURITY_STRATEGY=Permissive): {why}");
        }
        SecurityPlan::Enclave { dir } => {
            #[cfg(feature = "security")]
            {
                tracing::info!("DDS Security: enclave {}", dir.display());
                builder = builder.builtin_security(
                    rustdds::DomainParticipantSecurityConfigFiles::with_ros_default_names(
                        &dir,
                        String::new(),
                    ),
                );
            }
            #[cfg(not(feature = "security"))]
            {
                // resolve() refuses an enclave to a binary without the feature.
                let _ = dir;
            }
        }
    }
    let participant = builder
        .build()
        .map_err(|e| ParticipantError::Create(format!("{e:?}")))?;
    Context::from_domain_participant(participant)
        .map_err(|e| ParticipantError::Create(format!("{e:?}")))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn env(d: Option<&str>, r: Option<&str>, l: Option<&str>) -> RosEnv {
        RosEnv {
            domain_id: d.map(String::from),
            discovery_range: r.map(String::from),
            localhost_only: l.map(String::from),
        }
    }

    #[test]
    fn defaults_are_domain_0_on_every_interface() {
        let s = DdsSettings::resolve(&RosEnv::default(), None, false).unwrap();
        assert_eq!(
            s,
            DdsSettings {
                domain_id: 0,
                range: DiscoveryRange::Subnet
            }
        );
    }

    #[test]
    fn environment_is_honoured() {
        let s =
            DdsSettings::resolve(&env(Some("42"), Some("LOCALHOST"), None), None, false).unwrap();
        assert_eq!(s, DdsSettings::localhost(42));
        let s = DdsSettings::resolve(&env(Some(" 7 "), Some("subnet"), Some("1")), None, false)
            .unwrap();
        assert_eq!(s, DdsSettings::localhost(7));
        let s = DdsSettings::resolve(&env(Some(""), Some(""), None), None, false).unwrap();
        assert_eq!(s.domain_id, 0);
    }

    #[test]
    fn cli_wins_over_environment() {
        let s = DdsSettings::resolve(&env(Some("3"), Some("SUBNET"), None), Some(9), true).unwrap();
        assert_eq!(s, DdsSettings::localhost(9));
    }

    #[test]
    fn bad_values_are_errors() {
        for d in ["233", "-1", "x", "70000"] {
            assert!(matches!(
                DdsSettings::resolve(&env(Some(d), None, None), None, false),
                Err(ParticipantError::DomainId(_))
            ));
        }
        assert!(DdsSettings::resolve(&RosEnv::default(), Some(300), false).is_err());
        assert!(matches!(
            DdsSettings::resolve(&env(None, Some("LAN"), None), None, false),
            Err(ParticipantError::DiscoveryRange(_))
        ));
    }
}
