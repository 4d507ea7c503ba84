//! JSON form of IMC packets: the `imc_tool decode`/`encode` format, one JSON
//! object per packet (JSON Lines), lossless in both directions.
//!
//! ```json
//! {"timestamp": 1700000000.25, "src": 209, "src_ent": 5, "dst": 65535, "dst_ent": 255,
//!  "id": 350, "msg": "EstimatedState", "fields": {"lat": 0.7188, "lon": -0.1519, ...}}
//! ```
//!
//! * Field keys are IMC field names, in wire order.
//! * Integers and floats are JSON numbers. An `fp32_t` is written with the
//!   fewest digits that read back as the same `f32`. JSON has no NaN or
//!   infinity: those are the strings `"NaN"`, `"inf"` and `"-inf"`; a NaN whose
//!   bits differ from the default quiet NaN is `"NaN:0x7fc00001"` (its bits in
//!   hex), so every bit pattern survives.
//! * `plaintext` is a JSON string; text that is not valid UTF-8 is
//!   `{"bytes_b64": "<base64>"}`.
//! * `rawdata` is a base64 string (standard alphabet, padded).
//! * Enumerations are their IMC value name (`"EXECUTING"`), or the number when
//!   the value has no name; bitfields are integers. Names and numbers are both
//!   accepted when encoding.
//! * An inline message is `{"msg": "Goto", "fields": {...}}` or `null`; a
//!   message list is an array of such objects.
//! * A packet whose id has no definition (or whose payload does not decode) has
//!   `"msg": null` and `"payload": "<base64>"`, plus `"decode_error"` text when
//!   a definition existed but did not fit; `encode` ignores `decode_error`.
//! * A big-endian frame carries `"byte_order": "big"` and is encoded back
//!   big-endian; the key is absent for little-endian frames.
//!
//! Definitions come from the compiled messages ([`crate::imc::registry`]) and,
//! for ids without one, from a run-time IMC.xml ([`crate::imc::xml`]); both go
//! through the same [`DynMessage`](crate::imc::value::DynMessage) and the same
//! conversion, so a message decodes to the same JSON either way. A frame is
//! shown decoded only if encoding the decoded form gives back its exact bytes,
//! otherwise it is shown raw: `encode(decode(frame)) == frame` always holds.

mod packet;
mod value;

pub use packet::{Catalogue, Decoded, DecodedFrame, RawReason, utc_time};

use crate::imc::xml::DynCodecError;
use crate::imc::{EncodeError, FromDynError};

/// Why a JSON line could not be turned into a frame.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {kind}")]
pub struct JsonError {
    /// Where: a top-level key (`timestamp`, `id`), or a field path such as
    /// `fields.arg.maneuvers[1].data.lat`.
    pub path: String,
    /// What is wrong there.
    pub kind: JsonErrorKind,
}

/// The kinds of [`JsonError`].
#[derive(Debug, thiserror::Error)]
pub enum JsonErrorKind {
    /// The line is not JSON.
    #[error("not valid JSON: {0}")]
    Syntax(#[source] serde_json::Error),
    /// A required key is absent.
    #[error("missing")]
    Missing,
    /// A key that the format or the message definition does not have.
    #[error("unknown key (not in the {context})")]
    UnknownKey {
        /// What was looked in (`packet format`, a message name).
        context: String,
    },
    /// The JSON value has the wrong kind for the field.
    #[error("expected {expected}")]
    WrongType {
        /// What was expected, in words.
        expected: &'static str,
    },
    /// A number outside the range of the field's IMC type.
    #[error("{value} out of range for {imc_type}")]
    OutOfRange {
        /// The number as written.
        value: String,
        /// The IMC type name.
        imc_type: &'static str,
    },
    /// An enumeration or bitfield name the definition does not have.
    #[error("unknown value name {0:?}")]
    UnknownName(String),
    /// A message name without a definition.
    #[error("no definition for message {0:?} (use --imc-xml for messages not compiled in)")]
    UnknownMessage(String),
    /// A message id without a definition.
    #[error("no definition for id {0} (use --imc-xml for messages not compiled in)")]
    UnknownId(u16),
    /// `msg` does not name the message `id` is.
    #[error("id {id} is {expected}, not {found:?}")]
    NameMismatch {
        /// The id.
        id: u16,
        /// Its definition's name.
        expected: String,
        /// The name given.
        found: String,
    },
    /// Invalid base64.
    #[error("invalid base64: {0}")]
    Base64(#[from] base64::DecodeError),
    /// A text/data/list longer than a uint16 prefix can count.
    #[error("{len} elements or bytes, more than 65535")]
    TooLong {
        /// The length.
        len: usize,
    },
    /// The typed message rejected the value tree.
    #[error("{0}")]
    Typed(#[from] FromDynError),
    /// The run-time definitions rejected the value tree.
    #[error("{0}")]
    Dynamic(#[from] DynCodecError),
    /// The packet would exceed IMC's size limit.
    #[error("{0}")]
    Encode(#[from] EncodeError),
}

impl JsonError {
    pub(crate) fn new(path: impl Into<String>, kind: JsonErrorKind) -> Self {
        JsonError {
            path: path.into(),
            kind,
        }
    }
}
