//! The `lauv_sim` binary: bad flags are refused with a reason; a running simulator
//! prints its addresses and its traffic is visible to a plain TCP client.
#![allow(clippy::unwrap_used)]

use std::io::{BufRead, BufReader, Read};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use imc_ros2::imc::{Message, StreamDecoder};

const BIN: &str = env!("CARGO_BIN_EXE_lauv_sim");

#[test]
fn bad_flags_and_files_are_refused_with_a_reason() {
    let out = Command::new(BIN)
        .args(["--imc-id", "0xZZ"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("not an IMC address"));
    let out = Command::new(BIN)
        .args(["--lat", "123", "--tcp-port", "0", "--udp-port", "0"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("latitude"));
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.yaml");
    std::fs::write(
        &bad,
        "vehicles:\n  - name: a\n    imc_id: 1\n    lat_deg: 41\n    lon_deg: -8\n    wings: 2\n",
    )
    .unwrap();
    let out = Command::new(BIN).arg("--team").arg(&bad).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown field"));
}

#[test]
fn running_simulator_is_visible_over_tcp() {
    let mut child = Command::new(BIN)
        .args([
            "--name",
            "lauv-cli",
            "--imc-id",
            "0x00D7",
            "--tcp-port",
            "0",
            "--udp-port",
            "0",
            "--discovery-port",
            "0",
            "--boot-time",
            "0.2",
        ])
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    // "lauv-cli (IMC 0x00D7): tcp://127.0.0.1:PORT  udp: ..."
    let addr = line
        .split("tcp://")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .unwrap()
        .to_string();
    assert!(addr.starts_with("127.0.0.1:"), "{line}");
    let mut s = std::net::TcpStream::connect(&addr).unwrap();
    s.set_read_timeout(Some(Duration::from_millis(200)))
        .unwrap();
    let mut dec = StreamDecoder::new();
    let mut buf = [0u8; 4096];
    let mut es = 0;
    let end = Instant::now() + Duration::from_secs(3);
    while Instant::now() < end && es < 10 {
        if let Ok(n) = s.read(&mut buf) {
            dec.push(&buf[..n]);
        }
        while let Some(p) = dec.next_packet() {
            let p = p.unwrap();
            assert_eq!(p.header.src, 0x00D7);
            if matches!(p.message, Message::EstimatedState(_)) {
                es += 1;
            }
        }
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(es >= 10, "only {es} EstimatedState from the binary");
}
