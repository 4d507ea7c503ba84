//! Running simulated vehicles: one driver task per vehicle owning its
//! [`SimVehicle`], its servers, its log and its fault schedule, controlled through a
//! [`SimHandle`]. A [`Team`] is several of them in one process.
//!
//! The driver reads the wall clock (epoch seconds) and steps the vehicle at 100 Hz;
//! everything else is in the sans-IO [`SimVehicle`].

use std::net::{IpAddr, SocketAddr};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use tokio::net::{TcpListener, UdpSocket};
use tokio::sync::{broadcast, mpsc, oneshot, watch};
use tokio::task::JoinHandle;

use crate::clock::monotonic_now;
use crate::imc::lsf::LsfWriter;
use crate::imc::{PlanControlStateLastOutcome, PlanControlStateState, VehicleStateOpMode};

use super::config::{ConfigError, SimTeamVehicle, TeamConfig};
use super::engine::SimVehicle;
use super::faults::{FaultError, SimFault, TimedFault};
use super::model::ModelState;
use super::server::udp::PeerTable;
use super::server::{BusFrame, Inbound, tcp, udp};

/// Errors of the running simulator.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// Invalid configuration.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A socket could not be bound.
    #[error("cannot bind {what} on {addr}: {source}")]
    Bind {
        /// Which socket.
        what: &'static str,
        /// Address tried.
        addr: SocketAddr,
        /// Cause.
        source: std::io::Error,
    },
    /// The log could not be created.
    #[error("cannot create log {path}: {source}")]
    Log {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The fault was refused.
    #[error(transparent)]
    Fault(#[from] FaultError),
    /// The vehicle task has ended.
    #[error("simulated vehicle '{0}' is not running")]
    Stopped(String),
}

/// What a running vehicle looks like right now (for tests and tools).
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleSnapshot {
    /// Op mode.
    pub op_mode: VehicleStateOpMode,
    /// Plan engine state.
    pub plan_state: PlanControlStateState,
    /// Last plan outcome.
    pub last_outcome: PlanControlStateLastOutcome,
    /// Kinematic state.
    pub state: ModelState,
    /// False during a link-drop fault.
    pub link_up: bool,
}

enum Command {
    Inject(SimFault, oneshot::Sender<Result<(), FaultError>>),
    Snapshot(oneshot::Sender<VehicleSnapshot>),
}

/// Handle on one running simulated vehicle.
#[derive(Debug)]
pub struct SimHandle {
    name: String,
    imc_id: u16,
    tcp_addr: SocketAddr,
    udp_addr: Option<SocketAddr>,
    discovery_addr: Option<SocketAddr>,
    discovery_unavailable: Option<Vec<u16>>,
    commands: mpsc::Sender<Command>,
    shutdown: watch::Sender<bool>,
    task: JoinHandle<()>,
}

async fn bind_udp(what: &'static str, addr: SocketAddr) -> Result<UdpSocket, SimError> {
    UdpSocket::bind(addr)
        .await
        .map_err(|source| SimError::Bind { what, addr, source })
}

/// The discovery socket: the configured port (which must be free), else the
/// first free of `candidates`, else none (DUNE: "no available ports", and it
/// keeps running).
async fn bind_discovery(
    bind: IpAddr,
    port: Option<u16>,
    candidates: &[u16],
) -> Result<Option<UdpSocket>, SimError> {
    if let Some(p) = port {
        return bind_udp("discovery", SocketAddr::new(bind, p))
            .await
            .map(Some);
    }
    for &p in candidates {
        if let Ok(s) = UdpSocket::bind(SocketAddr::new(bind, p)).await {
            return Ok(Some(s));
        }
    }
    Ok(None)
}

/// `30100-30104` for a run of consecutive ports, else `a,b,c`.
pub fn port_list(ports: &[u16]) -> String {
    let consecutive = ports
        .windows(2)
        .all(|w| matches!(w, [a, b] if a.checked_add(1) == Some(*b)));
    match (ports.first(), ports.last()) {
        (Some(first), Some(last)) if consecutive && ports.len() > 1 => format!("{first}-{last}"),
        _ => ports
            .iter()
            .map(u16::to_string)
            .collect::<Vec<_>>()
            .join(","),
    }
}

/// DUNE-like Announce services (local variant: loopback URLs).
fn services(cfg: &SimTeamVehicle, udp: Option<SocketAddr>) -> String {
    let ip = if cfg.bind.is_unspecified() {
        IpAddr::from([127, 0, 0, 1])
    } else {
        cfg.bind
    };
    let mut s = vec![
        format!("dune://0.0.0.0/uid/{}{:05}", std::process::id(), cfg.imc_id),
        format!(
            "dune://0.0.0.0/version/lauv_sim-{}",
            env!("CARGO_PKG_VERSION")
        ),
        "imc+info://0.0.0.0/version/5.4.31".to_owned(),
    ];
    if let Some(u) = udp {
        s.push(format!("imc+udp://{ip}:{}/", u.port()));
    }
    s.sort();
    s.join(";")
}

impl SimHandle {
    /// Binds the vehicle's sockets and starts it. `log_dir`: write
    /// `<log_dir>/<name>/Data.lsf` with every frame sent and received.
    pub async fn spawn(
        cfg: &SimTeamVehicle,
        log_dir: Option<&Path>,
    ) -> Result<SimHandle, SimError> {
        let mut engine_cfg = cfg.to_engine()?;
        let tcp_addr = SocketAddr::new(cfg.bind, cfg.tcp_port);
        let listener = TcpListener::bind(tcp_addr)
            .await
            .map_err(|source| SimError::Bind {
                what: "TCP server",
                addr: tcp_addr,
                source,
            })?;
        let tcp_addr = listener.local_addr().unwrap_or(tcp_addr);
        let udp_socket = match cfg.udp_port {
            Some(p) => Some(bind_udp("UDP transport", SocketAddr::new(cfg.bind, p)).await?),
            None => None,
        };
        let udp_addr = udp_socket.as_ref().and_then(|s| s.local_addr().ok());
        let discovery = match udp_socket {
            Some(_) => bind_discovery(cfg.bind, cfg.discovery_port, &cfg.discovery_ports).await?,
            None => None,
        };
        let discovery_addr = discovery.as_ref().and_then(|s| s.local_addr().ok());
        let discovery_unavailable =
            (udp_socket.is_some() && discovery.is_none()).then(|| cfg.discovery_ports.clone());
        if discovery_unavailable.is_some() {
            // Once per vehicle, at start: nothing retries the ports later (DUNE neither).
            tracing::warn!(
                "{}: no free discovery port in {} on {}: running without a discovery \
                 listener (TCP, the UDP transport and Announces still work; peers that \
                 only announce to those ports are not heard)",
                cfg.name,
                port_list(&cfg.discovery_ports),
                cfg.bind
            );
        }
        let log = match log_dir {
            Some(dir) => {
                let folder = dir.join(&cfg.name);
                let path = folder.join("Data.lsf");
                std::fs::create_dir_all(&folder).map_err(|source| SimError::Log {
                    path: path.clone(),
                    source,
                })?;
                Some(LsfWriter::create(&path).map_err(|source| SimError::Log { path, source })?)
            }
            None => None,
        };
        engine_cfg.services = services(cfg, udp_addr);
        let (bus, _) = broadcast::channel::<BusFrame>(4096);
        let (inbound_tx, inbound_rx) = mpsc::channel::<Inbound>(1024);
        let (shutdown_tx, shutdown_rx) = watch::channel(false);
        let (cmd_tx, cmd_rx) = mpsc::channel(64);
        tokio::spawn(tcp::serve(
            listener,
            bus.clone(),
            inbound_tx.clone(),
            shutdown_rx.clone(),
        ));
        if let Some(sock) = udp_socket {
            let peers = Arc::new(Mutex::new(PeerTable::default()));
            let refresh = Duration::from_secs_f64(cfg.udp_contact_refresh_s.max(0.01));
            if let Some(disc) = discovery {
                tokio::spawn(udp::discovery(
                    disc,
                    cfg.imc_id,
                    peers.clone(),
                    inbound_tx.clone(),
                    shutdown_rx.clone(),
                ));
            }
            tokio::spawn(udp::transport(
                sock,
                peers,
                refresh,
                bus.subscribe(),
                inbound_tx.clone(),
                shutdown_rx.clone(),
            ));
            let own_disc = discovery_addr.map(|a| a.port());
            let targets: Vec<SocketAddr> = cfg
                .announce_ports
                .iter()
                .filter(|&&p| Some(p) != own_disc)
                .map(|&p| SocketAddr::from(([127, 0, 0, 1], p)))
                .collect();
            let ann = bind_udp("announce", SocketAddr::from(([127, 0, 0, 1], 0))).await?;
            tokio::spawn(udp::announcer(
                ann,
                cfg.imc_id,
                targets,
                bus.subscribe(),
                shutdown_rx.clone(),
            ));
        }
        drop(inbound_tx);
        let driver = Driver {
            vehicle: SimVehicle::new(engine_cfg),
            bus,
            log,
            faults: cfg.faults.clone(),
            started: monotonic_now(),
        };
        let task = tokio::spawn(driver.run(inbound_rx, cmd_rx, shutdown_rx));
        tracing::info!(name = %cfg.name, imc_id = cfg.imc_id, %tcp_addr, ?udp_addr, ?discovery_addr, "simulated vehicle running");
        Ok(SimHandle {
            name: cfg.name.clone(),
            imc_id: cfg.imc_id,
            tcp_addr,
            udp_addr,
            discovery_addr,
            discovery_unavailable,
            commands: cmd_tx,
            shutdown: shutdown_tx,
            task,
        })
    }

    /// System name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// IMC address.
    pub fn imc_id(&self) -> u16 {
        self.imc_id
    }

    /// Bound TCP server address.
    pub fn tcp_addr(&self) -> SocketAddr {
        self.tcp_addr
    }

    /// Bound UDP transport address (None without UDP).
    pub fn udp_addr(&self) -> Option<SocketAddr> {
        self.udp_addr
    }

    /// Bound discovery address (None without UDP, or when no port was free).
    pub fn discovery_addr(&self) -> Option<SocketAddr> {
        self.discovery_addr
    }

    /// The discovery ports that were all taken when the vehicle started (it runs
    /// without a discovery listener), or None.
    pub fn discovery_unavailable(&self) -> Option<&[u16]> {
        self.discovery_unavailable.as_deref()
    }

    /// Applies a fault now.
    pub async fn inject(&self, fault: SimFault) -> Result<(), SimError> {
        let (tx, rx) = oneshot::channel();
        let stopped = || SimError::Stopped(self.name.clone());
        self.commands
            .send(Command::Inject(fault, tx))
            .await
            .map_err(|_| stopped())?;
        rx.await.map_err(|_| stopped())?.map_err(SimError::from)
    }

    /// The vehicle's current state.
    pub async fn snapshot(&self) -> Result<VehicleSnapshot, SimError> {
        let (tx, rx) = oneshot::channel();
        let stopped = || SimError::Stopped(self.name.clone());
        self.commands
            .send(Command::Snapshot(tx))
            .await
            .map_err(|_| stopped())?;
        rx.await.map_err(|_| stopped())
    }

    /// Stops the vehicle, closes its sockets and flushes its log.
    pub async fn shutdown(self) {
        let _ = self.shutdown.send(true);
        let _ = self.task.await;
    }
}

struct Driver {
    vehicle: SimVehicle,
    bus: broadcast::Sender<BusFrame>,
    log: Option<LsfWriter<std::fs::File>>,
    faults: Vec<TimedFault>,
    started: f64,
}

impl Driver {
    async fn run(
        mut self,
        mut inbound: mpsc::Receiver<Inbound>,
        mut commands: mpsc::Receiver<Command>,
        mut shutdown: watch::Receiver<bool>,
    ) {
        let mut tick = tokio::time::interval(Duration::from_millis(10));
        tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
        let mut flush = tokio::time::interval(Duration::from_secs(5));
        self.faults.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
        self.faults.reverse();
        loop {
            tokio::select! {
                _ = tick.tick() => {
                    let now = monotonic_now();
                    self.timed_faults(now);
                    self.vehicle.step(now);
                    self.flush_outputs(now);
                }
                Some(inb) = inbound.recv() => {
                    let now = monotonic_now();
                    if self.vehicle.link_up(now) {
                        // DUNE's loopback: what a peer sends is on the bus for every
                        // transport that forwards its type, the sender included.
                        self.publish(&inb.packet);
                        self.vehicle.handle_packet(&inb.packet, now);
                        self.flush_outputs(now);
                    }
                }
                Some(cmd) = commands.recv() => {
                    let now = monotonic_now();
                    match cmd {
                        Command::Inject(f, reply) => {
                            let _ = reply.send(self.vehicle.inject(&f, now));
                        }
                        Command::Snapshot(reply) => {
                            let v = &self.vehicle;
                            let _ = reply.send(VehicleSnapshot {
                                op_mode: v.op_mode(),
                                plan_state: v.plan_state(),
                                last_outcome: v.last_outcome(),
                                state: v.state(),
                                link_up: v.link_up(now),
                            });
                        }
                    }
                    self.flush_outputs(now);
                }
                _ = flush.tick() => {
                    if let Some(l) = self.log.as_mut()
                        && let Err(e) = l.flush()
                    {
                        tracing::warn!(error = %e, "log flush failed; logging stopped");
                        self.log = None;
                    }
                }
                _ = shutdown.changed() => break,
            }
        }
        if let Some(l) = self.log.take()
            && let Err(e) = l.finish()
        {
            tracing::warn!(error = %e, "log close failed");
        }
    }

    fn timed_faults(&mut self, now: f64) {
        while self
            .faults
            .last()
            .is_some_and(|f| now >= self.started + f.at_s)
        {
            if let Some(f) = self.faults.pop()
                && let Err(e) = self.vehicle.inject(&f.fault, now)
            {
                tracing::warn!(error = %e, "timed fault refused");
            }
        }
    }

    fn publish(&mut self, pkt: &crate::imc::Packet) {
        let Some(frame) = BusFrame::encode(pkt) else {
            return;
        };
        if let Some(l) = self.log.as_mut()
            && l.write_frame(&frame.bytes).is_err()
        {
            self.log = None;
        }
        // No receiver (no client connected) is not an error.
        let _ = self.bus.send(frame);
    }

    fn flush_outputs(&mut self, now: f64) {
        let up = self.vehicle.link_up(now);
        while let Some(pkt) = self.vehicle.poll_output() {
            if up {
                self.publish(&pkt);
            }
        }
    }
}

/// Several simulated vehicles in one process.
#[derive(Debug)]
pub struct Team {
    sims: Vec<SimHandle>,
}

impl Team {
    /// Starts every vehicle of `cfg` (validated first). On a bind error the vehicles
    /// already started are shut down again.
    pub async fn start(cfg: &TeamConfig) -> Result<Team, SimError> {
        cfg.validate()?;
        let mut sims = Vec::with_capacity(cfg.vehicles.len());
        for v in &cfg.vehicles {
            match SimHandle::spawn(v, cfg.log_dir.as_deref()).await {
                Ok(h) => sims.push(h),
                Err(e) => {
                    for h in sims {
                        h.shutdown().await;
                    }
                    return Err(e);
                }
            }
        }
        Ok(Team { sims })
    }

    /// The vehicles, in configuration order.
    pub fn sims(&self) -> &[SimHandle] {
        &self.sims
    }

    /// The vehicle named `name`.
    pub fn get(&self, name: &str) -> Option<&SimHandle> {
        self.sims.iter().find(|s| s.name == name)
    }

    /// Stops every vehicle.
    pub async fn shutdown(self) {
        for s in self.sims {
            s.shutdown().await;
        }
    }
}
