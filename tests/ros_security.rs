//! DDS Security between RustDDS participants with a keystore made by
//! `imc_tool keystore` (only with `--features security`; loopback, a leased
//! domain), around a real bridge of lauv_sim in the bridge enclave:
//! the coordinator enclave's requests (topic and service) reach it and are
//! answered; a viewer reads telemetry but may not create a request writer or a
//! service client; a bridge enclave may not answer the coordinator's services;
//! a participant without certificates discovers nothing; Enforce without a
//! keystore fails at start-up; a request flood from an authorised operator is
//! bounded by the bridge's `max_in_flight` and leaves the running plan alone.
#![cfg(feature = "security")]
#![allow(clippy::unwrap_used)]

mod dds_domain;
mod ros_common;

use std::path::Path;
use std::time::Duration;

use imc_ros2::ros::RosType;
use imc_ros2::ros::creation;
use imc_ros2::ros::msg::*;
use imc_ros2::ros::participant::{DdsSettings, create_context_with};
use imc_ros2::ros::qos;
use imc_ros2::ros::security::SecurityEnv;
use imc_ros2::ros::security::keystore::{self, EnclaveRole};
use imc_ros2::ros::std_types::*;
use ros_common::*;
use ros2_client::{Context, Name, Node, ServiceMapping, ServiceTypeName};

const WAIT: Duration = Duration::from_secs(40);

/// One secured team at a time: two of them (nine secured participants and two
/// simulators) in parallel on a loaded machine made a run hang once in three.
static ONE_TEAM: tokio::sync::Mutex<()> = tokio::sync::Mutex::const_new(());

fn env(ks: &Path, enclave: Option<&str>) -> SecurityEnv {
    SecurityEnv {
        enable: Some("true".into()),
        strategy: Some("Enforce".into()),
        keystore: Some(ks.to_str().unwrap().into()),
        enclave_override: enclave.map(String::from),
    }
}

/// A keystore with a bridge, coordinator, operator and viewer enclave.
fn team_keystore(dir: &Path) -> std::path::PathBuf {
    let ks = dir.join("ks");
    keystore::create(&ks).unwrap();
    let (from, to) = ("2020-01-01T00:00:00", "2099-01-01T00:00:00");
    for (e, r) in [
        ("/t/bridge", EnclaveRole::Bridge),
        ("/t/coordinator", EnclaveRole::Coordinator),
        ("/t/operator", EnclaveRole::Operator),
        ("/t/viewer", EnclaveRole::Viewer),
    ] {
        keystore::add_enclave(&ks, e, r, from, to).unwrap();
    }
    ks
}

fn secured(domain: u16, ks: &Path, enclave: &str) -> Context {
    create_context_with(DdsSettings::localhost(domain), &env(ks, Some(enclave))).unwrap()
}

fn pc_client(
    node: &mut Node,
    service: &str,
) -> ros2_client::error::CreateResult<ros2_client::Client<PlanControlRequest, PlanControlResponse>>
{
    // Entities are created under the library's creation lock, as the product's
    // are (RustDDS 0.15.1 security deadlock, `imc_ros2::ros::creation`).
    creation::one_at_a_time(|| {
        node.create_client::<PlanControlRequest, PlanControlResponse>(
            ServiceMapping::Enhanced,
            &Name::parse(service).unwrap(),
            &ServiceTypeName::new("imc_ros_msgs", "PlanControl"),
            qos::service(),
            qos::service(),
        )
    })
}

fn request_writer(
    node: &mut Node,
    topic: &str,
) -> ros2_client::error::CreateResult<ros2_client::Publisher<PlanControl>> {
    creation::one_at_a_time(|| {
        let t = node
            .create_topic(
                &Name::parse(topic).unwrap(),
                PlanControl::type_name(),
                &qos::commands(),
            )
            .unwrap();
        node.create_publisher::<PlanControl>(&t, Some(qos::commands()))
    })
}

fn stamped(op: u8, request_id: u16, client: &str) -> PlanControl {
    plan_control_request(op, request_id, client)
}

fn goto(north_m: f64) -> Maneuver {
    let p = imc_ros2::geo::displace(
        imc_ros2::geo::Wgs84::from_degrees(START.0, START.1, 0.0),
        imc_ros2::geo::Ned::new(north_m, 0.0, 0.0),
    );
    Maneuver::goto(Goto {
        timeout: 1000,
        lat: p.lat,
        lon: p.lon,
        z: 0.0,
        z_units: Goto::Z_UNITS_DEPTH,
        speed: 1.0,
        speed_units: Goto::SPEED_UNITS_METERS_PS,
        roll: -1.0,
        pitch: -1.0,
        yaw: -1.0,
        custom: String::new(),
    })
}

async fn call(
    node: &Node,
    client: &ros2_client::Client<PlanControlRequest, PlanControlResponse>,
    req: PlanControlRequest,
) -> PlanControlResponse {
    tokio::time::timeout(WAIT, client.wait_for_service(node))
        .await
        .expect("service not discovered");
    // The server must have matched our reply reader too, or the reply is lost
    // (`ros_common::SERVICE_SETTLE`).
    tokio::time::sleep(SERVICE_SETTLE).await;
    tokio::time::timeout(WAIT, client.async_call_service(req))
        .await
        .expect("service call hung")
        .unwrap()
}

fn start_plan(plan_id: &str) -> PlanControlRequest {
    PlanControlRequest {
        op: PlanControl::OP_START,
        plan_id: plan_id.into(),
        maneuver: vec![goto(400.0)],
        ..Default::default()
    }
}

#[test]
fn enforce_without_a_keystore_fails_at_start_up() {
    let tmp = tempfile::tempdir().unwrap();
    let err = create_context_with(
        DdsSettings::localhost(dds_domain::lease()),
        &env(&tmp.path().join("none"), Some("/t/x")),
    )
    .err()
    .unwrap()
    .to_string();
    assert!(
        err.contains("Enforce") && err.contains("missing") && err.contains("cert.pem"),
        "{err}"
    );
}

/// Each enclave file corrupted in turn (garbage, then truncated to half): the
/// secured start-up (RustDDS parses the PEM, p7s and XML) fails with an error,
/// never a panic, and never runs unsecured.
#[test]
fn a_corrupted_enclave_file_fails_at_start_up() {
    let tmp = tempfile::tempdir().unwrap();
    let ks = team_keystore(tmp.path());
    let good = ks.join("enclaves/t/bridge");
    let d = dds_domain::lease();
    for (i, file) in imc_ros2::ros::security::ENCLAVE_FILES.iter().enumerate() {
        let original = std::fs::read(good.join(file)).unwrap();
        let bad: [Vec<u8>; 2] = [
            b"-----BEGIN CERTIFICATE-----\nnot base64 \x01\x02\n".to_vec(),
            original[..original.len() / 2].to_vec(),
        ];
        for (j, bytes) in bad.iter().enumerate() {
            let name = format!("c{i}_{j}");
            let dir = ks.join("enclaves/t").join(&name);
            std::fs::create_dir_all(&dir).unwrap();
            for f in imc_ros2::ros::security::ENCLAVE_FILES {
                std::fs::copy(good.join(f), dir.join(f)).unwrap();
            }
            std::fs::write(dir.join(file), bytes).unwrap();
            let r = create_context_with(
                DdsSettings::localhost(d),
                &env(&ks, Some(&format!("/t/{name}"))),
            );
            assert!(
                r.is_err(),
                "{file} corrupted ({j}): the participant started"
            );
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn only_authorised_enclaves_command_a_secured_bridge() {
    let _one = ONE_TEAM.lock().await;
    let tmp = tempfile::tempdir().unwrap();
    let ks = team_keystore(tmp.path());
    let d = dds_domain::lease();
    let sim = start_sim("lauv-sec-1").await;
    let _bridge = start_bridge_on(
        secured(d, &ks, "/t/bridge"),
        bridge_settings("lauv_s", sim.tcp_addr(), |_| {}),
    );
    let mut coord = Peer::on(secured(d, &ks, "/t/coordinator"));
    let mut viewer = Peer::on(secured(d, &ks, "/t/viewer"));
    let mut plain =
        Peer::on(create_context_with(DdsSettings::localhost(d), &SecurityEnv::default()).unwrap());

    // Telemetry: the viewer reads it, the participant without certificates not.
    let viewer_fix = viewer.collect::<NavSatFix>("/lauv_s/fix", qos::telemetry());
    let plain_fix = plain.collect::<NavSatFix>("/lauv_s/fix", qos::telemetry());
    viewer_fix
        .wait_for("the viewer reads the bridge's fix", WAIT, |_| true)
        .await;

    // The coordinator's service call is answered and executed.
    let pcs = coord.collect::<PlanControlState>("/lauv_s/imc/plan_control_state", qos::latched());
    let replies = coord.collect::<PlanControl>("/lauv_s/imc/plan_control_reply", qos::commands());
    pcs.wait_for("vehicle ready", WAIT, |s| {
        s.state == PlanControlState::STATE_READY
    })
    .await;
    let client = pc_client(&mut coord.node, "/lauv_s/plan_control").unwrap();
    let resp = call(&coord.node, &client, start_plan("sec")).await;
    assert!(resp.success, "{resp:?}");
    pcs.wait_for("plan executing", WAIT, |s| {
        s.state == PlanControlState::STATE_EXECUTING && s.plan_id == "sec"
    })
    .await;
    // The coordinator's topic request reaches the bridge and its reply comes back.
    let w = request_writer(&mut coord.node, "/lauv_s/imc/plan_control_request").unwrap();
    tokio::time::timeout(WAIT, w.wait_for_subscription(&coord.node))
        .await
        .expect("the bridge's request reader not matched");
    w.publish(stamped(PlanControl::OP_GET, 7, "coordinator"))
        .unwrap();
    replies
        .wait_for("the reply to the coordinator's topic request", WAIT, |r| {
            r.request_id == 7 && r.client == "coordinator" && r.r#type == PlanControl::TYPE_SUCCESS
        })
        .await;

    // The viewer may not make a request writer nor a service client (access
    // control refuses the DDS writer at creation), neither for a vehicle nor the team.
    assert!(request_writer(&mut viewer.node, "/lauv_s/imc/plan_control_request").is_err());
    assert!(pc_client(&mut viewer.node, "/lauv_s/plan_control").is_err());
    assert!(
        creation::one_at_a_time(|| viewer
            .node
            .create_client::<TriggerRequest, TriggerResponse>(
                ServiceMapping::Enhanced,
                &Name::parse("/formation/abort").unwrap(),
                &ServiceTypeName::new("std_srvs", "Trigger"),
                qos::service(),
                qos::service(),
            ))
        .is_err()
    );

    // A bridge enclave may serve a vehicle's plan_control but not answer the
    // coordinator's /formation/abort (its reply writer is refused).
    let mut rogue = Peer::on(secured(d, &ks, "/t/bridge"));
    let trigger_server = |n: &mut Node, s: &str| {
        creation::one_at_a_time(|| {
            n.create_server::<TriggerRequest, TriggerResponse>(
                ServiceMapping::Enhanced,
                &Name::parse(s).unwrap(),
                &ServiceTypeName::new("std_srvs", "Trigger"),
                qos::service(),
                qos::service(),
            )
            .map(|_| ())
        })
    };
    assert!(trigger_server(&mut rogue.node, "/lauv_x/stop_plan").is_ok());
    assert!(trigger_server(&mut rogue.node, "/formation/abort").is_err());
    assert!(trigger_server(&mut rogue.node, "/formation/start").is_err());

    // The participant without certificates: no telemetry, no service.
    let plain_client = pc_client(&mut plain.node, "/lauv_s/plan_control").unwrap();
    assert!(
        tokio::time::timeout(
            Duration::from_secs(3),
            plain_client.wait_for_service(&plain.node)
        )
        .await
        .is_err(),
        "a participant without certificates discovered the bridge's service"
    );
    assert_eq!(
        plain_fix.len(),
        0,
        "a participant without certificates read telemetry"
    );
    assert!(viewer_fix.len() > 1);
    sim.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn a_request_flood_is_bounded_and_the_running_plan_unharmed() {
    let _one = ONE_TEAM.lock().await;
    let tmp = tempfile::tempdir().unwrap();
    let ks = team_keystore(tmp.path());
    let d = dds_domain::lease();
    let sim = start_sim("lauv-sec-2").await;
    let _bridge = start_bridge_on(
        secured(d, &ks, "/t/bridge"),
        bridge_settings("lauv_f", sim.tcp_addr(), |b| b.max_in_flight = 2),
    );
    let mut coord = Peer::on(secured(d, &ks, "/t/coordinator"));
    let mut op = Peer::on(secured(d, &ks, "/t/operator"));
    let pcs = coord.collect::<PlanControlState>("/lauv_f/imc/plan_control_state", qos::latched());
    pcs.wait_for("vehicle ready", WAIT, |s| {
        s.state == PlanControlState::STATE_READY
    })
    .await;
    let client = pc_client(&mut coord.node, "/lauv_f/plan_control").unwrap();
    assert!(
        call(&coord.node, &client, start_plan("mission"))
            .await
            .success
    );
    pcs.wait_for("plan executing", WAIT, |s| {
        s.state == PlanControlState::STATE_EXECUTING && s.plan_id == "mission"
    })
    .await;

    // An authorised operator floods the request topic: 40 GETs at once.
    const N: u16 = 40;
    let replies = op.collect::<PlanControl>("/lauv_f/imc/plan_control_reply", qos::commands());
    let w = request_writer(&mut op.node, "/lauv_f/imc/plan_control_request").unwrap();
    tokio::time::timeout(WAIT, w.wait_for_subscription(&op.node))
        .await
        .expect("the bridge's request reader not matched");
    let guid = {
        let gid = ros2_client::Gid::from(w.guid());
        imc_ros2::ros::bridge::requests::guid_hex(&gid.as_bytes()[..16])
    };
    for id in 1..=N {
        w.publish(stamped(PlanControl::OP_GET, id, "flood"))
            .unwrap();
    }
    let finals = |rs: &[PlanControl]| -> Vec<PlanControl> {
        rs.iter()
            .filter(|r| r.client_guid == guid && r.r#type != PlanControl::TYPE_IN_PROGRESS)
            .cloned()
            .collect()
    };
    replies
        .wait_for("a final reply to every flood request", WAIT, |_| {
            finals(&replies.all()).len() >= N as usize
        })
        .await;
    let f = finals(&replies.all());
    let ids: std::collections::BTreeSet<u16> = f.iter().map(|r| r.request_id).collect();
    assert_eq!(ids.len(), N as usize, "one final reply per request");
    let refused: Vec<&PlanControl> = f
        .iter()
        .filter(|r| r.r#type == PlanControl::TYPE_FAILURE)
        .collect();
    assert!(!refused.is_empty(), "nothing refused beyond max_in_flight");
    for r in &refused {
        assert!(r.info.contains("requests already in flight"), "{}", r.info);
    }
    // Bounded: at most what the vehicle answered got through, the rest refused.
    assert!(f.len() - refused.len() < N as usize);

    // The coordinator's plan still runs and the bridge still serves it.
    tokio::time::sleep(Duration::from_secs(1)).await;
    let last = pcs.last().unwrap();
    assert!(
        last.state == PlanControlState::STATE_EXECUTING && last.plan_id == "mission",
        "{last:?}"
    );
    let resp = call(
        &coord.node,
        &client,
        PlanControlRequest {
            op: PlanControl::OP_GET,
            ..Default::default()
        },
    )
    .await;
    assert!(resp.success, "{resp:?}");
    sim.shutdown().await;
}

/// Two readers of one topic in one secured participant (as `imc_bridge` has one
/// `/formation/status` reader per vehicle node in its single participant), both
/// of one writer in another. Measured 2026-12-17: see docs/security.md
/// "Several readers"; run with `--ignored` to re-measure.
#[ignore = "RustDDS 0.15.1 under DDS Security: a second reader of the same writer in one participant (docs/security.md)"]
#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn two_readers_in_one_secured_participant_both_receive() {
    let _one = ONE_TEAM.lock().await;
    let tmp = tempfile::tempdir().unwrap();
    let ks = team_keystore(tmp.path());
    let d = dds_domain::lease();
    let mut coord = Peer::on(secured(d, &ks, "/t/coordinator"));
    let mut viewer = Peer::on(secured(d, &ks, "/t/viewer"));
    let first = viewer.collect::<StdString>("/t/status", qos::telemetry());
    let second = viewer.collect::<StdString>("/t/status", qos::telemetry());
    let w = coord.publisher::<StdString>("/t/status", qos::telemetry());
    tokio::time::timeout(WAIT, w.wait_for_subscription(&coord.node))
        .await
        .expect("viewer's reader not matched");
    let deadline = tokio::time::Instant::now() + Duration::from_secs(15);
    while tokio::time::Instant::now() < deadline && (first.len() == 0 || second.len() == 0) {
        w.publish(StdString { data: "s".into() }).unwrap();
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    eprintln!(
        "first reader: {} samples, second: {}",
        first.len(),
        second.len()
    );
    assert!(first.len() > 0 && second.len() > 0);
}
