//! [`LinkSnapshot`] and [`LinkCounters`]: what the driver publishes on its watch channel.

use crate::clock::Time;

use crate::link::url::LinkUrl;

/// Running totals of a link since it was spawned (never reset by reconnects).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct LinkCounters {
    /// Valid packets received (echoes of our own packets included).
    pub rx_packets: u64,
    /// Bytes received (all bytes read from the socket, valid or not).
    pub rx_bytes: u64,
    /// Packets sent (each resend counts).
    pub tx_packets: u64,
    /// Bytes sent.
    pub tx_bytes: u64,
    /// Frames dropped because their CRC did not match.
    pub crc_errors: u64,
    /// Bytes skipped while resynchronising on a stream (garbage between frames).
    pub resync_bytes: u64,
    /// Frames or datagrams dropped for other reasons (bad payload, bad datagram, ...).
    pub decode_errors: u64,
    /// Echoes of our own packets (`src` == our address) dropped.
    pub echoes_dropped: u64,
    /// New sessions after a lost one (TCP reconnect, UDP rebind + re-announce).
    pub reconnects: u64,
    /// Failed connection attempts (connect or bind errors).
    pub connect_failures: u64,
    /// Request resends (attempts after the first).
    pub retries: u64,
    /// Requests that were never acknowledged before their deadline.
    pub requests_failed: u64,
}

/// A snapshot of a link, published by the driver on every change of connection, liveness
/// or identity, and at least every `state_period` while counters move.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkSnapshot {
    /// The link URL.
    pub url: LinkUrl,
    /// A transport session exists (TCP connected / UDP socket bound).
    pub connected: bool,
    /// Some packet from the vehicle arrived within `rx_timeout`.
    pub up: bool,
    /// When the last valid packet arrived ([`crate::clock::monotonic_now`]).
    pub last_rx: Option<Time>,
    /// Seconds since the last valid packet, as of this snapshot.
    pub last_rx_age_s: Option<f64>,
    /// The vehicle's IMC address (configured or learned).
    pub vehicle_imc_id: Option<u16>,
    /// The vehicle's system name (configured or learned).
    pub vehicle_name: Option<String>,
    /// A mismatch between configured and observed identity, if any.
    pub identity_mismatch: Option<String>,
    /// Why the last session ended or the last connection attempt failed.
    pub last_error: Option<String>,
    /// The running totals.
    pub counters: LinkCounters,
}

impl LinkSnapshot {
    /// The state of a link that has not connected yet.
    pub fn new(url: LinkUrl) -> Self {
        LinkSnapshot {
            url,
            connected: false,
            up: false,
            last_rx: None,
            last_rx_age_s: None,
            vehicle_imc_id: None,
            vehicle_name: None,
            identity_mismatch: None,
            last_error: None,
            counters: LinkCounters::default(),
        }
    }
}
