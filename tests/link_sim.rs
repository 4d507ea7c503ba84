//! Link against the real simulator (`lauv_sim` through its Rust API) over loopback TCP
//! and UDP: plans acknowledged with DUNE's replies, reconnect after a simulator restart,
//! garbage on the wire, link-drop faults.
#![allow(clippy::unwrap_used)]

mod link_support;

use std::time::Duration;

use imc_ros2::imc::{
    Message, Packet, PlanControl, PlanControlOp, PlanControlType, PlanManeuver, PlanSpecification,
    PlanTransition, VehicleStateOpMode,
};
use imc_ros2::link::{self, LinkHandle, LinkUrl};
use imc_ros2::sim::config::SimTeamVehicle;
use imc_ros2::sim::faults::SimFault;
use imc_ros2::sim::team::SimHandle;
use link_support::*;
use tokio::sync::broadcast;

const WAIT: Duration = Duration::from_secs(15);
const SIM_ID: u16 = 0x00D1;
const SIM_NAME: &str = "lauv-simulator-1";

/// A simulator on ephemeral loopback ports (or the given TCP port), no Announce to the
/// shared 30100-30104 ports (tests run in parallel), short boot and UDP contact refresh.
fn sim_config(tcp_port: u16) -> SimTeamVehicle {
    let mut c = SimTeamVehicle::new(SIM_NAME, SIM_ID, 41.185, -8.7062);
    c.tcp_port = tcp_port;
    c.udp_port = Some(0);
    c.discovery_port = Some(0);
    c.announce_ports = vec![];
    c.boot_time_s = 0.2;
    c.udp_contact_refresh_s = 0.5;
    c
}

fn tcp_url(sim: &SimHandle) -> LinkUrl {
    format!("tcp://{}", sim.tcp_addr()).parse().unwrap()
}

fn udp_url(sim: &SimHandle) -> LinkUrl {
    format!(
        "udp://{}?discovery={}",
        sim.udp_addr().unwrap(),
        sim.discovery_addr().unwrap().port()
    )
    .parse()
    .unwrap()
}

fn goto(lat_deg: f64, lon_deg: f64) -> Message {
    Message::Goto(sim_goto(lat_deg, lon_deg))
}

/// PlanControl START of a two-Goto plan (request id 0: the link allocates).
fn two_goto_start(plan_id: &str) -> PlanControl {
    let maneuver = |id: &str, m: Message| PlanManeuver {
        maneuver_id: id.into(),
        data: Some(Box::new(m)),
        ..Default::default()
    };
    let spec = PlanSpecification {
        plan_id: plan_id.into(),
        start_man_id: "goto1".into(),
        maneuvers: vec![
            maneuver("goto1", goto(41.1855, -8.7062)),
            maneuver("goto2", goto(41.1855, -8.7055)),
        ],
        transitions: vec![PlanTransition {
            source_man: "goto1".into(),
            dest_man: "goto2".into(),
            conditions: "ManeuverIsDone".into(),
            ..Default::default()
        }],
        ..Default::default()
    };
    PlanControl {
        r#type: PlanControlType::REQUEST,
        op: PlanControlOp::START,
        request_id: 0,
        plan_id: plan_id.into(),
        arg: Some(Box::new(Message::PlanSpecification(spec))),
        ..Default::default()
    }
}

async fn next_matching(
    rx: &mut broadcast::Receiver<Packet>,
    f: impl Fn(&Packet) -> bool,
) -> Packet {
    tokio::time::timeout(WAIT, async {
        loop {
            match rx.recv().await {
                Ok(p) if f(&p) => return p,
                Ok(_) | Err(broadcast::error::RecvError::Lagged(_)) => {}
                Err(e) => panic!("{e}"),
            }
        }
    })
    .await
    .expect("packet within the wait")
}

/// Wait until the simulator reports SERVICE (booted, ready for plans).
async fn wait_ready(link: &LinkHandle) {
    let mut rx = link.subscribe();
    next_matching(&mut rx, |p| {
        matches!(&p.message, Message::VehicleState(vs) if vs.op_mode == VehicleStateOpMode::SERVICE)
    })
    .await;
}

async fn start_plan_and_check_replies(link: &LinkHandle) {
    wait_ready(link).await;
    let mut rx = link.subscribe();
    let outcome = tokio::time::timeout(WAIT, link.plan_control(two_goto_start("two_gotos")))
        .await
        .unwrap()
        .unwrap();
    assert_eq!(outcome.final_reply.r#type, PlanControlType::SUCCESS);
    assert_eq!(outcome.final_reply.info.to_string_lossy(), "plan loaded");
    assert_eq!(outcome.final_reply.op, PlanControlOp::START);
    assert_eq!(outcome.final_reply.plan_id.to_string_lossy(), "two_gotos");
    let id = outcome.request_id;
    // DUNE's second reply for the same request id.
    let executing = next_matching(&mut rx, |p| {
        matches!(&p.message, Message::PlanControl(pc)
            if pc.request_id == id && pc.info.to_string_lossy().contains("executing"))
    })
    .await;
    let Message::PlanControl(pc) = &executing.message else {
        unreachable!()
    };
    assert_eq!(pc.r#type, PlanControlType::SUCCESS);
    assert_eq!(pc.info.to_string_lossy(), "goto1: executing maneuver");
    assert_eq!(executing.header.dst, OWN_ID);
}

#[tokio::test]
async fn tcp_plan_of_gotos_is_acknowledged() {
    let sim = SimHandle::spawn(&sim_config(0), None).await.unwrap();
    let link = link::spawn(fast_config(tcp_url(&sim)));
    let s = wait_state(&link, WAIT, |s| s.up && s.vehicle_imc_id == Some(SIM_ID)).await;
    assert!(s.connected);
    start_plan_and_check_replies(&link).await;
    let s = wait_state(&link, WAIT, |s| s.vehicle_name.is_some()).await;
    assert_eq!(s.vehicle_name.as_deref(), Some(SIM_NAME));
    assert_eq!(s.identity_mismatch, None);
    assert_eq!(s.counters.requests_failed, 0);
    assert_eq!((s.counters.crc_errors, s.counters.decode_errors), (0, 0));
    sim.shutdown().await;
}

#[tokio::test]
async fn udp_plan_of_gotos_is_acknowledged() {
    let sim = SimHandle::spawn(&sim_config(0), None).await.unwrap();
    let link = link::spawn(fast_config(udp_url(&sim)));
    let s = wait_state(&link, WAIT, |s| s.up && s.vehicle_imc_id == Some(SIM_ID)).await;
    assert!(s.counters.rx_packets > 0 && s.counters.tx_packets > 0);
    start_plan_and_check_replies(&link).await;
    sim.shutdown().await;
}

#[tokio::test]
async fn tcp_reconnects_when_the_sim_restarts_on_the_same_port() {
    let sim = SimHandle::spawn(&sim_config(0), None).await.unwrap();
    let port = sim.tcp_addr().port();
    let link = link::spawn(fast_config(tcp_url(&sim)));
    wait_state(&link, WAIT, |s| s.up).await;
    sim.shutdown().await;
    let s = wait_state(&link, WAIT, |s| !s.connected).await;
    assert_eq!(s.counters.reconnects, 0);
    let sim = SimHandle::spawn(&sim_config(port), None).await.unwrap();
    let s = wait_state(&link, WAIT, |s| {
        s.connected && s.up && s.counters.reconnects == 1
    })
    .await;
    assert_eq!(s.vehicle_imc_id, Some(SIM_ID));
    // Commands work again on the new connection.
    start_plan_and_check_replies(&link).await;
    sim.shutdown().await;
}

#[tokio::test]
async fn tcp_garbage_mid_stream_keeps_the_link_up() {
    let sim = SimHandle::spawn(&sim_config(0), None).await.unwrap();
    let relay = Relay::start(sim.tcp_addr()).await;
    let link = link::spawn(fast_config(relay.url()));
    wait_state(&link, WAIT, |s| s.up).await;
    for _ in 0..5 {
        relay.inject.lock().unwrap().extend(garbage(64));
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let s = wait_state(&link, WAIT, |s| s.counters.crc_errors >= 5).await;
    assert!(s.counters.resync_bytes >= 5 * 64, "{:?}", s.counters);
    let before = s.counters.rx_packets;
    let s = wait_state(&link, WAIT, |s| s.counters.rx_packets > before + 10).await;
    assert!(s.connected && s.up);
    assert_eq!(s.counters.reconnects, 0);
    // And commands still work.
    start_plan_and_check_replies(&link).await;
    sim.shutdown().await;
}

#[tokio::test]
async fn link_drop_fault_takes_the_link_down_and_back_up() {
    let sim = SimHandle::spawn(&sim_config(0), None).await.unwrap();
    let link = link::spawn(fast_config(tcp_url(&sim)));
    wait_state(&link, WAIT, |s| s.up).await;
    sim.inject(SimFault::LinkDrop { duration_s: 1.5 })
        .await
        .unwrap();
    let s = wait_state(&link, WAIT, |s| !s.up).await;
    assert!(s.last_rx_age_s.unwrap() >= 1.0);
    let s = wait_state(&link, WAIT, |s| s.up).await;
    // 1.5 s of silence is below silence_timeout (2 s): same connection.
    assert_eq!(s.counters.reconnects, 0);
    sim.shutdown().await;
}

#[tokio::test]
async fn udp_link_recovers_when_the_sim_restarts_on_the_same_ports() {
    let sim = SimHandle::spawn(&sim_config(0), None).await.unwrap();
    let (udp, disc) = (sim.udp_addr().unwrap(), sim.discovery_addr().unwrap());
    let link = link::spawn(fast_config(udp_url(&sim)));
    wait_state(&link, WAIT, |s| s.up).await;
    sim.shutdown().await;
    wait_state(&link, WAIT, |s| !s.up).await;
    // The new process knows nothing about us: only a fresh Announce makes it send again.
    let mut config = sim_config(0);
    config.udp_port = Some(udp.port());
    config.discovery_port = Some(disc.port());
    let sim = SimHandle::spawn(&config, None).await.unwrap();
    let before = link.state().borrow().counters.rx_packets;
    let s = wait_state(&link, WAIT, |s| s.up && s.counters.rx_packets > before).await;
    assert_eq!(s.vehicle_imc_id, Some(SIM_ID));
    start_plan_and_check_replies(&link).await;
    sim.shutdown().await;
}

#[tokio::test]
async fn two_consoles_with_the_same_request_id_each_get_their_own_reply() {
    let sim = SimHandle::spawn(&sim_config(0), None).await.unwrap();
    let a = link::spawn(fast_config(tcp_url(&sim)));
    let mut config_b = fast_config(tcp_url(&sim));
    config_b.own_imc_id = OWN_ID + 1;
    config_b.own_name = "link-test-b".into();
    let b = link::spawn(config_b);
    wait_ready(&a).await;
    wait_ready(&b).await;
    // Both start a plan with request id 7 at the same time: the sim sends every reply to
    // every TCP client, so each link must pick the ones addressed to it.
    let mut start_a = two_goto_start("plan_a");
    start_a.request_id = 7;
    let mut start_b = two_goto_start("plan_b");
    start_b.request_id = 7;
    let (outcome_a, outcome_b) = tokio::join!(a.plan_control(start_a), b.plan_control(start_b));
    let (outcome_a, outcome_b) = (outcome_a.unwrap(), outcome_b.unwrap());
    assert_eq!((outcome_a.request_id, outcome_b.request_id), (7, 7));
    assert_eq!(outcome_a.final_reply.plan_id.to_string_lossy(), "plan_a");
    assert_eq!(outcome_b.final_reply.plan_id.to_string_lossy(), "plan_b");
    for o in [&outcome_a, &outcome_b] {
        assert_eq!(o.final_reply.info.to_string_lossy(), "plan loaded");
        assert_eq!(o.replies.len(), 1);
    }
    // Each saw the other's traffic (DUNE forwards to everyone) but dropped only its own echoes.
    let (sa, sb) = (a.state().borrow().clone(), b.state().borrow().clone());
    assert!(sa.counters.echoes_dropped > 0 && sb.counters.echoes_dropped > 0);
    sim.shutdown().await;
}
