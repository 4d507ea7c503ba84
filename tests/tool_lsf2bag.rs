//! `imc_tool lsf2bag` on the real DUNE log: the bag holds what the bridge
//! would have published (counts from the log itself, values from the bridge's
//! conversions), and two independent Python readers decode it when available.
#![allow(clippy::unwrap_used)]

mod bag_common;
mod tool_support;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use imc_ros2::bag::BagReader;
use imc_ros2::geo;
use imc_ros2::imc::{self, lsf::LsfReader};

/// Messages of the vehicle in the log, by IMC name, and its first EstimatedState.
fn log_facts() -> (u16, BTreeMap<&'static str, u64>, imc::Packet) {
    let packets: Vec<imc::Packet> = LsfReader::open(tool_support::log_path())
        .unwrap()
        .filter_map(Result::ok)
        .collect();
    let first_state = packets
        .iter()
        .find(|p| matches!(p.message, imc::Message::EstimatedState(_)))
        .unwrap()
        .clone();
    let vehicle = first_state.header.src;
    let mut counts = BTreeMap::new();
    for p in packets.iter().filter(|p| p.header.src == vehicle) {
        let key = match &p.message {
            imc::Message::EstimatedState(_) => "EstimatedState",
            imc::Message::VehicleState(_) => "VehicleState",
            imc::Message::PlanControlState(_) => "PlanControlState",
            imc::Message::PlanControl(pc) if pc.r#type != imc::PlanControlType::REQUEST => {
                "PlanControlReply"
            }
            _ => "other",
        };
        *counts.entry(key).or_insert(0) += 1;
    }
    *counts.entry("all").or_insert(0) =
        packets.iter().filter(|p| p.header.src == vehicle).count() as u64;
    (vehicle, counts, first_state)
}

fn convert(extra: &[&str]) -> (tempfile::TempDir, PathBuf, String) {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("bag");
    let log_dir = tool_support::log_path().parent().unwrap().to_path_buf();
    let mut args = vec![
        "lsf2bag",
        log_dir.to_str().unwrap(),
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    let o = tool_support::run(&args, b"");
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{stderr}");
    (tmp, out, stderr)
}

fn topic_counts(bag: &Path) -> BTreeMap<String, u64> {
    let r = BagReader::open(bag).unwrap();
    let meta = r.metadata.unwrap().rosbag2_bagfile_information;
    meta.topics_with_message_count
        .iter()
        .map(|t| (t.topic_metadata.name.clone(), t.message_count))
        .collect()
}

#[test]
fn the_real_log_becomes_the_bridge_topics() {
    let (_vehicle, want, first) = log_facts();
    // The fixture: DUNE's lauv-simulator-1 running a plan.
    assert_eq!(want["EstimatedState"], 900);
    let (_tmp, bag, stderr) = convert(&[]);
    assert!(stderr.contains("-> /lauv_simulator_1"), "{stderr}");
    let counts = topic_counts(&bag);
    let ns = "/lauv_simulator_1";
    let got = |t: &str| counts.get(&format!("{ns}/{t}")).copied().unwrap_or(0);
    assert_eq!(got("imc/estimated_state"), want["EstimatedState"]);
    assert_eq!(got("fix"), want["EstimatedState"]);
    assert_eq!(got("odom"), want["EstimatedState"]);
    assert_eq!(got("imc/vehicle_state"), want["VehicleState"]);
    assert_eq!(got("imc/plan_control_state"), want["PlanControlState"]);
    assert_eq!(got("imc/plan_control_reply"), want["PlanControlReply"]);
    assert!(want["PlanControlReply"] > 0);
    assert_eq!(counts.len(), 6, "{counts:?}");

    // Values: the first fix is DUNE's displace of the first EstimatedState,
    // received (and stamped) at its IMC time.
    let imc::Message::EstimatedState(es) = &first.message else {
        unreachable!()
    };
    let abs = geo::displace(
        geo::Wgs84::new(es.lat, es.lon, f64::from(es.height)),
        geo::Ned::new(f64::from(es.x), f64::from(es.y), f64::from(es.z)),
    );
    let msgs = BagReader::open(&bag).unwrap().decoded_messages().unwrap();
    let fix = msgs
        .iter()
        .find(|m| m.topic == format!("{ns}/fix"))
        .unwrap();
    assert_eq!(fix.type_name, "sensor_msgs/msg/NavSatFix");
    assert_eq!(
        fix.value.path("latitude").unwrap().as_f64(),
        Some(abs.lat_deg())
    );
    assert_eq!(
        fix.value.path("longitude").unwrap().as_f64(),
        Some(abs.lon_deg())
    );
    let stamp = (first.header.timestamp * 1e9).round() as u64;
    assert_eq!(fix.log_time_ns, stamp);
    let header_stamp = fix.value.stamp_ns("header.stamp").unwrap();
    assert!(
        (header_stamp - i128::from(stamp)).abs() < 1_000,
        "{header_stamp} vs {stamp}"
    );
    assert_eq!(
        fix.value.path("header.frame_id").unwrap().as_str(),
        Some("lauv_simulator_1/base_link")
    );
    // Honest fix: DUNE sends NavigationUncertainty with every EstimatedState and
    // a valid GpsFix each second at the surface, so the last fix has a known
    // diagonal covariance (east = the IMC y variance) and claims a GNSS fix.
    let last = msgs
        .iter()
        .rev()
        .find(|m| m.topic == format!("{ns}/fix"))
        .unwrap();
    assert_eq!(
        last.value
            .path("position_covariance_type")
            .and_then(|v| v.as_f64()),
        Some(2.0),
        "{:?}",
        last.value
    );
    let east_var = last
        .value
        .path("position_covariance")
        .and_then(|v| v.as_array())
        .and_then(|a| a.first())
        .and_then(|v| v.as_f64())
        .unwrap();
    assert!(east_var > 0.0 && east_var < 1.0, "{east_var}");
    assert_eq!(
        last.value.path("status.status").and_then(|v| v.as_f64()),
        Some(0.0),
        "STATUS_FIX"
    );
    // Receive times never go backwards within a topic (the log is in order).
    let times: Vec<u64> = msgs
        .iter()
        .filter(|m| m.topic == format!("{ns}/imc/estimated_state"))
        .map(|m| m.log_time_ns)
        .collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]));
}

#[test]
fn raw_and_vehicle_name_options() {
    let (_vehicle, want, _) = log_facts();
    let (_tmp, bag, _) = convert(&["--raw", "--vehicle", "auv_a"]);
    let counts = topic_counts(&bag);
    assert_eq!(counts.get("/auv_a/imc/raw").copied(), Some(want["all"]));
    assert_eq!(
        counts.get("/auv_a/imc/estimated_state").copied(),
        Some(want["EstimatedState"])
    );
}

#[test]
fn bad_input_is_a_clear_error_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("bag");
    let log = tool_support::log_path();
    let o = tool_support::run(
        &[
            "lsf2bag",
            log.to_str().unwrap(),
            out.to_str().unwrap(),
            "--vehicle",
            "1-bad",
        ],
        b"",
    );
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a ROS name"));
    assert!(!out.exists());
    let o = tool_support::run(
        &[
            "lsf2bag",
            tmp.path().to_str().unwrap(),
            out.to_str().unwrap(),
        ],
        b"",
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("no Data.lsf.gz or Data.lsf"));
    assert!(!out.exists());
    // An existing bag is never overwritten.
    std::fs::create_dir(&out).unwrap();
    let o = tool_support::run(
        &["lsf2bag", log.to_str().unwrap(), out.to_str().unwrap()],
        b"",
    );
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("exists already"));
}

#[test]
fn python_readers_decode_the_converted_log() {
    let (_tmp, bag, _) = convert(&[]);
    // Skips (printed) without the readers, except under CI=true where it fails.
    let Some(stdout) = bag_common::python_check(&bag) else {
        return;
    };
    let total: u64 = topic_counts(&bag).values().sum();
    assert!(
        stdout.contains(&format!("ok: {total} messages on 6 topics")),
        "{stdout}"
    );
}
