//! `imc_bag`: rosbag2 (MCAP) bags of a run and their figures.
//!
//! * `imc_bag plot BAG_OR_JSON -o DIR`: figures (SVG and PNG) and `run_data.json`.
//! * `imc_bag info BAG`: topics, types and message counts.
//! * `imc_bag record -o OUT (--topic T ... | --all) [--duration S]`: record a
//!   live ROS 2 graph.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use clap::{CommandFactory as _, Parser, Subcommand};
use imc_ros2::bag::record::{RecordOptions, RecordingProgress, record};
use imc_ros2::bag::topics::{Selection, absolute_topic};
use imc_ros2::bag::{BagReader, SchemaRegistry};
use imc_ros2::cli::{DdsArgs, init_logging};
use imc_ros2::plot;
use imc_ros2::ros::participant::create_context;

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
    /// Record topics of a live ROS 2 graph into a rosbag2 bag (MCAP storage),
    /// readable by `ros2 bag info/play`. Stops on Ctrl-C or after --duration,
    /// finishing the file (index, summary) and metadata.yaml. Honours
    /// ROS_DOMAIN_ID, ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST and ROS_LOCALHOST_ONLY=1.
    Record {
        /// Bag folder to create (must not exist).
        #[arg(short, long)]
        output: PathBuf,
        /// A topic to record (repeatable), e.g. /lauv_1/fix.
        #[arg(
            short,
            long = "topic",
            value_name = "TOPIC",
            required_unless_present = "all"
        )]
        topics: Vec<String>,
        /// Record every topic discovered (of a type with a known schema).
        #[arg(short, long, conflicts_with = "topics")]
        all: bool,
        /// Stop after this many seconds.
        #[arg(short, long, value_name = "SECONDS")]
        duration: Option<f64>,
        /// DDS domain and discovery range (shared by every executable).
        #[command(flatten)]
        dds: DdsArgs,
    },
    /// Print a bag's topics, types and message counts.
    Info {
        /// A rosbag2 bag folder or a single .mcap file.
        bag: PathBuf,
    },
}

fn print_progress(p: &RecordingProgress) {
    let counts: Vec<String> = p
        .per_topic
        .iter()
        .map(|(topic, n)| format!("{topic}: {n}"))
        .collect();
    let line = if counts.is_empty() {
        "waiting for publishers of the selected topics".to_string()
    } else {
        counts.join(", ")
    };
    eprintln!("[{:7.1} s] {line}", p.elapsed_s);
}

fn run_record(
    output: PathBuf,
    topics: Vec<String>,
    all: bool,
    duration: Option<f64>,
    dds: DdsArgs,
) -> anyhow::Result<()> {
    let duration = match duration {
        Some(s) if s.is_finite() && s > 0.0 && s < 1e9 => {
            Some(std::time::Duration::from_secs_f64(s))
        }
        Some(s) => anyhow::bail!("--duration must be a positive number of seconds, got {s}"),
        None => None,
    };
    let selection = if all {
        Selection::All
    } else {
        Selection::Topics(topics.iter().map(|t| absolute_topic(t)).collect())
    };
    let settings = dds.settings(None, false)?;
    let runtime = tokio::runtime::Runtime::new()?;
    let summary = runtime.block_on(async {
        let context = create_context(settings)?;
        eprintln!(
            "recording to {} (domain {}, {:?}); Ctrl-C stops",
            output.display(),
            settings.domain_id,
            settings.range
        );
        let options = RecordOptions {
            output,
            selection,
            duration,
            registry: SchemaRegistry::with_known_types(),
        };
        let mut reported_skips = std::collections::BTreeSet::new();
        let stop = async {
            // If the signal handler cannot be installed, only --duration stops.
            if tokio::signal::ctrl_c().await.is_err() {
                std::future::pending::<()>().await;
            }
        };
        let summary = record(context.domain_participant(), options, stop, |p| {
            for (topic, why) in &p.skipped {
                if reported_skips.insert(topic.clone()) {
                    eprintln!("not recording {topic}: {why}");
                }
            }
            print_progress(p);
        })
        .await?;
        anyhow::Ok(summary)
    })?;
    eprintln!(
        "wrote {}: {} messages on {} topics",
        summary.dir.display(),
        summary.message_count,
        summary.per_topic.len()
    );
    Ok(())
}

/// The `--ros-args` hook: `imc_bag record` takes `-p NAME:=VALUE` for its
/// flags (`topic:=[/a, /b]`, `duration:=60`), `--params-file`, `--log-level`.
fn ros_cli() -> anyhow::Result<Cli> {
    let cmd = Cli::command();
    let record = cmd
        .find_subcommand("record")
        .context("imc_bag has no record subcommand")?;
    let args = imc_ros2::ros::args::NodeArgs::from_env(record, |_| "/".into(), "imc_bag")?;
    if !args.ros.is_empty() {
        anyhow::ensure!(
            args.argv.get(1).is_some_and(|a| a == "record"),
            "--ros-args is for `imc_bag record` (the ROS graph recorder)"
        );
    }
    args.require_plain(
        "/",
        "imc_bag",
        "imc_bag record reads the graph through DDS, without a node to rename",
    )?;
    Ok(Cli::parse_from(args.argv))
}

fn main() -> anyhow::Result<()> {
    init_logging("warn");
    let cli = ros_cli()?;
    match cli.command {
        Command::Record {
            output,
            topics,
            all,
            duration,
            dds,
        } => run_record(output, topics, all, duration, dds)?,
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
            let mut text = String::new();
            if let Some(meta) = &reader.metadata {
                let info = &meta.rosbag2_bagfile_information;
                text.push_str(&format!(
                    "version {}, storage {}, {} messages, {:.3} s\n",
                    info.version,
                    info.storage_identifier,
                    info.message_count,
                    info.duration.nanoseconds as f64 / 1e9
                ));
            }
            for ((topic, ty), n) in counts {
                text.push_str(&format!("{topic}  {ty}  {n}\n"));
            }
            // `imc_bag info BAG | head` closes the pipe early: that is not an error.
            match std::io::stdout().lock().write_all(text.as_bytes()) {
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
                other => other.context("writing to standard output")?,
            }
        }
    }
    Ok(())
}
