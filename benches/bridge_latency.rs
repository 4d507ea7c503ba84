//! Latency simulator-write -> ROS subscriber through imc_bridge, for 1, 10 and 50
//! vehicles at 20 Hz (lauv_sim's TCP EstimatedState rate), all on loopback.
//!
//! The simulated vehicles run in a `lauv_sim --team` child process (as in a real
//! deployment); this process holds every bridge node (one DDS participant, as
//! `imc_bridge --vehicles` does) and a ROS subscriber on every
//! `/<vehicle>/imc/estimated_state` (a second participant). Latency = receive
//! wall-clock time - the IMC timestamp the simulator put in the frame when it
//! produced it; p50/p99/max over every sample of a fixed window.
//!
//! CPU and RSS are read from /proc for this process (bridges + subscriber: an
//! upper bound for the bridges alone) and for the simulator process, and given
//! per added vehicle: (figure at 50 - figure at 1) / 49.
//!
//! Yardsticks, measured in the same run (the machine is shared and noisy): the
//! round trip of a 100-byte message over a loopback TCP connection, back to
//! back, before and after the teams; and, during each window, the one-way
//! latency of a 100-byte message written every 10 ms between two threads over
//! loopback TCP (the reader sleeps between messages as the bridge does, so this
//! shows how late this machine wakes a sleeping reader under its current load).
//!
//! Not criterion: criterion runs the measured code back to back and scales the
//! number of iterations to the measurement time, but EstimatedStates arrive at
//! 20 Hz per vehicle whatever we do (with 1 vehicle and ~0.5 ms latency it would
//! plan a 20-minute sample). A fixed wall-clock window per team is used instead.
//!
//! `cargo bench --bench bridge_latency` (window per team: BRIDGE_BENCH_WINDOW_S,
//! default 20 s; BRIDGE_BENCH_DUMP=DIR writes every stamp and latency there).
#![allow(clippy::unwrap_used, missing_docs)]

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use imc_ros2::clock::epoch_now;
use imc_ros2::link;
use imc_ros2::ros::bridge::BridgeNode;
use imc_ros2::ros::bridge::config::{BridgeDefaults, BridgeVehicle};
use imc_ros2::ros::msg::EstimatedState;
use imc_ros2::ros::participant::{DdsSettings, create_context};
use imc_ros2::ros::{RosType, qos};
use imc_ros2_dev::soak::{ProcReading, load_average, read_proc};
use imc_ros2_dev::stats::percentile;
use ros2_client::{Name, NodeName, NodeOptions};

/// utime + stime of a process, seconds (USER_HZ = 100 on Linux); 0 if it is gone.
fn cpu_seconds(pid: &str) -> f64 {
    proc_reading(pid).map_or(0.0, |r| r.cpu_ticks as f64 / 100.0)
}

/// VmRSS of a process, MiB; 0 if it is gone.
fn rss_mib(pid: &str) -> f64 {
    proc_reading(pid).map_or(0.0, |r| r.rss_kib as f64 / 1024.0)
}

fn proc_reading(pid: &str) -> Option<ProcReading> {
    read_proc(pid.parse().ok()?)
}

/// p50, p99 of `n` loopback TCP round trips of 100 bytes, seconds.
fn tcp_round_trip(n: usize) -> (f64, f64) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    let echo = std::thread::spawn(move || {
        let (mut s, _) = listener.accept().unwrap();
        s.set_nodelay(true).unwrap();
        let mut buf = [0u8; 100];
        while s.read_exact(&mut buf).is_ok() {
            if s.write_all(&buf).is_err() {
                break;
            }
        }
    });
    let mut c = TcpStream::connect(addr).unwrap();
    c.set_nodelay(true).unwrap();
    let mut buf = [7u8; 100];
    let mut rtt = Vec::with_capacity(n);
    for _ in 0..n {
        let t = Instant::now();
        c.write_all(&buf).unwrap();
        c.read_exact(&mut buf).unwrap();
        rtt.push(t.elapsed().as_secs_f64());
    }
    drop(c);
    echo.join().unwrap();
    rtt.sort_by(f64::total_cmp);
    (percentile(&rtt, 0.5), percentile(&rtt, 0.99))
}

/// One-way latency of a 100-byte message written every 10 ms on a loopback
/// TCP connection between two threads (idle between messages, as the bridge's
/// pipeline is: it measures how fast this machine wakes a sleeping reader),
/// until `stop` is set; the sorted latencies, seconds.
fn paced_tcp(stop: Arc<std::sync::atomic::AtomicBool>) -> std::thread::JoinHandle<Vec<f64>> {
    use std::sync::atomic::Ordering;
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    let reader = std::thread::spawn(move || {
        let (mut s, _) = listener.accept().unwrap();
        let mut buf = [0u8; 100];
        let mut lat = Vec::new();
        while s.read_exact(&mut buf).is_ok() {
            let sent = f64::from_le_bytes(buf[..8].try_into().unwrap());
            lat.push(epoch_now() - sent);
        }
        lat
    });
    std::thread::spawn(move || {
        let mut c = TcpStream::connect(addr).unwrap();
        c.set_nodelay(true).unwrap();
        let mut buf = [0u8; 100];
        while !stop.load(Ordering::Relaxed) {
            std::thread::sleep(Duration::from_millis(10));
            buf[..8].copy_from_slice(&epoch_now().to_le_bytes());
            c.write_all(&buf).unwrap();
        }
        drop(c);
        let mut lat = reader.join().unwrap();
        lat.sort_by(f64::total_cmp);
        lat
    })
}

/// `lauv_sim --team` with `n` vehicles on free loopback ports (no UDP), and the
/// TCP address of each vehicle as it printed them.
fn start_sims(n: usize, dir: &std::path::Path) -> (Child, Vec<String>) {
    let mut yaml = String::from("vehicles:\n");
    for i in 0..n {
        yaml += &format!(
            "  - {{name: bench-{i}, imc_id: {}, lat_deg: 41.185, lon_deg: {}, tcp_port: 0, \
             udp_port: null, announce_ports: [], boot_time_s: 0.5}}\n",
            0x0100 + i,
            -8.706 + 0.001 * i as f64
        );
    }
    let team = dir.join(format!("team-{n}.yaml"));
    std::fs::write(&team, yaml).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_lauv_sim"))
        .arg("--team")
        .arg(&team)
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    // Keep reading its stdout (a closed pipe would break its logging).
    let (tx, rx) = std::sync::mpsc::channel();
    let out = child.stdout.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(out).lines() {
            let Ok(line) = line else { break };
            // "bench-3 (IMC 0x0103): tcp://127.0.0.1:PORT  udp: off  discovery: off"
            if let Some(url) = line.split_whitespace().find(|w| w.starts_with("tcp://")) {
                let _ = tx.send(url.to_owned());
            }
        }
    });
    let addrs: Vec<String> = (0..n)
        .map(|_| {
            rx.recv_timeout(Duration::from_secs(60))
                .expect("lauv_sim printed no TCP address")
        })
        .collect();
    (child, addrs)
}

struct Figures {
    n: usize,
    samples: usize,
    p50: f64,
    p99: f64,
    max: f64,
    /// This process (bridges + subscriber), % of a core.
    cpu_bridge: f64,
    /// The simulator process, % of a core.
    cpu_sim: f64,
    rss_bridge: f64,
    rss_sim: f64,
    /// Share of the samples above 2 ms.
    over_2ms: f64,
    /// Paced loopback TCP yardstick during the window: p50, p99, s.
    paced: (f64, f64),
}

fn run_team(rt: &tokio::runtime::Runtime, n: usize, domain: u16, window: Duration) -> Figures {
    let dir = tempfile::tempdir().unwrap();
    let (mut sim, addrs) = start_sims(n, dir.path());
    let sim_pid = sim.id().to_string();
    let latencies = Arc::new(Mutex::new(Vec::<(f64, f64)>::new()));
    let (bridges, peer, contexts) = rt.block_on(async {
        let bridge_ctx = create_context(DdsSettings::localhost(domain)).unwrap();
        let peer_ctx = create_context(DdsSettings::localhost(domain)).unwrap();
        let mut peer = peer_ctx
            .new_node(NodeName::new("/bench", "peer").unwrap(), NodeOptions::new())
            .unwrap();
        tokio::spawn(peer.spinner().unwrap().spin());
        let mut bridges = Vec::new();
        for (i, addr) in addrs.iter().enumerate() {
            let name = format!("v{i}");
            let settings = BridgeDefaults::default()
                .node_settings(&BridgeVehicle {
                    name: name.clone(),
                    link: addr.clone(),
                    bridge_imc_id: 0x4100 + i as u16,
                    vehicle_imc_id: None,
                    limits: None,
                    publish_raw: None,
                    fence: None,
                })
                .unwrap();
            let l = link::try_spawn(settings.link.clone()).unwrap();
            bridges.push((
                BridgeNode::start(&bridge_ctx, settings, l.clone()).unwrap(),
                l,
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
                        let stamp = m.header.stamp.as_secs_f64();
                        store.lock().unwrap().push((stamp, epoch_now() - stamp));
                    }
                }
            });
        }
        (bridges, peer, (bridge_ctx, peer_ctx))
    });
    // Discovery done and every link up: every vehicle delivered a second of data.
    let deadline = Instant::now() + Duration::from_secs(60);
    while latencies.lock().unwrap().len() < 20 * n && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(100));
    }
    std::thread::sleep(Duration::from_secs(2));
    latencies.lock().unwrap().clear();
    let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let paced = paced_tcp(stop.clone());
    let me = std::process::id().to_string();
    let (cpu_b0, cpu_s0, t0) = (cpu_seconds(&me), cpu_seconds(&sim_pid), Instant::now());
    std::thread::sleep(window);
    let wall = t0.elapsed().as_secs_f64();
    let cpu_bridge = 100.0 * (cpu_seconds(&me) - cpu_b0) / wall;
    let cpu_sim = 100.0 * (cpu_seconds(&sim_pid) - cpu_s0) / wall;
    let (rss_bridge, rss_sim) = (rss_mib(&me), rss_mib(&sim_pid));
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let paced = paced.join().unwrap();
    let paced = (percentile(&paced, 0.5), percentile(&paced, 0.99));
    let pairs = std::mem::take(&mut *latencies.lock().unwrap());
    // BRIDGE_BENCH_DUMP=DIR: every (stamp, latency) pair, for looking at the tail.
    if let Ok(dir) = std::env::var("BRIDGE_BENCH_DUMP") {
        let text: String = pairs
            .iter()
            .map(|(s, l)| format!("{s:.6} {l:.6}\n"))
            .collect();
        std::fs::write(
            std::path::Path::new(&dir).join(format!("latency-{n}.txt")),
            text,
        )
        .unwrap();
    }
    let mut all: Vec<f64> = pairs.iter().map(|p| p.1).collect();
    all.sort_by(f64::total_cmp);

    rt.block_on(async {
        for (_, l) in &bridges {
            l.shutdown();
        }
        drop(bridges);
        drop(peer);
        drop(contexts);
        tokio::time::sleep(Duration::from_millis(200)).await;
    });
    let _ = sim.kill();
    let _ = sim.wait();
    Figures {
        n,
        samples: all.len(),
        p50: percentile(&all, 0.5),
        p99: percentile(&all, 0.99),
        max: all.last().copied().unwrap_or(f64::NAN),
        over_2ms: all.iter().filter(|&&l| l > 2e-3).count() as f64 / all.len().max(1) as f64,
        cpu_bridge,
        cpu_sim,
        rss_bridge,
        rss_sim,
        paced,
    }
}

fn main() {
    // `cargo bench` passes --bench; `cargo test --benches` does not: this is a
    // measurement, not a test, so it then only says how to run it.
    if !std::env::args().any(|a| a == "--bench") {
        println!("bridge_latency: a benchmark; run it with cargo bench --bench bridge_latency");
        return;
    }
    let window = Duration::from_secs_f64(
        std::env::var("BRIDGE_BENCH_WINDOW_S")
            .ok()
            .and_then(|v| v.parse::<f64>().ok())
            .filter(|v| v.is_finite() && *v > 0.0)
            .unwrap_or(20.0),
    );
    let sizes: &[usize] = &[1, 10, 50];
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .unwrap();
    // A domain of its own per run, so parallel test runs do not see our topics.
    let domain = 100 + (std::process::id() % 100) as u16;
    println!("load average at start: {}", load_average());
    let (rtt50_a, rtt99_a) = tcp_round_trip(5000);
    let mut rows = Vec::new();
    for (k, &n) in sizes.iter().enumerate() {
        let f = run_team(&rt, n, domain + k as u16, window);
        println!(
            "{n} vehicles: {} samples in {:.0} s, latency p50 {:.3} ms, p99 {:.3} ms, max {:.3} ms; \
             CPU bridge+subscriber {:.1} %, sim {:.1} % of a core; RSS bridge {:.1} MiB, sim {:.1} MiB",
            f.samples,
            window.as_secs_f64(),
            f.p50 * 1e3,
            f.p99 * 1e3,
            f.max * 1e3,
            f.cpu_bridge,
            f.cpu_sim,
            f.rss_bridge,
            f.rss_sim
        );
        println!(
            "  {:.2} % of the samples above 2 ms; yardstick during the window: paced loopback TCP one-way p50 {:.3} ms, p99 {:.3} ms",
            100.0 * f.over_2ms,
            f.paced.0 * 1e3,
            f.paced.1 * 1e3
        );
        rows.push(f);
    }
    let (rtt50_b, rtt99_b) = tcp_round_trip(5000);
    println!(
        "yardstick: loopback TCP round trip of 100 bytes p50 {:.1} / {:.1} us, p99 {:.1} / {:.1} us (before / after)",
        rtt50_a * 1e6,
        rtt50_b * 1e6,
        rtt99_a * 1e6,
        rtt99_b * 1e6
    );
    println!("load average at end: {}", load_average());
    println!();
    println!(
        "| vehicles | samples | p50 ms | p99 ms | max ms | paced TCP p50 / p99 ms | p50 / paced p50 | p99 / paced p99 | p99 / p99 at 1 vehicle | CPU bridge+sub % core | CPU sim % core | RSS bridge+sub MiB | RSS sim MiB |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let p99_1 = rows.first().map_or(f64::NAN, |r| r.p99);
    for f in &rows {
        println!(
            "| {} | {} | {:.3} | {:.3} | {:.3} | {:.3} / {:.3} | {:.1} | {:.1} | {:.2} | {:.1} | {:.1} | {:.1} | {:.1} |",
            f.n,
            f.samples,
            f.p50 * 1e3,
            f.p99 * 1e3,
            f.max * 1e3,
            f.paced.0 * 1e3,
            f.paced.1 * 1e3,
            f.p50 / f.paced.0,
            f.p99 / f.paced.1,
            f.p99 / p99_1,
            f.cpu_bridge,
            f.cpu_sim,
            f.rss_bridge,
            f.rss_sim
        );
    }
    if let (Some(a), Some(b)) = (rows.first(), rows.last())
        && b.n > a.n
    {
        let added = (b.n - a.n) as f64;
        println!();
        println!(
            "per added vehicle ({} -> {}): bridge+subscriber CPU {:.2} % of a core, RSS {:.2} MiB; sim CPU {:.2} %, RSS {:.2} MiB",
            a.n,
            b.n,
            (b.cpu_bridge - a.cpu_bridge) / added,
            (b.rss_bridge - a.rss_bridge) / added,
            (b.cpu_sim - a.cpu_sim) / added,
            (b.rss_sim - a.rss_sim) / added
        );
    }
}
