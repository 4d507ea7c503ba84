//! Link over loopback TCP against an in-test fake DUNE TCP server.
#![allow(clippy::unwrap_used)]

mod link_support;

use std::sync::atomic::Ordering;
use std::time::Duration;

use imc_ros2::imc::{Heartbeat, Message, PlanControlType, PlanDB, PlanDBOp, PlanDBType};
use imc_ros2::link::{self, LinkError};
use link_support::*;

const WAIT: Duration = Duration::from_secs(10);

#[tokio::test]
async fn data_flows_identity_learned_heartbeats_sent() {
    let vehicle = TcpVehicle::start().await;
    let link = link::spawn(fast_config(vehicle.url()));
    let mut packets = link.subscribe();
    let s = wait_state(&link, WAIT, |s| {
        s.up && s.vehicle_imc_id == Some(VEHICLE_ID) && s.vehicle_name.is_some()
    })
    .await;
    assert!(s.connected);
    assert_eq!(s.vehicle_name.as_deref(), Some(VEHICLE_NAME));
    assert_eq!(s.identity_mismatch, None);
    assert!(s.last_rx_age_s.unwrap() < 1.0);
    let p = tokio::time::timeout(WAIT, packets.recv())
        .await
        .unwrap()
        .unwrap();
    assert_eq!(p.header.src, VEHICLE_ID);
    // Heartbeats go out with our identity, addressed to the vehicle once it is known.
    let b = vehicle.behaviour.clone();
    wait_for(WAIT, "heartbeat to the vehicle", || {
        !b.received_where(|p| {
            matches!(p.message, Message::Heartbeat(_)) && p.header.dst == VEHICLE_ID
        })
        .is_empty()
    })
    .await;
    for p in b.received_where(|_| true) {
        assert_eq!(p.header.src, OWN_ID);
        assert!(p.header.timestamp > 1.6e9, "timestamp is epoch time");
    }
    // Echoes of our heartbeats are dropped, not delivered.
    let s = wait_state(&link, WAIT, |s| {
        s.counters.echoes_dropped > 0 && s.counters.rx_packets > 5
    })
    .await;
    let c = &s.counters;
    assert!(c.rx_packets > 5 && c.rx_bytes > 5 * 22, "{c:?}");
    assert!(c.tx_packets >= 1 && c.tx_bytes >= 22, "{c:?}");
    assert_eq!((c.crc_errors, c.resync_bytes, c.reconnects), (0, 0, 0));
    while let Ok(p) = packets.try_recv() {
        assert_ne!(p.header.src, OWN_ID, "echo delivered to subscribers");
    }
    link.shutdown();
    tokio::time::timeout(WAIT, link.closed()).await.unwrap();
}

#[tokio::test]
async fn send_fills_header() {
    let vehicle = TcpVehicle::start().await;
    let link = link::spawn(fast_config(vehicle.url()));
    wait_state(&link, WAIT, |s| s.vehicle_imc_id.is_some()).await;
    link.send(Message::Abort(Default::default())).unwrap();
    let b = vehicle.behaviour.clone();
    wait_for(WAIT, "abort", || {
        !b.received_where(|p| matches!(p.message, Message::Abort(_)))
            .is_empty()
    })
    .await;
    let abort = b.received_where(|p| matches!(p.message, Message::Abort(_)))[0].clone();
    assert_eq!(
        (abort.header.src, abort.header.src_ent, abort.header.dst),
        (OWN_ID, 0xFF, VEHICLE_ID)
    );
}

#[tokio::test]
async fn plan_control_acknowledged_later_replies_reach_subscribers() {
    let vehicle = TcpVehicle::start().await;
    let link = link::spawn(fast_config(vehicle.url()));
    let mut packets = link.subscribe();
    let outcome = tokio::time::timeout(WAIT, link.plan_control(start_request()))
        .await
        .unwrap()
        .unwrap();
    assert_ne!(outcome.request_id, 0, "link allocates an id");
    assert_eq!(outcome.attempts, 1);
    assert_eq!(outcome.final_reply.r#type, PlanControlType::SUCCESS);
    assert_eq!(outcome.final_reply.info.to_string_lossy(), "plan loaded");
    assert_eq!(outcome.replies.len(), 1);
    // The second reply ("executing maneuver") is not part of the outcome but arrives.
    let executing = tokio::time::timeout(WAIT, async {
        loop {
            if let Ok(p) = packets.recv().await
                && let Message::PlanControl(pc) = &p.message
                && pc.info.to_string_lossy().contains("executing")
            {
                return pc.clone();
            }
        }
    })
    .await
    .unwrap();
    assert_eq!(executing.request_id, outcome.request_id);
    // Two requests get distinct ids; a caller-chosen id is kept.
    let second = link.plan_control(start_request()).await.unwrap();
    assert_ne!(second.request_id, outcome.request_id);
    let mut own = start_request();
    own.request_id = 4242;
    assert_eq!(link.plan_control(own).await.unwrap().request_id, 4242);
    let s = link.state().borrow().clone();
    assert_eq!((s.counters.retries, s.counters.requests_failed), (0, 0));
}

#[tokio::test]
async fn replies_to_others_or_for_another_op_do_not_count() {
    let vehicle = TcpVehicle::start().await;
    vehicle
        .behaviour
        .decoy_replies
        .store(true, Ordering::SeqCst);
    let link = link::spawn(fast_config(vehicle.url()));
    let mut packets = link.subscribe();
    let outcome = link.plan_control(start_request()).await.unwrap();
    assert_eq!(outcome.final_reply.r#type, PlanControlType::SUCCESS);
    assert_eq!(outcome.final_reply.info.to_string_lossy(), "plan loaded");
    assert_eq!(outcome.replies.len(), 1);
    // The decoys did arrive (subscribers see everything), they just did not match.
    let mut decoys = 0;
    while let Ok(p) = packets.try_recv() {
        if let Message::PlanControl(pc) = &p.message
            && pc.r#type == PlanControlType::FAILURE
        {
            decoys += 1;
        }
    }
    assert_eq!(decoys, 2);
}

#[tokio::test]
async fn lost_requests_are_resent_until_acknowledged() {
    let vehicle = TcpVehicle::start().await;
    vehicle.behaviour.drop_requests.store(2, Ordering::SeqCst);
    let link = link::spawn(fast_config(vehicle.url()));
    let outcome = link.plan_control(start_request()).await.unwrap();
    assert_eq!(outcome.attempts, 3);
    let s = link.state().borrow().clone();
    assert_eq!(s.counters.retries, 2);
    // All three attempts carried the same request id, addressed to the vehicle.
    let sent = vehicle
        .behaviour
        .received_where(|p| matches!(p.message, Message::PlanControl(_)));
    assert_eq!(sent.len(), 3);
    for p in sent {
        let Message::PlanControl(pc) = p.message else {
            unreachable!()
        };
        assert_eq!(pc.request_id, outcome.request_id);
        assert_eq!(p.header.dst, VEHICLE_ID);
    }
}

#[tokio::test]
async fn unanswered_request_fails_at_deadline() {
    let vehicle = TcpVehicle::start().await;
    vehicle.behaviour.mute.store(true, Ordering::SeqCst);
    let mut config = fast_config(vehicle.url());
    config.request_deadline = Duration::from_millis(900);
    let link = link::spawn(config);
    let started = tokio::time::Instant::now();
    let err = tokio::time::timeout(WAIT, link.plan_control(start_request()))
        .await
        .unwrap()
        .unwrap_err();
    match err {
        LinkError::Timeout { attempts, .. } => assert!(attempts >= 2, "{attempts}"),
        other => panic!("{other:?}"),
    }
    assert!(started.elapsed() < Duration::from_secs(5));
    let s = wait_state(&link, WAIT, |s| s.counters.requests_failed == 1).await;
    assert!(s.counters.retries >= 1);
}

#[tokio::test]
async fn plan_db_in_progress_then_success() {
    let vehicle = TcpVehicle::start().await;
    let link = link::spawn(fast_config(vehicle.url()));
    let request = PlanDB {
        r#type: PlanDBType::REQUEST,
        op: PlanDBOp::GET_STATE,
        ..Default::default()
    };
    let outcome = link.plan_db(request).await.unwrap();
    assert_eq!(outcome.replies.len(), 2);
    assert_eq!(outcome.replies[0].r#type, PlanDBType::IN_PROGRESS);
    assert_eq!(outcome.final_reply.r#type, PlanDBType::SUCCESS);
    assert_eq!(outcome.final_reply.op, PlanDBOp::GET_STATE);
}

#[tokio::test]
async fn a_reply_is_not_a_request() {
    let vehicle = TcpVehicle::start().await;
    let link = link::spawn(fast_config(vehicle.url()));
    let mut pc = start_request();
    pc.r#type = PlanControlType::SUCCESS;
    assert!(matches!(
        link.plan_control(pc).await,
        Err(LinkError::NotARequest { r#type: 1 })
    ));
}

#[tokio::test]
async fn reconnects_after_vehicle_restart() {
    let vehicle = TcpVehicle::start().await;
    let link = link::spawn(fast_config(vehicle.url()));
    wait_state(&link, WAIT, |s| s.up).await;
    let (port, behaviour) = vehicle.stop().await;
    let s = wait_state(&link, WAIT, |s| !s.connected).await;
    assert!(s.last_error.is_some());
    assert_eq!(s.counters.reconnects, 0);
    // Down for a while: connection attempts fail and are counted.
    wait_state(&link, WAIT, |s| s.counters.connect_failures >= 1).await;
    assert!(matches!(
        link.send(Message::Heartbeat(Heartbeat {})),
        Err(LinkError::NotConnected)
    ));
    let vehicle = TcpVehicle::start_on(port, behaviour).await;
    let s = wait_state(&link, WAIT, |s| {
        s.connected && s.up && s.counters.reconnects == 1
    })
    .await;
    assert_eq!(s.vehicle_imc_id, Some(VEHICLE_ID));
    // Commands work on the new connection.
    let outcome = link.plan_control(start_request()).await.unwrap();
    assert_eq!(outcome.final_reply.r#type, PlanControlType::SUCCESS);
    drop(vehicle);
}

#[tokio::test]
async fn garbage_mid_stream_is_skipped_and_counted() {
    let vehicle = TcpVehicle::start().await;
    let link = link::spawn(fast_config(vehicle.url()));
    wait_state(&link, WAIT, |s| s.up).await;
    // Plain garbage (odd bytes: no sync pair in it), then a frame with a broken CRC, then a
    // lone 0xFE that pairs with the next real frame's first byte into a false sync.
    let mut junk: Vec<u8> = (0..200u8).map(|i| i.wrapping_mul(7) | 1).collect();
    let mut bad = imc_ros2::imc::Packet::new(Default::default(), Heartbeat {})
        .to_bytes()
        .unwrap();
    let last = bad.len() - 1;
    bad[last] ^= 0xFF;
    junk.extend(bad);
    junk.push(0xFE);
    let junk_len = junk.len() as u64;
    *vehicle.behaviour.inject.lock().unwrap() = junk;
    let s = wait_state(&link, WAIT, |s| s.counters.crc_errors >= 1).await;
    assert!(
        s.counters.resync_bytes >= 200 && s.counters.resync_bytes <= junk_len,
        "{s:?}"
    );
    // Data keeps flowing on the same connection.
    let before = s.counters.rx_packets;
    let s = wait_state(&link, WAIT, |s| s.counters.rx_packets > before + 5).await;
    assert!(s.connected && s.up);
    assert_eq!(s.counters.reconnects, 0);
}

#[tokio::test]
async fn configured_identity_mismatch_is_reported() {
    let vehicle = TcpVehicle::start().await;
    let mut config = fast_config(vehicle.url());
    config.vehicle_imc_id = Some(VEHICLE_ID);
    config.vehicle_name = Some("lauv-xplore-1".into());
    let link = link::spawn(config);
    let s = wait_state(&link, WAIT, |s| s.identity_mismatch.is_some()).await;
    assert!(s.identity_mismatch.unwrap().contains(VEHICLE_NAME));
    // Configuration wins.
    assert_eq!(s.vehicle_name.as_deref(), Some("lauv-xplore-1"));
}

#[tokio::test]
async fn nothing_hangs_without_a_vehicle() {
    // A port nobody listens on: bind, learn the port, close.
    let port = {
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        l.local_addr().unwrap().port()
    };
    let mut config = fast_config(format!("tcp://127.0.0.1:{port}").parse().unwrap());
    config.request_deadline = Duration::from_millis(500);
    let link = link::spawn(config);
    let err = tokio::time::timeout(WAIT, link.plan_control(start_request()))
        .await
        .unwrap()
        .unwrap_err();
    assert!(
        matches!(err, LinkError::Timeout { attempts: 0, .. }),
        "{err:?}"
    );
    let s = wait_state(&link, WAIT, |s| s.counters.connect_failures >= 2).await;
    assert!(!s.connected && !s.up);
    assert!(matches!(
        link.send(Message::Heartbeat(Heartbeat {})),
        Err(LinkError::NotConnected)
    ));
    // Shutdown fails what is in flight and stops the driver.
    let pending = link.plan_control(start_request());
    link.shutdown();
    assert!(matches!(
        tokio::time::timeout(WAIT, pending).await.unwrap(),
        Err(LinkError::Closed)
    ));
    tokio::time::timeout(WAIT, link.closed()).await.unwrap();
    assert!(matches!(
        link.send(Message::Heartbeat(Heartbeat {})),
        Err(LinkError::Closed)
    ));
}

#[tokio::test]
async fn invalid_config_gives_a_closed_handle() {
    let mut config = fast_config("tcp://127.0.0.1:6006".parse().unwrap());
    config.own_imc_id = 0x00D1;
    assert!(matches!(
        link::try_spawn(config.clone()),
        Err(LinkError::InvalidConfig {
            field: "own_imc_id",
            ..
        })
    ));
    let link = link::spawn(config);
    assert!(link.state().borrow().last_error.is_some());
    assert!(matches!(
        link.plan_control(start_request()).await,
        Err(LinkError::Closed)
    ));
}

#[tokio::test]
async fn garbage_on_the_wire_through_a_relay() {
    let vehicle = TcpVehicle::start().await;
    let relay = Relay::start(vehicle.addr).await;
    let link = link::spawn(fast_config(relay.url()));
    wait_state(&link, WAIT, |s| s.up).await;
    for _ in 0..3 {
        relay.inject.lock().unwrap().extend(garbage(100));
        tokio::time::sleep(Duration::from_millis(120)).await;
    }
    let s = wait_state(&link, WAIT, |s| s.counters.crc_errors >= 3).await;
    assert!(s.counters.resync_bytes >= 300, "{:?}", s.counters);
    let before = s.counters.rx_packets;
    let s = wait_state(&link, WAIT, |s| s.counters.rx_packets > before + 5).await;
    assert!(s.up);
    assert_eq!(s.counters.reconnects, 0);
}

#[test]
fn spawn_outside_a_runtime_does_not_panic() {
    let config = fast_config("tcp://127.0.0.1:6006".parse().unwrap());
    assert!(matches!(
        link::try_spawn(config.clone()),
        Err(LinkError::NoRuntime)
    ));
    let link = link::spawn(config);
    assert!(link.state().borrow().last_error.is_some());
    assert!(matches!(
        link.send(Message::Heartbeat(Heartbeat {})),
        Err(LinkError::Closed)
    ));
}
