//! The scale soak's helper (`launch_scripts/soak.sh`): writes the team files of an
//! N-vehicle formation, measures EstimatedState counts and latency on the ROS
//! side with CPU and memory of the team's processes, and turns a run into a row
//! of the soak table.
//!
//! ```text
//! soak_probe team --vehicles 10 --dir /tmp/soak10      # mission.yaml, team.yaml
//! soak_probe bridges --vehicles 10 --sim-output lauv_sim.log --out vehicles.yaml
//! soak_probe probe --vehicles 10 --duration 60 --pid lauv_sim=123 ... --out probe.json
//! soak_probe report --probe probe.json --lsf LOGDIR/lsf --summary summary.json
//! ```
//!
//! Latency = receive wall-clock time - `header.stamp` (the IMC timestamp the
//! simulator put in the frame). Sent = the EstimatedStates in the simulators'
//! logs whose timestamp lies in the probe's window; received = those the probe
//! got with a stamp in the same window (it listens 3 s past the window's end).
#![allow(missing_docs)]

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use anyhow::{Context as _, bail};
use clap::{Parser, Subcommand};
use imc_ros2::clock::epoch_now;
use imc_ros2::ros::msg::{EstimatedState, FormationStatus};
use imc_ros2::ros::participant::{DdsSettings, RosEnv, create_context};
use imc_ros2::ros::{RosType, qos};
use imc_ros2_dev::soak::{
    FIRST_SIM_ID, LatencyStats, ProcReading, bridge_team_yaml, count_estimated_states,
    load_average, mission_yaml, read_proc, ros_name, sim_team_yaml,
};
use ros2_client::{Name, NodeName, NodeOptions};
use serde::{Deserialize, Serialize};

/// Scale-soak helper: team files, ROS-side probe, report row.
#[derive(Debug, Parser)]
#[command(name = "soak_probe", verbatim_doc_comment)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Debug, Subcommand)]
enum Cmd {
    /// Write DIR/mission.yaml (the formation) and DIR/team.yaml (lauv_sim).
    Team {
        #[arg(long)]
        vehicles: usize,
        #[arg(long)]
        dir: PathBuf,
    },
    /// Write the imc_bridge team file from lauv_sim's output (waits until it
    /// lists every vehicle).
    Bridges {
        #[arg(long)]
        vehicles: usize,
        #[arg(long)]
        sim_output: PathBuf,
        #[arg(long)]
        out: PathBuf,
        /// Give up after this long, s.
        #[arg(long, default_value_t = 60.0)]
        wait: f64,
    },
    /// Subscribe to every /<vehicle>/imc/estimated_state; once every vehicle
    /// was heard from and --settle s passed, measure for --duration s.
    Probe {
        #[arg(long)]
        vehicles: usize,
        #[arg(long)]
        duration: f64,
        #[arg(long, default_value_t = 5.0)]
        settle: f64,
        /// Give up when not every vehicle is heard from within this long, s.
        #[arg(long, default_value_t = 120.0)]
        ready_timeout: f64,
        /// A process to measure, NAME=PID (repeatable).
        #[arg(long = "pid", value_parser = parse_pid)]
        pids: Vec<(String, u32)>,
        /// Keep DDS on loopback (also ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST).
        #[arg(long)]
        localhost: bool,
        /// Before settling, wait until /formation/status says RUNNING.
        #[arg(long)]
        wait_running: bool,
        #[arg(long)]
        out: PathBuf,
    },
    /// Print the soak table row of a run (--header: the table head).
    Report {
        #[arg(long, required_unless_present = "header")]
        probe: Option<PathBuf>,
        /// lauv_sim --log folder (one <name>/Data.lsf per vehicle).
        #[arg(long, required_unless_present = "header")]
        lsf: Option<PathBuf>,
        /// formation_coordinator --summary file.
        #[arg(long)]
        summary: Option<PathBuf>,
        #[arg(long)]
        header: bool,
    },
}

fn parse_pid(s: &str) -> Result<(String, u32), String> {
    let (name, pid) = s
        .split_once('=')
        .ok_or_else(|| format!("{s:?}: expected NAME=PID"))?;
    let pid = pid
        .parse::<u32>()
        .map_err(|e| format!("{s:?}: bad pid: {e}"))?;
    Ok((name.to_owned(), pid))
}

#[derive(Debug, Serialize, Deserialize)]
struct ProcFigures {
    name: String,
    pid: u32,
    /// % of one core over the window.
    cpu_percent: f64,
    rss_mib: f64,
    peak_rss_mib: f64,
}

#[derive(Debug, Serialize, Deserialize)]
struct ProbeResult {
    vehicles: usize,
    window: [f64; 2],
    /// EstimatedStates received per vehicle with a stamp in the window.
    received: BTreeMap<String, u64>,
    /// Latency of those, s.
    latency: LatencyStats,
    procs: Vec<ProcFigures>,
    load_average_start: String,
    load_average_end: String,
    /// /formation/status phase at the window's start and end (255: none heard).
    phase_at_start: u8,
    phase_at_end: u8,
}

type Samples = Arc<Mutex<Vec<Vec<(f64, f64)>>>>;

fn probe(
    n: usize,
    duration: f64,
    settle: f64,
    ready_timeout: f64,
    pids: &[(String, u32)],
    localhost: bool,
    wait_running: bool,
) -> anyhow::Result<ProbeResult> {
    let dds = DdsSettings::resolve(&RosEnv::from_process(), None, localhost)?;
    let rt = tokio::runtime::Runtime::new()?;
    rt.block_on(async move {
        let context = create_context(dds)?;
        let mut node = context.new_node(NodeName::new("/soak", "probe")?, NodeOptions::new())?;
        tokio::spawn(node.spinner()?.spin());
        let samples: Samples = Arc::new(Mutex::new(vec![Vec::new(); n]));
        for i in 0..n {
            let topic = node.create_topic(
                &Name::new(&format!("/{}/imc", ros_name(i)), "estimated_state")?,
                EstimatedState::type_name(),
                &qos::telemetry(),
            )?;
            let sub = node.create_subscription::<EstimatedState>(&topic, Some(qos::telemetry()))?;
            let store = samples.clone();
            tokio::spawn(async move {
                loop {
                    if let Ok((m, _)) = sub.async_take().await {
                        let now = epoch_now();
                        let stamp = m.header.stamp.as_secs_f64();
                        if let Ok(mut s) = store.lock()
                            && let Some(v) = s.get_mut(i)
                        {
                            v.push((stamp, now - stamp));
                        }
                    }
                }
            });
        }
        // The coordinator's phase, as /formation/status says (u8::MAX: not heard).
        let phase = Arc::new(AtomicU8::new(u8::MAX));
        let status_topic = node.create_topic(
            &Name::new("/formation", "status")?,
            FormationStatus::type_name(),
            &qos::telemetry(),
        )?;
        let statuses =
            node.create_subscription::<FormationStatus>(&status_topic, Some(qos::telemetry()))?;
        let seen = phase.clone();
        tokio::spawn(async move {
            loop {
                if let Ok((m, _)) = statuses.async_take().await {
                    seen.store(m.phase, Ordering::Relaxed);
                }
            }
        });
        let heard = |s: &Samples| {
            s.lock()
                .map(|v| v.iter().filter(|x| !x.is_empty()).count())
                .unwrap_or(0)
        };
        let deadline = tokio::time::Instant::now() + Duration::from_secs_f64(ready_timeout);
        while heard(&samples) < n {
            if tokio::time::Instant::now() > deadline {
                bail!(
                    "only {} of {n} vehicles heard from within {ready_timeout} s",
                    heard(&samples)
                );
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        eprintln!("soak_probe: every vehicle heard from");
        if wait_running {
            let deadline = tokio::time::Instant::now() + Duration::from_secs_f64(ready_timeout);
            while phase.load(Ordering::Relaxed) != FormationStatus::PHASE_RUNNING {
                if tokio::time::Instant::now() > deadline {
                    bail!("the formation was not running within {ready_timeout} s");
                }
                tokio::time::sleep(Duration::from_millis(100)).await;
            }
            eprintln!("soak_probe: the formation is running");
        }
        eprintln!("soak_probe: settling {settle} s");
        tokio::time::sleep(Duration::from_secs_f64(settle)).await;
        let load_average_start = load_average();
        let t0 = epoch_now();
        let phase_at_start = phase.load(Ordering::Relaxed);
        let before: Vec<Option<ProcReading>> = pids.iter().map(|(_, p)| read_proc(*p)).collect();
        eprintln!("soak_probe: measuring for {duration} s");
        tokio::time::sleep(Duration::from_secs_f64(duration)).await;
        let t1 = epoch_now();
        let after: Vec<Option<ProcReading>> = pids.iter().map(|(_, p)| read_proc(*p)).collect();
        let load_average_end = load_average();
        let phase_at_end = phase.load(Ordering::Relaxed);
        // Samples stamped just before t1 may still be on their way.
        tokio::time::sleep(Duration::from_secs(3)).await;
        let wall = t1 - t0;
        let mut procs = Vec::new();
        for (((name, pid), b), a) in pids.iter().zip(&before).zip(&after) {
            let (Some(b), Some(a)) = (b, a) else {
                bail!("process {name} (pid {pid}) ended during the measurement");
            };
            procs.push(ProcFigures {
                name: name.clone(),
                pid: *pid,
                cpu_percent: 100.0 * a.cpu_ticks.saturating_sub(b.cpu_ticks) as f64 / 100.0 / wall,
                rss_mib: a.rss_kib as f64 / 1024.0,
                peak_rss_mib: a.hwm_kib as f64 / 1024.0,
            });
        }
        let all = samples
            .lock()
            .map_err(|_| anyhow::anyhow!("sample store poisoned"))?
            .clone();
        let mut received = BTreeMap::new();
        let mut latencies = Vec::new();
        for (i, v) in all.iter().enumerate() {
            let inside: Vec<f64> = v
                .iter()
                .filter(|(s, _)| *s >= t0 && *s < t1)
                .map(|(_, l)| *l)
                .collect();
            received.insert(ros_name(i), inside.len() as u64);
            latencies.extend(inside);
        }
        Ok(ProbeResult {
            vehicles: n,
            window: [t0, t1],
            received,
            latency: LatencyStats::of(&mut latencies),
            procs,
            load_average_start,
            load_average_end,
            phase_at_start,
            phase_at_end,
        })
    })
}

fn proc_cell(p: &ProbeResult, name: &str) -> String {
    p.procs
        .iter()
        .find(|f| f.name == name)
        .map_or("-".into(), |f| {
            format!("{:.1} % / {:.0} MiB", f.cpu_percent, f.rss_mib)
        })
}

fn report(
    probe: &ProbeResult,
    lsf: &std::path::Path,
    summary: Option<&serde_json::Value>,
) -> anyhow::Result<(String, u64)> {
    let [t0, t1] = probe.window;
    let mut sent_by_id: BTreeMap<u16, u64> = BTreeMap::new();
    for entry in std::fs::read_dir(lsf).with_context(|| format!("{}", lsf.display()))? {
        let log = entry?.path().join("Data.lsf");
        if log.exists() {
            for (id, c) in count_estimated_states(&log, t0, t1)? {
                *sent_by_id.entry(id).or_insert(0) += c;
            }
        }
    }
    let (mut sent, mut received, mut lost, mut extra) = (0u64, 0u64, 0u64, 0u64);
    for i in 0..probe.vehicles {
        let id = u16::try_from(i)
            .ok()
            .and_then(|i| FIRST_SIM_ID.checked_add(i))
            .context("too many vehicles")?;
        let s = sent_by_id.get(&id).copied().unwrap_or(0);
        let r = probe.received.get(&ros_name(i)).copied().unwrap_or(0);
        sent += s;
        received += r;
        lost += s.saturating_sub(r);
        extra += r.saturating_sub(s);
    }
    let tick = summary
        .and_then(|s| s.get("loop_timing"))
        .map_or("-".to_owned(), |t| {
            let f = |k: &str| {
                t.get(k)
                    .and_then(serde_json::Value::as_f64)
                    .unwrap_or(f64::NAN)
            };
            format!(
                "{:.2} / {:.2} / {:.2} ({} late)",
                f("p50_ms"),
                f("p99_ms"),
                f("max_ms"),
                t.get("late_ticks")
                    .and_then(serde_json::Value::as_u64)
                    .unwrap_or(0)
            )
        });
    // The formation ran through the whole window.
    let running = probe.phase_at_start == FormationStatus::PHASE_RUNNING
        && probe.phase_at_end == FormationStatus::PHASE_RUNNING;
    let l = &probe.latency;
    let row = format!(
        "| {} | {:.0} | {sent} | {received} | {lost}{} | {:.2} / {:.2} / {:.2} | {tick} | {} | {} | {} | {} | {} |",
        probe.vehicles,
        t1 - t0,
        if extra > 0 {
            format!(" (+{extra} extra)")
        } else {
            String::new()
        },
        l.p50 * 1e3,
        l.p99 * 1e3,
        l.max * 1e3,
        if running { "yes" } else { "no" },
        proc_cell(probe, "lauv_sim"),
        proc_cell(probe, "imc_bridge"),
        proc_cell(probe, "formation_coordinator"),
        probe.load_average_end,
    );
    Ok((row, lost + extra))
}

const HEADER: &str = "| vehicles | window s | EstimatedState sent | received | lost | latency p50 / p99 / max ms | coordinator tick p50 / p99 / max ms | formation running in window | lauv_sim CPU / RSS | imc_bridge CPU / RSS | coordinator CPU / RSS | load avg (1/5/15 min) |\n|---|---|---|---|---|---|---|---|---|---|---|---|";

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.cmd {
        Cmd::Team { vehicles, dir } => {
            let mission = mission_yaml(vehicles)?;
            let parsed = imc_ros2::ros::coordinator::parse_mission_file(&mission)
                .map_err(|e| anyhow::anyhow!("generated mission rejected: {}", e.join("; ")))?;
            let team = sim_team_yaml(&parsed.mission)?;
            std::fs::create_dir_all(&dir)?;
            std::fs::write(dir.join("mission.yaml"), mission)?;
            std::fs::write(dir.join("team.yaml"), team)?;
        }
        Cmd::Bridges {
            vehicles,
            sim_output,
            out,
            wait,
        } => {
            let deadline = std::time::Instant::now() + Duration::from_secs_f64(wait);
            let yaml = loop {
                let text = std::fs::read_to_string(&sim_output).unwrap_or_default();
                match bridge_team_yaml(&text, vehicles) {
                    Ok(y) => break y,
                    Err(e) if std::time::Instant::now() > deadline => {
                        bail!("{e} (after {wait} s)")
                    }
                    Err(_) => std::thread::sleep(Duration::from_millis(200)),
                }
            };
            std::fs::write(&out, yaml)?;
        }
        Cmd::Probe {
            vehicles,
            duration,
            settle,
            ready_timeout,
            pids,
            localhost,
            wait_running,
            out,
        } => {
            for (name, v) in [
                ("duration", duration),
                ("settle", settle),
                ("ready-timeout", ready_timeout),
            ] {
                anyhow::ensure!(v.is_finite() && v >= 0.0, "--{name} must be >= 0");
            }
            let r = probe(
                vehicles,
                duration,
                settle,
                ready_timeout,
                &pids,
                localhost,
                wait_running,
            )?;
            std::fs::write(&out, serde_json::to_string_pretty(&r)? + "\n")?;
        }
        Cmd::Report {
            probe,
            lsf,
            summary,
            header,
        } => {
            if header {
                println!("{HEADER}");
                return Ok(());
            }
            let (Some(probe), Some(lsf)) = (probe, lsf) else {
                bail!("--probe and --lsf are needed");
            };
            let p: ProbeResult = serde_json::from_str(
                &std::fs::read_to_string(&probe).with_context(|| format!("{}", probe.display()))?,
            )?;
            let s: Option<serde_json::Value> = match summary {
                Some(path) => std::fs::read_to_string(&path)
                    .ok()
                    .and_then(|t| serde_json::from_str(&t).ok()),
                None => None,
            };
            let (row, bad) = report(&p, &lsf, s.as_ref())?;
            println!("{row}");
            if bad > 0 {
                eprintln!("soak_probe: {bad} EstimatedState(s) lost or unmatched");
                std::process::exit(3);
            }
        }
    }
    Ok(())
}
