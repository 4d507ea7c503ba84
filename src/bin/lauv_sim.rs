//! `lauv_sim`: simulated LAUVs that talk IMC like DUNE's lauv-simulator-1.
//!
//! One vehicle from flags, or a team from a YAML file; runs until Ctrl-C.

use std::net::IpAddr;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Parser;
use imc_ros2::sim::config::{SimTeamVehicle, TeamConfig};
use imc_ros2::sim::team::{Team, port_list};

/// Simulated LAUV(s) speaking IMC like DUNE's LAUV simulator: TCP server (BackSeat,
/// default 127.0.0.1:6006, no handshake), UDP transport (6002) with DUNE's announce
/// rule, discovery on the first free port of 30100-30104, plan engine with DUNE's
/// replies and op modes.
///
/// When every discovery port is taken (say six simulators on one host), the vehicle
/// keeps running as DUNE does: one warning, no discovery listener ("discovery: off"
/// in the startup line); TCP, the UDP transport and its Announces still work.
///
/// Examples:
///   lauv_sim --name lauv-1 --imc-id 0x00D1 --tcp-port 6006 --lat 41.185 --lon -8.7062
///   lauv_sim --team config/team.yaml --log /tmp/lauv-logs
#[derive(Debug, Parser)]
#[command(name = "lauv_sim", version, verbatim_doc_comment)]
struct Cli {
    /// Team file (YAML, see config/team.yaml); the per-vehicle flags are then ignored.
    #[arg(long, env = "LAUV_SIM_TEAM")]
    team: Option<PathBuf>,
    /// System name of the single vehicle.
    #[arg(long, default_value = "lauv-simulator-1")]
    name: String,
    /// IMC address (decimal or 0x hex).
    #[arg(long, default_value = "0x00D1", value_parser = parse_imc_id)]
    imc_id: u16,
    /// Start latitude, degrees.
    #[arg(long, default_value_t = 41.185, allow_negative_numbers = true)]
    lat: f64,
    /// Start longitude, degrees.
    #[arg(long, default_value_t = -8.7062, allow_negative_numbers = true)]
    lon: f64,
    /// Start heading, degrees from north.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    heading: f64,
    /// Address to bind the servers to (loopback by default).
    #[arg(long, default_value = "127.0.0.1")]
    bind: IpAddr,
    /// TCP server port (0 = any free port).
    #[arg(long, default_value_t = 6006)]
    tcp_port: u16,
    /// UDP transport port (0 = any free port).
    #[arg(long, default_value_t = 6002)]
    udp_port: u16,
    /// Disable the UDP transport and discovery.
    #[arg(long)]
    no_udp: bool,
    /// Discovery port (default: first free of --discovery-ports); must be free.
    #[arg(long)]
    discovery_port: Option<u16>,
    /// Discovery ports, tried in order (and the ports the vehicle announces to):
    /// A-B or a comma list. None free: no discovery listener, the rest runs.
    #[arg(long, value_name = "PORTS", default_value = "30100-30104", value_parser = parse_ports)]
    discovery_ports: PortList,
    /// Seconds in BOOT before SERVICE.
    #[arg(long, default_value_t = 2.0)]
    boot_time: f64,
    /// Write a Data.lsf per vehicle under DIR/NAME/.
    #[arg(long, value_name = "DIR")]
    log: Option<PathBuf>,
}

fn parse_imc_id(s: &str) -> Result<u16, String> {
    let t = s.trim();
    let parsed = match t.strip_prefix("0x").or_else(|| t.strip_prefix("0X")) {
        Some(hex) => u16::from_str_radix(hex, 16),
        None => t.parse::<u16>(),
    };
    parsed.map_err(|e| format!("'{s}' is not an IMC address (0..65535, decimal or 0x hex): {e}"))
}

/// A list of UDP ports from the command line.
#[derive(Debug, Clone)]
struct PortList(Vec<u16>);

/// `A-B` (inclusive) or `a,b,c`.
fn parse_ports(s: &str) -> Result<PortList, String> {
    let port = |t: &str| {
        t.trim()
            .parse::<u16>()
            .ok()
            .filter(|&p| p != 0)
            .ok_or_else(|| format!("'{t}' is not a port (1-65535)"))
    };
    let ports: Vec<u16> = match s.split_once('-') {
        Some((a, b)) => {
            let (a, b) = (port(a)?, port(b)?);
            if b < a || b - a >= 64 {
                return Err(format!("'{s}': expected A-B with A <= B, at most 64 ports"));
            }
            (a..=b).collect()
        }
        None => s.split(',').map(port).collect::<Result<_, _>>()?,
    };
    Ok(PortList(ports))
}

fn team_config(cli: &Cli) -> Result<TeamConfig> {
    let mut team = match &cli.team {
        Some(path) => {
            TeamConfig::load(path).with_context(|| format!("team file {}", path.display()))?
        }
        None => {
            let mut v = SimTeamVehicle::new(&cli.name, cli.imc_id, cli.lat, cli.lon);
            v.heading_deg = cli.heading;
            v.bind = cli.bind;
            v.tcp_port = cli.tcp_port;
            v.udp_port = (!cli.no_udp).then_some(cli.udp_port);
            v.discovery_port = cli.discovery_port;
            v.discovery_ports = cli.discovery_ports.0.clone();
            v.announce_ports = cli.discovery_ports.0.clone();
            v.boot_time_s = cli.boot_time;
            let t = TeamConfig {
                vehicles: vec![v],
                log_dir: None,
            };
            t.validate()?;
            t
        }
    };
    if cli.log.is_some() {
        team.log_dir = cli.log.clone();
    }
    Ok(team)
}

#[tokio::main]
async fn main() -> Result<()> {
    imc_ros2::cli::init_logging("info");
    let cli = Cli::parse();
    let cfg = team_config(&cli)?;
    let team = Team::start(&cfg).await?;
    for s in team.sims() {
        println!(
            "{} (IMC 0x{:04X}): tcp://{}  udp: {}  discovery: {}",
            s.name(),
            s.imc_id(),
            s.tcp_addr(),
            s.udp_addr().map_or("off".to_owned(), |a| a.to_string()),
            match (s.discovery_addr(), s.discovery_unavailable()) {
                (Some(a), _) => a.to_string(),
                (None, Some(ports)) => format!(
                    "off (no free port in {}; TCP, UDP and Announces still work)",
                    port_list(ports)
                ),
                (None, None) => "off".to_owned(),
            },
        );
    }
    tokio::signal::ctrl_c()
        .await
        .context("waiting for Ctrl-C")?;
    team.shutdown().await;
    Ok(())
}
