//! Latency simulator-write -> ROS subscriber through imc_bridge, for 1, 10 and 50
//! vehicles at 20 Hz (lauv_sim's TCP EstimatedState rate) in one bridge process,
//! all on loopback. Criterion measures the mean latency per EstimatedState
//! (`iter_custom`: the sum of `iters` latencies); the p50/p99 of every sample
//! seen and the process CPU and RSS per vehicle are printed beside it.
//!
//! Latency = receive wall-clock time - the IMC timestamp the simulator put in
//! the frame when it wrote it. The process holds the simulators, the bridges and
//! the subscriber, so CPU and RSS are upper bounds for the bridge alone.
//!
//! `cargo bench --bench bridge_latency`
#![allow(clippy::unwrap_used, missing_docs)]

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use imc_ros2::link;
use imc_ros2::ros::bridge::BridgeNode;
use imc_ros2::ros::bridge::config::{BridgeDefaults, VehicleConfig};
use imc_ros2::ros::msg::EstimatedState;
use imc_ros2::ros::participant::{DdsSettings, create_context};
use imc_ros2::ros::{RosType, qos};
use imc_ros2::sim::config::VehicleConfig as SimConfig;
use imc_ros2::sim::team::SimHandle;
use ros2_client::{Name, NodeName, NodeOptions};

fn epoch_now() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_secs_f64()
}

/// utime + stime of this process, seconds.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let tick = 100.0; // USER_HZ on Linux
    let get = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (get(11) + get(12)) / tick
}

fn rss_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find(|l| l.starts_with("VmRSS:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse::<f64>().ok())
        .map_or(0.0, |kib| kib / 1024.0)
}

struct Team {
    latencies: Arc<Mutex<Vec<f64>>>,
    _keep: Vec<Box<dyn std::any::Any + Send>>,
    sims: Vec<SimHandle>,
}

async fn start(n: usize, domain: u16) -> Team {
    let bridge_ctx = create_context(DdsSettings::localhost(domain)).unwrap();
    let peer_ctx = create_context(DdsSettings::localhost(domain)).unwrap();
    let mut peer = peer_ctx
        .new_node(NodeName::new("/bench", "peer").unwrap(), NodeOptions::new())
        .unwrap();
    tokio::spawn(peer.spinner().unwrap().spin());
    let latencies = Arc::new(Mutex::new(Vec::new()));
    let mut keep: Vec<Box<dyn std::any::Any + Send>> = Vec::new();
    let mut sims = Vec::new();
    for i in 0..n {
        let mut cfg = SimConfig::new(
            &format!("bench-{i}"),
            0x0100 + i as u16,
            41.185,
            -8.706 + 0.001 * i as f64,
        );
        cfg.tcp_port = 0;
        cfg.udp_port = None;
        cfg.discovery_port = Some(0);
        cfg.announce_ports = Vec::new();
        let sim = SimHandle::spawn(&cfg, None).await.unwrap();
        let name = format!("v{i}");
        let settings = BridgeDefaults::default()
            .node_settings(&VehicleConfig {
                name: name.clone(),
                link: format!("tcp://{}", sim.tcp_addr()),
                bridge_imc_id: 0x4100 + i as u16,
                vehicle_imc_id: None,
                limits: None,
                publish_raw: None,
            })
            .unwrap();
        let l = link::try_spawn(settings.link.clone()).unwrap();
        keep.push(Box::new(
            BridgeNode::start(&bridge_ctx, settings, l).unwrap(),
        ));
        let topic = peer
            .create_topic(
                &Name::new(&format!("/{name}/imc"), "estimated_state").unwrap(),
                EstimatedState::type_name(),
                &qos::telemetry(),
            )
            .unwrap();
        let sub = peer
            .create_subscription::<EstimatedState>(&topic, Some(qos::telemetry()))
            .unwrap();
        let store = latencies.clone();
        tokio::spawn(async move {
            loop {
                if let Ok((m, _)) = sub.async_take().await {
                    let lat = epoch_now() - m.header.stamp.as_secs_f64();
                    store.lock().unwrap().push(lat);
                }
            }
        });
        sims.push(sim);
    }
    keep.push(Box::new(peer));
    keep.push(Box::new(bridge_ctx));
    keep.push(Box::new(peer_ctx));
    Team {
        latencies,
        _keep: keep,
        sims,
    }
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

fn bench(c: &mut Criterion) {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .unwrap();
    let mut group = c.benchmark_group("sim_to_ros_subscriber_latency");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8))
        .warm_up_time(Duration::from_secs(2));
    for (k, &n) in [1usize, 10, 50].iter().enumerate() {
        let team = rt.block_on(start(n, 200 + k as u16));
        // Let discovery finish and every link come up.
        rt.block_on(async {
            let deadline = Instant::now() + Duration::from_secs(30);
            while team.latencies.lock().unwrap().len() < 20 * n && Instant::now() < deadline {
                tokio::time::sleep(Duration::from_millis(100)).await;
            }
        });
        team.latencies.lock().unwrap().clear();
        let (cpu0, t0) = (cpu_seconds(), Instant::now());
        group.bench_function(format!("{n}_vehicles_20Hz"), |b| {
            b.iter_custom(|iters| {
                let start = team.latencies.lock().unwrap().len();
                let want = start + iters as usize;
                rt.block_on(async {
                    while team.latencies.lock().unwrap().len() < want {
                        tokio::time::sleep(Duration::from_millis(5)).await;
                    }
                });
                let l = team.latencies.lock().unwrap();
                Duration::from_secs_f64(l[start..want].iter().map(|v| v.max(0.0)).sum())
            })
        });
        let (cpu, wall) = (cpu_seconds() - cpu0, t0.elapsed().as_secs_f64());
        let mut all = team.latencies.lock().unwrap().clone();
        all.sort_by(f64::total_cmp);
        println!(
            "{n} vehicles: {} samples, latency p50 {:.3} ms, p99 {:.3} ms; CPU {:.1} % of a core per vehicle; RSS {:.1} MiB total, {:.2} MiB per vehicle",
            all.len(),
            percentile(&all, 0.5) * 1e3,
            percentile(&all, 0.99) * 1e3,
            100.0 * cpu / wall / n as f64,
            rss_mib(),
            rss_mib() / n as f64,
        );
        let Team { sims, _keep, .. } = team;
        drop(_keep);
        rt.block_on(async {
            for s in sims {
                s.shutdown().await;
            }
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
