//! UDP transport with DUNE's announce rule, plus the discovery and announce sockets.
//!
//! * Discovery socket: accepts Announce datagrams only (≤ 4096 bytes), drops one
//!   whose header timestamp repeats the previous from the same sender IP, ignores the
//!   vehicle's own, and records each announced `imc+udp://IP:PORT/` service. The
//!   first Announce of an IMC address fixes its services for the life of the process
//!   (DUNE's node table is insert-only).
//! * UDP socket: a datagram is accepted only from an announced IMC address whose
//!   source IP is one of its announced IPs; others are dropped silently. Peers that
//!   sent something within 30 s become active at the next contact refresh (DUNE: every
//!   5 s) and then receive every forwarded message at their announced port, with
//!   DUNE's rate limiters (EstimatedState 2 Hz).
//! * Announce: the vehicle's Announce goes to 127.0.0.1 on the announce ports.

use std::collections::HashMap;
use std::net::{IpAddr, SocketAddr};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use tokio::net::UdpSocket;
use tokio::sync::{broadcast, mpsc, watch};

use crate::imc::{Message, decode_datagram};

use super::{BusFrame, Inbound, UDP_FORWARD, UDP_RATE_LIMITS};

/// A peer without packets for this long goes inactive (DUNE `Contact Timeout`).
pub const CONTACT_TIMEOUT: Duration = Duration::from_secs(30);
/// Most peers remembered (the table is insert-only, so it is bounded).
pub const MAX_PEERS: usize = 256;
/// Discovery reads at most this many bytes per datagram, like DUNE.
pub const DISCOVERY_MAX: usize = 4096;

#[derive(Debug, Clone, Default)]
struct Peer {
    services: Vec<SocketAddr>,
    last_rx: Option<Instant>,
    active: bool,
}

/// Announced peers, shared by the discovery and UDP tasks.
#[derive(Debug, Default)]
pub struct PeerTable {
    peers: HashMap<u16, Peer>,
    last_ts: HashMap<IpAddr, f64>,
}

impl PeerTable {
    /// Addresses currently receiving telemetry.
    pub fn active_destinations(&self) -> Vec<SocketAddr> {
        let mut v: Vec<SocketAddr> = self
            .peers
            .values()
            .filter(|p| p.active)
            .flat_map(|p| p.services.iter().copied())
            .collect();
        v.sort();
        v.dedup();
        v
    }
}

/// `imc+udp://IP:PORT/` entries of an Announce `services` text.
pub fn udp_services(services: &str) -> Vec<SocketAddr> {
    services
        .split(';')
        .filter_map(|s| s.trim().strip_prefix("imc+udp://"))
        .filter_map(|rest| rest.trim_end_matches('/').parse::<SocketAddr>().ok())
        .take(16)
        .collect()
}

/// The discovery task: see the module documentation.
pub async fn discovery(
    socket: UdpSocket,
    own_id: u16,
    peers: Arc<Mutex<PeerTable>>,
    inbound: mpsc::Sender<Inbound>,
    mut shutdown: watch::Receiver<bool>,
) {
    let mut buf = vec![0u8; DISCOVERY_MAX];
    loop {
        let (n, from) = tokio::select! {
            r = socket.recv_from(&mut buf) => match r {
                Ok(x) => x,
                // ICMP errors from earlier sends show up here on some systems.
                Err(_) => continue,
            },
            _ = shutdown.changed() => return,
        };
        let Ok(packet) = decode_datagram(buf.get(..n).unwrap_or_default()) else {
            continue;
        };
        let Message::Announce(a) = &packet.message else {
            continue;
        };
        if packet.header.src == own_id {
            continue;
        }
        {
            let Ok(mut t) = peers.lock() else { return };
            if t.last_ts.get(&from.ip()) == Some(&packet.header.timestamp) {
                continue;
            }
            if t.last_ts.len() < MAX_PEERS || t.last_ts.contains_key(&from.ip()) {
                t.last_ts.insert(from.ip(), packet.header.timestamp);
            }
            let services = udp_services(&a.services.to_string_lossy());
            if !services.is_empty()
                && t.peers.len() < MAX_PEERS
                && !t.peers.contains_key(&packet.header.src)
            {
                t.peers.insert(
                    packet.header.src,
                    Peer {
                        services,
                        ..Peer::default()
                    },
                );
            }
        }
        if inbound
            .send(Inbound {
                packet,
                via: "discovery",
            })
            .await
            .is_err()
        {
            return;
        }
    }
}

/// The UDP transport task: see the module documentation.
pub async fn transport(
    socket: UdpSocket,
    peers: Arc<Mutex<PeerTable>>,
    contact_refresh: Duration,
    mut bus: broadcast::Receiver<BusFrame>,
    inbound: mpsc::Sender<Inbound>,
    mut shutdown: watch::Receiver<bool>,
) {
    let mut buf = vec![0u8; 65535];
    let mut refresh = tokio::time::interval(contact_refresh.max(Duration::from_millis(10)));
    refresh.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let mut destinations: Vec<SocketAddr> = Vec::new();
    let mut last_sent: HashMap<(u16, u8), Instant> = HashMap::new();
    loop {
        tokio::select! {
            r = socket.recv_from(&mut buf) => {
                let Ok((n, from)) = r else { continue };
                let Ok(packet) = decode_datagram(buf.get(..n).unwrap_or_default()) else { continue };
                let known = {
                    let Ok(mut t) = peers.lock() else { return };
                    match t.peers.get_mut(&packet.header.src) {
                        Some(p) if p.services.iter().any(|s| s.ip() == from.ip()) => {
                            p.last_rx = Some(Instant::now());
                            true
                        }
                        _ => false,
                    }
                };
                if known && inbound.send(Inbound { packet, via: "udp" }).await.is_err() {
                    return;
                }
            }
            _ = refresh.tick() => {
                let Ok(mut t) = peers.lock() else { return };
                let now = Instant::now();
                for p in t.peers.values_mut() {
                    p.active = p.last_rx.is_some_and(|r| now.duration_since(r) < CONTACT_TIMEOUT);
                }
                destinations = t.active_destinations();
            }
            frame = bus.recv() => match frame {
                Ok(f) if UDP_FORWARD.contains(&f.id) && !destinations.is_empty() => {
                    if let Some(&(_, hz)) = UDP_RATE_LIMITS.iter().find(|(id, _)| *id == f.id) {
                        let now = Instant::now();
                        let key = (f.id, f.src_ent);
                        let min_gap = Duration::from_secs_f64(1.0 / hz);
                        // Small slack so a 20 Hz source yields a steady 2 Hz.
                        if last_sent.get(&key).is_some_and(|t| now.duration_since(*t) + Duration::from_millis(10) < min_gap) {
                            continue;
                        }
                        last_sent.insert(key, now);
                    }
                    for d in &destinations {
                        // A peer that went away costs nothing: errors are per datagram.
                        let _ = socket.send_to(&f.bytes, d).await;
                    }
                }
                Ok(_) => {}
                Err(broadcast::error::RecvError::Lagged(_)) => {}
                Err(broadcast::error::RecvError::Closed) => return,
            },
            _ = shutdown.changed() => return,
        }
    }
}

/// Sends every Announce of the vehicle `own_id` on the bus to `targets`
/// (127.0.0.1 discovery ports).
pub async fn announcer(
    socket: UdpSocket,
    own_id: u16,
    targets: Vec<SocketAddr>,
    mut bus: broadcast::Receiver<BusFrame>,
    mut shutdown: watch::Receiver<bool>,
) {
    loop {
        tokio::select! {
            frame = bus.recv() => match frame {
                Ok(f) if f.id == crate::imc::Announce::ID && f.src == own_id => {
                    for t in &targets {
                        let _ = socket.send_to(&f.bytes, t).await;
                    }
                }
                Ok(_) | Err(broadcast::error::RecvError::Lagged(_)) => {}
                Err(broadcast::error::RecvError::Closed) => return,
            },
            _ = shutdown.changed() => return,
        }
    }
}
