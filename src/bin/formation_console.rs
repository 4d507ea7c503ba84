//! `formation_console`: the operator console in the browser.

use std::net::SocketAddr;
use std::process::ExitCode;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use clap::Parser;
use imc_ros2::cli::{DdsArgs, init_logging};
use imc_ros2::clock::monotonic_now;
use imc_ros2::console::auth::Access;
use imc_ros2::console::state::{ConsoleState, Projection};
use imc_ros2::console::web::{PageConfig, Server, lock};
use imc_ros2::ros::console::ConsoleNode;
use imc_ros2::ros::participant::create_context;

/// The operator console: a web page to plan a formation mission on a map (the
/// slaves' paths, lead-in points and the coordinator's validation drawn while
/// editing), load, prepare, start, watch and abort it, and watch the team's
/// links. A ROS 2 peer of formation_coordinator and the imc_bridge nodes (their
/// topics and services only). Open the printed URL.
///
/// Safety: binds 127.0.0.1 by default. Binding any other address requires an
/// access token (--token, or one is generated and printed), checked on every API
/// request and on the WebSocket; commands are logged with the client address.
///
/// Environment: ROS_DOMAIN_ID, ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (or
/// --localhost) keeps DDS on loopback; RUST_LOG.
#[derive(Debug, Parser)]
#[command(name = "formation_console", version, verbatim_doc_comment)]
struct Args {
    /// Address to serve on (IP:PORT).
    #[arg(long, value_name = "ADDR", default_value = "127.0.0.1:8080")]
    listen: SocketAddr,
    /// Access token (at least 16 of [A-Za-z0-9_-]); required by every request
    /// when given. Default: none on loopback, a generated one elsewhere.
    #[arg(long, value_name = "TOKEN", env = "FORMATION_CONSOLE_TOKEN")]
    token: Option<String>,
    /// Map tile URL template with {z}, {x}, {y} (e.g. a local tile server); off
    /// by default: the map is a metric grid and works offline.
    #[arg(long, value_name = "TEMPLATE")]
    tile_url: Option<String>,
    /// Map origin until a vehicle reports its position, "LAT,LON" degrees.
    #[arg(long, value_name = "LAT,LON", default_value = "41.18518,-8.7062")]
    origin: String,
    /// Live updates per second sent to each browser.
    #[arg(long, value_name = "HZ", default_value_t = 5.0)]
    push_hz: f64,
    #[command(flatten)]
    dds: DdsArgs,
}

fn parse_origin(s: &str) -> anyhow::Result<Projection> {
    let (a, b) = s
        .split_once(',')
        .ok_or_else(|| anyhow::anyhow!("--origin must be LAT,LON, got {s:?}"))?;
    let lat: f64 = a.trim().parse()?;
    let lon: f64 = b.trim().parse()?;
    anyhow::ensure!(
        lat.is_finite() && lon.is_finite() && lat.abs() <= 89.0 && lon.abs() <= 180.0,
        "--origin out of range: {s}"
    );
    Ok(Projection::at(lat, lon))
}

fn check_tile_url(t: &str) -> anyhow::Result<()> {
    anyhow::ensure!(
        (t.starts_with("http://") || t.starts_with("https://"))
            && ["{z}", "{x}", "{y}"].iter().all(|k| t.contains(k))
            && !t.contains(['"', '\'', '<', '>', ' ']),
        "--tile-url must be an http(s) URL with {{z}}, {{x}} and {{y}}"
    );
    Ok(())
}

async fn run(args: Args) -> anyhow::Result<()> {
    let origin = parse_origin(&args.origin)?;
    anyhow::ensure!(
        args.push_hz.is_finite() && args.push_hz > 0.0 && args.push_hz <= 50.0,
        "--push-hz must be in (0, 50]"
    );
    if let Some(t) = &args.tile_url {
        check_tile_url(t)?;
    }
    let access = Access::for_bind(args.listen, args.token.clone())?;
    let settings = args.dds.settings(None, false)?;
    let context = create_context(settings)?;
    let state = Arc::new(Mutex::new(ConsoleState::new(origin)));
    let clock: Arc<dyn Fn() -> f64 + Send + Sync> = Arc::new(monotonic_now);
    let commands = ConsoleNode::start(&context, state.clone(), clock.clone())?;
    let st = state.clone();
    tokio::spawn(async move {
        let mut tick = tokio::time::interval(Duration::from_millis(200));
        loop {
            tick.tick().await;
            lock(&st).update(monotonic_now());
        }
    });
    let listener = tokio::net::TcpListener::bind(args.listen)
        .await
        .map_err(|e| anyhow::anyhow!("cannot listen on {}: {e}", args.listen))?;
    let bound = listener.local_addr()?;
    let url = match access.token() {
        Some(t) => format!("http://{bound}/?token={t}"),
        None => format!("http://{bound}/"),
    };
    if !bound.ip().is_loopback() {
        eprintln!(
            "formation_console: WARNING: serving on {bound}, reachable from other machines; \
             every request needs the access token"
        );
    }
    println!("formation_console: open {url}");
    let server = Server::new(
        state,
        access,
        commands,
        clock,
        PageConfig {
            tile_url: args.tile_url,
            push_ms: (1000.0 / args.push_hz).round() as u64,
            version: env!("CARGO_PKG_VERSION"),
        },
    );
    server
        .serve(listener, async {
            let _ = tokio::signal::ctrl_c().await;
        })
        .await?;
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    init_logging("info,rustdds=off,ros2_client=off");
    let rt = match tokio::runtime::Runtime::new() {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("formation_console: cannot start the runtime: {e}");
            return ExitCode::FAILURE;
        }
    };
    match rt.block_on(run(args)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("formation_console: {e:#}");
            ExitCode::FAILURE
        }
    }
}
