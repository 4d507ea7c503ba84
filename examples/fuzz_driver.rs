//! In-tree random-input driver for the fuzz entry points in `imc_ros2_dev::fuzzing`, for
//! machines without cargo-fuzz: for each target, for SECONDS, feeds seeded random bytes
//! and mutations (bit flips, byte edits, truncation, splices) of valid seed inputs, and
//! reports executions per second. A panic is caught, its input written to
//! `target/fuzz-crashes/TARGET-N.bin`, and the exit status is 1.
//!
//! `cargo run --release --example fuzz_driver -- [SECONDS_PER_TARGET] [SEED]`

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use imc_ros2::imc::json::Catalogue;
use imc_ros2::imc::{EstimatedState, Header, Heartbeat, Packet, StreamDecoder};
use imc_ros2_dev::fuzzing;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

type Target = fn(&[u8]);

fn frames() -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    if let Ok(b) = Packet::new(Header::default(), Heartbeat {}).to_bytes() {
        out.push(b);
    }
    if let Ok(b) = Packet::new(Header::default(), EstimatedState::default()).to_bytes() {
        out.push(b);
    }
    out
}

fn json_lines() -> Vec<Vec<u8>> {
    let catalogue = Catalogue::new(None);
    let mut out = Vec::new();
    for frame in frames() {
        let mut decoder = StreamDecoder::new();
        decoder.push(&frame);
        while let Some(f) = decoder.next_frame() {
            let mut line = Vec::new();
            catalogue.write_json(&catalogue.decode(f), &mut line);
            out.push(line);
        }
    }
    out
}

fn missions() -> Vec<Vec<u8>> {
    files_in(&Path::new(env!("CARGO_MANIFEST_DIR")).join("config/missions"))
}

fn fences() -> Vec<Vec<u8>> {
    fixtures("fence_config")
}

fn keystore_inputs() -> Vec<Vec<u8>> {
    fixtures("keystore_inputs")
}

fn fixtures(target: &str) -> Vec<Vec<u8>> {
    files_in(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures/fuzz")
            .join(target),
    )
}

/// The bytes of every file in `dir` (none when it is missing: a seed corpus is optional).
fn files_in(dir: &Path) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            if let Ok(b) = std::fs::read(e.path()) {
                out.push(b);
            }
        }
    }
    out
}

fn ros_requests() -> Vec<Vec<u8>> {
    let pc = imc_ros2::ros::msg::PlanControl::default();
    imc_ros2::ros::cdr::to_cdr_bytes(&pc).into_iter().collect()
}

fn mutate(rng: &mut StdRng, seeds: &[Vec<u8>]) -> Vec<u8> {
    if seeds.is_empty() || rng.gen_bool(0.1) {
        let len = rng.gen_range(0..512);
        return (0..len).map(|_| rng.r#gen()).collect();
    }
    let mut data = seeds[rng.gen_range(0..seeds.len())].clone();
    for _ in 0..rng.gen_range(1..8) {
        let len = data.len();
        match rng.gen_range(0..6) {
            0 if len > 0 => {
                let i = rng.gen_range(0..len);
                data[i] ^= 1 << rng.gen_range(0..8);
            }
            1 if len > 0 => {
                let i = rng.gen_range(0..len);
                data[i] = rng.r#gen();
            }
            2 => {
                let i = rng.gen_range(0..=len);
                data.insert(i, rng.r#gen());
            }
            3 if len > 0 => {
                data.remove(rng.gen_range(0..len));
            }
            4 => data.truncate(rng.gen_range(0..=len)),
            _ => {
                let other = &seeds[rng.gen_range(0..seeds.len())];
                let at = rng.gen_range(0..=len);
                let from = rng.gen_range(0..=other.len());
                data.splice(at..at, other[from..].iter().copied());
            }
        }
    }
    data
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let seconds: f64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10.0);
    let seed: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let targets: [(&str, Target, Vec<Vec<u8>>); 6] = [
        ("stream_decoder", fuzzing::stream_decoder, frames()),
        ("json_line", fuzzing::json_line, json_lines()),
        ("mission_yaml", fuzzing::mission_yaml, missions()),
        ("ros_request", fuzzing::ros_request, ros_requests()),
        ("fence_config", fuzzing::fence_config, fences()),
        (
            "keystore_inputs",
            fuzzing::keystore_inputs,
            keystore_inputs(),
        ),
    ];
    // Panics are reported by us, with the input saved; the default hook's message stays.
    let crash_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fuzz-crashes");
    let mut crashes = 0u64;
    for (name, target, seeds) in targets {
        let mut rng = StdRng::seed_from_u64(seed);
        let start = Instant::now();
        let budget = Duration::from_secs_f64(seconds.max(0.0));
        let mut execs = 0u64;
        // Every seed as is first: a valid input must not crash either.
        let mut queue: Vec<Vec<u8>> = seeds.clone();
        while start.elapsed() < budget {
            let input = queue.pop().unwrap_or_else(|| mutate(&mut rng, &seeds));
            execs += 1;
            if catch_unwind(AssertUnwindSafe(|| target(&input))).is_err() {
                crashes += 1;
                let _ = std::fs::create_dir_all(&crash_dir);
                let path = crash_dir.join(format!("{name}-{crashes}.bin"));
                let _ = std::fs::write(&path, &input);
                eprintln!("{name}: CRASH, input saved to {}", path.display());
            }
        }
        let secs = start.elapsed().as_secs_f64();
        println!(
            "{name}: {execs} execs in {secs:.1} s ({:.0} execs/s), {} seed inputs",
            execs as f64 / secs.max(1e-9),
            seeds.len()
        );
    }
    println!("crashes: {crashes}");
    if crashes > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
