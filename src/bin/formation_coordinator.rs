//! `formation_coordinator`: the formation team in one ROS 2 node (namespace
//! `/formation`), driven by services, or headless for experiments and CI.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use clap::Parser;
use imc_ros2::cli::{DdsArgs, init_logging_with};
use imc_ros2::ros::bridge::BridgeFile;
use imc_ros2::ros::coordinator::params::startup;
use imc_ros2::ros::coordinator::{
    AutostartOptions, Coordinator, CoordinatorOptions, CoreOptions, Envelopes, Outcome,
    SimulatedTeam, envelopes_of, parse_mission_file,
};
use imc_ros2::ros::params::ParamSpec;
use imc_ros2::ros::participant::{DdsSettings, DiscoveryRange, create_context};

/// Runs the cooperative formation method over the team's `imc_bridge` nodes.
///
/// Topics: /formation/status (at the loop rate: the bridges' watchdog heartbeat),
/// /formation/events, /formation/VEHICLE/path, /formation/markers (RViz /
/// Foxglove), /tf_static (map -> formation, once the bridges' /map_origin is heard). Services: /formation/load_mission,
/// prepare, start, abort, replan (std_srvs/Trigger), detach, attach.
///
/// Headless (--mission FILE --autostart): prepare once every member is heard
/// from, start once the team is in formation, run to the end (or --time-limit),
/// write --summary and exit 0 when the mission succeeded, 2 when it was
/// aborted, 3 at the time limit, 4 when the team never got ready, 5 when its
/// DDS set-up did not finish within 60 s, 1 on errors.
///
/// Simulated team (--simulate): the whole team in this process, e.g.
///   formation_coordinator --simulate --localhost --autostart --summary s.json \
///     --mission config/missions/scenarios/slave_b_falls_behind.yaml
///
/// ROS arguments (after --ros-args): -p NAME:=VALUE for any flag (also declared
/// parameters of /formation/formation_coordinator; rate, reply_timeout,
/// telemetry_timeout and trail may be set at run time), --params-file FILE,
/// -r FROM:=TO (topic / service remap), --log-level LEVEL.
///
/// Environment: ROS_DOMAIN_ID, ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST or
/// ROS_LOCALHOST_ONLY=1 (or --localhost) keeps DDS on loopback, RUST_LOG (default
/// info; rustdds and ros2_client stay at warn unless named) filters the logs.
#[derive(Debug, Parser)]
#[command(name = "formation_coordinator", version, verbatim_doc_comment)]
struct Args {
    /// Mission file (YAML, see config/missions/example.yaml) to load at start-up.
    #[arg(long, value_name = "FILE")]
    mission: Option<PathBuf>,
    /// Headless: prepare, start and run the --mission to its end, then exit.
    #[arg(long, requires = "mission")]
    autostart: bool,
    /// Headless: stop (abort the team) this many seconds after the load.
    #[arg(long, value_name = "S", requires = "autostart")]
    time_limit: Option<f64>,
    /// Headless: write the mission summary (JSON) here.
    #[arg(long, value_name = "FILE", requires = "autostart")]
    summary: Option<PathBuf>,
    /// Headless: give up when the team is not heard from within this long, s.
    #[arg(long, value_name = "S", default_value_t = 60.0)]
    ready_timeout: f64,
    /// Headless: give up when the team is not in formation this long after prepare, s.
    #[arg(long, value_name = "S", default_value_t = 300.0)]
    prepare_timeout: f64,
    /// Control loop and status rate, Hz (the thesis ran 5).
    #[arg(long, value_name = "HZ", default_value_t = 10.0)]
    rate: f64,
    /// A request not answered within this long is failed, s.
    #[arg(long, value_name = "S", default_value_t = 30.0)]
    reply_timeout: f64,
    /// A member whose telemetry is older than this counts as link down, s.
    #[arg(long, value_name = "S", default_value_t = 3.0)]
    telemetry_timeout: f64,
    /// DDS domain and discovery range (shared by every executable).
    #[command(flatten)]
    dds: DdsArgs,
    /// Also run the team in this process: one lauv_sim and one imc_bridge per
    /// member of --mission, each vehicle starting at its lead-in point; the
    /// mission file's `faults:` are applied to the sims after START.
    #[arg(long, requires = "mission")]
    simulate: bool,
    /// Prepended to the TF frame ids (map, formation) and to /map_origin: the
    /// bridges' tf.frame_prefix (empty, or e.g. "team_a/").
    #[arg(long, value_name = "PREFIX", default_value = "")]
    frame_prefix: String,
    /// Length of the vehicles' trails on /formation/markers, s.
    #[arg(long, value_name = "S", default_value_t = 600.0)]
    trail: f64,
    /// The bridges' team file (as given to `imc_bridge --vehicles`): a mission
    /// whose speed, depth or tracks exceed a member's bridge limits or
    /// operating area is refused at load.
    #[arg(long, value_name = "FILE")]
    bridges: Option<PathBuf>,
    /// --simulate: the bridges park their vehicle after this long without
    /// /formation/status during a mission, s.
    #[arg(long, value_name = "S", default_value_t = 5.0)]
    watchdog_timeout: f64,
}

/// The read-only ROS parameters of the flags that [`CoordinatorOptions`] does
/// not hold (the run-time ones come from the options: rate, reply_timeout,
/// telemetry_timeout, trail, frame_prefix). `dds`: the settings in force.
fn startup_params(args: &Args, dds: &DdsSettings) -> Vec<ParamSpec> {
    use ros2_client::ParameterValue as V;
    let path = |p: &Option<PathBuf>| {
        V::String(
            p.as_ref()
                .map_or(String::new(), |p| p.display().to_string()),
        )
    };
    vec![
        startup(
            "mission",
            "mission file loaded at start-up (empty: none)",
            path(&args.mission),
        ),
        startup(
            "autostart",
            "headless: prepare, start and run the mission, then exit",
            V::Boolean(args.autostart),
        ),
        startup(
            "time_limit",
            "headless: abort this long after the load, s (0: no limit)",
            V::Double(args.time_limit.unwrap_or(0.0)),
        ),
        startup(
            "summary",
            "headless: the summary file (empty: none)",
            path(&args.summary),
        ),
        startup(
            "ready_timeout",
            "headless: give up when the team is not heard from within this long, s",
            V::Double(args.ready_timeout),
        ),
        startup(
            "prepare_timeout",
            "headless: give up when the team is not in formation this long after prepare, s",
            V::Double(args.prepare_timeout),
        ),
        startup(
            "simulate",
            "the team runs in this process (lauv_sim and imc_bridge per member)",
            V::Boolean(args.simulate),
        ),
        startup(
            "bridges",
            "the bridges' team file missions are checked against (empty: none)",
            path(&args.bridges),
        ),
        startup(
            "watchdog_timeout",
            "--simulate: the bridges' watchdog timeout, s",
            V::Double(args.watchdog_timeout),
        ),
        startup(
            "domain_id",
            "ROS domain id in use",
            V::Integer(i64::from(dds.domain_id)),
        ),
        startup(
            "localhost",
            "DDS kept on loopback",
            V::Boolean(dds.range == DiscoveryRange::Localhost),
        ),
    ]
}

fn positive(name: &str, v: f64) -> anyhow::Result<f64> {
    anyhow::ensure!(v.is_finite() && v > 0.0, "--{name} must be > 0, got {v}");
    Ok(v)
}

async fn shutdown_signal() {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{SignalKind, signal};
        match signal(SignalKind::terminate()) {
            Ok(mut term) => {
                tokio::select! {
                    _ = tokio::signal::ctrl_c() => {}
                    _ = term.recv() => {}
                }
            }
            Err(_) => {
                let _ = tokio::signal::ctrl_c().await;
            }
        }
    }
    #[cfg(not(unix))]
    {
        let _ = tokio::signal::ctrl_c().await;
    }
}

async fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mission = match &args.mission {
        Some(p) => {
            // Bounded read: a huge (or endless, e.g. /dev/zero) file is an error, not a hang.
            use std::io::Read;
            let limit = imc_ros2::ros::coordinator::core::MAX_MISSION_BYTES;
            let mut text = String::new();
            std::fs::File::open(p)
                .and_then(|f| f.take(limit as u64 + 1).read_to_string(&mut text))
                .with_context(|| format!("cannot read the mission file {}", p.display()))?;
            if text.len() > limit {
                anyhow::bail!(
                    "the mission file {} is larger than {limit} bytes",
                    p.display()
                );
            }
            Some(text)
        }
        None => None,
    };
    let autostart = if args.autostart {
        Some(AutostartOptions {
            ready_timeout: positive("ready-timeout", args.ready_timeout)?,
            prepare_timeout: positive("prepare-timeout", args.prepare_timeout)?,
            time_limit: args
                .time_limit
                .map(|t| positive("time-limit", t))
                .transpose()?,
        })
    } else {
        None
    };
    let envelopes = match &args.bridges {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read the bridges' file {}", p.display()))?;
            let file =
                BridgeFile::from_yaml(&text).with_context(|| format!("in {}", p.display()))?;
            envelopes_of(&file)
                .map_err(|e| anyhow::anyhow!("{e}"))
                .with_context(|| format!("in {}", p.display()))?
        }
        None => Envelopes::new(),
    };
    let settings = args.dds.settings(None, false)?;
    let opts = CoordinatorOptions {
        envelopes,
        rate_hz: args.rate,
        core: CoreOptions {
            reply_timeout: positive("reply-timeout", args.reply_timeout)?,
            telemetry_timeout: positive("telemetry-timeout", args.telemetry_timeout)?,
            ..CoreOptions::default()
        },
        mission,
        autostart,
        frame_prefix: args.frame_prefix.clone(),
        trail_s: positive("trail", args.trail)?,
        startup_params: startup_params(&args, &settings),
        ..CoordinatorOptions::default()
    };
    // A DDS set-up that hangs (docs/security.md) ends the process with a message.
    let deadline = imc_ros2::ros::startup::exit_unless_started("formation_coordinator");
    // The simulated team gets its own participant (as separate processes would).
    let team = match (&opts.mission, args.simulate) {
        (Some(text), true) => {
            let file = parse_mission_file(text)
                .map_err(|e| anyhow::anyhow!("mission rejected:\n  {}", e.join("\n  ")))?;
            let team = SimulatedTeam::start(
                create_context(settings)?,
                &file.mission,
                positive("watchdog-timeout", args.watchdog_timeout)?,
            )
            .await?;
            let faults = team.apply_faults(file.faults)?;
            Some((team, faults))
        }
        _ => None,
    };
    let context = create_context(settings)?;
    let node = Coordinator::new(&context, opts)?;
    deadline.met();
    let result = node.run(shutdown_signal()).await;
    if let Some((team, faults)) = team {
        faults.abort();
        drop(team);
    }
    if let (Some(path), Some(summary)) = (&args.summary, &result.summary) {
        let json = serde_json::to_string_pretty(summary)?;
        std::fs::write(path, json + "\n")
            .with_context(|| format!("cannot write the summary {}", path.display()))?;
        tracing::info!("summary written to {}", path.display());
    }
    Ok(match result.outcome {
        None | Some(Outcome::Done) => ExitCode::SUCCESS,
        Some(Outcome::Aborted) => ExitCode::from(2),
        Some(Outcome::TimeLimit) => ExitCode::from(3),
        Some(Outcome::NotReady) | Some(Outcome::Running) => ExitCode::from(4),
    })
}

/// Default log filter: the mission log at info; the DDS stack's own chatter off.
const DEFAULT_LOG: &str = "info,rustdds=off,ros2_client=error";

fn main() -> ExitCode {
    // --ros-args: -p NAME:=VALUE for any flag (rate, reply_timeout, ...),
    // --params-file, --log-level; the node name is the team's interface.
    let (args, ros) = match imc_ros2::ros::args::parse_fixed::<Args>(
        "/formation",
        "formation_coordinator",
        "the bridges and tools address the team at /formation",
    ) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("formation_coordinator: {e}");
            return ExitCode::from(2);
        }
    };
    init_logging_with(ros.log_filter().as_deref(), DEFAULT_LOG);
    let rt = match tokio::runtime::Runtime::new() {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("formation_coordinator: cannot start the runtime: {e}");
            return ExitCode::FAILURE;
        }
    };
    match rt.block_on(run(args)) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("formation_coordinator: {e:#}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn every_flag_is_a_declared_parameter() {
        let args = Args::parse_from(["formation_coordinator", "--mission", "m.yaml"]);
        let opts = CoordinatorOptions {
            startup_params: startup_params(&args, &DdsSettings::default()),
            ..CoordinatorOptions::default()
        };
        let table = imc_ros2::ros::coordinator::params::table(&opts);
        let flags = imc_ros2::ros::args::clap_flags(&Args::command());
        assert!(flags.len() >= 15, "{flags:?}");
        for (flag, _) in flags {
            let name = flag.replace('-', "_");
            assert!(
                table.spec(&name).is_some(),
                "--{flag} is no parameter {name}"
            );
        }
        assert_eq!(table.get(&["mission".into()])[0].string_value, "m.yaml");
    }
}
