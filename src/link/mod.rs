//! IMC links to a vehicle (DUNE or `lauv_sim`) over TCP or UDP.
//!
//! # Layout
//!
//! Pure, sans-IO parts (time is an argument, unit-tested on a virtual clock):
//! [`url`] (link URLs), [`backoff`] (reconnect schedule), [`liveness`] (up/down from the
//! last receive time), [`tracker`] (requests matched with replies, resend, deadline),
//! [`identity`] (the vehicle's address and name, configured or learned).
//!
//! The async part is thin: [`spawn`] starts a driver task that owns the socket and
//! returns a cloneable [`LinkHandle`] (`subscribe`, `send`, `plan_control`, `plan_db`,
//! `state`, `shutdown`). The driver reconnects forever with capped exponential backoff,
//! sends a Heartbeat every `heartbeat_period` (and, for UDP, an Announce every
//! `announce_period`, see [`udp`]), fills our identity into every header, drops echoes of
//! our own packets, learns the vehicle's identity, matches replies to requests, and
//! publishes [`LinkSnapshot`] on a watch channel.
//!
//! ```no_run
//! # async fn demo() -> Result<(), imc_ros2::link::LinkError> {
//! use imc_ros2::link::{self, LinkConfig};
//! let url = "tcp://127.0.0.1:6006".parse()?;
//! let link = link::spawn(LinkConfig::new(url, 0x4001, "ros2-bridge"));
//! let mut packets = link.subscribe();
//! while let Ok(packet) = packets.recv().await {
//!     println!("{:?} from 0x{:04X}", packet.message.name(), packet.header.src);
//! }
//! # Ok(()) }
//! ```
//!
//! Errors: [`LinkError`]; its docs say which errors are per packet and which end a
//! connection.
//!
//! # Recovery rules
//!
//! * Bad bytes never end a connection: the stream decoder skips and resynchronises, and
//!   the link counts `crc_errors`, `resync_bytes`, `decode_errors`.
//! * A connection ends on an IO error, on EOF, or after `silence_timeout` without any valid
//!   packet. The last one also covers a decoder stalled by a false sync whose header
//!   announces a large payload (it waits for up to 64 KiB that never form a frame).
//! * Reconnect delays follow [`Backoff`]; the schedule restarts from `backoff_min` once a
//!   valid packet arrives on a new connection. The link never gives up.
//! * Requests outlive connections: one in flight when a connection drops is resent on the
//!   next one, until its deadline.

pub mod backoff;
pub mod config;
pub mod conversation;
mod driver;
pub mod error;
mod handle;
pub mod identity;
pub mod liveness;
mod session;
pub mod state;
pub mod tracker;
pub mod tuning;
pub mod udp;
pub mod url;

pub use backoff::Backoff;
pub use config::LinkConfig;
pub use conversation::{Conversation, RequestOutcome};
pub use error::{IoOp, LinkError, UrlPart};
pub use handle::{LinkHandle, spawn, try_spawn};
pub use identity::{Identity, Observation};
pub use liveness::Liveness;
pub use state::{LinkCounters, LinkSnapshot};
pub use tracker::{ReplyClass, RequestTracker, TrackerEvent, Transmit};
pub use tuning::LinkTuning;
pub use url::{LinkUrl, PortRange};
