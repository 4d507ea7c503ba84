//! One transport session (a TCP connection or a bound UDP socket): only moves bytes.

use std::net::{IpAddr, Ipv4Addr, Ipv6Addr, SocketAddr};
use std::time::Duration;

use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::tcp::{OwnedReadHalf, OwnedWriteHalf};
use tokio::net::{TcpStream, UdpSocket};

use crate::imc::{DecodeError, DecoderStats, Packet, StreamDecoder, decode_datagram};
use crate::link::error::{IoOp, LinkError};
use crate::link::udp::services_uri;
use crate::link::url::LinkUrl;

/// Read buffer size: one maximal IMC packet / UDP datagram.
const RX_BUF: usize = 65536;

/// What one socket read produced.
#[derive(Debug, Default)]
pub(crate) struct Received {
    /// Bytes read.
    pub bytes: usize,
    /// Decoded packets, in order.
    pub packets: Vec<Packet>,
    /// Frames with a bad CRC.
    pub crc_errors: u64,
    /// Bytes skipped while resynchronising.
    pub resync_bytes: u64,
    /// Other undecodable frames or datagrams.
    pub decode_errors: u64,
}

pub(crate) enum Session {
    Tcp {
        read: OwnedReadHalf,
        write: OwnedWriteHalf,
        decoder: StreamDecoder,
        seen: DecoderStats,
        buf: Vec<u8>,
    },
    Udp {
        socket: UdpSocket,
        peer: SocketAddr,
        discovery: Vec<SocketAddr>,
        services: String,
        buf: Vec<u8>,
    },
}

fn io(op: IoOp, peer: &str) -> impl FnOnce(std::io::Error) -> LinkError + '_ {
    move |source| LinkError::Io {
        op,
        peer: peer.to_owned(),
        source,
    }
}

async fn resolve(url: &LinkUrl) -> Result<SocketAddr, LinkError> {
    let authority = url.authority();
    let addrs: Vec<SocketAddr> = tokio::net::lookup_host(authority.as_str())
        .await
        .map_err(io(IoOp::Resolve, &authority))?
        .collect();
    // Prefer IPv4: DUNE's announced endpoints are IPv4.
    addrs
        .iter()
        .find(|a| a.is_ipv4())
        .or_else(|| addrs.first())
        .copied()
        .ok_or_else(|| LinkError::Io {
            op: IoOp::Resolve,
            peer: authority.clone(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "no address"),
        })
}

/// The local address the OS would use to reach `peer` (no packet is sent).
async fn local_ip_towards(peer: SocketAddr) -> IpAddr {
    let any: SocketAddr = if peer.is_ipv4() {
        (Ipv4Addr::UNSPECIFIED, 0).into()
    } else {
        (Ipv6Addr::UNSPECIFIED, 0).into()
    };
    let probe = async {
        let s = UdpSocket::bind(any).await.ok()?;
        s.connect(peer).await.ok()?;
        s.local_addr().ok().map(|a| a.ip())
    };
    match probe.await {
        Some(ip) if !ip.is_unspecified() => ip,
        _ if peer.is_ipv4() => IpAddr::V4(Ipv4Addr::LOCALHOST),
        _ => IpAddr::V6(Ipv6Addr::LOCALHOST),
    }
}

impl Session {
    /// Open a session to `url`. For UDP, `udp_port` is the port to bind (0: ephemeral);
    /// the port actually bound is returned with the session so later sessions reuse it.
    pub async fn open(
        url: LinkUrl,
        connect_timeout: Duration,
        udp_port: u16,
    ) -> Result<(Session, u16), LinkError> {
        let url = &url;
        let peer = resolve(url).await?;
        let peer_text = peer.to_string();
        match url {
            LinkUrl::Tcp { .. } => {
                let stream = tokio::time::timeout(connect_timeout, TcpStream::connect(peer))
                    .await
                    .map_err(|_| LinkError::Io {
                        op: IoOp::Connect,
                        peer: peer_text.clone(),
                        source: std::io::ErrorKind::TimedOut.into(),
                    })?
                    .map_err(io(IoOp::Connect, &peer_text))?;
                // Small frames (Heartbeat, PlanControl) must not wait for Nagle.
                stream
                    .set_nodelay(true)
                    .map_err(io(IoOp::Connect, &peer_text))?;
                let (read, write) = stream.into_split();
                let session = Session::Tcp {
                    read,
                    write,
                    decoder: StreamDecoder::new(),
                    seen: DecoderStats::default(),
                    buf: vec![0; RX_BUF],
                };
                Ok((session, udp_port))
            }
            LinkUrl::Udp {
                discovery,
                announce,
                ..
            } => {
                let ip = local_ip_towards(peer).await;
                let socket = UdpSocket::bind((ip, udp_port))
                    .await
                    .map_err(io(IoOp::Bind, &peer_text))?;
                let port = socket
                    .local_addr()
                    .map_err(io(IoOp::Bind, &peer_text))?
                    .port();
                let discovery = discovery
                    .iter()
                    .flat_map(|range| range.ports())
                    .map(|p| SocketAddr::new(peer.ip(), p))
                    .collect();
                let session = Session::Udp {
                    socket,
                    peer,
                    discovery,
                    services: match announce {
                        Some(a) => services_uri(IpAddr::V4(*a.ip()), a.port()),
                        None => services_uri(ip, port),
                    },
                    buf: vec![0; RX_BUF],
                };
                Ok((session, port))
            }
        }
    }

    /// The `services` string to announce (UDP only).
    pub fn services(&self) -> Option<&str> {
        match self {
            Session::Tcp { .. } => None,
            Session::Udp { services, .. } => Some(services),
        }
    }

    /// Wait for bytes and decode them. Cancel-safe (no bytes are lost if dropped while
    /// waiting).
    pub async fn recv(&mut self) -> Result<Received, LinkError> {
        match self {
            Session::Tcp {
                read,
                decoder,
                seen,
                buf,
                ..
            } => {
                let n = read.read(buf).await.map_err(|source| LinkError::Io {
                    op: IoOp::Read,
                    peer: read.peer_addr().map(|a| a.to_string()).unwrap_or_default(),
                    source,
                })?;
                if n == 0 {
                    return Err(LinkError::ConnectionClosed);
                }
                decoder.push(buf.get(..n).unwrap_or_default());
                let mut rx = Received {
                    bytes: n,
                    ..Received::default()
                };
                while let Some(item) = decoder.next_packet() {
                    // Payload errors are counted in the decoder stats below.
                    if let Ok(packet) = item {
                        rx.packets.push(packet);
                    }
                }
                let now = decoder.stats();
                rx.crc_errors = now.crc_errors.saturating_sub(seen.crc_errors);
                rx.resync_bytes = now.resync_bytes.saturating_sub(seen.resync_bytes);
                rx.decode_errors = now
                    .decode_errors
                    .saturating_sub(seen.decode_errors)
                    .saturating_add(now.length_errors.saturating_sub(seen.length_errors));
                *seen = now;
                Ok(rx)
            }
            Session::Udp {
                socket, peer, buf, ..
            } => loop {
                let (n, from) = socket
                    .recv_from(buf)
                    .await
                    .map_err(|source| LinkError::Io {
                        op: IoOp::Read,
                        peer: peer.to_string(),
                        source,
                    })?;
                // Only the vehicle host; strangers on our port are not the vehicle.
                if from.ip() != peer.ip() {
                    continue;
                }
                let mut rx = Received {
                    bytes: n,
                    ..Received::default()
                };
                match decode_datagram(buf.get(..n).unwrap_or_default()) {
                    Ok(packet) => rx.packets.push(packet),
                    Err(DecodeError::BadCrc { .. }) => rx.crc_errors = 1,
                    Err(_) => rx.decode_errors = 1,
                }
                return Ok(rx);
            },
        }
    }

    /// Send one encoded packet to the vehicle.
    pub async fn send(&mut self, bytes: &[u8], write_timeout: Duration) -> Result<(), LinkError> {
        match self {
            Session::Tcp { write, .. } => {
                let peer = write.peer_addr().map(|a| a.to_string()).unwrap_or_default();
                match tokio::time::timeout(write_timeout, write.write_all(bytes)).await {
                    Ok(Ok(())) => Ok(()),
                    Ok(Err(source)) => Err(LinkError::Io {
                        op: IoOp::Write,
                        peer,
                        source,
                    }),
                    Err(_) => Err(LinkError::Io {
                        op: IoOp::Write,
                        peer,
                        source: std::io::ErrorKind::TimedOut.into(),
                    }),
                }
            }
            Session::Udp { socket, peer, .. } => {
                socket
                    .send_to(bytes, *peer)
                    .await
                    .map_err(io(IoOp::Write, &peer.to_string()))?;
                Ok(())
            }
        }
    }

    /// Send one encoded Announce to every discovery port (UDP only). Returns how many
    /// datagrams went out; a discovery port nobody listens on is not an error.
    pub async fn send_announce(&mut self, bytes: &[u8]) -> usize {
        let Session::Udp {
            socket, discovery, ..
        } = self
        else {
            return 0;
        };
        let mut sent = 0;
        for target in discovery.iter() {
            if socket.send_to(bytes, *target).await.is_ok() {
                sent += 1;
            }
        }
        sent
    }
}
