//! [`LinkError`]: the one error type of the link layer.
//!
//! # Which errors end what
//!
//! | kind | variants | effect |
//! |---|---|---|
//! | configuration | [`InvalidUrl`](LinkError::InvalidUrl), [`InvalidConfig`](LinkError::InvalidConfig), [`NoRuntime`](LinkError::NoRuntime) | returned to the caller; nothing starts |
//! | per packet | [`Decode`](LinkError::Decode) | counted (`crc_errors`, `resync_bytes`, `decode_errors`), packet skipped, link goes on |
//! | per call | [`Encode`](LinkError::Encode), [`NotConnected`](LinkError::NotConnected), [`QueueFull`](LinkError::QueueFull), [`NotARequest`](LinkError::NotARequest), [`RequestIdInUse`](LinkError::RequestIdInUse), [`Timeout`](LinkError::Timeout) | returned to that caller only; the link goes on |
//! | per connection | [`Io`](LinkError::Io), [`ConnectionClosed`](LinkError::ConnectionClosed), [`Silent`](LinkError::Silent) | the connection is dropped and re-established with backoff (counted in `reconnects`) |
//! | end of link | [`Closed`](LinkError::Closed) | the driver has stopped (after [`shutdown`](crate::link::LinkHandle::shutdown)) |

use std::fmt;
use std::time::Duration;

/// The part of a link URL that a parse error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum UrlPart {
    /// `tcp://` / `udp://`.
    Scheme,
    /// The vehicle host.
    Host,
    /// The vehicle port.
    Port,
    /// The query string in general (unknown key, not `KEY=VALUE`, ...).
    Query,
    /// The `local_port=` parameter.
    LocalPort,
    /// The `discovery=` parameter.
    Discovery,
    /// The `announce=` parameter.
    Announce,
}

impl fmt::Display for UrlPart {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            UrlPart::Scheme => "scheme",
            UrlPart::Host => "host",
            UrlPart::Port => "port",
            UrlPart::Query => "query",
            UrlPart::LocalPort => "local_port",
            UrlPart::Discovery => "discovery",
            UrlPart::Announce => "announce",
        })
    }
}

/// What the link was doing when an IO error happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum IoOp {
    /// Resolving the vehicle host name.
    Resolve,
    /// Opening the TCP connection.
    Connect,
    /// Binding the local UDP socket.
    Bind,
    /// Reading from the socket.
    Read,
    /// Writing to the socket.
    Write,
}

impl fmt::Display for IoOp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            IoOp::Resolve => "resolve",
            IoOp::Connect => "connect",
            IoOp::Bind => "bind",
            IoOp::Read => "read",
            IoOp::Write => "write",
        })
    }
}

/// Errors of the link layer (see the [module docs](self) for which end a connection).
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// A link URL could not be parsed; `part` says which part is wrong.
    #[error("invalid link URL `{url}`: {part}: {reason}")]
    InvalidUrl {
        /// The URL as given.
        url: String,
        /// The wrong part.
        part: UrlPart,
        /// What is wrong with it.
        reason: String,
    },
    /// A [`LinkConfig`](crate::link::LinkConfig) field is out of range.
    #[error("invalid link configuration: {field}: {reason}")]
    InvalidConfig {
        /// The field name.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// [`spawn`](crate::link::spawn) was called outside a tokio runtime.
    #[error("a link needs a tokio runtime")]
    NoRuntime,
    /// A socket operation failed (ends the connection; the driver reconnects).
    #[error("{op} failed for {peer}: {source}")]
    Io {
        /// What was being done.
        op: IoOp,
        /// The peer (`host:port`).
        peer: String,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// The vehicle closed the TCP connection (ends the connection; the driver reconnects).
    #[error("connection closed by the vehicle")]
    ConnectionClosed,
    /// A TCP connection delivered nothing for too long (ends it; the driver reconnects).
    #[error("no data for {idle:?}, connection presumed dead")]
    Silent {
        /// How long nothing arrived.
        idle: Duration,
    },
    /// Bytes that are not a valid IMC packet (per packet: counted and skipped).
    #[error("bad IMC data: {0}")]
    Decode(#[from] crate::imc::DecodeError),
    /// A message too large for IMC (per call: that message is not sent).
    #[error("cannot send: {0}")]
    Encode(#[from] crate::imc::EncodeError),
    /// A message cannot be sent right now because there is no connection.
    #[error("link not connected")]
    NotConnected,
    /// The driver's command queue is full (the caller sends faster than the link writes).
    #[error("link command queue full")]
    QueueFull,
    /// A request call was given a message whose `type` is not REQUEST.
    #[error("not a request: type {type}")]
    NotARequest {
        /// The `type` field given.
        r#type: u8,
    },
    /// A caller-chosen request id is already waiting for its reply.
    #[error("request id {request_id} is already in flight")]
    RequestIdInUse {
        /// The id.
        request_id: u16,
    },
    /// A request was never acknowledged (no SUCCESS/FAILURE) before its deadline.
    #[error("request {request_id} not acknowledged after {attempts} attempts")]
    Timeout {
        /// The request id.
        request_id: u16,
        /// How many times it was sent.
        attempts: u32,
    },
    /// The link driver has stopped.
    #[error("link closed")]
    Closed,
}

impl LinkError {
    /// True for errors that end a connection (the driver then reconnects with backoff).
    pub fn ends_connection(&self) -> bool {
        matches!(
            self,
            LinkError::Io { .. } | LinkError::ConnectionClosed | LinkError::Silent { .. }
        )
    }
}
