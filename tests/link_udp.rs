//! Link over loopback UDP against an in-test fake DUNE UDP transport with discovery.
#![allow(clippy::unwrap_used)]

mod link_support;

use std::time::Duration;

use imc_ros2::imc::{Message, PlanControlType, SystemType};
use imc_ros2::link;
use link_support::*;

const WAIT: Duration = Duration::from_secs(10);

#[tokio::test]
async fn announce_then_heartbeat_then_data() {
    let vehicle = UdpVehicle::start().await;
    let link = link::spawn(fast_config(vehicle.url()));
    let s = wait_state(&link, WAIT, |s| {
        s.up && s.vehicle_imc_id == Some(VEHICLE_ID)
    })
    .await;
    assert!(s.connected);
    // Our Announce reached discovery: a CCU with our name and an imc+udp service whose port
    // is the one our heartbeats come from.
    let announces = vehicle.announces.lock().unwrap().clone();
    let first = announces.first().expect("an announce");
    let Message::Announce(a) = &first.message else {
        panic!("not an announce: {first:?}")
    };
    assert_eq!(first.header.src, OWN_ID);
    assert_eq!(a.sys_name.to_string_lossy(), "link-test");
    assert_eq!(a.sys_type, SystemType::CCU);
    let services = a.services.to_string_lossy().to_string();
    assert!(services.starts_with("imc+udp://127.0.0.1:"), "{services}");
    let heartbeats = vehicle
        .behaviour
        .received_where(|p| matches!(p.message, Message::Heartbeat(_)));
    assert!(!heartbeats.is_empty());
    assert!(heartbeats.iter().all(|p| p.header.src == OWN_ID));
    let c = &s.counters;
    assert!(c.rx_packets > 0 && c.tx_packets > 1, "{c:?}");
    // Announces keep coming with fresh timestamps (DUNE drops repeated timestamps).
    wait_for(WAIT, "a second announce", || {
        vehicle.announces.lock().unwrap().len() >= 2
    })
    .await;
    let announces = vehicle.announces.lock().unwrap().clone();
    assert!(announces[1].header.timestamp > announces[0].header.timestamp);
}

#[tokio::test]
async fn plan_control_over_udp() {
    let vehicle = UdpVehicle::start().await;
    let link = link::spawn(fast_config(vehicle.url()));
    let outcome = tokio::time::timeout(WAIT, link.plan_control(start_request()))
        .await
        .unwrap()
        .unwrap();
    assert_eq!(outcome.final_reply.r#type, PlanControlType::SUCCESS);
    assert_eq!(outcome.final_reply.info.to_string_lossy(), "plan loaded");
}

#[tokio::test]
async fn fixed_local_port_is_announced_and_kept() {
    let vehicle = UdpVehicle::start().await;
    let port = {
        let s = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
        s.local_addr().unwrap().port()
    };
    let url = format!(
        "udp://{}?local_port={port}&discovery={}",
        vehicle.addr,
        vehicle.discovery.port()
    );
    let link = link::spawn(fast_config(url.parse().unwrap()));
    wait_state(&link, WAIT, |s| s.up).await;
    let announces = vehicle.announces.lock().unwrap().clone();
    let Message::Announce(a) = &announces[0].message else {
        panic!()
    };
    assert_eq!(
        a.services.to_string_lossy(),
        format!("imc+udp://127.0.0.1:{port}/")
    );
}

#[tokio::test]
async fn silent_vehicle_means_rebind_and_reannounce() {
    let mut vehicle = UdpVehicle::start().await;
    let link = link::spawn(fast_config(vehicle.url()));
    wait_state(&link, WAIT, |s| s.up).await;
    vehicle.stop();
    let s = wait_state(&link, WAIT, |s| !s.up).await;
    assert_eq!(s.counters.reconnects, 0);
    // silence_timeout (2 s) ends the session; a new one starts on the same port.
    let s = wait_state(&link, WAIT, |s| s.counters.reconnects >= 1 && s.connected).await;
    assert!(s.last_error.unwrap().contains("no data"));
}
