//! `imc_tool lsf2bag`: a DUNE log into a rosbag2 (MCAP) bag holding what
//! `imc_bridge` would have published for that vehicle, translated by the
//! bridge's own [`Translator`].
//!
//! Two passes over the log: the first finds the vehicle (the system that sent
//! the most EstimatedState, its name from its Announce), the second translates.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context as _, bail};
use clap::Args;
use imc_ros2::bag::{Rosbag2Writer, SchemaRegistry};
use imc_ros2::imc::{self, lsf::LsfError, lsf::LsfReader};
use imc_ros2::ros::bridge::Translator;
use imc_ros2::ros::bridge::config::check_vehicle_name;

/// `lsf2bag` options.
#[derive(Debug, Args)]
pub struct Lsf2BagArgs {
    /// DUNE log: Data.lsf, Data.lsf.gz, or a log folder holding one of them.
    pub input: PathBuf,
    /// Bag folder to create (must not exist), as `ros2 bag record -o`.
    pub output: PathBuf,
    /// ROS vehicle name (namespace of the topics). Default: the log's Announce
    /// `sys_name` made ROS-safe (lauv-simulator-1 -> lauv_simulator_1).
    #[arg(long, value_name = "NAME")]
    pub vehicle: Option<String>,
    /// Also write every frame of the vehicle on /NAME/imc/raw (ImcRaw).
    #[arg(long)]
    pub raw: bool,
    /// No progress lines on standard error (the summary is still printed).
    #[arg(long, short)]
    pub quiet: bool,
}

/// The log file of `input`: the file itself, or Data.lsf.gz / Data.lsf in it.
fn log_file(input: &Path) -> anyhow::Result<PathBuf> {
    if input.is_dir() {
        ["Data.lsf.gz", "Data.lsf"]
            .iter()
            .map(|n| input.join(n))
            .find(|p| p.is_file())
            .with_context(|| format!("no Data.lsf.gz or Data.lsf in {}", input.display()))
    } else if input.is_file() {
        Ok(input.to_path_buf())
    } else {
        bail!("{}: no such file or folder", input.display())
    }
}

/// A ROS-safe name from an IMC system name: letters and digits kept, every
/// run of other characters one `_`, a leading letter guaranteed, <= 64 bytes.
pub fn ros_safe_name(sys_name: &str) -> String {
    let mut out = String::new();
    for c in sys_name.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c);
        } else if !out.is_empty() && !out.ends_with('_') {
            out.push('_');
        }
    }
    while out.ends_with('_') {
        out.pop();
    }
    if !out.starts_with(|c: char| c.is_ascii_alphabetic()) {
        out.insert_str(0, "v_");
    }
    out.truncate(64);
    while out.ends_with('_') {
        out.pop();
    }
    out
}

/// The vehicle of a log: its IMC address and Announce name, if any.
#[derive(Debug)]
struct Vehicle {
    imc_id: u16,
    sys_name: Option<String>,
}

fn find_vehicle(file: &Path) -> anyhow::Result<Vehicle> {
    let mut states: BTreeMap<u16, u64> = BTreeMap::new();
    let mut names: BTreeMap<u16, String> = BTreeMap::new();
    let reader =
        LsfReader::open(file).with_context(|| format!("cannot open {}", file.display()))?;
    for item in reader {
        match item {
            Ok(p) => match &p.message {
                imc::Message::EstimatedState(_) => {
                    *states.entry(p.header.src).or_default() += 1;
                }
                imc::Message::Announce(a) => {
                    names
                        .entry(p.header.src)
                        .or_insert_with(|| a.sys_name.to_string_lossy().into_owned());
                }
                _ => {}
            },
            Err(LsfError::Decode(_)) => {}
            Err(e) => return Err(e).with_context(|| format!("reading {}", file.display())),
        }
    }
    let Some((&imc_id, _)) = states.iter().max_by_key(|(_, n)| **n) else {
        bail!(
            "{}: no EstimatedState in the log, cannot tell which vehicle it is",
            file.display()
        );
    };
    Ok(Vehicle {
        imc_id,
        sys_name: names.remove(&imc_id),
    })
}

/// Receive time in ns since the epoch, if the IMC timestamp is one.
fn stamp_ns(timestamp: f64) -> Option<u64> {
    let ns = (timestamp * 1e9).round();
    // u64::MAX as f64 rounds up to 2^64, so `<` keeps the cast exact.
    (ns.is_finite() && ns >= 0.0 && ns < u64::MAX as f64).then_some(ns as u64)
}

/// Runs `imc_tool lsf2bag`.
pub fn run(args: &Lsf2BagArgs) -> anyhow::Result<ExitCode> {
    let started = Instant::now();
    let file = log_file(&args.input)?;
    let vehicle = find_vehicle(&file)?;
    let name = match (&args.vehicle, &vehicle.sys_name) {
        (Some(n), _) => n.clone(),
        (None, Some(sys)) => ros_safe_name(sys),
        (None, None) => format!("imc_{}", vehicle.imc_id),
    };
    check_vehicle_name(&name).map_err(|e| anyhow::anyhow!("--vehicle: {e}"))?;
    eprintln!(
        "imc_tool: {}: vehicle {} (IMC 0x{:04X}) -> /{name}",
        file.display(),
        vehicle.sys_name.as_deref().unwrap_or("(no Announce)"),
        vehicle.imc_id
    );

    let registry = SchemaRegistry::with_known_types();
    let mut schemas: BTreeMap<String, String> = BTreeMap::new();
    let mut writer = Rosbag2Writer::create(&args.output)
        .with_context(|| format!("cannot create the bag {}", args.output.display()))?;
    let mut translator = Translator::new(&name, None, args.raw);
    let (mut packets, mut decode_errors, mut skipped, mut bad_time) = (0u64, 0u64, 0u64, 0u64);
    let reader =
        LsfReader::open(&file).with_context(|| format!("cannot open {}", file.display()))?;
    for item in reader {
        let pkt = match item {
            Ok(p) => p,
            Err(LsfError::Decode(_)) => {
                decode_errors += 1;
                continue;
            }
            Err(e) => return Err(e).with_context(|| format!("reading {}", file.display())),
        };
        packets += 1;
        if !args.quiet && packets % 20_000 == 0 {
            eprintln!("imc_tool: {packets} packets...");
        }
        let outputs = translator.translate(&pkt, Some(vehicle.imc_id));
        if outputs.is_empty() {
            skipped += 1;
            continue;
        }
        let Some(ns) = stamp_ns(pkt.header.timestamp) else {
            bad_time += 1;
            continue;
        };
        for o in outputs {
            let (type_name, cdr) = o.to_cdr()?;
            if !schemas.contains_key(&type_name) {
                let text = registry.schema_text(&type_name)?;
                schemas.insert(type_name.clone(), text);
            }
            let schema = schemas.get(&type_name).map(String::as_str).unwrap_or("");
            let topic = format!("/{name}/{}", o.topic());
            writer.write_message(&topic, &type_name, schema, &cdr, ns)?;
        }
    }
    let summary = writer.finish()?;
    eprintln!(
        "imc_tool: {packets} packets read ({decode_errors} undecodable, {skipped} without a \
         bridge topic, {bad_time} with a bad timestamp) in {:.2} s",
        started.elapsed().as_secs_f64()
    );
    eprintln!(
        "imc_tool: {} messages written to {}:",
        summary.message_count,
        summary.dir.display()
    );
    for (topic, count) in &summary.per_topic {
        eprintln!("  {count:>8}  {topic}");
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_become_ros_safe() {
        assert_eq!(ros_safe_name("lauv-simulator-1"), "lauv_simulator_1");
        assert_eq!(ros_safe_name("--x..y--"), "x_y");
        assert_eq!(ros_safe_name("1st"), "v_1st");
        assert_eq!(ros_safe_name(""), "v");
        assert!(check_vehicle_name(&ros_safe_name(&"é-".repeat(80))).is_ok());
        assert!(check_vehicle_name(&ros_safe_name(&"ab-".repeat(80))).is_ok());
    }

    #[test]
    fn stamps_must_be_epoch_times() {
        assert_eq!(stamp_ns(1.5), Some(1_500_000_000));
        assert_eq!(stamp_ns(-1.0), None);
        assert_eq!(stamp_ns(f64::NAN), None);
        assert_eq!(stamp_ns(1e300), None);
    }
}
