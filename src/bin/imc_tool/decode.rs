//! `imc_tool decode`: frames to JSON Lines or summary lines.

use std::process::ExitCode;

use imc_ros2::imc::json::Catalogue;

use crate::args::DecodeArgs;
use crate::frames::FrameSink;
use crate::input::{XmlDefault, load_xml, open_frames};
use crate::output::PipeOutput;

/// Runs the subcommand.
pub fn run(args: &DecodeArgs) -> anyhow::Result<ExitCode> {
    let xml = load_xml(
        &args.xml,
        Some(&args.file),
        args.quiet,
        XmlDefault::LogFolder,
    )?;
    let mut reader = open_frames(&args.file)?;
    let mut sink = FrameSink::new(
        Catalogue::new(xml),
        args.summary,
        PipeOutput::stdout(),
        None,
    );
    let read = reader.for_each_frame(|frame| sink.handle(frame));
    let _ = sink.flush();
    if !args.quiet {
        eprintln!("{}", sink.report("decode", &reader.stats()));
    }
    if let Some(e) = sink.error {
        return Err(anyhow::Error::new(e).context("cannot write to standard output"));
    }
    if let Err(e) = read {
        eprintln!("imc_tool decode: input ends with an error: {e}");
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}
