//! Frames to JSON lines (and summary lines), JSON lines back to frames.

// Input-facing code: no panics, indexing or unchecked arithmetic on data.
#![deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::arithmetic_side_effects
)]

use std::fmt::Write as _;

use base64::Engine as _;
use base64::engine::general_purpose::STANDARD as BASE64;
use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};
use serde_json::{Map, Value as Json};

use super::value::{
    F64Json, FieldsJson, check_keys, float_from_json, message_from_json, write_json,
};
use super::{JsonError, JsonErrorKind};
use crate::imc::value::DynMessage;
use crate::imc::xml::{Definitions, DynCodecError};
use crate::imc::{ByteOrder, DecodeError, Frame, Header, Message, Packet};

/// Message definitions for JSON: the compiled ones, plus optionally those of a
/// run-time IMC.xml for ids that are not compiled in.
#[derive(Debug, Clone)]
pub struct Catalogue {
    compiled: Definitions,
    xml: Option<Definitions>,
}

/// How the payload of a frame was understood.
#[derive(Debug, Clone, PartialEq)]
pub enum Decoded {
    /// By its compiled definition.
    Typed(DynMessage),
    /// By the run-time IMC.xml.
    Dynamic(DynMessage),
    /// Not decoded: shown as raw payload.
    Raw(RawReason),
}

/// Why a frame is shown raw.
#[derive(Debug, Clone, PartialEq)]
pub enum RawReason {
    /// No definition for its id.
    NoDefinition,
    /// The compiled definition did not fit the payload.
    Typed(DecodeError),
    /// The IMC.xml definition did not fit the payload.
    Dynamic(DynCodecError),
    /// The payload decoded, but encoding it back gives other bytes (so showing
    /// it decoded would not be lossless).
    NotExact,
}

impl std::fmt::Display for RawReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RawReason::NoDefinition => f.write_str("no definition"),
            RawReason::Typed(e) => write!(f, "{e}"),
            RawReason::Dynamic(e) => write!(f, "{e} (IMC.xml definition)"),
            RawReason::NotExact => f.write_str("decoded form does not re-encode to the same bytes"),
        }
    }
}

/// A checked frame and its decoded payload.
#[derive(Debug, Clone)]
pub struct DecodedFrame<'a> {
    /// The frame.
    pub frame: Frame<'a>,
    /// Its payload, as understood.
    pub decoded: Decoded,
}

impl DecodedFrame<'_> {
    /// True when a definition existed but did not fit (a decode error to count).
    pub fn is_error(&self) -> bool {
        matches!(
            &self.decoded,
            Decoded::Raw(RawReason::Typed(_) | RawReason::Dynamic(_) | RawReason::NotExact)
        )
    }

    /// The decoded message, if any.
    pub fn message(&self) -> Option<&DynMessage> {
        match &self.decoded {
            Decoded::Typed(m) | Decoded::Dynamic(m) => Some(m),
            Decoded::Raw(_) => None,
        }
    }
}

const PACKET_KEYS: &[&str] = &[
    "timestamp",
    "src",
    "src_ent",
    "dst",
    "dst_ent",
    "id",
    "msg",
    "fields",
    "payload",
    "byte_order",
    "decode_error",
];

impl Default for Catalogue {
    fn default() -> Self {
        Self::new(None)
    }
}

impl Catalogue {
    /// The compiled definitions plus, if given, a run-time IMC.xml.
    pub fn new(xml: Option<Definitions>) -> Self {
        Catalogue {
            compiled: Definitions::compiled(),
            xml,
        }
    }

    /// The run-time definitions, if any.
    pub fn xml(&self) -> Option<&Definitions> {
        self.xml.as_ref()
    }

    /// The name of message `id` (compiled first, then IMC.xml).
    pub fn name_of(&self, id: u16) -> Option<&str> {
        self.compiled
            .by_id(id)
            .or_else(|| self.xml.as_ref().and_then(|x| x.by_id(id)))
            .map(|spec| spec.name.as_str())
    }

    /// Decodes the payload of `frame`: with its compiled definition, else with
    /// the IMC.xml one, else raw. A decoded form is kept only if it encodes back
    /// to the very same bytes.
    pub fn decode<'a>(&self, frame: Frame<'a>) -> DecodedFrame<'a> {
        let mut reason = RawReason::NoDefinition;
        if self.compiled.by_id(frame.id).is_some() {
            match Message::decode_payload(frame.id, frame.order, frame.payload) {
                Ok(message) => {
                    let packet = Packet {
                        header: frame.header,
                        message,
                    };
                    let mut bytes = Vec::with_capacity(frame.len());
                    if packet.encode_in(frame.order, &mut bytes).is_ok() && bytes == frame.bytes {
                        return DecodedFrame {
                            frame,
                            decoded: Decoded::Typed(packet.message.to_dyn()),
                        };
                    }
                    reason = RawReason::NotExact;
                }
                Err(e) => reason = RawReason::Typed(e),
            }
        }
        if let Some(xml) = self.xml.as_ref().filter(|x| x.by_id(frame.id).is_some()) {
            match xml.decode_payload(frame.id, frame.order, frame.payload) {
                Ok(message) => {
                    let mut bytes = Vec::with_capacity(frame.payload.len());
                    if xml
                        .encode_payload(&message, frame.order, &mut bytes)
                        .is_ok()
                        && bytes == frame.payload
                    {
                        return DecodedFrame {
                            frame,
                            decoded: Decoded::Dynamic(message),
                        };
                    }
                    reason = RawReason::NotExact;
                }
                // A compiled definition's complaint is the more telling one.
                Err(e) if reason == RawReason::NoDefinition => reason = RawReason::Dynamic(e),
                Err(_) => {}
            }
        }
        DecodedFrame {
            frame,
            decoded: Decoded::Raw(reason),
        }
    }

    /// Appends the JSON object of `d` (no newline).
    pub fn write_json(&self, d: &DecodedFrame<'_>, out: &mut Vec<u8>) {
        write_json(out, &PacketJson { cat: self, d });
    }

    /// Appends a one-line human summary of `d` (no newline): UTC time, source
    /// and destination (address/entity), message name and id, frame size and
    /// the first fields, cut at about `width` characters.
    pub fn write_summary(&self, d: &DecodedFrame<'_>, width: usize, out: &mut Vec<u8>) {
        let f = &d.frame;
        let h = &f.header;
        let mut line = String::with_capacity(width.saturating_add(16));
        let name = d
            .message()
            .and_then(|m| m.name.as_deref())
            .or_else(|| self.name_of(f.id))
            .unwrap_or("?");
        let _ = write!(
            line,
            "{} {:04X}/{:<3} -> {:04X}/{:<3} {name}({}) {}B",
            utc_time(h.timestamp),
            h.src,
            h.src_ent,
            h.dst,
            h.dst_ent,
            f.id,
            f.len()
        );
        match (&d.decoded, d.message()) {
            (_, Some(m)) => {
                let defs = self.defs_for(&d.decoded);
                let json = serde_json::to_value(FieldsJson { defs, message: m });
                if let Ok(Json::Object(fields)) = json {
                    // serde_json's map is sorted; print in wire order instead.
                    for (key, _) in &m.fields {
                        if let Some(v) = fields.get(key.as_ref()) {
                            let _ = write!(line, " {key}={v}");
                        }
                        if line.len() > width {
                            break;
                        }
                    }
                }
            }
            (Decoded::Raw(reason), None) if *reason != RawReason::NoDefinition => {
                let _ = write!(line, " (raw: {reason})");
            }
            _ => {}
        }
        if line.len() > width {
            let mut cut = width.saturating_sub(3);
            while !line.is_char_boundary(cut) {
                cut = cut.saturating_sub(1);
            }
            line.truncate(cut);
            line.push_str("...");
        }
        out.extend_from_slice(line.as_bytes());
    }

    fn defs_for(&self, decoded: &Decoded) -> &Definitions {
        match (decoded, &self.xml) {
            (Decoded::Dynamic(_), Some(xml)) => xml,
            _ => &self.compiled,
        }
    }

    /// Parses one JSON line and appends the frame it describes to `out`. The
    /// whole line is checked first: on error nothing is appended.
    pub fn encode_line(&self, line: &str, out: &mut Vec<u8>) -> Result<(), JsonError> {
        let json: Json = serde_json::from_str(line)
            .map_err(|e| JsonError::new("(line)", JsonErrorKind::Syntax(e)))?;
        let Json::Object(map) = json else {
            return Err(JsonError::new(
                "(line)",
                JsonErrorKind::WrongType {
                    expected: "a JSON object",
                },
            ));
        };
        check_keys(&map, PACKET_KEYS, "", "packet format")?;
        let header = Header {
            timestamp: float_from_json(required(&map, "timestamp")?)
                .map_err(|k| JsonError::new("timestamp", k))?,
            src: header_int(&map, "src")?,
            src_ent: header_int(&map, "src_ent")?,
            dst: header_int(&map, "dst")?,
            dst_ent: header_int(&map, "dst_ent")?,
        };
        let id: u16 = header_int(&map, "id")?;
        let order = match map.get("byte_order") {
            None => ByteOrder::Little,
            Some(Json::String(s)) if s == "little" => ByteOrder::Little,
            Some(Json::String(s)) if s == "big" => ByteOrder::Big,
            Some(_) => {
                return Err(JsonError::new(
                    "byte_order",
                    JsonErrorKind::WrongType {
                        expected: "\"little\" or \"big\"",
                    },
                ));
            }
        };
        let message = match required(&map, "msg")? {
            Json::Null => {
                reject(&map, "fields", "a packet with \"msg\": null")?;
                let payload = match required(&map, "payload")? {
                    Json::String(s) => BASE64
                        .decode(s)
                        .map_err(|e| JsonError::new("payload", e.into()))?,
                    _ => {
                        return Err(JsonError::new(
                            "payload",
                            JsonErrorKind::WrongType {
                                expected: "a base64 string",
                            },
                        ));
                    }
                };
                Message::Unknown { id, payload }
            }
            Json::String(name) => {
                reject(&map, "payload", "a decoded packet (\"msg\" is not null)")?;
                let fields = required(&map, "fields")?;
                self.message_from_json(id, name, fields, order)?
            }
            _ => {
                return Err(JsonError::new(
                    "msg",
                    JsonErrorKind::WrongType {
                        expected: "a message name or null",
                    },
                ));
            }
        };
        Packet { header, message }
            .encode_in(order, out)
            .map_err(|e| JsonError::new("fields", e.into()))
    }

    /// The message for `fields` of message `id` called `name`: typed when it
    /// is compiled in, otherwise (or if the typed form rejects it, e.g. for a
    /// nested message only IMC.xml defines) as a raw payload built from the
    /// IMC.xml definition.
    fn message_from_json(
        &self,
        id: u16,
        name: &str,
        fields: &Json,
        order: ByteOrder,
    ) -> Result<Message, JsonError> {
        let xml_spec = self.xml.as_ref().and_then(|x| x.by_id(id).map(|s| (x, s)));
        let compiled = self.compiled.by_id(id);
        let check_name = |expected: &str| {
            if expected == name {
                Ok(())
            } else {
                Err(JsonError::new(
                    "msg",
                    JsonErrorKind::NameMismatch {
                        id,
                        expected: expected.to_owned(),
                        found: name.to_owned(),
                    },
                ))
            }
        };
        let mut first_error = None;
        if let Some(spec) = compiled {
            let typed = check_name(&spec.name)
                .and_then(|()| message_from_json(&self.compiled, spec, fields, "fields"))
                .and_then(|d| {
                    Message::from_dyn(&d).map_err(|e| JsonError::new("fields", e.into()))
                });
            match typed {
                Ok(message) => return Ok(message),
                Err(e) => first_error = Some(e),
            }
        }
        let Some((xml, spec)) = xml_spec else {
            return Err(
                first_error.unwrap_or_else(|| JsonError::new("id", JsonErrorKind::UnknownId(id)))
            );
        };
        let dynamic = check_name(&spec.name)
            .and_then(|()| message_from_json(xml, spec, fields, "fields"))
            .and_then(|d| {
                let mut payload = Vec::new();
                xml.encode_payload(&d, order, &mut payload)
                    .map_err(|e| JsonError::new("fields", e.into()))?;
                Ok(Message::Unknown { id, payload })
            });
        match (dynamic, first_error) {
            (Ok(message), _) => Ok(message),
            // The typed error is the one to show unless it only said that a
            // nested message is not compiled in.
            (Err(_), Some(e)) if !matches!(e.kind, JsonErrorKind::UnknownMessage(_)) => Err(e),
            (Err(e), _) => Err(e),
        }
    }
}

fn required<'a>(map: &'a Map<String, Json>, key: &str) -> Result<&'a Json, JsonError> {
    map.get(key)
        .ok_or_else(|| JsonError::new(key, JsonErrorKind::Missing))
}

fn reject(map: &Map<String, Json>, key: &str, context: &str) -> Result<(), JsonError> {
    match map.get(key) {
        Some(_) => Err(JsonError::new(
            key,
            JsonErrorKind::UnknownKey {
                context: context.to_owned(),
            },
        )),
        None => Ok(()),
    }
}

fn header_int<T: TryFrom<u64>>(map: &Map<String, Json>, key: &str) -> Result<T, JsonError> {
    match required(map, key)? {
        Json::Number(n) => n.as_u64().and_then(|v| T::try_from(v).ok()).ok_or_else(|| {
            JsonError::new(
                key,
                JsonErrorKind::OutOfRange {
                    value: n.to_string(),
                    imc_type: if key == "src_ent" || key == "dst_ent" {
                        "uint8_t"
                    } else {
                        "uint16_t"
                    },
                },
            )
        }),
        _ => Err(JsonError::new(
            key,
            JsonErrorKind::WrongType {
                expected: "an integer",
            },
        )),
    }
}

struct PacketJson<'a> {
    cat: &'a Catalogue,
    d: &'a DecodedFrame<'a>,
}

impl Serialize for PacketJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let f = &self.d.frame;
        let h = &f.header;
        let mut map = s.serialize_map(None)?;
        map.serialize_entry("timestamp", &F64Json(h.timestamp))?;
        map.serialize_entry("src", &h.src)?;
        map.serialize_entry("src_ent", &h.src_ent)?;
        map.serialize_entry("dst", &h.dst)?;
        map.serialize_entry("dst_ent", &h.dst_ent)?;
        map.serialize_entry("id", &f.id)?;
        match &self.d.decoded {
            Decoded::Typed(m) | Decoded::Dynamic(m) => {
                let defs = self.cat.defs_for(&self.d.decoded);
                let name = defs.by_id(f.id).map(|spec| spec.name.as_str());
                map.serialize_entry("msg", &name.or(m.name.as_deref()))?;
                map.serialize_entry("fields", &FieldsJson { defs, message: m })?;
            }
            Decoded::Raw(reason) => {
                map.serialize_entry("msg", &None::<&str>)?;
                map.serialize_entry("payload", &BASE64.encode(f.payload))?;
                if *reason != RawReason::NoDefinition {
                    map.serialize_entry("decode_error", &reason.to_string())?;
                }
            }
        }
        if f.order == ByteOrder::Big {
            map.serialize_entry("byte_order", "big")?;
        }
        map.end()
    }
}

/// `YYYY-MM-DDTHH:MM:SS.mmmZ` for an epoch time in seconds (the raw number if
/// it is not a plausible date).
pub fn utc_time(t: f64) -> String {
    if !(0.0..253_402_300_800.0).contains(&t) {
        return format!("{t}");
    }
    let millis = (t * 1000.0).round() as i64;
    let (days, ms_of_day) = (millis.div_euclid(86_400_000), millis.rem_euclid(86_400_000));
    let (y, m, d) = crate::clock::civil_from_days(days);
    let secs = ms_of_day / 1000;
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}.{:03}Z",
        secs / 3600,
        secs / 60 % 60,
        secs % 60,
        ms_of_day % 1000
    )
}

#[cfg(test)]
mod tests {
    #![allow(
        clippy::unwrap_used,
        clippy::indexing_slicing,
        clippy::panic,
        clippy::arithmetic_side_effects
    )]
    use super::*;

    #[test]
    fn utc_times() {
        assert_eq!(utc_time(0.0), "1970-01-01T00:00:00.000Z");
        assert_eq!(utc_time(1_700_000_000.25), "2023-11-14T22:13:20.250Z");
        assert_eq!(utc_time(951_782_400.0), "2000-02-29T00:00:00.000Z");
        assert_eq!(utc_time(-1.0), "-1");
    }
}
