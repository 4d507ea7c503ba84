//! Faults and supervision end to end (lauv_sim + real imc_bridge nodes +
//! coordinator over loopback DDS): a master error aborts the team, a slave error
//! drops the slave and the mission completes, a killed coordinator makes every
//! bridge park its vehicle within the watchdog timeout, a bridge restart
//! mid-mission is survived.
#![allow(clippy::unwrap_used)]

mod coord_support;
mod dds_domain;

use std::time::Duration;

use coord_support::*;
use imc_ros2::imc::{PlanControlStateState, VehicleStateOpMode};
use imc_ros2::ros::coordinator::{Outcome, parse_mission_file};
use imc_ros2::ros::msg::FormationEvent;

/// The two-vehicle, 70 m "master catches up" mission with extra faults.
fn mission_with(faults: &str) -> String {
    format!(
        "{}faults:\n{faults}",
        mission_text("scenarios/master_catches_up.yaml")
    )
}

async fn headless_run(text: &str, domain: u16) -> (Rig, imc_ros2::ros::coordinator::Summary) {
    let file = parse_mission_file(text).unwrap();
    let rig = start_team(&file, domain, 5.0).await;
    let faults = rig.apply_faults(file.faults.clone());
    let (h, _stop) = spawn_coordinator(domain, headless(text, 200.0));
    let r = h.await.unwrap();
    faults.abort();
    let s = r.summary.unwrap();
    dump(&s);
    assert_eq!(r.outcome, Some(s.outcome));
    every_request_answered(&s);
    (rig, s)
}

/// The summary of a headless run waits for the last replies (the final STOPs of
/// an abort included): every request sent has an outcome.
fn every_request_answered(s: &imc_ros2::ros::coordinator::Summary) {
    let q = &s.requests;
    assert!(q.sent > 0);
    assert_eq!(q.sent, q.succeeded + q.failed, "{q:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn master_error_aborts_the_team() {
    let text = mission_with("  - { at_s: 5.0, vehicle: lauv_1, fault: { kind: error } }\n");
    let (rig, s) = headless_run(&text, dds_domain::lease()).await;
    assert_eq!(s.outcome, Outcome::Aborted);
    assert!(!s.success);
    let fault = first(&s, "fault", Some("lauv_1")).unwrap();
    let aborted = first(&s, "aborted", None).unwrap();
    assert!(aborted >= fault);
    let running = s.phase_times["running"];
    assert!(
        fault - running > 4.0 && fault - running < 10.0,
        "{}",
        fault - running
    );
    // The slave was stopped: no plan executing any more.
    tokio::time::sleep(Duration::from_secs(2)).await;
    let snap = rig.team.sim("lauv_2").unwrap().snapshot().await.unwrap();
    assert_ne!(snap.plan_state, PlanControlStateState::EXECUTING);
    assert!(s.vehicles.iter().all(|v| !v.finished));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn slave_error_drops_the_slave_and_the_mission_completes() {
    let text = mission_with("  - { at_s: 5.0, vehicle: lauv_2, fault: { kind: error } }\n");
    let (_rig, s) = headless_run(&text, dds_domain::lease()).await;
    assert_eq!(s.outcome, Outcome::Done);
    assert!(s.success);
    assert!(first(&s, "fault", Some("lauv_2")).is_some());
    assert!(first(&s, "aborted", None).is_none());
    let slave = s.vehicles.iter().find(|v| v.name == "lauv_2").unwrap();
    let master = s.vehicles.iter().find(|v| v.name == "lauv_1").unwrap();
    assert!(!slave.active && !slave.finished);
    assert!(master.active && master.finished);
}

fn coordinator_lost(
    events: &[(tokio::time::Instant, FormationEvent)],
    v: &str,
) -> Option<tokio::time::Instant> {
    events
        .iter()
        .find(|(_, e)| {
            e.kind == FormationEvent::COORDINATOR_LOST && e.vehicles.iter().any(|x| x == v)
        })
        .map(|(t, _)| *t)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn killing_the_coordinator_mid_mission_parks_every_vehicle() {
    let text = mission_text("scenarios/master_catches_up.yaml");
    let file = parse_mission_file(&text).unwrap();
    let watchdog = 3.0;
    let domain = dds_domain::lease();
    let rig = start_team(&file, domain, watchdog).await;
    let events = rig.events();
    let (h, stop) = spawn_coordinator(domain, headless(&text, 200.0));
    // Wait for the mission to run, then some more.
    let deadline = tokio::time::Instant::now() + Duration::from_secs(60);
    loop {
        let running = events
            .lock()
            .unwrap()
            .iter()
            .any(|(_, e)| e.text.contains("-> running"));
        if running {
            break;
        }
        assert!(
            tokio::time::Instant::now() < deadline,
            "the mission never ran"
        );
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    tokio::time::sleep(Duration::from_secs(5)).await;
    let killed = tokio::time::Instant::now();
    stop.send(()).unwrap();
    let r = h.await.unwrap();
    assert_eq!(r.outcome, None); // killed, not finished
    tokio::time::sleep(Duration::from_secs_f64(watchdog + 4.0)).await;
    let ev = events.lock().unwrap().clone();
    for v in ["lauv_1", "lauv_2"] {
        let t = coordinator_lost(&ev, v).unwrap_or_else(|| panic!("{v} not parked"));
        let after = (t - killed).as_secs_f64();
        assert!(
            after >= watchdog - 0.5 && after < watchdog + 3.0,
            "{v} parked after {after} s"
        );
        // Parked: a StationKeeping plan runs, the vehicle is on station.
        let snap = rig.team.sim(v).unwrap().snapshot().await.unwrap();
        assert_eq!(snap.op_mode, VehicleStateOpMode::MANEUVER);
    }
}

// The restarted bridge's new reader gets the coordinator's old requests (LOAD,
// prepare, mission START) repaired from the writer's DDS history; the bridge drops
// them as stale (ros::bridge::freshness) instead of restarting the slave's plan.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_bridge_restart_mid_mission_is_survived() {
    let _ = tracing_subscriber::fmt()
        .with_env_filter("info,rustdds=off,ros2_client=error")
        .with_test_writer()
        .try_init();
    let text = mission_text("scenarios/master_catches_up.yaml");
    let file = parse_mission_file(&text).unwrap();
    let domain = dds_domain::lease();
    let mut rig = start_team(&file, domain, 5.0).await;
    let events = rig.events();
    let (h, _stop) = spawn_coordinator(domain, headless(&text, 200.0));
    let deadline = tokio::time::Instant::now() + Duration::from_secs(60);
    while !events
        .lock()
        .unwrap()
        .iter()
        .any(|(_, e)| e.text.contains("-> running"))
    {
        assert!(
            tokio::time::Instant::now() < deadline,
            "the mission never ran"
        );
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    tokio::time::sleep(Duration::from_secs(8)).await;
    rig.team.stop_bridge("lauv_2");
    // Down until the coordinator sees the outage (telemetry timeout 3 s), then
    // back well within the mission's link timeout (10 s).
    let deadline = tokio::time::Instant::now() + Duration::from_secs(30);
    while !events
        .lock()
        .unwrap()
        .iter()
        .any(|(_, e)| e.text == "link to lauv_2 down")
    {
        assert!(
            tokio::time::Instant::now() < deadline,
            "the outage was never seen"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    rig.team.start_bridge("lauv_2").unwrap();
    let r = h.await.unwrap();
    let s = r.summary.unwrap();
    dump(&s);
    every_request_answered(&s);
    assert_eq!(s.outcome, Outcome::Done);
    assert!(s.vehicles.iter().all(|v| v.active && v.finished));
    assert!(first(&s, "fault", None).is_none());
    // No old request reached the vehicle again (a replayed LOAD fails on a vehicle
    // that executes a plan; a replayed START restarts its plan).
    assert!(first(&s, "command_failed", None).is_none());
    // The outage was seen (link down, then up again).
    let ks = kinds(&s);
    assert!(ks.iter().filter(|k| *k == "link").count() >= 2, "{ks:?}");
}
