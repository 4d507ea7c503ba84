//! Errors of the IMC layer: decoding, encoding and conversion from dynamic values.

use super::header::Header;
use super::registry::ImcType;

/// Why bytes could not be decoded into a packet or message.
///
/// Which of these a stream decoder counts and skips, and which reach the caller, is
/// documented in the module docs of [`crate::imc`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DecodeError {
    /// Fewer bytes than a field, header or frame needs.
    #[error("truncated: {needed} bytes needed, {available} available")]
    Truncated {
        /// Bytes the next item needs.
        needed: usize,
        /// Bytes that were left.
        available: usize,
    },
    /// The first two bytes are neither `54 FE` (little-endian) nor `FE 54` (big-endian).
    #[error("bad sync 0x{found:04X} (expected 0xFE54 in either byte order)")]
    BadSync {
        /// The two bytes read as a little-endian number.
        found: u16,
    },
    /// The frame's CRC-16/ARC does not match its contents.
    #[error("bad CRC: computed 0x{expected:04X}, frame carries 0x{found:04X}")]
    BadCrc {
        /// CRC computed over header and payload.
        expected: u16,
        /// CRC stored in the footer.
        found: u16,
    },
    /// The header announces a payload larger than a packet may be (65535 bytes in total).
    #[error("payload size {size} exceeds the limit of {limit} bytes")]
    TooLarge {
        /// Announced payload size.
        size: usize,
        /// Largest payload allowed.
        limit: usize,
    },
    /// A typed message did not use exactly the payload bytes of its frame.
    #[error("message {id}: payload has {extra} bytes beyond its fields")]
    TrailingBytes {
        /// Message id.
        id: u16,
        /// Bytes left after the last field.
        extra: usize,
    },
    /// A datagram held more than one packet's worth of bytes.
    #[error("datagram has {extra} bytes after the packet")]
    TrailingDatagramBytes {
        /// Bytes after the packet's CRC.
        extra: usize,
    },
    /// A nested (inline or list) message has an id without a compiled definition, so its
    /// length cannot be known.
    #[error("nested message with unknown id {id}")]
    UnknownNestedMessage {
        /// The id found.
        id: u16,
    },
    /// A typed message list held an element of another type (or a null element).
    #[error("field {field}: element of type {expected} expected, found id {found}")]
    WrongElementType {
        /// `Message.field` where it happened.
        field: &'static str,
        /// Expected element message name.
        expected: &'static str,
        /// Id found (0xFFFF = null).
        found: u16,
    },
    /// A null element (id 0xFFFF) inside a message list that cannot represent it.
    #[error("field {field}: null element in a message list")]
    NullElement {
        /// `Message.field` where it happened.
        field: &'static str,
    },
    /// Messages nested deeper than [`crate::imc::MAX_NESTING_DEPTH`].
    #[error("messages nested deeper than {limit} levels")]
    NestingTooDeep {
        /// The depth limit.
        limit: usize,
    },
    /// A CRC-valid frame whose payload failed to decode (stream and packet level).
    #[error("message {id} from 0x{src:04X}: {source}", src = header.src)]
    Payload {
        /// Message id of the frame.
        id: u16,
        /// The frame's header (already decoded).
        header: Header,
        /// What went wrong in the payload.
        source: Box<DecodeError>,
    },
}

impl DecodeError {
    /// Fills in the field name of element errors raised below field level.
    #[cold]
    pub(crate) fn in_field(self, field: &'static str) -> Self {
        match self {
            DecodeError::WrongElementType {
                field: "",
                expected,
                found,
            } => DecodeError::WrongElementType {
                field,
                expected,
                found,
            },
            DecodeError::NullElement { field: "" } => DecodeError::NullElement { field },
            other => other,
        }
    }
}

/// Why a packet could not be encoded. Writing fields cannot fail; only the size limit can.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EncodeError {
    /// The encoded packet would exceed IMC's 65535-byte limit.
    #[error("encoded packet of {size} bytes exceeds the limit of {limit}")]
    TooLarge {
        /// Size the packet (or payload) would have.
        size: usize,
        /// The limit.
        limit: usize,
    },
}

/// Why a [`crate::imc::value::DynMessage`] could not become a typed message.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FromDynError {
    /// A field of the definition is absent.
    #[error("{message}.{field}: missing")]
    MissingField {
        /// Message name.
        message: &'static str,
        /// Field name.
        field: &'static str,
    },
    /// A field not in the definition is present.
    #[error("{message}.{field}: no such field")]
    UnexpectedField {
        /// Message name.
        message: &'static str,
        /// The unexpected field name.
        field: String,
    },
    /// The value's kind does not fit the field's IMC type.
    #[error("{message}.{field}: value does not fit IMC type {expected}")]
    WrongType {
        /// Message name.
        message: &'static str,
        /// Field name.
        field: &'static str,
        /// The field's IMC type.
        expected: ImcType,
    },
    /// A message or message-list element has the wrong message type.
    #[error("{message}.{field}: element of type {expected} expected, found id {found}")]
    WrongElementType {
        /// Message name.
        message: &'static str,
        /// Field name.
        field: &'static str,
        /// Expected message name.
        expected: &'static str,
        /// Id found.
        found: u16,
    },
}

impl FromDynError {
    /// Fills in message and field names of errors raised at value level.
    #[cold]
    pub(crate) fn at(self, msg: &'static str, fld: &'static str) -> Self {
        match self {
            FromDynError::WrongType {
                message: "",
                field: "",
                expected,
            } => FromDynError::WrongType {
                message: msg,
                field: fld,
                expected,
            },
            FromDynError::WrongElementType {
                message: "",
                field: "",
                expected,
                found,
            } => FromDynError::WrongElementType {
                message: msg,
                field: fld,
                expected,
                found,
            },
            other => other,
        }
    }

    /// A value-level type mismatch (names filled in by [`FromDynError::at`]).
    pub(crate) fn wrong_type(expected: ImcType) -> Self {
        FromDynError::WrongType {
            message: "",
            field: "",
            expected,
        }
    }
}
