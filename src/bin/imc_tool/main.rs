//! `imc_tool`: IMC streams and DUNE logs for people and scripts (see `--help`).

mod args;

use clap::Parser;

use args::{Cli, Command};

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Decode(_) | Command::Encode(_) | Command::Dump(_) | Command::Stats(_) => {
            anyhow::bail!("not implemented yet")
        }
    }
}
