//! The command-line surface every executable shares: the DDS flags (one
//! spelling everywhere) and the log set-up (one filter rule everywhere).
//!
//! * [`DdsArgs`] is flattened into the clap parser of each executable that
//!   joins a ROS 2 graph (`imc_bridge`, `formation_coordinator`, `team_view`,
//!   `imc_bag record`): `--domain-id N`, `--localhost` (alias
//!   `--localhost-only`), on top of `ROS_DOMAIN_ID`,
//!   `ROS_AUTOMATIC_DISCOVERY_RANGE` and `ROS_LOCALHOST_ONLY`.
//! * [`init_logging`] is called by every executable. `RUST_LOG` (or the
//!   executable's default) filters the logs, which go to standard error; the
//!   DDS stack (`rustdds`, `ros2_client`) stays at `warn` unless the filter
//!   names that crate itself, because at `info` rustdds logs its discovery
//!   internals, hundreds of lines a second.

use clap::Args;

use crate::ros::participant::{DdsSettings, ParticipantError, RosEnv};

/// The DDS flags of every executable that joins a ROS 2 graph.
#[derive(Debug, Clone, Default, PartialEq, Eq, Args)]
pub struct DdsArgs {
    /// ROS domain id, 0-232 (default: ROS_DOMAIN_ID, else 0).
    #[arg(long, value_name = "N")]
    pub domain_id: Option<u16>,
    /// Keep DDS on loopback. Also turned on by ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
    /// (or OFF) and by ROS_LOCALHOST_ONLY=1.
    #[arg(long, visible_alias = "localhost-only")]
    pub localhost: bool,
}

impl DdsArgs {
    /// The DDS settings from these flags, then a config file's `dds:` values
    /// (`file_domain_id`, `file_localhost`), then the process environment.
    pub fn settings(
        &self,
        file_domain_id: Option<u16>,
        file_localhost: bool,
    ) -> Result<DdsSettings, ParticipantError> {
        self.settings_in(&RosEnv::from_process(), file_domain_id, file_localhost)
    }

    /// [`DdsArgs::settings`] with the environment passed in.
    pub fn settings_in(
        &self,
        env: &RosEnv,
        file_domain_id: Option<u16>,
        file_localhost: bool,
    ) -> Result<DdsSettings, ParticipantError> {
        DdsSettings::resolve(
            env,
            self.domain_id.or(file_domain_id),
            self.localhost || file_localhost,
        )
    }
}

/// Crates of the DDS stack kept at `warn` unless the filter names them.
pub const QUIET_CRATES: [&str; 2] = ["rustdds", "ros2_client"];

/// The log filter for `rust_log` (the `RUST_LOG` value, if set and not blank)
/// or else `default`: each crate of [`QUIET_CRATES`] the filter does not name
/// gets `=warn` appended.
pub fn log_filter(rust_log: Option<&str>, default: &str) -> String {
    let mut filter = rust_log
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .unwrap_or(default)
        .to_owned();
    for krate in QUIET_CRATES {
        if !names_crate(&filter, krate) {
            if !filter.is_empty() {
                filter.push(',');
            }
            filter.push_str(krate);
            filter.push_str("=warn");
        }
    }
    filter
}

/// Whether a directive of `filter` targets `krate` (or a module of it).
fn names_crate(filter: &str, krate: &str) -> bool {
    filter.split(',').any(|directive| {
        let target = directive.trim().split(['=', '[']).next().unwrap_or("");
        target == krate || target.starts_with(&format!("{krate}::"))
    })
}

/// Installs the process's log subscriber (standard error) with
/// [`log_filter`]`(RUST_LOG, default)`. A filter that does not parse is
/// reported once and replaced by `default` (with the same DDS rule).
pub fn init_logging(default: &str) {
    init_logging_with(None, default);
}

/// [`init_logging`], where a filter from the command line (`--ros-args
/// --log-level ...`) takes the place of `RUST_LOG` when given.
pub fn init_logging_with(cli_filter: Option<&str>, default: &str) {
    let rust_log = cli_filter
        .map(str::to_owned)
        .or_else(|| std::env::var("RUST_LOG").ok());
    let wanted = log_filter(rust_log.as_deref(), default);
    let filter = match tracing_subscriber::EnvFilter::try_new(&wanted) {
        Ok(filter) => filter,
        Err(e) => {
            eprintln!("log filter {wanted:?} does not parse ({e}); using {default:?}");
            tracing_subscriber::EnvFilter::new(log_filter(None, default))
        }
    };
    // A second call (tests) keeps the first subscriber.
    let _ = tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_env_filter(filter)
        .try_init();
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use clap::Parser;

    use super::*;
    use crate::ros::participant::DiscoveryRange;

    #[derive(Debug, Parser)]
    struct Cli {
        #[command(flatten)]
        dds: DdsArgs,
    }

    #[test]
    fn both_spellings_of_localhost_and_the_domain_id_parse() {
        for flag in ["--localhost", "--localhost-only"] {
            let cli = Cli::try_parse_from(["x", flag, "--domain-id", "7"]).unwrap();
            assert_eq!(
                cli.dds,
                DdsArgs {
                    domain_id: Some(7),
                    localhost: true
                }
            );
        }
        assert_eq!(Cli::try_parse_from(["x"]).unwrap().dds, DdsArgs::default());
        assert!(Cli::try_parse_from(["x", "--local"]).is_err());
    }

    #[test]
    fn flags_then_file_then_environment() {
        let env = RosEnv {
            domain_id: Some("9".into()),
            discovery_range: Some("SUBNET".into()),
            localhost_only: None,
        };
        let none = DdsArgs::default();
        let s = none.settings_in(&env, None, false).unwrap();
        assert_eq!((s.domain_id, s.range), (9, DiscoveryRange::Subnet));
        let s = none.settings_in(&env, Some(4), true).unwrap();
        assert_eq!((s.domain_id, s.range), (4, DiscoveryRange::Localhost));
        let flags = DdsArgs {
            domain_id: Some(3),
            localhost: true,
        };
        let s = flags.settings_in(&env, Some(4), false).unwrap();
        assert_eq!((s.domain_id, s.range), (3, DiscoveryRange::Localhost));
        let legacy = RosEnv {
            localhost_only: Some("1".into()),
            ..RosEnv::default()
        };
        let s = none.settings_in(&legacy, None, false).unwrap();
        assert_eq!(s.range, DiscoveryRange::Localhost);
        let too_big = DdsArgs {
            domain_id: Some(300),
            localhost: false,
        };
        assert!(
            too_big
                .settings_in(&RosEnv::default(), None, false)
                .is_err()
        );
    }

    #[test]
    fn dds_crates_stay_at_warn_unless_named() {
        assert_eq!(
            log_filter(Some("info"), "warn"),
            "info,rustdds=warn,ros2_client=warn"
        );
        assert_eq!(
            log_filter(None, "info"),
            "info,rustdds=warn,ros2_client=warn"
        );
        assert_eq!(
            log_filter(Some("  "), "info"),
            "info,rustdds=warn,ros2_client=warn"
        );
        assert_eq!(
            log_filter(Some("info,rustdds=debug"), "warn"),
            "info,rustdds=debug,ros2_client=warn"
        );
        assert_eq!(
            log_filter(Some("rustdds::discovery=trace,ros2_client=info"), "warn"),
            "rustdds::discovery=trace,ros2_client=info"
        );
        // A crate whose name only starts with "rustdds" does not count.
        assert_eq!(
            log_filter(Some("rustdds_extra=info"), "warn"),
            "rustdds_extra=info,rustdds=warn,ros2_client=warn"
        );
        for filter in [log_filter(Some("debug"), "x"), log_filter(None, "info")] {
            assert!(
                tracing_subscriber::EnvFilter::try_new(&filter).is_ok(),
                "{filter}"
            );
        }
    }
}
