//! A link-impairment relay: delay, jitter, loss, duplication, reordering, corruption,
//! stalls and scheduled cuts between a vehicle and a client, seeded so a run repeats.
//!
//! # Layout
//!
//! * [`impairment`]: the pure, seeded, sans-IO model. [`Impairment::schedule`] takes the
//!   time (since the relay started) and one chunk (TCP) or datagram (UDP) and returns what
//!   to deliver when. Unit-tested on a virtual clock.
//! * [`spec`]: parsing of durations (`100ms`) and cut windows (`30s+10s`).
//! * [`driver`]: the thin tokio part ([`Relay::run_tcp`], [`Relay::run_udp`]) that owns the sockets.
//!
//! # What each impairment means per transport
//!
//! | impairment | TCP (byte stream) | UDP (datagrams) |
//! |---|---|---|
//! | delay, jitter | per chunk, order kept (a chunk never overtakes the one before) | per datagram |
//! | loss | - (a stream cannot lose bytes) | datagram dropped |
//! | stall | with probability `stall`, a chunk and all after it wait `stall_for` more | - |
//! | duplicate | - (would be garbage in the stream; use corrupt) | datagram sent twice |
//! | reorder | - | datagram held back so later ones overtake it |
//! | corrupt | each byte has one bit flipped with this probability; length unchanged | same |
//! | cut | connections closed, new ones refused, for the window | datagrams dropped |
//!
//! # UDP and DUNE's discovery
//!
//! The UDP relay uses one socket: datagrams from the target go to the last client seen,
//! every other datagram makes its sender the client and goes to the target. A peer that
//! answers to the source address of what it receives (the in-tree test server, any
//! `udp://` peer without discovery) works through it unchanged. DUNE does not: it sends to
//! the port announced in the client's Announce, which reaches DUNE's discovery ports
//! directly, not through the relay. For DUNE the client must announce the relay's
//! address (`imc+udp://127.0.0.1:LISTEN_PORT/`); the relay does not rewrite Announce.

pub mod driver;
pub mod impairment;
pub mod spec;

pub use driver::{Relay, RelayStats};
pub use impairment::{Cut, Impairment, ImpairmentConfig, ImpairmentCounters, Transport};
pub use spec::{SpecError, parse_cut, parse_duration};
