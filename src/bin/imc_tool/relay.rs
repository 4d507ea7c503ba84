//! `imc_tool relay`: a link-impairment relay between a vehicle and a client.

use std::net::SocketAddr;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context, Result, bail};
use clap::Args;
use imc_ros2::relay::{
    Cut, Impairment, ImpairmentConfig, ImpairmentCounters, Relay, RelayStats, Transport, parse_cut,
    parse_duration,
};

/// `relay` options.
#[derive(Debug, Args)]
pub struct RelayArgs {
    /// Where clients connect: tcp://HOST:PORT or udp://HOST:PORT.
    #[arg(long, value_name = "URL")]
    pub listen: String,
    /// The vehicle (or lauv_sim): tcp://HOST:PORT or udp://HOST:PORT, same scheme as --listen.
    #[arg(long, value_name = "URL")]
    pub to: String,
    /// One-way delay added to every chunk/datagram (e.g. 100ms, 1.5s).
    #[arg(long, default_value = "0ms", value_parser = parse_duration)]
    pub delay: Duration,
    /// Delay varies uniformly within --delay ± --jitter (never below 0).
    #[arg(long, default_value = "0ms", value_parser = parse_duration)]
    pub jitter: Duration,
    /// UDP: probability that a datagram is lost.
    #[arg(long, default_value_t = 0.0)]
    pub loss: f64,
    /// UDP: probability that a datagram is sent twice.
    #[arg(long, default_value_t = 0.0)]
    pub duplicate: f64,
    /// UDP: probability that a datagram is held back by --reorder-hold, so later ones overtake it.
    #[arg(long, default_value_t = 0.0)]
    pub reorder: f64,
    /// How long a reordered datagram is held back.
    #[arg(long, default_value = "50ms", value_parser = parse_duration)]
    pub reorder_hold: Duration,
    /// Probability that a byte gets one bit flipped (TCP and UDP; lengths never change).
    #[arg(long, default_value_t = 0.0)]
    pub corrupt: f64,
    /// TCP: probability that a chunk, and the stream after it, stalls for --stall-for.
    #[arg(long, default_value_t = 0.0)]
    pub stall: f64,
    /// How long a TCP stall lasts.
    #[arg(long, default_value = "1s", value_parser = parse_duration)]
    pub stall_for: Duration,
    /// A scheduled outage START+LENGTH from the relay's start (e.g. 30s+10s); repeatable.
    /// TCP: connections are closed and new ones refused; UDP: datagrams are dropped.
    #[arg(long, value_parser = parse_cut, value_name = "START+LENGTH")]
    pub cut: Vec<Cut>,
    /// Seed of the impairment decisions: the same seed and traffic give the same run.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Seconds between counter lines on standard error (0: only the summary).
    #[arg(long, default_value_t = 5.0)]
    pub stats_every: f64,
    /// Stop after this many seconds (default: until Ctrl-C).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
}

fn split_url(url: &str) -> Result<(Transport, SocketAddr)> {
    let (transport, rest) = if let Some(rest) = url.strip_prefix("tcp://") {
        (Transport::Tcp, rest)
    } else if let Some(rest) = url.strip_prefix("udp://") {
        (Transport::Udp, rest)
    } else {
        bail!("{url:?}: expected tcp://HOST:PORT or udp://HOST:PORT");
    };
    let authority = rest.split(['?', '/']).next().unwrap_or(rest);
    let addr: SocketAddr = authority
        .parse()
        .with_context(|| format!("{url:?}: HOST:PORT must be an IP address and port"))?;
    Ok((transport, addr))
}

fn line(c: &ImpairmentCounters) -> String {
    format!(
        "forwarded {} ({} B), dropped {}, duplicated {}, reordered {}, corrupted {} B, stalls {}, cut {}",
        c.forwarded,
        c.forwarded_bytes,
        c.dropped,
        c.duplicated,
        c.reordered,
        c.corrupted,
        c.stalls,
        c.cut
    )
}

fn report(what: &str, s: &RelayStats) {
    eprintln!(
        "relay {what}: up: {} | down: {} | connections {}, cut connections {}",
        line(&s.up),
        line(&s.down),
        s.connections,
        s.cut_connections
    );
}

/// Run the relay until --duration or Ctrl-C, then print the summary.
pub fn run(args: &RelayArgs) -> Result<ExitCode> {
    let (transport, listen) = split_url(&args.listen)?;
    let (to_transport, target) = split_url(&args.to)?;
    if transport != to_transport {
        bail!("--listen and --to must use the same scheme (tcp:// or udp://)");
    }
    let config = ImpairmentConfig {
        transport,
        delay: args.delay,
        jitter: args.jitter,
        loss: args.loss,
        duplicate: args.duplicate,
        reorder: args.reorder,
        reorder_hold: args.reorder_hold,
        corrupt: args.corrupt,
        stall: args.stall,
        stall_for: args.stall_for,
        cuts: args.cut.clone(),
    };
    // Distinct streams per direction, both fixed by --seed.
    let up = Impairment::new(config.clone(), args.seed)?;
    let down = Impairment::new(config, args.seed ^ 0x9E37_79B9_7F4A_7C15)?;
    let duration = match args.duration {
        Some(s) => Some(Duration::try_from_secs_f64(s).context("--duration: seconds >= 0")?),
        None => None,
    };
    let stats_every = if args.stats_every == 0.0 {
        None
    } else {
        Some(Duration::try_from_secs_f64(args.stats_every).context("--stats-every: seconds >= 0")?)
    };
    let runtime = tokio::runtime::Runtime::new()?;
    runtime.block_on(async move {
        let relay = Relay::new(up, down);
        let serve = {
            let relay = relay.clone();
            async move {
                match transport {
                    Transport::Tcp => {
                        let l = tokio::net::TcpListener::bind(listen).await?;
                        eprintln!("relay: tcp {} -> {target}", l.local_addr()?);
                        relay.run_tcp(l, target).await
                    }
                    Transport::Udp => {
                        let s = tokio::net::UdpSocket::bind(listen).await?;
                        eprintln!("relay: udp {} -> {target}", s.local_addr()?);
                        relay.run_udp(s, target).await
                    }
                }
            }
        };
        let ticker = {
            let relay = relay.clone();
            async move {
                let Some(every) = stats_every else {
                    return std::future::pending().await;
                };
                let mut t = tokio::time::interval(every);
                t.tick().await;
                loop {
                    t.tick().await;
                    report("counters", &relay.stats());
                }
            }
        };
        let stop = async move {
            match duration {
                Some(d) => tokio::time::sleep(d).await,
                None => {
                    let _ = tokio::signal::ctrl_c().await;
                }
            }
        };
        let result: Result<()> = tokio::select! {
            r = serve => r.context("relay socket"),
            _ = ticker => Ok(()),
            _ = stop => Ok(()),
        };
        report("summary", &relay.stats());
        result.map(|()| ExitCode::SUCCESS)
    })
}
