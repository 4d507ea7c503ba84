//! Shared helpers of the `imc_tool` integration tests.
#![allow(dead_code, clippy::unwrap_used)]

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// The real DUNE log (gzip).
pub fn log_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/dune-lauv-simulator-plan/Data.lsf.gz")
}

/// Our own IMC.xml-format test definitions.
pub fn test_xml_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/test-imc.xml")
}

/// The decompressed bytes of the real log.
pub fn log_bytes() -> Vec<u8> {
    let mut bytes = Vec::new();
    flate2::read::MultiGzDecoder::new(std::fs::File::open(log_path()).unwrap())
        .read_to_end(&mut bytes)
        .unwrap();
    bytes
}

/// Runs `imc_tool args...` with `stdin` as standard input.
pub fn run(args: &[&str], stdin: &[u8]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_imc_tool"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut input = child.stdin.take().unwrap();
    let stdin = stdin.to_vec();
    // Feed stdin from a thread so a large output cannot dead-lock the pipes.
    let feeder = std::thread::spawn(move || {
        let _ = input.write_all(&stdin);
    });
    let output = child.wait_with_output().unwrap();
    feeder.join().unwrap();
    output
}

/// Runs `imc_tool` and requires success; returns standard output.
pub fn run_ok(args: &[&str], stdin: &[u8]) -> Vec<u8> {
    let output = run(args, stdin);
    assert!(
        output.status.success(),
        "imc_tool {args:?} failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    output.stdout
}

/// The JSON objects of JSON Lines output.
pub fn json_lines(stdout: &[u8]) -> Vec<serde_json::Value> {
    std::str::from_utf8(stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// The frames of a raw byte stream, split with the library's decoder.
pub fn frames_of(bytes: &[u8]) -> Vec<Vec<u8>> {
    let mut decoder = imc_ros2::imc::StreamDecoder::new();
    decoder.push(bytes);
    decoder.finish();
    let mut frames = Vec::new();
    while let Some(frame) = decoder.next_frame() {
        frames.push(frame.bytes.to_vec());
    }
    frames
}
