//! The IMC protocol (LSTS Inter-Module Communication, IMC 5.4): packets, typed messages,
//! a sans-IO codec and reflection.
//!
//! * [`Packet`] = [`Header`] + [`Message`]; [`Packet::encode`] writes little-endian
//!   frames (20-byte header, payload, CRC-16/ARC), [`decode_packet`] /
//!   [`decode_datagram`] read one frame in either byte order.
//! * [`StreamDecoder`]: bytes in with any chunking, frames ([`Frame`]) or packets out;
//!   resynchronises on bad input.
//! * Typed messages (`EstimatedState`, `PlanControl`, ...) are written as declarative
//!   definitions (`imc_message!`), which generate coding, [`registry`] definitions and
//!   [`value`] conversions. Ids without a definition are kept as [`Message::Unknown`] and
//!   re-encoded byte for byte. Unknown enumeration values and bitfield bits are kept.
//!
//! # Errors: per packet or fatal
//!
//! Nothing in this layer is fatal to a link: the codec holds no state that bad bytes can
//! break, so every [`DecodeError`] concerns one frame or one datagram.
//!
//! * Framing errors inside a stream — [`DecodeError::BadSync`], [`DecodeError::BadCrc`],
//!   [`DecodeError::TooLarge`] — are handled by [`StreamDecoder`] itself: it skips one
//!   byte, resynchronises and counts them in [`DecoderStats`] (`crc_errors`,
//!   `length_errors`, `resync_bytes`). They never come out of the iterator.
//! * A CRC-valid frame whose payload does not decode (truncated field, count larger than
//!   the payload, trailing bytes, unknown nested id, wrong element type, nesting too deep)
//!   comes out as [`DecodeError::Payload`] (with the header): count it, log it, continue.
//! * For UDP, [`decode_datagram`] returns any of these for that datagram: drop it, count
//!   it, continue.
//! * [`EncodeError::TooLarge`] concerns the one packet being sent (it is not sent).
//!
//! Only IO errors of a transport (in `link`) can end a link.
//!
//! # Byte order
//!
//! Frames are accepted in both orders (sync `54 FE` = little-endian, `FE 54` =
//! big-endian; every multi-byte field is swapped, nested ones included) and written
//! little-endian. The payload of a [`Message::Unknown`] is kept in the order of its
//! frame (it cannot be swapped without a definition); [`Frame::order`] tells which.
//!
//! # Bounds
//!
//! Decoding never panics, never allocates more than the input justifies (list
//! capacities are capped by the remaining bytes) and never recurses deeper than
//! [`MAX_NESTING_DEPTH`].
//!
//! The codec modules deny indexing, unwrap/expect, panic and unchecked arithmetic
//! (clippy lints on each module declaration below).

#[deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::arithmetic_side_effects
)]
#[macro_use]
mod macros;

#[deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::arithmetic_side_effects
)]
pub mod crc;
#[deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::arithmetic_side_effects
)]
pub mod enums;
#[deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::arithmetic_side_effects
)]
mod error;
#[deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::arithmetic_side_effects
)]
mod header;
pub mod json;
pub mod lsf;
#[deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::arithmetic_side_effects
)]
pub mod message;
#[deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::arithmetic_side_effects
)]
pub mod msg;
#[deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::arithmetic_side_effects
)]
mod packet;
#[deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::arithmetic_side_effects
)]
mod plaintext;
#[deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::arithmetic_side_effects
)]
pub mod plan_graph;
#[deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::arithmetic_side_effects
)]
pub mod registry;
#[deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::arithmetic_side_effects
)]
mod stream;
#[deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::arithmetic_side_effects
)]
pub mod value;
#[deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::arithmetic_side_effects
)]
pub mod wire;
pub mod xml;

pub use enums::*;
pub use error::{DecodeError, EncodeError, FromDynError};
pub use header::{
    ByteOrder, ENTITY_ANY, FOOTER_SIZE, HEADER_SIZE, Header, MAX_PACKET_SIZE, MAX_PAYLOAD_SIZE,
    SYNC, SYNC_SWAPPED, addr,
};
pub use message::Message;
pub use msg::*;
pub use packet::{Frame, Packet, decode_datagram, decode_packet};
pub use plaintext::Plaintext;
pub use stream::{DecoderStats, StreamDecoder};
pub use wire::{MAX_NESTING_DEPTH, NULL_ID, TypedMessage};
