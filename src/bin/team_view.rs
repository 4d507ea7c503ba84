//! `team_view`: live terminal view of the formation coordinator.

use std::io::Write as _;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::Parser;
use imc_ros2::cli::{DdsArgs, init_logging_with};
use imc_ros2::ros::participant::create_context;
use imc_ros2::ros::view::{ViewNode, render};

/// Shows /formation/status and /formation/events in the terminal: phase, one
/// row per member (role, behaviour, progress, distance to master, desired
/// distance, TC1 error in units of epsilon, link), team progress and ETA, and
/// the last 8 events. Redrawn in place (ANSI) unless --plain or --once.
///
/// ROS arguments (after --ros-args): -p NAME:=VALUE for any flag, --params-file
/// FILE, -r FROM:=TO (e.g. -r /formation/status:=/team_a/status), --log-level.
///
/// Environment: ROS_DOMAIN_ID, ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST or
/// ROS_LOCALHOST_ONLY=1 (or --localhost) keeps DDS on loopback; RUST_LOG
/// (default warn, to standard error).
#[derive(Debug, Parser)]
#[command(name = "team_view", version, verbatim_doc_comment)]
struct Args {
    /// Print frames as plain lines (no cursor movement), for logs and CI.
    #[arg(long)]
    plain: bool,
    /// Print one plain frame once a status arrived (or --timeout passed), then exit
    /// (status 0 when a status arrived, 1 otherwise).
    #[arg(long)]
    once: bool,
    /// --once: how long to wait for a status, s.
    #[arg(long, value_name = "S", default_value_t = 15.0)]
    timeout: f64,
    /// Redraw period, s (plain mode: one frame per period).
    #[arg(long, value_name = "S", default_value_t = 0.5)]
    interval: f64,
    /// Exit after this many seconds.
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Line width (default: $COLUMNS, else 100).
    #[arg(long, value_name = "N")]
    width: Option<usize>,
    /// DDS domain and discovery range (shared by every executable).
    #[command(flatten)]
    dds: DdsArgs,
}

fn seconds(name: &str, v: f64) -> anyhow::Result<Duration> {
    anyhow::ensure!(
        v.is_finite() && v > 0.0 && v < 1e7,
        "--{name} must be > 0 s, got {v}"
    );
    Ok(Duration::from_secs_f64(v))
}

async fn run(args: Args) -> anyhow::Result<ExitCode> {
    let interval = seconds("interval", args.interval)?;
    let timeout = seconds("timeout", args.timeout)?;
    let duration = args.duration.map(|d| seconds("duration", d)).transpose()?;
    let width = args
        .width
        .or_else(|| std::env::var("COLUMNS").ok()?.trim().parse().ok())
        .unwrap_or(100)
        .clamp(20, 1000);
    let settings = args.dds.settings(None, false)?;
    let context = create_context(settings)?;
    let view = ViewNode::start(&context)?;
    let started = Instant::now();
    let live = !(args.plain || args.once);
    let mut ticker = tokio::time::interval(interval);
    let mut stdout = std::io::stdout();
    loop {
        tokio::select! {
            _ = ticker.tick() => {}
            _ = tokio::signal::ctrl_c() => break,
        }
        let now = Instant::now();
        let (snap, events, received) = {
            let st = view.state();
            let (snap, events) = st.snapshot(imc_ros2::clock::time_at(now));
            (snap, events, st.statuses_received())
        };
        let elapsed = now.saturating_duration_since(started);
        if args.once {
            if received > 0 || elapsed >= timeout {
                print!("{}", render(&snap, &events, width));
                return Ok(if received > 0 {
                    ExitCode::SUCCESS
                } else {
                    ExitCode::FAILURE
                });
            }
            continue;
        }
        let frame = render(&snap, &events, width);
        if live {
            // Cursor home, draw, clear whatever the previous frame left below.
            let _ = write!(stdout, "\x1b[H\x1b[2J{frame}");
        } else {
            let _ = writeln!(stdout, "--- team_view +{:.1} s", elapsed.as_secs_f64());
            let _ = write!(stdout, "{frame}");
        }
        let _ = stdout.flush();
        if duration.is_some_and(|d| elapsed >= d) {
            break;
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn main() -> ExitCode {
    // --ros-args: -p NAME:=VALUE for any flag, --params-file, --log-level.
    let (args, ros) = match imc_ros2::ros::args::parse_fixed::<Args>(
        "/",
        "team_view",
        "team_view does not take a node name in this version",
    ) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("team_view: {e}");
            return ExitCode::from(2);
        }
    };
    // The view owns the terminal: by default even the DDS stack's warnings are off.
    init_logging_with(
        ros.log_filter().as_deref(),
        "warn,rustdds=off,ros2_client=off",
    );
    let rt = match tokio::runtime::Runtime::new() {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("team_view: cannot start the runtime: {e}");
            return ExitCode::FAILURE;
        }
    };
    match rt.block_on(run(args)) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("team_view: {e:#}");
            ExitCode::FAILURE
        }
    }
}
