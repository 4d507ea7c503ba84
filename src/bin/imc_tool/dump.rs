//! `imc_tool dump`: print the packets of a live TCP stream.

use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context as _, bail};
use imc_ros2::imc::StreamDecoder;
use imc_ros2::imc::json::Catalogue;
use tokio::io::AsyncReadExt as _;
use tokio::net::TcpStream;

use crate::args::DumpArgs;
use crate::frames::FrameSink;
use crate::input::load_xml;
use crate::output::Output;

/// Runs the subcommand.
pub fn run(args: &DumpArgs) -> anyhow::Result<ExitCode> {
    let address = match args.url.strip_prefix("tcp://") {
        Some(rest) => rest.trim_end_matches('/').to_owned(),
        None => bail!(
            "unsupported URL {:?}: expected tcp://HOST:PORT (e.g. tcp://127.0.0.1:6006)",
            args.url
        ),
    };
    let duration = match args.duration {
        Some(s) if s.is_finite() && s >= 0.0 => Some(Duration::from_secs_f64(s)),
        Some(s) => bail!("--duration {s}: expected a non-negative number of seconds"),
        None => None,
    };
    let xml = load_xml(&args.xml, None, args.quiet)?;
    let sink = FrameSink::new(
        Catalogue::new(xml),
        args.summary,
        Output::stdout(),
        args.count,
    );
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .context("cannot start the async runtime")?;
    runtime.block_on(dump(address, duration, sink, args.quiet))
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
