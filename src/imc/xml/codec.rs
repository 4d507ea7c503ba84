//! Payload coding driven by run-time [`Definitions`]: bytes to
//! [`DynMessage`] and back, with the crate's primitive field coding
//! ([`crate::imc::wire`]) so that a run-time message is read exactly like a
//! compiled one (same byte orders, same bounds, same nesting limit).

// Input-facing code: no panics, indexing or unchecked arithmetic on data.
#![deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::arithmetic_side_effects
)]

use std::borrow::Cow;

use super::{Definitions, FieldSpec, ImcType, MessageSpec};
use crate::imc::value::{DynMessage, Value};
use crate::imc::wire::{Be, Field, Le, NULL_ID, Order, Reader, put_u16};
use crate::imc::{ByteOrder, DecodeError, MAX_PAYLOAD_SIZE, Plaintext};

/// Why a payload could not be decoded or encoded with run-time definitions.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DynCodecError {
    /// The (top-level or nested) message id has no definition.
    #[error("{path}message id {id} has no definition")]
    NoDefinition {
        /// Where (`Message.field.`), empty at top level.
        path: String,
        /// The id.
        id: u16,
    },
    /// Reading a field failed (truncated, nesting too deep, null list element).
    #[error("{path}: {source}")]
    Decode {
        /// `Message.field` where it happened (nested ones joined by `/`).
        path: String,
        /// What went wrong.
        source: DecodeError,
    },
    /// The payload has bytes after the last field.
    #[error("message {id}: payload has {extra} bytes beyond its fields")]
    TrailingBytes {
        /// Message id.
        id: u16,
        /// Bytes left over.
        extra: usize,
    },
    /// A field of the definition is absent from the value tree.
    #[error("{message}.{field}: missing")]
    MissingField {
        /// Message name.
        message: String,
        /// Field name.
        field: String,
    },
    /// The value tree has a field the definition does not.
    #[error("{message}.{field}: no such field")]
    UnexpectedField {
        /// Message name.
        message: String,
        /// Field name.
        field: String,
    },
    /// A value does not fit the field's IMC type.
    #[error("{message}.{field}: value does not fit IMC type {expected}")]
    WrongType {
        /// Message name.
        message: String,
        /// Field name.
        field: String,
        /// The field's type.
        expected: ImcType,
    },
    /// The encoded payload (or a list or text in it) exceeds what IMC can carry.
    #[error("encoded payload of {size} bytes exceeds the limit of {limit}")]
    TooLarge {
        /// Size reached.
        size: usize,
        /// The limit.
        limit: usize,
    },
}

impl DynCodecError {
    /// Prefixes the location of a nested error with `message.field`.
    fn within(self, message: &str, field: &str) -> Self {
        match self {
            DynCodecError::Decode { path, source } => DynCodecError::Decode {
                path: if path.is_empty() {
                    format!("{message}.{field}")
                } else {
                    format!("{message}.{field}/{path}")
                },
                source,
            },
            DynCodecError::NoDefinition { path, id } => DynCodecError::NoDefinition {
                path: format!("{message}.{field}: {path}"),
                id,
            },
            other => other,
        }
    }
}

impl From<DecodeError> for DynCodecError {
    fn from(source: DecodeError) -> Self {
        DynCodecError::Decode {
            path: String::new(),
            source,
        }
    }
}

impl Definitions {
    /// Decodes the whole payload of message `id` (every byte must be used).
    pub fn decode_payload(
        &self,
        id: u16,
        order: ByteOrder,
        payload: &[u8],
    ) -> Result<DynMessage, DynCodecError> {
        match order {
            ByteOrder::Little => self.decode_in::<Le>(id, payload),
            ByteOrder::Big => self.decode_in::<Be>(id, payload),
        }
    }

    fn decode_in<O: Order>(&self, id: u16, payload: &[u8]) -> Result<DynMessage, DynCodecError> {
        let spec = self.by_id(id).ok_or(DynCodecError::NoDefinition {
            path: String::new(),
            id,
        })?;
        let mut r = Reader::<O>::new(payload);
        let message = self.read_message(spec, &mut r)?;
        match r.remaining() {
            0 => Ok(message),
            extra => Err(DynCodecError::TrailingBytes { id, extra }),
        }
    }

    /// Appends the payload of `message` (looked up by its id) in byte order `order`.
    /// On error `out` is left as it was.
    pub fn encode_payload(
        &self,
        message: &DynMessage,
        order: ByteOrder,
        out: &mut Vec<u8>,
    ) -> Result<(), DynCodecError> {
        let start = out.len();
        let result = match order {
            ByteOrder::Little => self.write_message::<Le>(message, out),
            ByteOrder::Big => self.write_message::<Be>(message, out),
        };
        let size = out.len().saturating_sub(start);
        let result = match result {
            Ok(()) if size > MAX_PAYLOAD_SIZE => Err(DynCodecError::TooLarge {
                size,
                limit: MAX_PAYLOAD_SIZE,
            }),
            other => other,
        };
        if result.is_err() {
            out.truncate(start);
        }
        result
    }

    fn read_message<O: Order>(
        &self,
        spec: &MessageSpec,
        r: &mut Reader<'_, O>,
    ) -> Result<DynMessage, DynCodecError> {
        let mut fields = Vec::with_capacity(spec.fields.len());
        for field in &spec.fields {
            let value = self
                .read_value(field, r)
                .map_err(|e| e.within(&spec.name, &field.name))?;
            fields.push((Cow::Owned(field.name.clone()), value));
        }
        Ok(DynMessage {
            id: spec.id,
            name: Some(Cow::Owned(spec.name.clone())),
            fields,
            raw: None,
        })
    }

    fn read_nested<O: Order>(
        &self,
        id: u16,
        r: &mut Reader<'_, O>,
    ) -> Result<DynMessage, DynCodecError> {
        let spec = self.by_id(id).ok_or(DynCodecError::NoDefinition {
            path: String::new(),
            id,
        })?;
        r.enter()?;
        let message = self.read_message(spec, r);
        r.leave();
        message
    }

    fn read_value<O: Order>(
        &self,
        field: &FieldSpec,
        r: &mut Reader<'_, O>,
    ) -> Result<Value, DynCodecError> {
        Ok(match field.imc_type {
            ImcType::UInt8 => Value::U8(u8::read(r)?),
            ImcType::UInt16 => Value::U16(u16::read(r)?),
            ImcType::UInt32 => Value::U32(u32::read(r)?),
            ImcType::Int8 => Value::I8(i8::read(r)?),
            ImcType::Int16 => Value::I16(i16::read(r)?),
            ImcType::Int32 => Value::I32(i32::read(r)?),
            ImcType::Int64 => Value::I64(i64::read(r)?),
            ImcType::Fp32 => Value::F32(f32::read(r)?),
            ImcType::Fp64 => Value::F64(f64::read(r)?),
            ImcType::Plaintext => Value::Plaintext(Plaintext::read(r)?),
            ImcType::Rawdata => Value::Rawdata(Vec::<u8>::read(r)?),
            ImcType::Message => match r.u16()? {
                NULL_ID => Value::Message(None),
                id => Value::Message(Some(Box::new(self.read_nested(id, r)?))),
            },
            ImcType::MessageList => {
                let count = r.u16()?;
                // Each element takes at least its 2-byte id: a forged count cannot
                // reserve more than the payload justifies.
                let mut list = Vec::with_capacity(usize::from(count).min(r.remaining() / 2));
                for _ in 0..count {
                    match r.u16()? {
                        NULL_ID => Err(DecodeError::NullElement { field: "" })?,
                        id => list.push(self.read_nested(id, r)?),
                    }
                }
                Value::MessageList(list)
            }
        })
    }

    fn write_message<O: Order>(
        &self,
        message: &DynMessage,
        out: &mut Vec<u8>,
    ) -> Result<(), DynCodecError> {
        let spec = self.by_id(message.id).ok_or(DynCodecError::NoDefinition {
            path: String::new(),
            id: message.id,
        })?;
        if let Some((name, _)) = message
            .fields
            .iter()
            .find(|(name, _)| !spec.fields.iter().any(|f| f.name == name.as_ref()))
        {
            return Err(DynCodecError::UnexpectedField {
                message: spec.name.clone(),
                field: name.to_string(),
            });
        }
        for field in &spec.fields {
            let value = message
                .get(&field.name)
                .ok_or_else(|| DynCodecError::MissingField {
                    message: spec.name.clone(),
                    field: field.name.clone(),
                })?;
            self.write_value::<O>(field, value, out)
                .map_err(|e| match e {
                    DynCodecError::WrongType { expected, .. } => DynCodecError::WrongType {
                        message: spec.name.clone(),
                        field: field.name.clone(),
                        expected,
                    },
                    other => other.within(&spec.name, &field.name),
                })?;
        }
        Ok(())
    }

    fn write_value<O: Order>(
        &self,
        field: &FieldSpec,
        value: &Value,
        out: &mut Vec<u8>,
    ) -> Result<(), DynCodecError> {
        let wrong = || DynCodecError::WrongType {
            message: String::new(),
            field: String::new(),
            expected: field.imc_type,
        };
        fn int<T: TryFrom<i128>>(v: &Value) -> Option<T> {
            v.as_i128().and_then(|i| T::try_from(i).ok())
        }
        match field.imc_type {
            ImcType::UInt8 => int::<u8>(value).ok_or_else(wrong)?.write::<O>(out),
            ImcType::UInt16 => int::<u16>(value).ok_or_else(wrong)?.write::<O>(out),
            ImcType::UInt32 => int::<u32>(value).ok_or_else(wrong)?.write::<O>(out),
            ImcType::Int8 => int::<i8>(value).ok_or_else(wrong)?.write::<O>(out),
            ImcType::Int16 => int::<i16>(value).ok_or_else(wrong)?.write::<O>(out),
            ImcType::Int32 => int::<i32>(value).ok_or_else(wrong)?.write::<O>(out),
            ImcType::Int64 => int::<i64>(value).ok_or_else(wrong)?.write::<O>(out),
            ImcType::Fp32 => match value {
                Value::F32(x) => x.write::<O>(out),
                other => (other.as_f64().ok_or_else(wrong)? as f32).write::<O>(out),
            },
            ImcType::Fp64 => value.as_f64().ok_or_else(wrong)?.write::<O>(out),
            ImcType::Plaintext => match value {
                Value::Plaintext(p) => write_bytes::<O>(p.as_bytes(), out)?,
                _ => return Err(wrong()),
            },
            ImcType::Rawdata => match value {
                Value::Rawdata(b) => write_bytes::<O>(b, out)?,
                _ => return Err(wrong()),
            },
            ImcType::Message => match value {
                Value::Message(None) => put_u16::<O>(out, NULL_ID),
                Value::Message(Some(m)) => {
                    put_u16::<O>(out, m.id);
                    self.write_message::<O>(m, out)?;
                }
                _ => return Err(wrong()),
            },
            ImcType::MessageList => match value {
                Value::MessageList(list) => {
                    put_u16::<O>(out, length_prefix(list.len())?);
                    for m in list {
                        put_u16::<O>(out, m.id);
                        self.write_message::<O>(m, out)?;
                    }
                }
                _ => return Err(wrong()),
            },
        }
        Ok(())
    }
}

fn length_prefix(len: usize) -> Result<u16, DynCodecError> {
    u16::try_from(len).map_err(|_| DynCodecError::TooLarge {
        size: len,
        limit: usize::from(u16::MAX),
    })
}

fn write_bytes<O: Order>(bytes: &[u8], out: &mut Vec<u8>) -> Result<(), DynCodecError> {
    put_u16::<O>(out, length_prefix(bytes.len())?);
    out.extend_from_slice(bytes);
    Ok(())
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

    const XML: &str = r#"<messages version="t">
      <message id="9100" name="Box" abbrev="Box">
        <field name="Tag" abbrev="tag" type="uint8_t"/>
        <field name="Inner" abbrev="inner" type="message"/>
      </message>
      <message id="9101" name="Many" abbrev="Many">
        <field name="Items" abbrev="items" type="message-list"/>
        <field name="Text" abbrev="text" type="plaintext"/>
      </message>
    </messages>"#;

    fn defs() -> Definitions {
        Definitions::from_xml_str(XML).unwrap()
    }

    /// A Box inside a Box ... `depth` times, then null.
    fn nested(depth: usize) -> Vec<u8> {
        let mut payload = Vec::new();
        for _ in 0..depth {
            payload.push(1);
            payload.extend_from_slice(&9100u16.to_le_bytes());
        }
        payload.push(1);
        payload.extend_from_slice(&NULL_ID.to_le_bytes());
        payload
    }

    #[test]
    fn round_trips_both_byte_orders() {
        let d = defs();
        let payload = nested(3);
        let m = d.decode_payload(9100, ByteOrder::Little, &payload).unwrap();
        let mut le = Vec::new();
        d.encode_payload(&m, ByteOrder::Little, &mut le).unwrap();
        assert_eq!(le, payload);
        let mut be = Vec::new();
        d.encode_payload(&m, ByteOrder::Big, &mut be).unwrap();
        assert_eq!(d.decode_payload(9100, ByteOrder::Big, &be).unwrap(), m);
        assert_eq!(&be[1..3], &9100u16.to_be_bytes());
    }

    #[test]
    fn nesting_is_bounded() {
        let d = defs();
        assert!(
            d.decode_payload(9100, ByteOrder::Little, &nested(10))
                .is_ok()
        );
        let err = d
            .decode_payload(9100, ByteOrder::Little, &nested(40))
            .unwrap_err();
        assert!(
            matches!(
                &err,
                DynCodecError::Decode {
                    source: DecodeError::NestingTooDeep { .. },
                    ..
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn bad_payloads_are_errors_not_panics() {
        let d = defs();
        // Truncated, trailing bytes, unknown nested id, forged list count, null element.
        let cases: [(&[u8], &str); 5] = [
            (&[1, 0x8c], "truncated"),
            (&[1, 0xff, 0xff, 9], "beyond"),
            (&[1, 0x01, 0x00], "no definition"),
            (&[0xff, 0xff, 0, 0], "message id 0 has no definition"),
            (&[1, 0, 0xff, 0xff, 0, 0], "null element"),
        ];
        for (i, (payload, text)) in cases.iter().enumerate() {
            let id = if i >= 3 { 9101 } else { 9100 };
            let err = d
                .decode_payload(id, ByteOrder::Little, payload)
                .unwrap_err();
            assert!(err.to_string().contains(text), "{i}: {err}");
        }
        assert!(matches!(
            d.decode_payload(1, ByteOrder::Little, &[]),
            Err(DynCodecError::NoDefinition { id: 1, .. })
        ));
    }

    #[test]
    fn encoding_checks_the_value_tree() {
        let d = defs();
        let mut m = d
            .decode_payload(9100, ByteOrder::Little, &nested(0))
            .unwrap();
        m.fields[0].1 = Value::U16(300);
        let mut out = vec![7];
        let err = d
            .encode_payload(&m, ByteOrder::Little, &mut out)
            .unwrap_err();
        assert!(matches!(err, DynCodecError::WrongType { .. }), "{err}");
        assert_eq!(out, [7], "nothing appended on error");
        m.fields[0].1 = Value::U8(1);
        m.fields.pop();
        assert!(matches!(
            d.encode_payload(&m, ByteOrder::Little, &mut out),
            Err(DynCodecError::MissingField { .. })
        ));
        let big = DynMessage {
            id: 9101,
            name: None,
            fields: vec![
                ("items".into(), Value::MessageList(Vec::new())),
                (
                    "text".into(),
                    Value::Plaintext(Plaintext::from(vec![b'x'; 70_000])),
                ),
            ],
            raw: None,
        };
        assert!(matches!(
            d.encode_payload(&big, ByteOrder::Little, &mut out),
            Err(DynCodecError::TooLarge { .. })
        ));
    }
}
