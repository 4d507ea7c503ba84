//! `imc_bag`: rosbag2 (MCAP) bags of a run and their figures.
//!
//! * `imc_bag plot BAG_OR_JSON -o DIR`: figures (SVG and PNG) and `run_data.json`.
//! * `imc_bag info BAG`: topics, types and message counts.

use std::path::PathBuf;

use anyhow::Context;
use clap::{Parser, Subcommand};
use imc_ros2::bag::BagReader;
use imc_ros2::plot;

/// rosbag2 (MCAP) bags of an imc_ros2 run: record a live ROS 2 graph, plot a run.
#[derive(Debug, Parser)]
#[command(version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Draw the run's figures: trajectories over planned paths with event
    /// markers, distance to master against the constraint band per slave,
    /// speed and progress per vehicle (SVG and PNG each), plus the plotted
    /// data as run_data.json.
    Plot {
        /// A rosbag2 bag folder, a single .mcap file, or a JSON file holding
        /// run data (or a summary with a "run_data" key).
        input: PathBuf,
        /// Output folder (created if missing).
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Print a bag's topics, types and message counts.
    Info {
        /// A rosbag2 bag folder or a single .mcap file.
        bag: PathBuf,
    },
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Plot { input, output } => {
            let data =
                plot::load(&input).with_context(|| format!("reading {}", input.display()))?;
            let files = plot::render_all(&data, &output)?;
            let json = output.join("run_data.json");
            std::fs::write(&json, serde_json::to_string_pretty(&data)?)
                .with_context(|| format!("writing {}", json.display()))?;
            for f in files.iter().chain([&json]) {
                println!("{}", f.display());
            }
        }
        Command::Info { bag } => {
            let reader =
                BagReader::open(&bag).with_context(|| format!("opening {}", bag.display()))?;
            let mut counts: std::collections::BTreeMap<(String, String), u64> = Default::default();
            for m in reader.raw_messages()? {
                *counts.entry((m.topic, m.type_name)).or_default() += 1;
            }
            if let Some(meta) = &reader.metadata {
                let info = &meta.rosbag2_bagfile_information;
                println!(
                    "version {}, storage {}, {} messages, {:.3} s",
                    info.version,
                    info.storage_identifier,
                    info.message_count,
                    info.duration.nanoseconds as f64 / 1e9
                );
            }
            for ((topic, ty), n) in counts {
                println!("{topic}  {ty}  {n}");
            }
        }
    }
    Ok(())
}
