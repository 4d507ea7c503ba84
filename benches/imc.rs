//! IMC codec benchmarks: one EstimatedState packet, a PlanControl carrying a
//! PlanSpecification of 50 Gotos, and stream decoding of a 64 MiB mixed stream (the real
//! DUNE log's frames repeated) clean and with 1 % corrupted bytes, against a plain copy
//! of the same bytes as the yardstick.
//!
//! Run: `cargo bench --bench imc -- --warm-up-time 1 --measurement-time 3`.
//! The last lines print each figure and its ratio to the target / to the copy.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::hint::black_box;
use std::io::Read;
use std::path::PathBuf;
use std::time::Duration;

use criterion::{Criterion, Throughput};
use imc_ros2::imc::*;
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

const STREAM_SIZE: usize = 64 << 20;
/// Bytes handed to the decoder per push, like a socket read.
const CHUNK: usize = 64 << 10;

fn log_frames() -> Vec<Vec<u8>> {
    let f = std::fs::File::open(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/dune-lauv-simulator-plan/Data.lsf.gz"
    ))
    .unwrap();
    let mut data = Vec::new();
    flate2::read::MultiGzDecoder::new(f)
        .read_to_end(&mut data)
        .unwrap();
    let mut dec = StreamDecoder::new();
    dec.push(&data);
    std::iter::from_fn(|| dec.next_frame().map(|f| f.bytes.to_vec())).collect()
}

fn plan_control_50_gotos() -> Packet {
    let maneuvers = (0..50)
        .map(|i| PlanManeuver {
            maneuver_id: format!("goto{i}").into(),
            data: Some(Box::new(
                Goto {
                    timeout: 1000,
                    lat: 0.7188 + f64::from(i) * 1e-5,
                    lon: -0.1519,
                    z: 2.0,
                    z_units: ZUnits::DEPTH,
                    speed: 1.2,
                    speed_units: SpeedUnits::METERS_PS,
                    roll: -1.0,
                    pitch: -1.0,
                    yaw: -1.0,
                    custom: "".into(),
                }
                .into(),
            )),
            ..Default::default()
        })
        .collect();
    let transitions = (0..49)
        .map(|i| PlanTransition {
            source_man: format!("goto{i}").into(),
            dest_man: format!("goto{}", i + 1).into(),
            conditions: "ManeuverIsDone".into(),
            actions: Vec::new(),
        })
        .collect();
    let spec = PlanSpecification {
        plan_id: "bench".into(),
        start_man_id: "goto0".into(),
        maneuvers,
        transitions,
        ..Default::default()
    };
    Packet::new(
        Header {
            timestamp: 1.7e9,
            src: 0x4001,
            dst: 0x00D1,
            ..Default::default()
        },
        PlanControl {
            r#type: PlanControlType::REQUEST,
            op: PlanControlOp::START,
            request_id: 1,
            plan_id: "bench".into(),
            arg: Some(Box::new(spec.into())),
            ..Default::default()
        },
    )
}

fn decode_stream(bytes: &[u8]) -> u64 {
    let mut dec = StreamDecoder::new();
    let mut n = 0u64;
    for c in bytes.chunks(CHUNK) {
        dec.push(c);
        while let Some(f) = dec.next_frame() {
            n += u64::from(f.id);
        }
    }
    n
}

fn decode_stream_packets(bytes: &[u8]) -> u64 {
    let mut dec = StreamDecoder::new();
    let mut n = 0u64;
    for c in bytes.chunks(CHUNK) {
        dec.push(c);
        while let Some(p) = dec.next_packet() {
            n += u64::from(p.is_ok());
        }
    }
    n
}

fn benches(c: &mut Criterion) {
    let frames = log_frames();
    let es_bytes = frames
        .iter()
        .find(|f| decode_datagram(f).is_ok_and(|p| p.message.id() == EstimatedState::ID))
        .unwrap()
        .clone();
    let es = decode_datagram(&es_bytes).unwrap();
    let pc = plan_control_50_gotos();
    let pc_bytes = pc.to_bytes().unwrap();

    let mut g = c.benchmark_group("imc");
    g.bench_function("estimated_state_decode", |b| {
        b.iter(|| decode_datagram(black_box(&es_bytes)).unwrap())
    });
    let mut out = Vec::with_capacity(256);
    g.bench_function("estimated_state_encode", |b| {
        b.iter(|| {
            out.clear();
            black_box(&es).encode(&mut out).unwrap();
            black_box(out.len())
        })
    });
    g.throughput(Throughput::Bytes(pc_bytes.len() as u64));
    g.bench_function("plan_control_50_gotos_decode", |b| {
        b.iter(|| decode_datagram(black_box(&pc_bytes)).unwrap())
    });
    let mut out = Vec::with_capacity(pc_bytes.len());
    g.bench_function("plan_control_50_gotos_encode", |b| {
        b.iter(|| {
            out.clear();
            black_box(&pc).encode(&mut out).unwrap();
            black_box(out.len())
        })
    });
    g.finish();

    // 64 MiB of the log's frames, repeated; a copy with 1 % of its bytes replaced.
    let mut clean = Vec::with_capacity(STREAM_SIZE + 70_000);
    while clean.len() < STREAM_SIZE {
        for f in &frames {
            clean.extend_from_slice(f);
            if clean.len() >= STREAM_SIZE {
                break;
            }
        }
    }
    let mut corrupt = clean.clone();
    let mut rng = SmallRng::seed_from_u64(7);
    for _ in 0..corrupt.len() / 100 {
        let at = rng.gen_range(0..corrupt.len());
        corrupt[at] = rng.r#gen();
    }
    let mut g = c.benchmark_group("imc_stream");
    g.sample_size(10);
    g.throughput(Throughput::Bytes(clean.len() as u64));
    let mut dst = vec![0u8; clean.len()];
    g.bench_function("copy", |b| {
        b.iter(|| {
            dst.copy_from_slice(black_box(&clean));
            black_box(dst.len())
        })
    });
    g.bench_function("frames_clean", |b| {
        b.iter(|| decode_stream(black_box(&clean)))
    });
    g.bench_function("frames_corrupt_1pct", |b| {
        b.iter(|| decode_stream(black_box(&corrupt)))
    });
    g.bench_function("packets_clean", |b| {
        b.iter(|| decode_stream_packets(black_box(&clean)))
    });
    g.bench_function("packets_corrupt_1pct", |b| {
        b.iter(|| decode_stream_packets(black_box(&corrupt)))
    });
    g.finish();
}

/// Median time per iteration (ns) that criterion stored for `group/name`.
fn median_ns(group: &str, name: &str) -> Option<f64> {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target"));
    let path = target
        .join("criterion")
        .join(group)
        .join(name)
        .join("new/estimates.json");
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(path).ok()?).ok()?;
    json["median"]["point_estimate"].as_f64()
}

fn summary(stream_bytes: f64) {
    println!("\n== IMC benchmark summary (criterion medians)");
    for (name, target) in [
        ("estimated_state_decode", 60.0),
        ("estimated_state_encode", 40.0),
    ] {
        if let Some(ns) = median_ns("imc", name) {
            println!(
                "{name}: {ns:.1} ns (target <= {target} ns, {:.2}x of budget)",
                ns / target
            );
        }
    }
    for name in [
        "plan_control_50_gotos_decode",
        "plan_control_50_gotos_encode",
    ] {
        if let Some(ns) = median_ns("imc", name) {
            println!("{name}: {:.2} us", ns / 1000.0);
        }
    }
    let Some(copy) = median_ns("imc_stream", "copy") else {
        return;
    };
    let gbps = |ns: f64| stream_bytes / ns;
    println!("copy: {:.2} GB/s (yardstick)", gbps(copy));
    for name in [
        "frames_clean",
        "frames_corrupt_1pct",
        "packets_clean",
        "packets_corrupt_1pct",
    ] {
        if let Some(ns) = median_ns("imc_stream", name) {
            println!(
                "{name}: {:.2} GB/s = {:.3} of copy (target for clean: >= 1 GB/s, >= 0.1 of copy)",
                gbps(ns),
                copy / ns
            );
        }
    }
}

fn main() {
    let mut c = Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .configure_from_args();
    benches(&mut c);
    c.final_summary();
    // The stream size actually built (the first frame boundary past 64 MiB).
    let frames = log_frames();
    let mut total = 0usize;
    'outer: loop {
        for f in &frames {
            total += f.len();
            if total >= STREAM_SIZE {
                break 'outer;
            }
        }
    }
    summary(total as f64);
}
