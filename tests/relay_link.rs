//! The impairment relay on loopback: a link through it (delay, cut, corruption) and
//! seeded UDP loss/duplication/reordering counts.
#![allow(clippy::unwrap_used)]

mod link_support;

use std::net::SocketAddr;
use std::time::Duration;

use imc_ros2::link::{self, LinkUrl};
use imc_ros2::relay::{Cut, Impairment, ImpairmentConfig, Relay, Transport};
use link_support::*;
use tokio::net::{TcpListener, UdpSocket};

const WAIT: Duration = Duration::from_secs(15);

async fn tcp_relay(config: ImpairmentConfig, target: SocketAddr) -> (Relay, LinkUrl) {
    let up = Impairment::new(config.clone(), 1).unwrap();
    let down = Impairment::new(config, 2).unwrap();
    let relay = Relay::new(up, down);
    let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let url = format!("tcp://{}", listener.local_addr().unwrap())
        .parse()
        .unwrap();
    let r = relay.clone();
    tokio::spawn(async move { r.run_tcp(listener, target).await });
    (relay, url)
}

#[tokio::test]
async fn link_works_through_a_delayed_relay() {
    let vehicle = TcpVehicle::start().await;
    let mut c = ImpairmentConfig::new(Transport::Tcp);
    c.delay = Duration::from_millis(100);
    c.jitter = Duration::from_millis(30);
    let (relay, url) = tcp_relay(c, vehicle.addr).await;
    let link = link::spawn(fast_config(url));
    let s = wait_state(&link, WAIT, |s| {
        s.up && s.vehicle_imc_id == Some(VEHICLE_ID) && s.counters.rx_packets > 20
    })
    .await;
    assert_eq!((s.counters.crc_errors, s.counters.resync_bytes), (0, 0));
    // Heartbeats went up through the relay, telemetry came down.
    let b = vehicle.behaviour.clone();
    wait_for(WAIT, "heartbeat at the vehicle", || {
        !b.received_where(|_| true).is_empty()
    })
    .await;
    let st = relay.stats();
    assert!(st.up.forwarded > 0 && st.down.forwarded > 0, "{st:?}");
    assert_eq!(st.connections, 1);
    link.shutdown();
}

#[tokio::test]
async fn a_cut_takes_the_link_down_and_it_recovers() {
    let vehicle = TcpVehicle::start().await;
    let mut c = ImpairmentConfig::new(Transport::Tcp);
    c.cuts = vec![Cut {
        start: Duration::from_millis(1500),
        length: Duration::from_millis(2000),
    }];
    let (relay, url) = tcp_relay(c, vehicle.addr).await;
    let link = link::spawn(fast_config(url));
    wait_state(&link, WAIT, |s| s.up).await;
    let down = wait_state(&link, WAIT, |s| !s.up).await;
    assert!(relay.stats().cut_connections >= 1, "{:?}", relay.stats());
    assert_eq!(down.counters.reconnects, 0);
    // Back up on a new connection after the cut: fresh packets, a reconnect.
    let s = wait_state(&link, WAIT, |s| {
        s.up && s.counters.reconnects >= 1 && s.counters.rx_packets > down.counters.rx_packets + 5
    })
    .await;
    assert!(s.connected);
    assert!(relay.stats().connections >= 2, "{:?}", relay.stats());
    link.shutdown();
}

#[tokio::test]
async fn corruption_raises_crc_and_resync_counters_but_link_stays_up() {
    let vehicle = TcpVehicle::start().await;
    let mut c = ImpairmentConfig::new(Transport::Tcp);
    c.corrupt = 0.0005;
    let (relay, url) = tcp_relay(c, vehicle.addr).await;
    let link = link::spawn(fast_config(url));
    let s = wait_state(&link, WAIT, |s| {
        s.up && s.counters.crc_errors > 0 && s.counters.resync_bytes > 0
    })
    .await;
    assert!(relay.stats().down.corrupted > 0);
    let before = s.counters.rx_packets;
    tokio::time::sleep(Duration::from_millis(500)).await;
    let after = link.state().borrow().clone();
    assert!(after.up, "{after:?}");
    assert!(after.counters.rx_packets > before, "packets keep coming");
    link.shutdown();
}

/// Send `n` numbered datagrams through a UDP relay to a counting target; returns the
/// relay and the sequence numbers the target received, in arrival order.
async fn udp_run(config: ImpairmentConfig, seed: u64, n: u32) -> (Relay, Vec<u32>) {
    let target = UdpSocket::bind("127.0.0.1:0").await.unwrap();
    let relay_socket = UdpSocket::bind("127.0.0.1:0").await.unwrap();
    let relay_addr = relay_socket.local_addr().unwrap();
    let up = Impairment::new(config.clone(), seed).unwrap();
    let down = Impairment::new(config, seed + 1).unwrap();
    let relay = Relay::new(up, down);
    let r = relay.clone();
    let target_addr = target.local_addr().unwrap();
    tokio::spawn(async move { r.run_udp(relay_socket, target_addr).await });
    let client = UdpSocket::bind("127.0.0.1:0").await.unwrap();
    // Receive while sending: the kernel buffer holds only a few hundred small datagrams.
    let target = std::sync::Arc::new(target);
    let rx = target.clone();
    let receiver = tokio::spawn(async move {
        let mut got = Vec::new();
        let mut buf = [0u8; 64];
        while let Ok(Ok((len, _))) =
            tokio::time::timeout(Duration::from_millis(500), rx.recv_from(&mut buf)).await
        {
            got.push(u32::from_le_bytes(buf[..len].try_into().unwrap()));
        }
        got
    });
    for i in 0..n {
        client.send_to(&i.to_le_bytes(), relay_addr).await.unwrap();
        if i % 50 == 49 {
            tokio::time::sleep(Duration::from_millis(2)).await;
        }
    }
    let got = receiver.await.unwrap();
    // The reply path: the target answers the relay, the relay passes it to the client.
    target.send_to(b"pong", relay_addr).await.unwrap();
    let mut reply = [0u8; 8];
    let (len, _) = tokio::time::timeout(WAIT, client.recv_from(&mut reply))
        .await
        .unwrap()
        .unwrap();
    assert_eq!(&reply[..len], b"pong");
    (relay, got)
}

#[tokio::test]
async fn udp_loss_duplication_reordering_counts_are_seeded() {
    let mut c = ImpairmentConfig::new(Transport::Udp);
    c.loss = 0.05;
    c.duplicate = 0.05;
    c.reorder = 0.05;
    c.reorder_hold = Duration::from_millis(30);
    let n = 2000;
    let (relay, got) = udp_run(c.clone(), 7, n).await;
    let st = relay.stats().up;
    assert_eq!(st.received, u64::from(n));
    // Binomial(2000, 0.05): mean 100, sd ~10; 5 sd either side.
    for (what, count) in [
        ("dropped", st.dropped),
        ("duplicated", st.duplicated),
        ("reordered", st.reordered),
    ] {
        assert!((50..=150).contains(&count), "{what} {count}");
    }
    assert_eq!(got.len() as u64, st.forwarded, "target got every delivery");
    let inversions = got.windows(2).filter(|w| w[0] > w[1]).count();
    assert!(inversions > 0, "some datagrams overtaken");
    // Same seed, same decisions.
    let (again, _) = udp_run(c, 7, n).await;
    assert_eq!(again.stats().up, st);
}
