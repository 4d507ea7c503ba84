//! The four reference scenarios of the method document, run headless end to end:
//! lauv_sim team + bridges + formation_coordinator over real DDS (loopback only),
//! the scenario's faults applied at mission-relative times. Each checks the
//! strategies the method expects and the summary's figures.
#![allow(clippy::unwrap_used)]

mod coord_support;
mod dds_domain;

use coord_support::*;
use imc_ros2::ros::coordinator::Outcome;

async fn run(name: &str, domain: u16, limit: f64) -> imc_ros2::ros::coordinator::Summary {
    let (text, file) = scenario(name);
    let rig = start_team(&file, domain, 5.0).await;
    let faults = rig.apply_faults(file.faults.clone());
    let (h, _stop) = spawn_coordinator(domain, headless(&text, limit));
    let r = h.await.unwrap();
    faults.abort();
    let s = r.summary.unwrap();
    dump(&s);
    s
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn slave_b_falls_behind_master_and_a_wait_then_b_is_left_behind() {
    let s = run("slave_b_falls_behind", dds_domain::lease(), 240.0).await;
    assert_eq!(s.outcome, Outcome::Done);
    assert!(s.success);
    let violated = first(&s, "tc1_violated", Some("lauv_3")).unwrap();
    let cs1 = first(&s, "cs1", Some("lauv_1")).unwrap();
    let cs5 = first(&s, "cs5", Some("lauv_2")).unwrap();
    let running = s.phase_times["running"];
    // B stops 14 s after start; the violation follows some seconds later.
    assert!(
        violated - running > 14.0 && violated - running < 35.0,
        "{violated}"
    );
    assert!(cs1 >= violated && cs5 >= cs1);
    let timeout = first(&s, "master_wait_timeout", Some("lauv_3")).unwrap();
    assert!(
        (timeout - cs1 - 15.0).abs() < 2.0,
        "master waited {}",
        timeout - cs1
    );
    assert!(first(&s, "lagging", Some("lauv_3")).is_some());
    assert!(first(&s, "resumed", Some("lauv_1")).unwrap() >= timeout);
    // The master waits for B only once (once per slave).
    let waits_for_b = s
        .events
        .iter()
        .filter(|e| e.kind == "cs1" && e.vehicles.get(1).map(String::as_str) == Some("lauv_3"))
        .count();
    assert_eq!(waits_for_b, 1);
    assert!(s.vehicles.iter().all(|v| v.finished));
    assert!(s.start_skew_s.unwrap() < 1.0);
    let b = s.vehicles.iter().find(|v| v.name == "lauv_3").unwrap();
    assert!(b.error.max_m > b.epsilon_m && b.error.time_out_of_formation_s > 5.0);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn master_falls_behind_the_slave_waits_cs2() {
    let s = run("master_falls_behind", dds_domain::lease(), 240.0).await;
    assert_eq!(s.outcome, Outcome::Done);
    let running = s.phase_times["running"];
    let violated = first(&s, "tc1_violated", Some("lauv_2")).unwrap();
    assert!(
        violated - running > 2.0 && violated - running < 20.0,
        "{violated}"
    );
    let cs2 = first(&s, "cs2", Some("lauv_2")).unwrap();
    assert!(cs2 >= violated);
    // The slave resumes only after the master restarted (20 s after start).
    let resumed = first(&s, "resumed", Some("lauv_2")).unwrap();
    assert!(resumed - running > 20.0, "{}", resumed - running);
    // The first strategy is the slave's wait (the master may wait later, when
    // the resumed slave lags while accelerating).
    let ks = kinds(&s);
    let first_strategy = ks.iter().find(|k| k.starts_with("cs")).unwrap();
    assert_eq!(first_strategy, "cs2");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn slave_catches_up_the_slave_waits_cs3() {
    let s = run("slave_catches_up", dds_domain::lease(), 240.0).await;
    assert_eq!(s.outcome, Outcome::Done);
    let running = s.phase_times["running"];
    let violated = first(&s, "tc1_violated", Some("lauv_2")).unwrap();
    assert!(
        violated - running > 17.0 && violated - running < 40.0,
        "{violated}"
    );
    let cs3 = first(&s, "cs3", Some("lauv_2")).unwrap();
    assert!(cs3 >= violated);
    let resumed = first(&s, "resumed", Some("lauv_2")).unwrap();
    assert!(resumed - running > 45.0, "{}", resumed - running);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn master_catches_up_formation_holds() {
    let s = run("master_catches_up", dds_domain::lease(), 240.0).await;
    assert_eq!(s.outcome, Outcome::Done);
    // Path deviations may name CS3/CS4 early on; nothing else fires.
    let ks = kinds(&s);
    assert!(
        !ks.iter().any(|k| matches!(
            k.as_str(),
            "cs1" | "cs2" | "cs5" | "lagging" | "fault" | "infeasible"
        )),
        "{ks:?}"
    );
    let a = s.vehicles.iter().find(|v| v.name == "lauv_2").unwrap();
    assert!(a.error.samples > 100);
    assert!(a.error.mean_m < a.epsilon_m, "{:?}", a.error);
    // 70 m at 1 m/s.
    assert!(s.mission_time_s.unwrap() > 60.0);
}
