//! `imc_bridge`: ROS 2 nodes for IMC vehicles (LAUV / DUNE / lauv_sim).
//!
//! One vehicle from flags, or a whole team from a YAML file; every bridge node of
//! the process shares one DDS participant.

use std::path::PathBuf;

use anyhow::{Context as _, bail};
use clap::{CommandFactory as _, Parser};
use imc_ros2::cli::{DdsArgs, init_logging_with};
use imc_ros2::link;
use imc_ros2::ros::args::{NodeArgs, ParamAssign};
use imc_ros2::ros::bridge::config::{BridgeDefaults, BridgeFile, BridgeVehicle};
use imc_ros2::ros::bridge::{BridgeNode, NodeSettings};
use imc_ros2::ros::participant::{DiscoveryRange, create_context};

/// Bridge IMC vehicles into ROS 2: one node `/<vehicle>/imc_bridge` per vehicle
/// publishing `imc/estimated_state`, `fix`, `odom`, `imc/vehicle_state`, `link`,
/// `/diagnostics`, ... and serving `plan_control`, `abort`, `stop_plan`.
///
/// Examples:
///   imc_bridge --name lauv_1 --link tcp://127.0.0.1:6006 --imc-id 0x4001
///   imc_bridge --vehicles config/vehicles.yaml
///
/// ROS arguments (after --ros-args, up to --): -r __ns:=/lauv_1 (the vehicle
/// name), -r __node:=NAME, -p NAME:=VALUE (any flag below, e.g. link, imc_id, or
/// a key of the `bridge:` section, nested keys dotted: watchdog.timeout_s),
/// --params-file FILE (ROS format: `/lauv_1/imc_bridge: ros__parameters: ...`,
/// `/**` for every node), -r FROM:=TO (topic / service remap, relative names per
/// vehicle: -r imc/estimated_state:=nav/state), --log-level LEVEL. For example:
///   imc_bridge --ros-args -r __ns:=/lauv_1 -p link:=tcp://127.0.0.1:6006
///
/// Environment: ROS_DOMAIN_ID (domain), ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
/// or ROS_LOCALHOST_ONLY=1 (keep DDS on loopback), RUST_LOG (log filter, default
/// info; rustdds and ros2_client stay at warn unless RUST_LOG names them).
#[derive(Debug, Parser)]
#[command(name = "imc_bridge", version, verbatim_doc_comment)]
struct Cli {
    /// Team file (YAML: dds, bridge defaults, vehicles); see config/vehicles.yaml.
    #[arg(long, conflicts_with_all = ["name", "link"])]
    vehicles: Option<PathBuf>,
    /// Bridge only these vehicles of the --vehicles file (repeatable); under DDS
    /// Security a process serves one vehicle (see docs/security.md).
    #[arg(long, requires = "vehicles", value_name = "NAME")]
    select: Vec<String>,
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
    /// DDS domain and discovery range (shared by every executable).
    #[command(flatten)]
    dds: DdsArgs,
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

/// The nodes to run, and the `dds:` section of the file (domain id, loopback);
/// `params` are the `--ros-args` parameters.
fn settings(
    cli: &Cli,
    params: &[ParamAssign],
) -> anyhow::Result<(Vec<NodeSettings>, Option<u16>, bool)> {
    if let Some(path) = &cli.vehicles {
        let mut file = read_file(path)?;
        file.bridge = file.bridge.with_parameters(params)?;
        if cli.raw {
            file.bridge.publish_raw = true;
        }
        let mut nodes = file.node_settings()?;
        if !cli.select.is_empty() {
            if let Some(unknown) = cli
                .select
                .iter()
                .find(|n| !nodes.iter().any(|s| &s.name == *n))
            {
                let names: Vec<&str> = nodes.iter().map(|s| s.name.as_str()).collect();
                bail!(
                    "--select {unknown}: no such vehicle in {} (it has {})",
                    path.display(),
                    names.join(", ")
                );
            }
            nodes.retain(|s| cli.select.contains(&s.name));
        }
        return Ok((nodes, file.dds.domain_id, file.dds.localhost_only));
    }
    let (Some(name), Some(url)) = (&cli.name, &cli.link) else {
        bail!("give --vehicles FILE, or --name and --link (see --help)");
    };
    let (defaults, dds) = match &cli.config {
        Some(path) => {
            let f = read_file(path)?;
            (f.bridge, f.dds)
        }
        None => (BridgeDefaults::default(), Default::default()),
    };
    let mut defaults = defaults.with_parameters(params)?;
    defaults.publish_raw |= cli.raw;
    let v = BridgeVehicle {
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
        dds.domain_id,
        dds.localhost_only,
    ))
}

/// The `--ros-args` hook: `__ns` names the single vehicle, `__node` renames
/// every bridge node, parameters become flags or `bridge:` settings.
fn ros_cli() -> anyhow::Result<(Cli, NodeArgs)> {
    let name_ns = |own: &[std::ffi::OsString]| match imc_ros2::ros::args::flag_value(own, "name") {
        Some(n) => format!("/{n}"),
        None => "/".into(),
    };
    let mut ros = NodeArgs::from_env(&Cli::command(), name_ns, "imc_bridge")?;
    // Topic and service remaps apply to every bridge node of the process.
    imc_ros2::ros::args::install_remaps(&ros.ros)?;
    let given = imc_ros2::ros::args::flag_value(&ros.argv, "name");
    if ros.namespace != "/" && given.is_none() {
        let name = ros.namespace.trim_start_matches('/');
        anyhow::ensure!(
            !name.contains('/'),
            "-r __ns:={}: the bridge's namespace is the vehicle name, one token (e.g. /lauv_1)",
            ros.namespace
        );
        ros.argv.push(format!("--name={name}").into());
    } else if given.is_some_and(|n| format!("/{n}") != ros.namespace) {
        bail!("--name and -r __ns:= disagree: give one of them");
    }
    Ok((Cli::parse_from(ros.argv.clone()), ros))
}

fn main() -> anyhow::Result<()> {
    let (cli, ros) = ros_cli()?;
    init_logging_with(ros.ros.log_filter().as_deref(), "info");
    let (mut nodes, domain_id, localhost) = settings(&cli, &ros.extra)?;
    for n in &mut nodes {
        n.node_name = ros.node.clone();
    }
    let names: Vec<String> = nodes.iter().map(|n| n.name.clone()).collect();
    imc_ros2::ros::security::check_bridge_process(
        &imc_ros2::ros::security::SecurityEnv::from_process(),
        &names,
    )
    .map_err(anyhow::Error::msg)?;
    let dds = cli.dds.settings(domain_id, localhost)?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()?;
    runtime.block_on(async move {
        // A DDS set-up that hangs (docs/security.md) ends the process with a message.
        let deadline = imc_ros2::ros::startup::exit_unless_started("imc_bridge");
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
        deadline.met();
        tokio::signal::ctrl_c().await?;
        tracing::info!("shutting down {} bridge node(s)", bridges.len());
        drop(bridges);
        for l in &links {
            l.shutdown();
        }
        Ok::<(), anyhow::Error>(())
    })
}
