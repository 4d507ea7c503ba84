//! `imc_tool`: IMC streams and DUNE logs for people and scripts (see `--help`).

mod args;
mod decode;
mod dump;
mod encode;
mod frames;
mod input;
mod keystore;
mod lsf2bag;
mod output;
mod relay;
mod stats;

use std::process::ExitCode;

use clap::Parser;

use args::{Cli, ToolCommand};

fn main() -> ExitCode {
    // Logs (from the link of `dump udp://`, for one) go to standard error;
    // standard output carries the data.
    imc_ros2::cli::init_logging("warn");
    let cli = Cli::parse();
    let result = match &cli.command {
        ToolCommand::Decode(args) => decode::run(args),
        ToolCommand::Encode(args) => encode::run(args),
        ToolCommand::Dump(args) => dump::run(args),
        ToolCommand::Stats(args) => stats::run(args),
        ToolCommand::Lsf2bag(args) => lsf2bag::run(args),
        ToolCommand::Relay(args) => relay::run(args),
        ToolCommand::Keystore(args) => keystore::run(args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("imc_tool: error: {e:#}");
            ExitCode::from(2)
        }
    }
}
