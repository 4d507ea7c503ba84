//! imc_bridge against lauv_sim, seen by a Rust ROS peer (all on loopback, each test
//! on its own DDS domain): telemetry values equal what the simulator sent, plans
//! through the service are executed, invalid requests never reach the vehicle,
//! link loss shows on `link` and `/diagnostics`, the coordinator watchdog parks.
#![allow(clippy::unwrap_used)]

mod dds_domain;
mod ros_common;

use std::time::Duration;

use imc_ros2::geo::{self, Ned, Wgs84};
use imc_ros2::imc::{self, Message};
use imc_ros2::ros::msg::*;
use imc_ros2::ros::qos;
use imc_ros2::ros::std_types::*;
use imc_ros2::sim::faults::SimFault;
use ros_common::*;

const WAIT: Duration = Duration::from_secs(20);

fn metres_between(a: (f64, f64), b: (f64, f64)) -> f64 {
    let d = geo::displacement(
        Wgs84::from_degrees(a.0, a.1, 0.0),
        Wgs84::from_degrees(b.0, b.1, 0.0),
    );
    d.north.hypot(d.east)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn telemetry_on_every_topic_equals_what_the_simulator_sent() {
    let d = domain();
    let sim = start_sim("lauv-sim-1").await;
    let tap = Tap::connect(sim.tcp_addr()).await;
    let _bridge = start_bridge(
        d,
        bridge_settings("lauv_1", sim.tcp_addr(), |b| b.publish_raw = true),
    );
    let mut peer = Peer::new(d);
    let es = peer.collect::<EstimatedState>("/lauv_1/imc/estimated_state", qos::telemetry());
    let raw = peer.collect::<ImcRaw>("/lauv_1/imc/raw", qos::telemetry());
    let fix = peer.collect::<NavSatFix>("/lauv_1/fix", qos::telemetry());
    let odom = peer.collect::<Odometry>("/lauv_1/odom", qos::telemetry());

    es.wait_for("20 EstimatedState", WAIT, |_| es.len() >= 20)
        .await;
    // Latched topics: a subscriber that joins late still gets the current value.
    let vs = peer.collect::<VehicleState>("/lauv_1/imc/vehicle_state", qos::latched());
    let pcs = peer.collect::<PlanControlState>("/lauv_1/imc/plan_control_state", qos::latched());
    let link = peer.collect::<LinkState>("/lauv_1/link", qos::latched());

    // The standard types come with every sample, best effort like it: wait for
    // most of them, then check those that arrived (a sample lost on a loaded
    // machine is not a wrong one).
    fix.wait_for("15 NavSatFix", WAIT, |_| fix.len() >= 15)
        .await;
    odom.wait_for("15 Odometry", WAIT, |_| odom.len() >= 15)
        .await;
    let sent = tap.packets();
    let (fixes, odoms) = (fix.all(), odom.all());
    let mut matched = 0;
    let (mut with_fix, mut with_odom) = (0, 0);
    for m in es.all() {
        let Some(pkt) = sent.iter().find(|p| {
            matches!(p.message, Message::EstimatedState(_))
                && Time::from_secs_f64(p.header.timestamp) == m.header.stamp
        }) else {
            continue;
        };
        let Message::EstimatedState(s) = &pkt.message else {
            unreachable!()
        };
        assert_eq!(pkt.header.src, SIM_ID);
        assert_eq!(m.header.frame_id, "lauv_1/ned");
        assert_eq!((m.lat, m.lon, m.height), (s.lat, s.lon, s.height));
        assert_eq!(
            (m.x, m.y, m.z, m.phi, m.theta, m.psi),
            (s.x, s.y, s.z, s.phi, s.theta, s.psi)
        );
        assert_eq!(
            (m.u, m.v, m.w, m.vx, m.vy, m.vz),
            (s.u, s.v, s.w, s.vx, s.vy, s.vz)
        );
        assert_eq!(
            (m.p, m.q, m.r, m.depth, m.alt),
            (s.p, s.q, s.r, s.depth, s.alt)
        );
        // Position to the millimetre against DUNE's displace of the sent values.
        let want = geo::displace(
            Wgs84::new(s.lat, s.lon, f64::from(s.height)),
            Ned::new(f64::from(s.x), f64::from(s.y), f64::from(s.z)),
        );
        assert!(metres_between((m.latitude, m.longitude), (want.lat_deg(), want.lon_deg())) < 1e-3);
        assert!((m.absolute_height - want.height).abs() < 1e-3);
        matched += 1;
        // The standard types of the same sample.
        if let Some(f) = fixes.iter().find(|f| f.header.stamp == m.header.stamp) {
            assert!(
                metres_between((f.latitude, f.longitude), (want.lat_deg(), want.lon_deg())) < 1e-3
            );
            assert!((f.altitude - want.height).abs() < 1e-3);
            assert_eq!(f.header.frame_id, "lauv_1/base_link");
            with_fix += 1;
        }
        if let Some(o) = odoms.iter().find(|o| o.header.stamp == m.header.stamp) {
            assert_eq!(
                (o.header.frame_id.as_str(), o.child_frame_id.as_str()),
                ("lauv_1/odom", "lauv_1/base_link")
            );
            let q = imc_ros2::ros::imc_mirror::enu_quaternion_from_ned_euler(
                f64::from(s.phi),
                f64::from(s.theta),
                f64::from(s.psi),
            );
            assert_eq!(o.pose.pose.orientation, q);
            assert_eq!(o.twist.twist.linear.x, f64::from(s.u));
            with_odom += 1;
        }
    }
    assert!(
        matched >= 15,
        "only {matched} EstimatedState matched a sent packet"
    );
    assert!(
        with_fix >= 10 && with_odom >= 10,
        "of {matched} samples only {with_fix} had their NavSatFix and {with_odom} their Odometry"
    );

    // imc/raw: header fields and payload bytes of the very frames sent.
    let mut raw_matched = 0;
    for r in raw.all() {
        let Some(pkt) = sent
            .iter()
            .find(|p| p.header.timestamp == r.timestamp && p.message.id() == r.mgid)
        else {
            continue;
        };
        let mut payload = Vec::new();
        pkt.message.encode_payload(&mut payload).unwrap();
        assert_eq!(r.payload, payload);
        assert_eq!(
            (r.src, r.src_ent, r.dst, r.dst_ent),
            (
                pkt.header.src,
                pkt.header.src_ent,
                pkt.header.dst,
                pkt.header.dst_ent
            )
        );
        assert_eq!(r.header.stamp, Time::from_secs_f64(pkt.header.timestamp));
        raw_matched += 1;
    }
    assert!(raw_matched >= 15, "only {raw_matched} raw frames matched");

    let v = vs.wait_for("latched VehicleState", WAIT, |_| true).await;
    let sent_vs: Vec<_> = sent
        .iter()
        .filter_map(|p| match &p.message {
            Message::VehicleState(s) => Some((Time::from_secs_f64(p.header.timestamp), s.clone())),
            _ => None,
        })
        .collect();
    let tap_again = tap.packets();
    let (_, s) = tap_again
        .iter()
        .filter_map(|p| match &p.message {
            Message::VehicleState(s)
                if Time::from_secs_f64(p.header.timestamp) == v.header.stamp =>
            {
                Some((p.header.timestamp, s))
            }
            _ => None,
        })
        .next()
        .expect("latched VehicleState was sent by the simulator");
    assert!(!sent_vs.is_empty());
    assert_eq!(v.op_mode, u8::from(s.op_mode));
    assert_eq!(
        (v.maneuver_type, v.maneuver_eta, v.error_count),
        (s.maneuver_type, s.maneuver_eta, s.error_count)
    );
    assert_eq!(v.control_loops, u32::from(s.control_loops));

    let p = pcs
        .wait_for("latched PlanControlState", WAIT, |_| true)
        .await;
    let (_, s) = tap
        .packets()
        .iter()
        .filter_map(|pk| match &pk.message {
            Message::PlanControlState(s)
                if Time::from_secs_f64(pk.header.timestamp) == p.header.stamp =>
            {
                Some((pk.header.timestamp, s.clone()))
            }
            _ => None,
        })
        .next()
        .expect("latched PlanControlState was sent by the simulator");
    assert_eq!(p.state, u8::from(s.state));
    assert_eq!(
        (p.plan_id.as_str(), p.man_type, p.plan_eta),
        (&*s.plan_id.to_string_lossy(), s.man_type, s.plan_eta)
    );

    let l = link.wait_for("latched link up", WAIT, |l| l.up).await;
    assert!(l.connected);
    assert_eq!(
        (l.vehicle.as_str(), l.vehicle_imc_id, l.bridge_imc_id),
        ("lauv_1", SIM_ID, BRIDGE_ID)
    );
    // The name comes with the vehicle's Announce (every 10 s).
    let named = link
        .wait_for("vehicle name learnt", WAIT, |l| !l.vehicle_name.is_empty())
        .await;
    assert_eq!(named.vehicle_name, "lauv-sim-1");
    assert!(l.rx_packets > 0 && l.last_rx_age >= 0.0 && l.last_rx_age < 3.0);
    assert!(l.url.starts_with("tcp://127.0.0.1:"));
    sim.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn a_plan_sent_through_the_service_is_executed_and_stopped() {
    let d = domain();
    let sim = start_sim("lauv-sim-2").await;
    let _bridge = start_bridge(d, bridge_settings("lauv_2", sim.tcp_addr(), |_| {}));
    let mut peer = Peer::new(d);
    let pcs = peer.collect::<PlanControlState>("/lauv_2/imc/plan_control_state", qos::latched());
    let replies = peer.collect::<PlanControl>("/lauv_2/imc/plan_control_reply", qos::commands());
    let client = pc_client(&mut peer, "lauv_2");
    pcs.wait_for("vehicle ready", WAIT, |s| {
        s.state == PlanControlState::STATE_READY
    })
    .await;

    let spec = two_maneuver_plan(
        "square",
        goto_near_start(200.0, 0.0, 1.5),
        goto_near_start(200.0, 200.0, 1.5),
    );
    let resp = call(
        &peer,
        &client,
        PlanControlRequest {
            op: PlanControl::OP_START,
            plan_id: "square".into(),
            plan_specification: vec![spec],
            ..Default::default()
        },
    )
    .await;
    assert!(resp.success, "{resp:?}");
    assert_eq!(
        (resp.error, resp.r#type),
        (PlanControlResponse::ERROR_NONE, PlanControl::TYPE_SUCCESS)
    );
    assert!(resp.attempts >= 1 && !resp.replies.is_empty());
    let state = pcs
        .wait_for("plan executing", WAIT, |s| {
            s.state == PlanControlState::STATE_EXECUTING && s.plan_id == "square"
        })
        .await;
    assert_eq!((state.man_id.as_str(), state.man_type), ("wp1", 450));
    let snap = sim.snapshot().await.unwrap();
    assert_eq!(snap.plan_state, imc::PlanControlStateState::EXECUTING);
    // The vehicle's replies to that request are on the reply topic with its id.
    replies
        .wait_for("reply with the request id", WAIT, |r| {
            r.request_id == resp.request_id
        })
        .await;

    let stop = trigger_client(&mut peer, "lauv_2", "stop_plan");
    let r = call(&peer, &stop, TriggerRequest::default()).await;
    assert!(r.success, "{r:?}");
    pcs.wait_for("plan stopped", WAIT, |s| {
        s.state == PlanControlState::STATE_READY && s.last_outcome == PlanControlState::LPO_FAILURE
    })
    .await;
    // A second STOP: nothing runs, the vehicle's FAILURE text comes back.
    let r = call(&peer, &stop, TriggerRequest::default()).await;
    assert!(!r.success && r.message.contains("no plan"), "{r:?}");

    let abort = trigger_client(&mut peer, "lauv_2", "abort");
    let r = call(&peer, &abort, TriggerRequest::default()).await;
    assert!(r.success, "{r:?}");
    let vs = peer.collect::<VehicleState>("/lauv_2/imc/vehicle_state", qos::latched());
    vs.wait_for("ERROR after Abort", WAIT, |v| {
        v.op_mode == VehicleState::OP_MODE_ERROR
    })
    .await;
    sim.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn invalid_requests_are_rejected_and_nothing_reaches_the_vehicle() {
    let d = domain();
    let sim = start_sim("lauv-sim-3").await;
    let tap = Tap::connect(sim.tcp_addr()).await;
    let _bridge = start_bridge(
        d,
        bridge_settings("lauv_3", sim.tcp_addr(), |b| b.limits.max_speed_mps = 2.0),
    );
    let mut peer = Peer::new(d);
    let pcs = peer.collect::<PlanControlState>("/lauv_3/imc/plan_control_state", qos::latched());
    let replies = peer.collect::<PlanControl>("/lauv_3/imc/plan_control_reply", qos::commands());
    let requests =
        peer.publisher::<PlanControl>("/lauv_3/imc/plan_control_request", qos::commands());
    let client = pc_client(&mut peer, "lauv_3");
    pcs.wait_for("vehicle ready", WAIT, |s| {
        s.state == PlanControlState::STATE_READY
    })
    .await;

    let too_fast = PlanControlRequest {
        op: PlanControl::OP_START,
        plan_id: "fast".into(),
        maneuver: vec![goto_near_start(50.0, 0.0, 2.5)],
        ..Default::default()
    };
    let r = call(&peer, &client, too_fast).await;
    assert!(!r.success);
    assert_eq!(
        (r.error, r.attempts),
        (PlanControlResponse::ERROR_REJECTED, 0)
    );
    assert!(
        r.info.contains("maneuver[0].goto_maneuver.speed"),
        "{}",
        r.info
    );
    let mut nan = goto_near_start(50.0, 0.0, 1.0);
    nan.goto_maneuver.lat = f64::NAN;
    let r = call(
        &peer,
        &client,
        PlanControlRequest {
            op: PlanControl::OP_START,
            plan_id: "nan".into(),
            maneuver: vec![nan],
            ..Default::default()
        },
    )
    .await;
    assert_eq!(r.error, PlanControlResponse::ERROR_REJECTED, "{r:?}");
    let r = call(
        &peer,
        &client,
        PlanControlRequest {
            op: 7,
            plan_id: "x".into(),
            ..Default::default()
        },
    )
    .await;
    assert_eq!(r.error, PlanControlResponse::ERROR_REJECTED, "{r:?}");

    // The coordinator's channel: the rejection comes back as a FAILURE reply.
    tokio::time::timeout(WAIT, requests.wait_for_subscription(&peer.node))
        .await
        .unwrap();
    let unknown = PlanControl {
        request_id: 4711,
        plan_id: "odd".into(),
        maneuver: vec![Maneuver {
            maneuver_type: 457,
            ..Default::default()
        }],
        ..Default::default()
    };
    requests.publish(unknown).unwrap();
    let f = replies
        .wait_for("bridge FAILURE for 4711", WAIT, |r| r.request_id == 4711)
        .await;
    assert_eq!(f.r#type, PlanControl::TYPE_FAILURE);
    assert!(
        f.info.contains("rejected by imc_bridge") && f.info.contains("457"),
        "{}",
        f.info
    );

    // Nothing of that reached the simulator (its server echoes every request it
    // gets to all clients, so the tap would see it) ...
    tokio::time::sleep(Duration::from_secs(1)).await;
    let from_bridge = |pk: &&imc::Packet| {
        pk.header.src == BRIDGE_ID && matches!(pk.message, Message::PlanControl(_))
    };
    assert_eq!(tap.packets().iter().filter(from_bridge).count(), 0);
    // ... while a valid request does.
    requests
        .publish(PlanControl {
            request_id: 4712,
            plan_id: "ok".into(),
            maneuver: vec![goto_near_start(50.0, 0.0, 1.0)],
            ..Default::default()
        })
        .unwrap();
    let ok = replies
        .wait_for("vehicle reply to 4712", WAIT, |r| r.request_id == 4712)
        .await;
    assert_eq!(ok.r#type, PlanControl::TYPE_SUCCESS, "{ok:?}");
    assert!(tap.packets().iter().filter(from_bridge).count() >= 1);
    sim.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn link_loss_and_recovery_appear_on_link_and_diagnostics() {
    let d = domain();
    let sim = start_sim("lauv-sim-4").await;
    let _bridge = start_bridge(d, bridge_settings("lauv_4", sim.tcp_addr(), |_| {}));
    let mut peer = Peer::new(d);
    let link = peer.collect::<LinkState>("/lauv_4/link", qos::latched());
    let diag = peer.collect::<DiagnosticArray>("/diagnostics", qos::telemetry());
    let ok = |a: &DiagnosticArray| {
        a.status
            .iter()
            .any(|s| s.name.contains("lauv_4") && s.level == DiagnosticStatus::OK)
    };
    diag.wait_for("diagnostics OK", WAIT, ok).await;
    link.wait_for("link up", WAIT, |l| l.up).await;
    let before = link.all().len();
    let diag_before = diag.all().len();

    sim.inject(SimFault::LinkDrop { duration_s: 6.0 })
        .await
        .unwrap();
    // Only samples after the link was seen up count: the latched state from
    // before the first packet also says "down".
    let down = link
        .wait_for_after(before, "link down", WAIT, |l| !l.up)
        .await;
    assert!(down.last_rx_age >= 2.5, "{down:?}");
    let warn = |a: &DiagnosticArray| {
        a.status
            .iter()
            .any(|s| s.name.contains("lauv_4") && s.level != DiagnosticStatus::OK)
    };
    diag.wait_for_after(diag_before, "diagnostics not OK", WAIT, warn)
        .await;
    // Recovery.
    let n = link.all().len();
    link.wait_for("link up again", WAIT, |l| l.up && link.len() > n)
        .await;
    let n = diag.all().len();
    diag.wait_for("diagnostics OK again", WAIT, |a| ok(a) && diag.len() > n)
        .await;
    assert!(link.all().len() > before);
    sim.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn the_coordinator_watchdog_parks_the_vehicle() {
    let d = domain();
    let sim = start_sim("lauv-sim-5").await;
    let _bridge = start_bridge(
        d,
        bridge_settings("lauv_5", sim.tcp_addr(), |b| b.watchdog.timeout_s = 2.0),
    );
    let mut peer = Peer::new(d);
    let pcs = peer.collect::<PlanControlState>("/lauv_5/imc/plan_control_state", qos::latched());
    let events = peer.collect::<FormationEvent>("/formation/events", qos::commands());
    let requests =
        peer.publisher::<PlanControl>("/lauv_5/imc/plan_control_request", qos::commands());
    let status = peer.publisher::<FormationStatus>("/formation/status", qos::telemetry());
    pcs.wait_for("vehicle ready", WAIT, |s| {
        s.state == PlanControlState::STATE_READY
    })
    .await;

    // A coordinator: status at 5 Hz, phase running with lauv_5 as a member.
    let running = FormationStatus {
        phase: FormationStatus::PHASE_RUNNING,
        members: vec![FormationMember {
            name: "lauv_5".into(),
            ..Default::default()
        }],
        ..Default::default()
    };
    let stop_status = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let (flag, s2) = (stop_status.clone(), running.clone());
    let coord = tokio::spawn(async move {
        while !flag.load(std::sync::atomic::Ordering::SeqCst) {
            let _ = status.publish(s2.clone());
            tokio::time::sleep(Duration::from_millis(200)).await;
        }
    });
    tokio::time::timeout(WAIT, requests.wait_for_subscription(&peer.node))
        .await
        .unwrap();
    tokio::time::sleep(Duration::from_secs(1)).await;
    requests
        .publish(PlanControl {
            request_id: 77,
            plan_id: "formation".into(),
            maneuver: vec![goto_near_start(500.0, 0.0, 1.5)],
            ..Default::default()
        })
        .unwrap();
    pcs.wait_for("coordinator plan executing", WAIT, |s| {
        s.state == PlanControlState::STATE_EXECUTING && s.plan_id == "formation"
    })
    .await;
    // While the coordinator talks, nothing happens.
    tokio::time::sleep(Duration::from_secs(3)).await;
    assert!(events.all().is_empty(), "{:?}", events.all());

    stop_status.store(true, std::sync::atomic::Ordering::SeqCst);
    coord.await.unwrap();
    let e = events
        .wait_for("COORDINATOR_LOST", WAIT, |e| {
            e.kind == FormationEvent::COORDINATOR_LOST
        })
        .await;
    assert_eq!(e.vehicles, vec!["lauv_5".to_string()]);
    assert!(e.text.contains("station keeping"), "{}", e.text);
    let parked = pcs
        .wait_for("parked", WAIT, |s| {
            s.plan_id == "imc_bridge_park" && s.state == PlanControlState::STATE_EXECUTING
        })
        .await;
    assert_eq!(parked.man_type, imc::StationKeeping::ID);
    assert_eq!(events.all().len(), 1, "fires once");
    sim.shutdown().await;
}

fn gid_hex(guid: rustdds::GUID) -> String {
    let gid = ros2_client::Gid::from(guid);
    imc_ros2::ros::bridge::requests::guid_hex(&gid.as_bytes()[..16])
}

fn request(op: u8, request_id: u16, client: &str) -> PlanControl {
    plan_control_request(op, request_id, client)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn colliding_request_ids_reach_their_own_senders_and_every_command_is_audited() {
    let d = domain();
    let sim = start_sim("lauv-sim-6").await;
    let dir = tempfile::tempdir().unwrap();
    let journal = dir.path().join("audit.jsonl");
    let path = journal.clone();
    let _bridge = start_bridge(
        d,
        bridge_settings("lauv_6", sim.tcp_addr(), move |b| {
            b.audit_journal = Some(path)
        }),
    );
    let mut peer = Peer::new(d);
    let pcs = peer.collect::<PlanControlState>("/lauv_6/imc/plan_control_state", qos::latched());
    let replies = peer.collect::<PlanControl>("/lauv_6/imc/plan_control_reply", qos::commands());
    let audit = peer.collect::<StdString>("/lauv_6/imc/audit", qos::commands());
    // Two topic clients (two writers) and a service client.
    let a = peer.publisher::<PlanControl>("/lauv_6/imc/plan_control_request", qos::commands());
    let b = peer.publisher::<PlanControl>("/lauv_6/imc/plan_control_request", qos::commands());
    let (ga, gb) = (gid_hex(a.guid()), gid_hex(b.guid()));
    assert_ne!(ga, gb);
    let client = pc_client(&mut peer, "lauv_6");
    pcs.wait_for("vehicle ready", WAIT, |s| {
        s.state == PlanControlState::STATE_READY
    })
    .await;
    for p in [&a, &b] {
        tokio::time::timeout(WAIT, p.wait_for_subscription(&peer.node))
            .await
            .unwrap();
    }
    tokio::time::timeout(WAIT, client.wait_for_service(&peer.node))
        .await
        .unwrap();

    // A fresh bridge allocates IMC id 1 to the service call; both topic clients send their
    // own id 1 while it is in flight (the old bridge forwarded it as is: refused as a
    // duplicate, and the replies told apart by id alone).
    let start = PlanControlRequest {
        op: PlanControl::OP_START,
        plan_id: "go".into(),
        maneuver: vec![goto_near_start(40.0, 0.0, 1.0)],
        ..Default::default()
    };
    let service = tokio::spawn(async move {
        tokio::time::timeout(Duration::from_secs(40), client.async_call_service(start)).await
    });
    a.publish(request(PlanControl::OP_GET, 1, "a")).unwrap();
    b.publish(request(PlanControl::OP_GET, 1, "b")).unwrap();
    // And an invalid one from a: refused, the FAILURE addressed to a alone.
    a.publish(request(7, 2, "a")).unwrap();
    let resp = service.await.unwrap().expect("service hung").unwrap();
    assert!(resp.success, "{resp:?}");
    let final_of = |guid: &str, id: u16| {
        let guid = guid.to_string();
        move |r: &PlanControl| {
            r.client_guid == guid && r.request_id == id && r.r#type != PlanControl::TYPE_IN_PROGRESS
        }
    };
    let ra = replies.wait_for("a's reply", WAIT, final_of(&ga, 1)).await;
    let rb = replies.wait_for("b's reply", WAIT, final_of(&gb, 1)).await;
    let rejected = replies
        .wait_for("a's rejection", WAIT, final_of(&ga, 2))
        .await;
    assert_eq!((ra.client.as_str(), rb.client.as_str()), ("a", "b"));
    assert_eq!(rejected.r#type, PlanControl::TYPE_FAILURE);
    assert!(
        rejected.info.contains("rejected by imc_bridge"),
        "{}",
        rejected.info
    );
    // Nobody's reply is another's: everything carrying a's GUID is a's, b's is b's, and
    // the service's replies on the topic carry neither.
    tokio::time::sleep(Duration::from_secs(1)).await;
    for r in replies.all() {
        if r.client_guid == ga {
            assert!(r.client == "a" && [1, 2].contains(&r.request_id), "{r:?}");
        } else if r.client_guid == gb {
            assert!(r.client == "b" && r.request_id == 1, "{r:?}");
        } else {
            assert!(r.client.is_empty(), "{r:?}");
        }
    }
    assert!(
        replies.all().iter().any(|r| r.request_id == resp.request_id
            && r.client_guid != ga
            && r.client_guid != gb
            && !r.client_guid.is_empty()),
        "the service's replies are routed to the service client"
    );

    // The audit: every command once, in the journal and on imc/audit, with who and what.
    let lines = || -> Vec<serde_json::Value> {
        std::fs::read_to_string(&journal)
            .unwrap_or_default()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect()
    };
    let deadline = std::time::Instant::now() + WAIT;
    while lines().len() < 4 && std::time::Instant::now() < deadline {
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let lines = lines();
    assert_eq!(lines.len(), 4, "{lines:#?}");
    let find = |source: &str, client: &str, op: &str| {
        lines
            .iter()
            .find(|l| l["source"] == source && l["client"] == client && l["op"] == op)
            .unwrap_or_else(|| panic!("no {source} {client} {op} in {lines:#?}"))
    };
    let s = find("service", "", "START");
    assert_eq!(
        (&s["action"], &s["outcome"], &s["imc_request_id"]),
        (
            &serde_json::json!("forwarded"),
            &serde_json::json!("success"),
            &serde_json::json!(resp.request_id)
        )
    );
    let la = find("topic", "a", "GET");
    assert_eq!(la["client_guid"], ga.as_str());
    assert_eq!(la["client_request_id"], 1);
    assert_eq!(la["participant"], &ga[..24]);
    assert_eq!(la["action"], "forwarded");
    let lb = find("topic", "b", "GET");
    assert_eq!(lb["client_guid"], gb.as_str());
    assert_ne!(la["imc_request_id"], lb["imc_request_id"]);
    let bad = find("topic", "a", "op 7");
    assert_eq!(bad["action"], "rejected");
    assert!(bad["reason"].as_str().unwrap().contains("op"), "{bad}");
    // The sender's node, from the ROS graph.
    let me = format!("/test/peer_{}", std::process::id());
    assert!(
        lines.iter().any(|l| l["nodes"]
            .as_array()
            .is_some_and(|n| n.iter().any(|n| n == me.as_str()))),
        "{me} not named in {lines:#?}"
    );
    let deadline = std::time::Instant::now() + WAIT;
    // Every journal line is also published; the subscriber may still be receiving.
    while audit.len() < lines.len() && std::time::Instant::now() < deadline {
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let published: Vec<serde_json::Value> = audit
        .all()
        .iter()
        .map(|m| serde_json::from_str(&m.data).unwrap())
        .collect();
    // The same records as the journal (the topic may deliver two commands finished at
    // the same moment in the other order).
    let sorted = |v: &[serde_json::Value]| {
        let mut t: Vec<String> = v.iter().map(|x| x.to_string()).collect();
        t.sort();
        t
    };
    assert_eq!(sorted(&published), sorted(&lines));
    sim.shutdown().await;
}
