//! The thin tokio part of the relay: sockets in, [`Impairment::schedule`] decides,
//! timers deliver. One [`Relay`] holds both directions' models and the counters.

use std::io;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use tokio::io::{AsyncRead, AsyncReadExt, AsyncWrite, AsyncWriteExt};
use tokio::net::{TcpListener, TcpStream, UdpSocket};
use tokio::sync::mpsc;
use tokio::time::Instant;

use crate::relay::impairment::{Impairment, ImpairmentCounters};

/// How long connecting to the target may take before the client is dropped.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(5);
/// How often a TCP connection checks whether a cut has begun.
const CUT_POLL: Duration = Duration::from_millis(20);
/// Deliveries queued per TCP direction before reading pauses (backpressure).
const QUEUE: usize = 4096;

/// A snapshot of the relay's counters.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RelayStats {
    /// Client to target.
    pub up: ImpairmentCounters,
    /// Target to client.
    pub down: ImpairmentCounters,
    /// TCP connections relayed (accepted outside a cut and connected to the target).
    pub connections: u64,
    /// TCP connections closed because a cut began, or refused during one.
    pub cut_connections: u64,
    /// UDP datagrams from the target dropped because no client had spoken yet.
    pub no_client: u64,
}

#[derive(Debug)]
struct Shared {
    up: Mutex<Impairment>,
    down: Mutex<Impairment>,
    start: Instant,
    connections: AtomicU64,
    cut_connections: AtomicU64,
    no_client: AtomicU64,
}

/// A relay: both directions' models and the counters; clone to share.
#[derive(Debug, Clone)]
pub struct Relay {
    shared: Arc<Shared>,
}

fn lock(m: &Mutex<Impairment>) -> MutexGuard<'_, Impairment> {
    // A poisoned lock only means a task panicked mid-update; the model stays usable.
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl Relay {
    /// A relay with `up` (client to target) and `down` (target to client) models; its
    /// clock (for delays and cut windows) starts now.
    pub fn new(up: Impairment, down: Impairment) -> Self {
        Relay {
            shared: Arc::new(Shared {
                up: Mutex::new(up),
                down: Mutex::new(down),
                start: Instant::now(),
                connections: AtomicU64::new(0),
                cut_connections: AtomicU64::new(0),
                no_client: AtomicU64::new(0),
            }),
        }
    }

    /// The counters so far.
    pub fn stats(&self) -> RelayStats {
        let s = &self.shared;
        RelayStats {
            up: lock(&s.up).counters().clone(),
            down: lock(&s.down).counters().clone(),
            connections: s.connections.load(Ordering::Relaxed),
            cut_connections: s.cut_connections.load(Ordering::Relaxed),
            no_client: s.no_client.load(Ordering::Relaxed),
        }
    }

    fn now(&self) -> Duration {
        self.shared.start.elapsed()
    }

    fn cut_active(&self) -> bool {
        lock(&self.shared.up).cut_active(self.now())
    }

    /// Relay TCP: accept clients on `listener`, connect each to `target`, shape both
    /// directions. Runs until accepting fails.
    pub async fn run_tcp(&self, listener: TcpListener, target: SocketAddr) -> io::Result<()> {
        loop {
            let (client, _) = listener.accept().await?;
            if self.cut_active() {
                self.shared.cut_connections.fetch_add(1, Ordering::Relaxed);
                drop(client);
                continue;
            }
            let relay = self.clone();
            tokio::spawn(async move { relay.serve_tcp(client, target).await });
        }
    }

    async fn serve_tcp(self, client: TcpStream, target: SocketAddr) {
        let Ok(Ok(vehicle)) =
            tokio::time::timeout(CONNECT_TIMEOUT, TcpStream::connect(target)).await
        else {
            return;
        };
        self.shared.connections.fetch_add(1, Ordering::Relaxed);
        // Latency is what this relay shapes; Nagle would add its own.
        let _ = client.set_nodelay(true);
        let _ = vehicle.set_nodelay(true);
        lock(&self.shared.up).reset_stream();
        lock(&self.shared.down).reset_stream();
        let (cr, cw) = client.into_split();
        let (vr, vw) = vehicle.into_split();
        let cut_watch = async {
            loop {
                tokio::time::sleep(CUT_POLL).await;
                if self.cut_active() {
                    self.shared.cut_connections.fetch_add(1, Ordering::Relaxed);
                    return;
                }
            }
        };
        // Whichever ends first (a side closed, or a cut) closes both sockets.
        tokio::select! {
            _ = self.pump(cr, vw, true) => {}
            _ = self.pump(vr, cw, false) => {}
            _ = cut_watch => {}
        }
    }

    async fn pump<R, W>(&self, mut reader: R, mut writer: W, up: bool)
    where
        R: AsyncRead + Unpin,
        W: AsyncWrite + Unpin,
    {
        let (tx, mut rx) = mpsc::channel::<(Duration, Vec<u8>)>(QUEUE);
        let read = async move {
            let mut buf = vec![0u8; 16 * 1024];
            loop {
                let n = match reader.read(&mut buf).await {
                    Ok(0) | Err(_) => return,
                    Ok(n) => n,
                };
                let chunk = buf.get(..n).unwrap_or_default();
                let out = self.model(up).schedule(self.now(), chunk);
                for delivery in out {
                    if tx.send(delivery).await.is_err() {
                        return;
                    }
                }
            }
        };
        let start = self.shared.start;
        let write = async move {
            while let Some((at, bytes)) = rx.recv().await {
                tokio::time::sleep_until(start + at).await;
                if writer.write_all(&bytes).await.is_err() {
                    return;
                }
            }
            let _ = writer.shutdown().await;
        };
        tokio::join!(read, write);
    }

    fn model(&self, up: bool) -> MutexGuard<'_, Impairment> {
        lock(if up {
            &self.shared.up
        } else {
            &self.shared.down
        })
    }

    /// Relay UDP on one socket: datagrams from `target` go to the last client seen, every
    /// other datagram makes its sender the client and goes to `target`. Runs until the
    /// socket fails.
    pub async fn run_udp(&self, socket: UdpSocket, target: SocketAddr) -> io::Result<()> {
        let socket = Arc::new(socket);
        let mut client: Option<SocketAddr> = None;
        let mut buf = vec![0u8; 65_536];
        loop {
            let (n, from) = socket.recv_from(&mut buf).await?;
            let datagram = buf.get(..n).unwrap_or_default();
            let (up, dest) = if from == target {
                (false, client)
            } else {
                client = Some(from);
                (true, Some(target))
            };
            let Some(dest) = dest else {
                self.shared.no_client.fetch_add(1, Ordering::Relaxed);
                continue;
            };
            let out = self.model(up).schedule(self.now(), datagram);
            for (at, bytes) in out {
                let socket = socket.clone();
                let when = self.shared.start + at;
                // One timer per datagram: deliveries may overtake each other (reordering).
                tokio::spawn(async move {
                    tokio::time::sleep_until(when).await;
                    let _ = socket.send_to(&bytes, dest).await;
                });
            }
        }
    }
}
