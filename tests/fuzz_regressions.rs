//! Inputs for the fuzz entry points that once crashed, or that stress a limit (huge
//! length fields, deep nesting, oversize plaintext): each file under
//! tests/fixtures/fuzz/TARGET/ must go through its target without a panic.
#![allow(clippy::unwrap_used)]

use std::path::Path;

use imc_ros2_dev::fuzzing;

fn run_all(target: &str, f: fn(&[u8])) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/fuzz")
        .join(target);
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let data = std::fs::read(&path).unwrap();
        // A panic fails the test and names the file.
        eprintln!("{target}: {}", path.display());
        f(&data);
        n += 1;
    }
    assert!(n > 0, "no fixtures in {}", dir.display());
}

#[test]
fn stream_decoder_inputs() {
    run_all("stream_decoder", fuzzing::stream_decoder);
}

#[test]
fn json_line_inputs() {
    run_all("json_line", fuzzing::json_line);
}

#[test]
fn mission_yaml_inputs() {
    run_all("mission_yaml", fuzzing::mission_yaml);
}

#[test]
fn fence_config_inputs() {
    run_all("fence_config", fuzzing::fence_config);
}

#[test]
fn ros_request_inputs() {
    run_all("ros_request", fuzzing::ros_request);
}
