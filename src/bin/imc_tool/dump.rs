//! `imc_tool dump`: print the packets of a live TCP stream or UDP link.

use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context as _, bail};
use imc_ros2::imc::json::Catalogue;
use imc_ros2::imc::{DecoderStats, Frame, StreamDecoder};
use imc_ros2::link::{self, LinkConfig, LinkUrl};
use tokio::io::AsyncReadExt as _;
use tokio::net::TcpStream;
use tokio::sync::broadcast::error::RecvError;

use crate::args::DumpArgs;
use crate::frames::FrameSink;
use crate::input::{XmlDefault, load_xml};
use crate::output::PipeOutput;

/// Runs the subcommand.
pub fn run(args: &DumpArgs) -> anyhow::Result<ExitCode> {
    let udp = args.url.starts_with("udp://");
    let address = match args.url.strip_prefix("tcp://") {
        Some(rest) => rest.trim_end_matches('/').to_owned(),
        None if udp => String::new(),
        None => bail!(
            "unsupported URL {:?}: expected tcp://HOST:PORT (e.g. tcp://127.0.0.1:6006) \
             or udp://HOST:PORT",
            args.url
        ),
    };
    let duration = match args.duration {
        Some(s) if s.is_finite() && s >= 0.0 => Some(Duration::from_secs_f64(s)),
        Some(s) => bail!("--duration {s}: expected a non-negative number of seconds"),
        None => None,
    };
    let xml = load_xml(&args.xml, None, args.quiet, XmlDefault::Nothing)?;
    let sink = FrameSink::new(
        Catalogue::new(xml),
        args.summary,
        PipeOutput::stdout(),
        args.count,
    );
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .context("cannot start the async runtime")?;
    if udp {
        let url: LinkUrl = args.url.parse().context("bad udp:// URL")?;
        let config = LinkConfig::new(url, args.imc_id, args.name.clone());
        config
            .validate()
            .context("cannot join the vehicle's UDP transport")?;
        return runtime.block_on(dump_link(config, duration, sink, args.quiet));
    }
    runtime.block_on(dump(address, duration, sink, args.quiet))
}

/// udp://: a `link` joins the vehicle's UDP transport as a CCU and hands out
/// decoded packets, re-encoded here (little-endian) for the common printing path.
async fn dump_link(
    config: LinkConfig,
    duration: Option<Duration>,
    mut sink: FrameSink,
    quiet: bool,
) -> anyhow::Result<ExitCode> {
    let deadline = duration.map(|d| tokio::time::Instant::now() + d);
    let link = link::try_spawn(config).context("cannot start the UDP link")?;
    let mut packets = link.subscribe();
    let mut stats = DecoderStats::default();
    let mut lost = 0u64;
    let mut bytes = Vec::with_capacity(1024);
    loop {
        let next = match deadline {
            Some(at) => match tokio::time::timeout_at(at, packets.recv()).await {
                Ok(next) => next,
                Err(_elapsed) => break,
            },
            None => packets.recv().await,
        };
        let packet = match next {
            Ok(packet) => packet,
            Err(RecvError::Lagged(n)) => {
                lost += n;
                continue;
            }
            Err(RecvError::Closed) => break,
        };
        bytes.clear();
        if packet.encode(&mut bytes).is_err() {
            continue;
        }
        let Ok(frame) = Frame::parse(&bytes) else {
            continue;
        };
        stats.packets += 1;
        if sink.handle(frame).is_break() || sink.flush().is_break() {
            break;
        }
    }
    link.shutdown();
    let _ = sink.flush();
    if !quiet {
        eprintln!("{}", sink.report("dump", &stats));
        if lost > 0 {
            eprintln!("imc_tool dump: {lost} packets lost (output too slow)");
        }
    }
    if let Some(e) = sink.error {
        return Err(anyhow::Error::new(e).context("cannot write to standard output"));
    }
    Ok(ExitCode::SUCCESS)
}

async fn dump(
    address: String,
    duration: Option<Duration>,
    mut sink: FrameSink,
    quiet: bool,
) -> anyhow::Result<ExitCode> {
    let deadline = duration.map(|d| tokio::time::Instant::now() + d);
    let mut stream = TcpStream::connect(&address)
        .await
        .with_context(|| format!("cannot connect to {address}"))?;
    let mut decoder = StreamDecoder::new();
    let mut buf = vec![0u8; 64 * 1024];
    let mut outcome = Ok(ExitCode::SUCCESS);
    'read: loop {
        let read = match deadline {
            Some(at) => match tokio::time::timeout_at(at, stream.read(&mut buf)).await {
                Ok(read) => read,
                Err(_elapsed) => break,
            },
            None => stream.read(&mut buf).await,
        };
        let n = match read {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) => {
                outcome = Err(anyhow::Error::new(e).context(format!("reading from {address}")));
                break;
            }
        };
        decoder.push(buf.get(..n).unwrap_or_default());
        while let Some(frame) = decoder.next_frame() {
            if sink.handle(frame).is_break() {
                break 'read;
            }
        }
        if sink.flush().is_break() {
            break;
        }
    }
    let _ = sink.flush();
    if !quiet {
        eprintln!("{}", sink.report("dump", &decoder.stats()));
    }
    if let Some(e) = sink.error {
        return Err(anyhow::Error::new(e).context("cannot write to standard output"));
    }
    outcome
}
