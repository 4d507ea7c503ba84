//! A small fake DUNE vehicle for link tests (TCP server and UDP transport with
//! discovery), plus helpers. Loopback only, ephemeral ports.
#![allow(clippy::unwrap_used, dead_code)]

use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use imc_ros2::imc::{
    Announce, EstimatedState, Goto, Header, Message, Packet, PlanControl, PlanControlOp,
    PlanControlType, PlanDB, PlanDBType, SpeedUnits, StreamDecoder, SystemType, ZUnits,
    decode_datagram,
};
use imc_ros2::link::{LinkConfig, LinkHandle, LinkSnapshot, LinkUrl};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpListener, UdpSocket};
use tokio::sync::watch;
use tokio::task::JoinSet;

pub const VEHICLE_ID: u16 = 0x00D1;
pub const VEHICLE_NAME: &str = "fake-lauv";
pub const OWN_ID: u16 = 0x4001;

/// A Goto the simulator flies: to (`lat_deg`, `lon_deg`) at the surface, 1.2 m/s,
/// 1000 s timeout, no roll/pitch/yaw constraint (-1).
pub fn sim_goto(lat_deg: f64, lon_deg: f64) -> Goto {
    Goto {
        timeout: 1000,
        lat: lat_deg.to_radians(),
        lon: lon_deg.to_radians(),
        z: 0.0,
        z_units: ZUnits::DEPTH,
        speed: 1.2,
        speed_units: SpeedUnits::METERS_PS,
        roll: -1.0,
        pitch: -1.0,
        yaw: -1.0,
        ..Default::default()
    }
}

/// How the fake behaves; shared with the test so it can change behaviour mid-run.
#[derive(Default)]
pub struct Behaviour {
    /// PlanControl/PlanDB requests to ignore before answering.
    pub drop_requests: AtomicUsize,
    /// Never answer requests.
    pub mute: AtomicBool,
    /// Before the real replies, send look-alikes that must not count: a FAILURE with the
    /// same request id addressed to another CCU, and one with the same id but another op.
    pub decoy_replies: AtomicBool,
    /// Bytes to write into the stream before the next frame (TCP).
    pub inject: Mutex<Vec<u8>>,
    /// Every packet received from the link.
    pub received: Mutex<Vec<Packet>>,
}

impl Behaviour {
    pub fn received_where(&self, f: impl Fn(&Packet) -> bool) -> Vec<Packet> {
        self.received
            .lock()
            .unwrap()
            .iter()
            .filter(|p| f(p))
            .cloned()
            .collect()
    }
}

fn header(dst: u16) -> Header {
    Header {
        timestamp: 1_700_000_000.0,
        src: VEHICLE_ID,
        src_ent: 5,
        dst,
        dst_ent: 0xFF,
    }
}

fn estimated_state() -> Packet {
    Packet::new(
        header(0xFFFF),
        EstimatedState {
            lat: 0.7188,
            lon: -0.1519,
            x: 1.0,
            ..Default::default()
        },
    )
}

fn vehicle_announce() -> Packet {
    Packet::new(
        header(0),
        Announce {
            sys_name: VEHICLE_NAME.into(),
            sys_type: SystemType::UUV,
            owner: 0xFFFF,
            services: "imc+udp://127.0.0.1:6002/".into(),
            ..Default::default()
        },
    )
}

/// DUNE-like answers to a request packet: PlanControl START gives "plan loaded" then
/// "goto1: executing maneuver"; other ops one SUCCESS; PlanDB one IN_PROGRESS then SUCCESS.
fn answers(p: &Packet, b: &Behaviour) -> Vec<Packet> {
    if p.header.dst != VEHICLE_ID {
        return vec![]; // DUNE ignores requests not addressed to it
    }
    let is_request = match &p.message {
        Message::PlanControl(pc) => pc.r#type == PlanControlType::REQUEST,
        Message::PlanDB(db) => db.r#type == PlanDBType::REQUEST,
        _ => false,
    };
    if !is_request || b.mute.load(Ordering::SeqCst) {
        return vec![];
    }
    if b.drop_requests
        .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| n.checked_sub(1))
        .is_ok()
    {
        return vec![];
    }
    let reply_header = header(p.header.src);
    match &p.message {
        Message::PlanControl(pc) => {
            let reply = |info: &str| {
                Packet::new(
                    reply_header,
                    PlanControl {
                        r#type: PlanControlType::SUCCESS,
                        info: info.into(),
                        arg: None,
                        ..pc.clone()
                    },
                )
            };
            let mut out = vec![];
            if b.decoy_replies.load(Ordering::SeqCst) {
                let mut other_ccu = reply("not yours");
                other_ccu.header.dst = 0x4099;
                if let Message::PlanControl(pc) = &mut other_ccu.message {
                    pc.r#type = PlanControlType::FAILURE;
                }
                let mut other_op = reply("other op");
                if let Message::PlanControl(pc) = &mut other_op.message {
                    pc.op = PlanControlOp(pc.op.0.wrapping_add(1));
                    pc.r#type = PlanControlType::FAILURE;
                }
                out.extend([other_ccu, other_op]);
            }
            if pc.op == PlanControlOp::START {
                out.extend([reply("plan loaded"), reply("goto1: executing maneuver")]);
            } else {
                out.push(reply("OK"));
            }
            out
        }
        Message::PlanDB(db) => {
            let reply = |t: PlanDBType| {
                Packet::new(
                    reply_header,
                    PlanDB {
                        r#type: t,
                        arg: None,
                        ..db.clone()
                    },
                )
            };
            vec![reply(PlanDBType::IN_PROGRESS), reply(PlanDBType::SUCCESS)]
        }
        _ => vec![],
    }
}

/// A fake DUNE TCP server: EstimatedState at 20 Hz, an Announce at connect and every
/// second, echoes everything a client sends (as DUNE does), answers requests.
pub struct TcpVehicle {
    pub addr: SocketAddr,
    pub behaviour: Arc<Behaviour>,
    task: tokio::task::JoinHandle<()>,
}

impl TcpVehicle {
    pub async fn start() -> Self {
        Self::start_on(0, Arc::new(Behaviour::default())).await
    }

    pub async fn start_on(port: u16, behaviour: Arc<Behaviour>) -> Self {
        let listener = TcpListener::bind(("127.0.0.1", port)).await.unwrap();
        let addr = listener.local_addr().unwrap();
        let b = behaviour.clone();
        let task = tokio::spawn(async move {
            // Connection tasks live in the set: aborting the server drops them all, like a
            // process restart.
            let mut conns = JoinSet::new();
            loop {
                let Ok((stream, _)) = listener.accept().await else {
                    return;
                };
                conns.spawn(serve_tcp(stream, b.clone()));
            }
        });
        TcpVehicle {
            addr,
            behaviour,
            task,
        }
    }

    pub fn url(&self) -> LinkUrl {
        format!("tcp://{}", self.addr).parse().unwrap()
    }

    /// Kill the server and every connection (a vehicle crash).
    pub async fn stop(self) -> (u16, Arc<Behaviour>) {
        self.task.abort();
        let _ = self.task.await;
        (self.addr.port(), self.behaviour)
    }
}

async fn serve_tcp(stream: tokio::net::TcpStream, b: Arc<Behaviour>) {
    let (mut rd, mut wr) = stream.into_split();
    let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel::<Vec<u8>>();
    let b2 = b.clone();
    let tx2 = tx.clone();
    let reader = tokio::spawn(async move {
        let mut dec = StreamDecoder::new();
        let mut buf = vec![0u8; 4096];
        loop {
            let n = match rd.read(&mut buf).await {
                Ok(0) | Err(_) => return,
                Ok(n) => n,
            };
            dec.push(&buf[..n]);
            while let Some(item) = dec.next_packet() {
                let Ok(p) = item else { continue };
                b2.received.lock().unwrap().push(p.clone());
                // DUNE echoes what clients send back to every client.
                let _ = tx2.send(p.to_bytes().unwrap());
                for a in answers(&p, &b2) {
                    let _ = tx2.send(a.to_bytes().unwrap());
                }
            }
        }
    });
    let mut tick = tokio::time::interval(Duration::from_millis(50));
    let mut n = 0u64;
    let _ = wr.write_all(&vehicle_announce().to_bytes().unwrap()).await;
    loop {
        tokio::select! {
            _ = tick.tick() => {
                let garbage = std::mem::take(&mut *b.inject.lock().unwrap());
                if !garbage.is_empty() && wr.write_all(&garbage).await.is_err() {
                    break;
                }
                n += 1;
                let mut out = estimated_state().to_bytes().unwrap();
                if n.is_multiple_of(20) {
                    out.extend(vehicle_announce().to_bytes().unwrap());
                }
                if wr.write_all(&out).await.is_err() {
                    break;
                }
            }
            Some(bytes) = rx.recv() => {
                if wr.write_all(&bytes).await.is_err() {
                    break;
                }
            }
        }
    }
    reader.abort();
}

/// A fake DUNE UDP transport with a discovery port: sends nothing until an Announce with
/// `imc+udp://IP:PORT/` reached discovery *and* a packet from that system arrived on the
/// main port; then EstimatedState at 20 Hz to the announced port, and answers requests.
pub struct UdpVehicle {
    pub addr: SocketAddr,
    pub discovery: SocketAddr,
    pub behaviour: Arc<Behaviour>,
    /// Announces seen on the discovery port.
    pub announces: Arc<Mutex<Vec<Packet>>>,
    tasks: JoinSet<()>,
}

impl UdpVehicle {
    pub async fn start() -> Self {
        let main = Arc::new(UdpSocket::bind("127.0.0.1:0").await.unwrap());
        let disc = UdpSocket::bind("127.0.0.1:0").await.unwrap();
        let addr = main.local_addr().unwrap();
        let discovery = disc.local_addr().unwrap();
        let behaviour = Arc::new(Behaviour::default());
        let announces = Arc::new(Mutex::new(Vec::new()));
        let (peer_tx, peer_rx) = watch::channel::<Option<SocketAddr>>(None);
        let mut tasks = JoinSet::new();
        let ann = announces.clone();
        tasks.spawn(async move {
            let mut buf = vec![0u8; 4096];
            loop {
                let Ok((n, _)) = disc.recv_from(&mut buf).await else {
                    return;
                };
                if let Ok(p) = decode_datagram(&buf[..n]) {
                    if let Message::Announce(a) = &p.message {
                        let services = a.services.to_string_lossy().to_string();
                        if let Some(ep) = services
                            .split(';')
                            .find_map(|s| s.strip_prefix("imc+udp://"))
                            .and_then(|s| s.trim_end_matches('/').parse::<SocketAddr>().ok())
                        {
                            let _ = peer_tx.send(Some(ep));
                        }
                    }
                    ann.lock().unwrap().push(p);
                }
            }
        });
        let b = behaviour.clone();
        let sock = main.clone();
        let active = Arc::new(AtomicBool::new(false));
        let active2 = active.clone();
        let peer_rx2 = peer_rx.clone();
        tasks.spawn(async move {
            let mut buf = vec![0u8; 65536];
            loop {
                let Ok((n, _from)) = sock.recv_from(&mut buf).await else {
                    return;
                };
                let Ok(p) = decode_datagram(&buf[..n]) else {
                    continue;
                };
                // Like DUNE: drop traffic from systems that have not announced.
                let Some(peer) = *peer_rx2.borrow() else {
                    continue;
                };
                b.received.lock().unwrap().push(p.clone());
                active2.store(true, Ordering::SeqCst);
                for a in answers(&p, &b) {
                    let _ = sock.send_to(&a.to_bytes().unwrap(), peer).await;
                }
            }
        });
        tasks.spawn(async move {
            let mut tick = tokio::time::interval(Duration::from_millis(50));
            loop {
                tick.tick().await;
                let peer = *peer_rx.borrow();
                if let (Some(peer), true) = (peer, active.load(Ordering::SeqCst)) {
                    let _ = main
                        .send_to(&estimated_state().to_bytes().unwrap(), peer)
                        .await;
                }
            }
        });
        UdpVehicle {
            addr,
            discovery,
            behaviour,
            announces,
            tasks,
        }
    }

    pub fn url(&self) -> LinkUrl {
        format!("udp://{}?discovery={}", self.addr, self.discovery.port())
            .parse()
            .unwrap()
    }

    pub fn stop(&mut self) {
        self.tasks.abort_all();
    }
}

/// A link configuration with short periods so tests run in seconds.
pub fn fast_config(url: LinkUrl) -> LinkConfig {
    let mut c = LinkConfig::new(url, OWN_ID, "link-test");
    c.backoff_min = Duration::from_millis(50);
    c.backoff_max = Duration::from_millis(400);
    c.heartbeat_period = Duration::from_millis(200);
    c.announce_period = Duration::from_millis(500);
    c.request_retry_period = Duration::from_millis(200);
    c.request_deadline = Duration::from_secs(3);
    c.state_period = Duration::from_millis(50);
    c.silence_timeout = Duration::from_secs(2);
    c.rx_timeout = Duration::from_secs(1);
    c
}

/// Wait until the link state satisfies `f` (panics with the last state after `within`).
pub async fn wait_state(
    link: &LinkHandle,
    within: Duration,
    f: impl Fn(&LinkSnapshot) -> bool,
) -> LinkSnapshot {
    let mut rx = link.state();
    let result = tokio::time::timeout(within, async {
        loop {
            {
                let s = rx.borrow_and_update();
                if f(&s) {
                    return s.clone();
                }
            }
            if rx.changed().await.is_err() {
                return rx.borrow().clone();
            }
        }
    })
    .await;
    match result {
        Ok(s) if f(&s) => s,
        _ => panic!(
            "state condition not met within {within:?}: {:#?}",
            *link.state().borrow()
        ),
    }
}

/// Wait until `f` holds (polling every 20 ms), panicking after `within`.
pub async fn wait_for(within: Duration, what: &str, f: impl Fn() -> bool) {
    let deadline = tokio::time::Instant::now() + within;
    while !f() {
        if tokio::time::Instant::now() > deadline {
            panic!("timed out waiting for {what}");
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// A PlanControl START request of a one-Goto plan (request id 0: the link allocates).
pub fn start_request() -> PlanControl {
    PlanControl {
        r#type: PlanControlType::REQUEST,
        op: PlanControlOp::START,
        request_id: 0,
        plan_id: "p1".into(),
        arg: Some(Box::new(Message::Goto(Default::default()))),
        ..Default::default()
    }
}

/// A loopback TCP relay between the link and a vehicle that can inject bytes into the
/// vehicle-to-link direction (garbage "on the wire"). One client at a time; when either
/// side closes, both are closed.
pub struct Relay {
    pub addr: SocketAddr,
    pub inject: Arc<Mutex<Vec<u8>>>,
    task: tokio::task::JoinHandle<()>,
}

impl Relay {
    pub async fn start(target: SocketAddr) -> Self {
        let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
        let addr = listener.local_addr().unwrap();
        let inject: Arc<Mutex<Vec<u8>>> = Arc::default();
        let inj = inject.clone();
        let task = tokio::spawn(async move {
            let mut conns = JoinSet::new();
            loop {
                let Ok((client, _)) = listener.accept().await else {
                    return;
                };
                let inj = inj.clone();
                conns.spawn(async move {
                    let Ok(vehicle) = tokio::net::TcpStream::connect(target).await else {
                        return;
                    };
                    let (mut cr, mut cw) = client.into_split();
                    let (mut vr, mut vw) = vehicle.into_split();
                    let up = async move {
                        let _ = tokio::io::copy(&mut cr, &mut vw).await;
                    };
                    let down = async move {
                        let mut buf = vec![0u8; 65536];
                        loop {
                            let n = match vr.read(&mut buf).await {
                                Ok(0) | Err(_) => return,
                                Ok(n) => n,
                            };
                            let garbage = std::mem::take(&mut *inj.lock().unwrap());
                            if !garbage.is_empty() && cw.write_all(&garbage).await.is_err() {
                                return;
                            }
                            if cw.write_all(&buf[..n]).await.is_err() {
                                return;
                            }
                        }
                    };
                    tokio::select! {
                        _ = up => {}
                        _ = down => {}
                    }
                });
            }
        });
        Relay { addr, inject, task }
    }

    pub fn url(&self) -> LinkUrl {
        format!("tcp://{}", self.addr).parse().unwrap()
    }
}

impl Drop for Relay {
    fn drop(&mut self) {
        self.task.abort();
    }
}

/// Bytes that can never contain an IMC sync pair (every byte odd, so no 0x54 or 0xFE),
/// followed by a Heartbeat frame with a broken CRC.
pub fn garbage(len: usize) -> Vec<u8> {
    let mut junk: Vec<u8> = (0..len).map(|i| (i as u8).wrapping_mul(37) | 1).collect();
    let mut bad = Packet::new(Header::default(), imc_ros2::imc::Heartbeat {})
        .to_bytes()
        .unwrap();
    if let Some(last) = bad.last_mut() {
        *last ^= 0xFF;
    }
    junk.extend(bad);
    junk
}
