//! TCP server like DUNE's `Transports.TCP.Server`: raw IMC frames back to back, no
//! handshake; every client gets every forwarded message of the bus; whatever a client
//! sends is decoded (garbage skipped byte by byte) and handed to the vehicle. A
//! client whose write fails or stalls for 5 s is dropped, as DUNE does.

use std::sync::Arc;
use std::time::Duration;

use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{Semaphore, broadcast, mpsc, watch};

use crate::imc::StreamDecoder;

use super::{BusFrame, Inbound, TCP_FORWARD};

/// Most simultaneous clients; more are refused (closed at once).
pub const MAX_CLIENTS: usize = 64;
/// Send timeout per frame, as DUNE's 5 s socket timeouts.
const WRITE_TIMEOUT: Duration = Duration::from_secs(5);

/// Accepts clients until `shutdown` turns true.
pub async fn serve(
    listener: TcpListener,
    bus: broadcast::Sender<BusFrame>,
    inbound: mpsc::Sender<Inbound>,
    mut shutdown: watch::Receiver<bool>,
) {
    let slots = Arc::new(Semaphore::new(MAX_CLIENTS));
    loop {
        tokio::select! {
            accepted = listener.accept() => {
                let Ok((stream, peer)) = accepted else {
                    // Accept errors (e.g. too many open files) are transient: keep serving.
                    tokio::time::sleep(Duration::from_millis(50)).await;
                    continue;
                };
                let Ok(permit) = slots.clone().try_acquire_owned() else {
                    tracing::warn!(%peer, "too many TCP clients, connection refused");
                    continue;
                };
                tracing::debug!(%peer, "TCP client connected");
                let rx = bus.subscribe();
                let inbound = inbound.clone();
                let shutdown = shutdown.clone();
                tokio::spawn(async move {
                    client(stream, rx, inbound, shutdown).await;
                    tracing::debug!(%peer, "TCP client gone");
                    drop(permit);
                });
            }
            _ = shutdown.changed() => break,
        }
    }
}

async fn client(
    stream: TcpStream,
    mut bus: broadcast::Receiver<BusFrame>,
    inbound: mpsc::Sender<Inbound>,
    mut shutdown: watch::Receiver<bool>,
) {
    let _ = stream.set_nodelay(true);
    let (mut rd, mut wr) = stream.into_split();
    let mut decoder = StreamDecoder::new();
    let mut buf = vec![0u8; 16 * 1024];
    loop {
        tokio::select! {
            read = rd.read(&mut buf) => {
                let n = match read {
                    Ok(0) | Err(_) => break,
                    Ok(n) => n,
                };
                decoder.push(buf.get(..n).unwrap_or_default());
                while let Some(next) = decoder.next_packet() {
                    // Payload errors concern one frame: skip it.
                    let Ok(packet) = next else { continue };
                    if inbound.send(Inbound { packet, via: "tcp" }).await.is_err() {
                        return;
                    }
                }
            }
            frame = bus.recv() => match frame {
                Ok(f) if TCP_FORWARD.contains(&f.id) => {
                    match tokio::time::timeout(WRITE_TIMEOUT, wr.write_all(&f.bytes)).await {
                        Ok(Ok(())) => {}
                        _ => break,
                    }
                }
                Ok(_) => {}
                // A slow client misses frames rather than stalling the vehicle.
                Err(broadcast::error::RecvError::Lagged(n)) => {
                    tracing::debug!(missed = n, "TCP client lagging");
                }
                Err(broadcast::error::RecvError::Closed) => break,
            },
            _ = shutdown.changed() => break,
        }
    }
}
