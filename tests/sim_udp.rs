//! UDP with DUNE's announce rule, and the simulator's own .lsf log.
#![allow(clippy::unwrap_used)]

mod sim_support;

use std::time::{Duration, Instant};

use imc_ros2::clock::epoch_now;
use imc_ros2::imc::{
    Announce, Header, Heartbeat, Message, Packet, PlanControlOp, PlanControlType, StreamDecoder,
    SystemType, decode_datagram,
};
use imc_ros2::sim::team::SimHandle;
use sim_support::*;
use tokio::net::UdpSocket;

async fn drain(sock: &UdpSocket, d: Duration) -> Vec<Packet> {
    let mut out = Vec::new();
    let mut buf = vec![0u8; 65535];
    let end = Instant::now() + d;
    while let Some(left) = end.checked_duration_since(Instant::now()) {
        match tokio::time::timeout(left, sock.recv_from(&mut buf)).await {
            Ok(Ok((n, _))) => {
                if let Ok(p) = decode_datagram(&buf[..n]) {
                    out.push(p);
                }
            }
            _ => break,
        }
    }
    out
}

fn hb(now: f64) -> Packet {
    Packet::new(
        Header {
            timestamp: now,
            src: CLIENT,
            src_ent: 0xFF,
            dst: VEHICLE,
            dst_ent: 0xFF,
        },
        Heartbeat {},
    )
}

#[tokio::test]
async fn udp_needs_an_announce_then_telemetry_flows_at_2_hz() {
    let sim = SimHandle::spawn(&test_vehicle("lauv-udp", VEHICLE), None)
        .await
        .unwrap();
    let udp = sim.udp_addr().unwrap();
    let disc = sim.discovery_addr().unwrap();
    assert!(udp.ip().is_loopback() && disc.ip().is_loopback());
    let me = UdpSocket::bind("127.0.0.1:0").await.unwrap();
    let my_port = me.local_addr().unwrap().port();
    // Heartbeats alone never get an answer.
    for _ in 0..5 {
        me.send_to(&hb(epoch_now()).to_bytes().unwrap(), udp)
            .await
            .unwrap();
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let nothing = drain(&me, Duration::from_millis(800)).await;
    assert!(
        nothing.is_empty(),
        "{} datagrams before any Announce",
        nothing.len()
    );
    // Announce ourselves on the discovery port, then keep sending.
    let ann = Announce {
        sys_name: "udp-test".into(),
        sys_type: SystemType::CCU,
        owner: 0xFFFF,
        services: format!("imc+udp://127.0.0.1:{my_port}/").as_str().into(),
        ..Default::default()
    };
    let ann_pkt = Packet::new(
        Header {
            timestamp: epoch_now(),
            src: CLIENT,
            src_ent: 0xFF,
            dst: 0,
            dst_ent: 0xFF,
        },
        ann,
    );
    me.send_to(&ann_pkt.to_bytes().unwrap(), disc)
        .await
        .unwrap();
    let start = Instant::now();
    let mut got = Vec::new();
    while start.elapsed() < Duration::from_secs(4) {
        me.send_to(&hb(epoch_now()).to_bytes().unwrap(), udp)
            .await
            .unwrap();
        got.extend(drain(&me, Duration::from_millis(200)).await);
    }
    let first_es = got
        .iter()
        .position(|p| p.message.id() == 350)
        .expect("no EstimatedState over UDP");
    let es: Vec<f64> = got[first_es..]
        .iter()
        .filter(|p| p.message.id() == 350)
        .map(|p| p.header.timestamp)
        .collect();
    let span = es.last().unwrap() - es.first().unwrap();
    let rate = (es.len() as f64 - 1.0) / span;
    assert!(
        es.len() >= 4 && rate > 1.5 && rate < 2.6,
        "EstimatedState {} over {span:.1} s = {rate:.2} Hz",
        es.len()
    );
    assert!(got.iter().any(|p| p.message.id() == 500), "no VehicleState");
    assert!(
        got.iter()
            .any(|p| p.message.id() == 150 && p.header.src == VEHICLE),
        "no Heartbeat from the vehicle"
    );
    assert!(
        got.iter().all(|p| p.message.id() != 151),
        "Announce is not sent over the UDP transport"
    );
    // A request over UDP is answered over UDP.
    let req = packet_to(
        VEHICLE,
        request(PlanControlOp::STOP, 31, "", None),
        epoch_now(),
    );
    me.send_to(&req.to_bytes().unwrap(), udp).await.unwrap();
    let after = drain(&me, Duration::from_millis(800)).await;
    assert!(after.iter().any(|p| matches!(&p.message, Message::PlanControl(pc) if pc.request_id == 31 && pc.r#type == PlanControlType::FAILURE)));
    sim.shutdown().await;
}

#[tokio::test]
async fn log_holds_every_frame_sent_and_received() {
    let dir = tempfile::tempdir().unwrap();
    let sim = SimHandle::spawn(&test_vehicle("lauv-log", VEHICLE), Some(dir.path()))
        .await
        .unwrap();
    let mut c = TcpClient::connect(sim.tcp_addr()).await;
    c.recv_until(Duration::from_secs(3), |p| {
        op_mode_of(p) == Some(imc_ros2::imc::VehicleStateOpMode::SERVICE)
    })
    .await
    .unwrap();
    c.collect(Duration::from_secs(1)).await;
    c.send(&packet_to(
        VEHICLE,
        request(PlanControlOp::STOP, 3, "", None),
        epoch_now(),
    ))
    .await;
    c.recv_until(
        Duration::from_secs(3),
        |p| matches!(&p.message, Message::PlanControl(pc) if pc.r#type == PlanControlType::FAILURE),
    )
    .await
    .unwrap();
    sim.shutdown().await;
    let bytes = std::fs::read(dir.path().join("lauv-log").join("Data.lsf")).unwrap();
    let mut dec = StreamDecoder::new();
    dec.push(&bytes);
    let mut pkts = Vec::new();
    while let Some(r) = dec.next_packet() {
        pkts.push(r.unwrap());
    }
    assert_eq!(
        dec.stats().resync_bytes,
        0,
        "log is not clean back-to-back frames"
    );
    let n_es = pkts.iter().filter(|p| p.message.id() == 350).count();
    assert!(n_es >= 15, "{n_es} EstimatedState in the log");
    assert!(
        pkts.iter()
            .any(|p| p.header.src == CLIENT && p.message.id() == 559),
        "received request not logged"
    );
    assert!(
        pkts.iter()
            .any(|p| p.header.src == VEHICLE && p.message.id() == 559),
        "reply not logged"
    );
}
