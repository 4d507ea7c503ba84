//! `imc_bridge`: ROS 2 nodes for IMC vehicles (LAUV / DUNE / lauv_sim).
//!
//! One vehicle from flags, or a whole team from a YAML file; every bridge node of
//! the process shares one DDS participant.

use std::path::PathBuf;

use anyhow::{Context as _, bail};
use clap::Parser;
use imc_ros2::link;
use imc_ros2::ros::bridge::config::{BridgeDefaults, BridgeFile, VehicleConfig};
use imc_ros2::ros::bridge::{BridgeNode, NodeSettings};
use imc_ros2::ros::participant::{DdsSettings, DiscoveryRange, RosEnv, create_context};

/// Bridge IMC vehicles into ROS 2: one node `/<vehicle>/imc_bridge` per vehicle
/// publishing `imc/estimated_state`, `fix`, `odom`, `imc/vehicle_state`, `link`,
/// `/diagnostics`, ... and serving `plan_control`, `abort`, `stop_plan`.
///
/// Examples:
///   imc_bridge --name lauv_1 --link tcp://127.0.0.1:6006 --imc-id 0x4001
///   imc_bridge --vehicles config/vehicles.yaml
///
/// Environment: ROS_DOMAIN_ID (domain), ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
/// (keep DDS on loopback), RUST_LOG (log filter, default info).
#[derive(Debug, Parser)]
#[command(name = "imc_bridge", version, verbatim_doc_comment)]
struct Cli {
    /// Team file (YAML: dds, bridge defaults, vehicles); see config/vehicles.yaml.
    #[arg(long, conflicts_with_all = ["name", "link"])]
    vehicles: Option<PathBuf>,
    /// ROS name of the single vehicle (namespace), e.g. lauv_1.
    #[arg(long, requires = "link")]
    name: Option<String>,
    /// IMC link URL of the single vehicle: tcp://host:port or udp://host:port.
    #[arg(long, requires = "name")]
    link: Option<String>,
    /// The bridge's own IMC address (CCU range 0x4000-0x5FFF), hex or decimal.
    #[arg(long, default_value = "0x4001", value_parser = parse_u16)]
    imc_id: u16,
    /// The vehicle's IMC address, if known (else learnt from its packets).
    #[arg(long, value_parser = parse_u16)]
    vehicle_imc_id: Option<u16>,
    /// Bridge defaults for the single vehicle (YAML with a `bridge:` section,
    /// e.g. config/bridge.yaml).
    #[arg(long, conflicts_with = "vehicles")]
    config: Option<PathBuf>,
    /// ROS domain id (default: ROS_DOMAIN_ID, else 0).
    #[arg(long)]
    domain_id: Option<u16>,
    /// Keep DDS on loopback (also set by ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST).
    #[arg(long)]
    localhost_only: bool,
    /// Publish every IMC frame on imc/raw.
    #[arg(long)]
    raw: bool,
}

fn parse_u16(s: &str) -> Result<u16, String> {
    let r = match s.strip_prefix("0x").or_else(|| s.strip_prefix("0X")) {
        Some(hex) => u16::from_str_radix(hex, 16),
        None => s.parse::<u16>(),
    };
    r.map_err(|e| format!("{s:?} is not a 16-bit address: {e}"))
}

fn read_file(path: &PathBuf) -> anyhow::Result<BridgeFile> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    BridgeFile::from_yaml(&text).with_context(|| format!("in {}", path.display()))
}

fn settings(cli: &Cli) -> anyhow::Result<(Vec<NodeSettings>, Option<u16>, bool)> {
    if let Some(path) = &cli.vehicles {
        let mut file = read_file(path)?;
        if cli.raw {
            file.bridge.publish_raw = true;
        }
        let nodes = file.node_settings()?;
        return Ok((
            nodes,
            cli.domain_id.or(file.dds.domain_id),
            cli.localhost_only || file.dds.localhost_only,
        ));
    }
    let (Some(name), Some(url)) = (&cli.name, &cli.link) else {
        bail!("give --vehicles FILE, or --name and --link (see --help)");
    };
    let (mut defaults, dds) = match &cli.config {
        Some(path) => {
            let f = read_file(path)?;
            (f.bridge, f.dds)
        }
        None => (BridgeDefaults::default(), Default::default()),
    };
    defaults.publish_raw |= cli.raw;
    let v = VehicleConfig {
        name: name.clone(),
        link: url.clone(),
        bridge_imc_id: cli.imc_id,
        vehicle_imc_id: cli.vehicle_imc_id,
        limits: None,
        publish_raw: None,
        fence: None,
    };
    Ok((
        vec![defaults.node_settings(&v)?],
        cli.domain_id.or(dds.domain_id),
        cli.localhost_only || dds.localhost_only,
    ))
}

fn main() -> anyhow::Result<()> {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info,rustdds=error")),
        )
        .init();
    let cli = Cli::parse();
    let (nodes, domain_id, localhost) = settings(&cli)?;
    let dds = DdsSettings::resolve(&RosEnv::from_process(), domain_id, localhost)?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()?;
    runtime.block_on(async move {
        let context = create_context(dds)?;
        tracing::info!(
            "DDS domain {} ({})",
            dds.domain_id,
            if dds.range == DiscoveryRange::Localhost {
                "loopback only"
            } else {
                "all interfaces"
            }
        );
        let mut bridges = Vec::new();
        let mut links = Vec::new();
        for s in nodes {
            let handle =
                link::try_spawn(s.link.clone()).with_context(|| format!("link of {}", s.name))?;
            tracing::info!("{}: link {}", s.name, s.link.url);
            bridges.push(BridgeNode::start(&context, s, handle.clone())?);
            links.push(handle);
        }
        tokio::signal::ctrl_c().await?;
        tracing::info!("shutting down {} bridge node(s)", bridges.len());
        drop(bridges);
        for l in &links {
            l.shutdown();
        }
        Ok::<(), anyhow::Error>(())
    })
}
