//! `imc_tool decode` on the real DUNE log: packet count, typed fields, lossless
//! round trip through `encode`, summary lines, input detection, `| head`.
#![allow(clippy::unwrap_used)]

mod tool_support;

use std::io::Read;
use std::process::{Command, Stdio};

use serde_json::Value;
use tool_support::*;

fn count(lines: &[Value], msg: &str) -> usize {
    lines.iter().filter(|l| l["msg"] == msg).count()
}

#[test]
fn whole_log_decodes_with_typed_fields_and_round_trips() {
    let log = log_path();
    let stdout = run_ok(&["decode", "-q", log.to_str().unwrap()], b"");
    let lines = json_lines(&stdout);
    assert_eq!(lines.len(), 60_730);
    assert_eq!(count(&lines, "EstimatedState"), 900);
    assert_eq!(count(&lines, "VehicleState"), 130);
    assert_eq!(count(&lines, "PlanControlState"), 131);
    assert_eq!(count(&lines, "PlanControl"), 3);
    assert_eq!(count(&lines, "Heartbeat"), 89);
    assert_eq!(count(&lines, "Announce"), 10);
    for line in &lines {
        let obj = line.as_object().unwrap();
        for key in ["timestamp", "src", "src_ent", "dst", "dst_ent", "id"] {
            assert!(obj[key].is_number(), "{key} in {line}");
        }
        if line["msg"].is_null() {
            assert!(obj["payload"].is_string());
            assert!(!obj.contains_key("decode_error"), "{line}");
        } else {
            assert!(obj["fields"].is_object());
        }
    }

    // EstimatedState: lat/lon near APDL (41.185 N, 8.706 W), in radians.
    let state = lines.iter().find(|l| l["msg"] == "EstimatedState").unwrap();
    assert_eq!(state["id"], 350);
    assert_eq!(state["src"], 0xD1);
    let lat = state["fields"]["lat"].as_f64().unwrap().to_degrees();
    let lon = state["fields"]["lon"].as_f64().unwrap().to_degrees();
    assert!(
        (lat - 41.185).abs() < 0.01 && (lon + 8.706).abs() < 0.01,
        "{lat} {lon}"
    );
    assert_eq!(state["fields"].as_object().unwrap().len(), 20);

    // The plan: a PlanSpecification with two Gotos (nested messages and lists).
    let spec = lines
        .iter()
        .find(|l| l["msg"] == "PlanSpecification")
        .unwrap();
    let maneuvers = spec["fields"]["maneuvers"].as_array().unwrap();
    assert_eq!(maneuvers.len(), 2);
    for m in maneuvers {
        assert_eq!(m["msg"], "PlanManeuver");
        let goto = &m["fields"]["data"];
        assert_eq!(goto["msg"], "Goto");
        assert!((goto["fields"]["lat"].as_f64().unwrap().to_degrees() - 41.185).abs() < 0.01);
        assert_eq!(goto["fields"]["speed"], 1.2);
        assert_eq!(goto["fields"]["z_units"], "DEPTH", "enum by name: {goto}");
    }
    assert_eq!(
        spec["fields"]["start_man_id"],
        maneuvers[0]["fields"]["maneuver_id"]
    );
    // The PlanControl replies carry a nested PlanStatistics; the STOP request a null arg.
    let replies: Vec<_> = lines
        .iter()
        .filter(|l| l["msg"] == "PlanControl" && l["fields"]["type"] == "SUCCESS")
        .collect();
    assert_eq!(replies.len(), 2);
    for reply in replies {
        assert_eq!(reply["fields"]["arg"]["msg"], "PlanStatistics");
        assert_eq!(reply["fields"]["arg"]["fields"]["plan_id"], "probe_plan");
    }
    let stop = lines
        .iter()
        .find(|l| l["msg"] == "PlanControl" && l["fields"]["type"] == "REQUEST")
        .unwrap();
    assert_eq!(stop["fields"]["op"], "STOP");
    assert!(stop["fields"]["arg"].is_null());
    // PlanControlState enum names.
    assert!(
        lines
            .iter()
            .any(|l| l["msg"] == "PlanControlState" && l["fields"]["state"] == "EXECUTING")
    );

    // encode(decode(log)) == log, byte for byte.
    let encoded = run_ok(&["encode"], &stdout);
    let original = log_bytes();
    assert_eq!(encoded.len(), original.len());
    assert!(encoded == original, "re-encoded log differs");
}

#[test]
fn gzip_is_detected_by_content_and_stdin_works() {
    let original = log_bytes();
    let frames = frames_of(&original);
    let piece: Vec<u8> = frames.iter().take(500).flatten().copied().collect();
    let dir = tempfile::tempdir().unwrap();
    // Plain frames under a .gz name, gzip under a plain name.
    let plain = dir.path().join("plain.lsf.gz");
    std::fs::write(&plain, &piece).unwrap();
    let gz = dir.path().join("Data.bin");
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    std::io::Write::write_all(&mut enc, &piece).unwrap();
    std::fs::write(&gz, enc.finish().unwrap()).unwrap();
    let a = run_ok(&["decode", "-q", plain.to_str().unwrap()], b"");
    let b = run_ok(&["decode", "-q", gz.to_str().unwrap()], b"");
    let c = run_ok(&["decode", "-q", "-"], &piece);
    assert_eq!(json_lines(&a).len(), 500);
    assert_eq!(a, b);
    assert_eq!(a, c);
}

#[test]
fn summary_has_one_line_per_packet() {
    let piece: Vec<u8> = frames_of(&log_bytes())
        .into_iter()
        .take(2000)
        .flatten()
        .collect();
    let output = run(&["decode", "--summary"], &piece);
    assert!(output.status.success());
    let text = String::from_utf8(output.stdout).unwrap();
    assert_eq!(text.lines().count(), 2000);
    let state = text
        .lines()
        .find(|l| l.contains("EstimatedState(350)"))
        .unwrap();
    assert!(state.contains("00D1/"), "{state}");
    assert!(state.contains(" lat=0.71"), "{state}");
    assert!(text.lines().all(|l| l.len() <= 160));
    let tally = String::from_utf8(output.stderr).unwrap();
    assert!(tally.contains("2000 packets"), "{tally}");
    assert!(tally.contains("0 resync bytes"), "{tally}");
}

#[test]
fn garbage_between_frames_is_skipped_and_counted() {
    let frames = frames_of(&log_bytes());
    let mut input = b"junk".to_vec();
    input.extend_from_slice(&frames[0]);
    input.extend_from_slice(&[0x54, 0xFE, 1, 2, 3]);
    input.extend_from_slice(&frames[1]);
    let output = run(&["decode"], &input);
    assert!(output.status.success());
    assert_eq!(json_lines(&output.stdout).len(), 2);
    let tally = String::from_utf8(output.stderr).unwrap();
    assert!(tally.contains("9 resync bytes"), "{tally}");
}

#[test]
fn closed_pipe_stops_quietly() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_imc_tool"))
        .args(["decode", "-q", log_path().to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let mut first = [0u8; 100];
    stdout.read_exact(&mut first).unwrap();
    drop(stdout);
    let output = child.wait_with_output().unwrap();
    assert!(output.status.success(), "{:?}", output.status);
    assert!(
        output.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}
