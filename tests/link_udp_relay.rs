//! A UDP link to the simulator through `imc_tool relay`'s UDP relay on loopback:
//! with `announce=RELAY` the vehicle's datagrams come back through the relay (and a
//! plan is acknowledged even with duplicated and reordered datagrams); without it
//! the vehicle answers the link directly and the relay sees nothing coming back.
#![allow(clippy::unwrap_used)]

mod link_support;

use std::net::SocketAddr;
use std::time::Duration;

use imc_ros2::imc::{Message, PlanControl, PlanControlOp, PlanControlType, VehicleStateOpMode};
use imc_ros2::link::{self, LinkUrl};
use imc_ros2::relay::{Impairment, ImpairmentConfig, Relay, Transport};
use imc_ros2::sim::config::SimTeamVehicle;
use imc_ros2::sim::team::SimHandle;
use link_support::*;
use tokio::net::UdpSocket;

const WAIT: Duration = Duration::from_secs(20);
const SIM_ID: u16 = 0x00D1;

/// A simulator on ephemeral loopback ports, no Announce to the shared ports.
async fn sim() -> SimHandle {
    let mut c = SimTeamVehicle::new("lauv-simulator-1", SIM_ID, 41.185, -8.7062);
    c.tcp_port = 0;
    c.udp_port = Some(0);
    c.discovery_port = Some(0);
    c.announce_ports = vec![];
    c.boot_time_s = 0.2;
    c.udp_contact_refresh_s = 0.5;
    SimHandle::spawn(&c, None).await.unwrap()
}

async fn udp_relay(config: ImpairmentConfig, target: SocketAddr) -> (Relay, SocketAddr) {
    let socket = UdpSocket::bind("127.0.0.1:0").await.unwrap();
    let addr = socket.local_addr().unwrap();
    let relay = Relay::new(
        Impairment::new(config.clone(), 11).unwrap(),
        Impairment::new(config, 12).unwrap(),
    );
    let r = relay.clone();
    tokio::spawn(async move { r.run_udp(socket, target).await });
    (relay, addr)
}

/// START of a one-Goto plan 50 m north of the simulator (request id 0: the link allocates).
fn start_goto() -> PlanControl {
    let goto = sim_goto(41.18545, -8.7062);
    PlanControl {
        r#type: PlanControlType::REQUEST,
        op: PlanControlOp::START,
        request_id: 0,
        plan_id: "through_the_relay".into(),
        arg: Some(Box::new(Message::Goto(goto))),
        ..Default::default()
    }
}

fn url(relay: SocketAddr, sim: &SimHandle, announce: bool) -> LinkUrl {
    let disc = sim.discovery_addr().unwrap().port();
    let extra = if announce {
        format!("&announce={relay}")
    } else {
        String::new()
    };
    format!("udp://{relay}?discovery={disc}{extra}")
        .parse()
        .unwrap()
}

#[tokio::test]
async fn announcing_the_relay_routes_the_vehicle_through_it() {
    let sim = sim().await;
    let mut c = ImpairmentConfig::new(Transport::Udp);
    c.delay = Duration::from_millis(20);
    c.jitter = Duration::from_millis(10);
    c.duplicate = 0.2;
    c.reorder = 0.2;
    c.reorder_hold = Duration::from_millis(30);
    let (relay, relay_addr) = udp_relay(c, sim.udp_addr().unwrap()).await;
    let link = link::spawn(fast_config(url(relay_addr, &sim, true)));
    let s = wait_state(&link, WAIT, |s| s.up && s.vehicle_imc_id == Some(SIM_ID)).await;
    assert!(s.counters.rx_packets > 0);
    // Wait for SERVICE (booted), then a plan: START acknowledged exactly as without a
    // relay, although requests and replies may arrive twice or out of order.
    let mut rx = link.subscribe();
    tokio::time::timeout(WAIT, async {
        loop {
            if let Ok(p) = rx.recv().await
                && matches!(&p.message, Message::VehicleState(v) if v.op_mode == VehicleStateOpMode::SERVICE)
            {
                return;
            }
        }
    })
    .await
    .unwrap();
    let outcome = tokio::time::timeout(WAIT, link.plan_control(start_goto()))
        .await
        .unwrap()
        .unwrap();
    assert_eq!(
        outcome.final_reply.r#type,
        PlanControlType::SUCCESS,
        "{:?}",
        outcome.final_reply.info
    );
    assert_eq!(outcome.final_reply.op, PlanControlOp::START);
    let st = relay.stats();
    assert!(st.up.forwarded > 0, "{st:?}");
    assert!(
        st.down.forwarded > 0,
        "the vehicle answered through the relay: {st:?}"
    );
    assert!(st.up.duplicated + st.down.duplicated > 0, "{st:?}");
    link.shutdown();
    sim.shutdown().await;
}

#[tokio::test]
async fn without_announce_the_vehicle_bypasses_the_relay() {
    let sim = sim().await;
    let (relay, relay_addr) = udp_relay(
        ImpairmentConfig::new(Transport::Udp),
        sim.udp_addr().unwrap(),
    )
    .await;
    let link = link::spawn(fast_config(url(relay_addr, &sim, false)));
    wait_state(&link, WAIT, |s| {
        s.up && s.vehicle_imc_id == Some(SIM_ID) && s.counters.rx_packets > 3
    })
    .await;
    let st = relay.stats();
    assert!(st.up.forwarded > 0, "{st:?}");
    assert_eq!(st.down.received, 0, "{st:?}");
    link.shutdown();
    sim.shutdown().await;
}
