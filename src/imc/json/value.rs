//! [`Value`] trees to JSON (serialised straight to the output, fields in wire
//! order) and JSON back to [`Value`] trees, both guided by a message
//! definition for enumeration names and exact IMC types.

// Input-facing code: no panics, indexing or unchecked arithmetic on data.
#![deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::arithmetic_side_effects
)]

use std::borrow::Cow;

use base64::Engine as _;
use base64::engine::general_purpose::STANDARD as BASE64;
use serde::ser::{SerializeMap, SerializeSeq};
use serde::{Serialize, Serializer};
use serde_json::{Map, Value as Json};

use super::{JsonError, JsonErrorKind};
use crate::imc::Plaintext;
use crate::imc::value::{DynMessage, Value};
use crate::imc::xml::{Definitions, FieldKind, FieldSpec, ImcType, MessageSpec, NamedValue};

/// Bits of the quiet NaN Rust (and C) produce by default.
const F32_DEFAULT_NAN: u32 = 0x7fc0_0000;
const F64_DEFAULT_NAN: u64 = 0x7ff8_0000_0000_0000;

/// An `fp32_t` as JSON.
pub(super) struct F32Json(pub f32);

impl Serialize for F32Json {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let x = self.0;
        if x.is_finite() {
            if f32_short_form_is_exact(x) {
                s.serialize_f32(x)
            } else {
                // Widening is exact, and the f64 form always reads back exactly.
                s.serialize_f64(f64::from(x))
            }
        } else if x.is_nan() {
            match x.to_bits() {
                F32_DEFAULT_NAN => s.serialize_str("NaN"),
                bits => s.serialize_str(&format!("NaN:0x{bits:08x}")),
            }
        } else if x > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }
}

/// Whether the shortest `f32` digits, read back the way the encoder reads
/// numbers (as `f64`, then narrowed), give the same bits. Guards against
/// double rounding, which is possible in principle.
fn f32_short_form_is_exact(x: f32) -> bool {
    let mut buf = [0u8; 64];
    let mut cursor = &mut buf[..];
    if serde_json::to_writer(&mut cursor, &x).is_err() {
        return false;
    }
    let left = cursor.len();
    let written = buf.len().saturating_sub(left);
    std::str::from_utf8(buf.get(..written).unwrap_or_default())
        .ok()
        .and_then(|t| t.parse::<f64>().ok())
        .is_some_and(|y| (y as f32).to_bits() == x.to_bits())
}

/// An `fp64_t` as JSON.
pub(super) struct F64Json(pub f64);

impl Serialize for F64Json {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let x = self.0;
        if x.is_finite() {
            s.serialize_f64(x)
        } else if x.is_nan() {
            match x.to_bits() {
                F64_DEFAULT_NAN => s.serialize_str("NaN"),
                bits => s.serialize_str(&format!("NaN:0x{bits:016x}")),
            }
        } else if x > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }
}

/// The fields of a message as a JSON object.
pub(super) struct FieldsJson<'a> {
    pub defs: &'a Definitions,
    pub message: &'a DynMessage,
}

impl Serialize for FieldsJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let spec = self.defs.by_id(self.message.id);
        let mut map = s.serialize_map(Some(self.message.fields.len()))?;
        for (index, (name, value)) in self.message.fields.iter().enumerate() {
            // Fields come in definition order: try the same index first.
            let field = spec.and_then(|spec| {
                spec.fields
                    .get(index)
                    .filter(|f| f.name == name.as_ref())
                    .or_else(|| spec.fields.iter().find(|f| f.name == name.as_ref()))
            });
            map.serialize_entry(
                name.as_ref(),
                &ValueJson {
                    defs: self.defs,
                    kind: field.map(|f| &f.kind),
                    value,
                },
            )?;
        }
        map.end()
    }
}

/// A nested message as `{"msg": name, "fields": {...}}`.
struct MessageJson<'a> {
    defs: &'a Definitions,
    message: &'a DynMessage,
}

impl Serialize for MessageJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let name = self
            .defs
            .by_id(self.message.id)
            .map(|spec| spec.name.as_str())
            .or(self.message.name.as_deref());
        let mut map = s.serialize_map(Some(2))?;
        map.serialize_entry("msg", &name)?;
        map.serialize_entry(
            "fields",
            &FieldsJson {
                defs: self.defs,
                message: self.message,
            },
        )?;
        map.end()
    }
}

/// A `plaintext` as a string, or `{"bytes_b64": ...}` when not UTF-8.
pub(super) struct PlaintextJson<'a>(pub &'a Plaintext);

impl Serialize for PlaintextJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.0.as_str() {
            Some(text) => s.serialize_str(text),
            None => {
                let mut map = s.serialize_map(Some(1))?;
                map.serialize_entry("bytes_b64", &BASE64.encode(self.0.as_bytes()))?;
                map.end()
            }
        }
    }
}

struct ValueJson<'a> {
    defs: &'a Definitions,
    kind: Option<&'a FieldKind>,
    value: &'a Value,
}

impl Serialize for ValueJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if let (Some(FieldKind::Enum(values)), Some(n)) = (self.kind, self.value.as_i128())
            && let Some(named) = i64::try_from(n)
                .ok()
                .and_then(|n| values.iter().find(|v| v.value == n))
        {
            return s.serialize_str(&named.abbrev);
        }
        match self.value {
            Value::U8(v) => s.serialize_u8(*v),
            Value::U16(v) => s.serialize_u16(*v),
            Value::U32(v) => s.serialize_u32(*v),
            Value::I8(v) => s.serialize_i8(*v),
            Value::I16(v) => s.serialize_i16(*v),
            Value::I32(v) => s.serialize_i32(*v),
            Value::I64(v) => s.serialize_i64(*v),
            Value::F32(v) => F32Json(*v).serialize(s),
            Value::F64(v) => F64Json(*v).serialize(s),
            Value::Plaintext(p) => PlaintextJson(p).serialize(s),
            Value::Rawdata(b) => s.serialize_str(&BASE64.encode(b)),
            Value::Message(None) => s.serialize_none(),
            Value::Message(Some(m)) => MessageJson {
                defs: self.defs,
                message: m,
            }
            .serialize(s),
            Value::MessageList(list) => {
                let mut seq = s.serialize_seq(Some(list.len()))?;
                for m in list {
                    seq.serialize_element(&MessageJson {
                        defs: self.defs,
                        message: m,
                    })?;
                }
                seq.end()
            }
        }
    }
}

/// A JSON `fields` object to a message of definition `spec`; `path` is the
/// location for error messages (`fields`, `fields.arg`, ...).
pub(super) fn message_from_json(
    defs: &Definitions,
    spec: &MessageSpec,
    fields: &Json,
    path: &str,
) -> Result<DynMessage, JsonError> {
    let Json::Object(map) = fields else {
        return Err(JsonError::new(
            path,
            JsonErrorKind::WrongType {
                expected: "an object of fields",
            },
        ));
    };
    if let Some(key) = map
        .keys()
        .find(|k| !spec.fields.iter().any(|f| &f.name == *k))
    {
        return Err(JsonError::new(
            format!("{path}.{key}"),
            JsonErrorKind::UnknownKey {
                context: format!("definition of {}", spec.name),
            },
        ));
    }
    let mut out = Vec::with_capacity(spec.fields.len());
    for field in &spec.fields {
        let here = || format!("{path}.{}", field.name);
        let json = map
            .get(&field.name)
            .ok_or_else(|| JsonError::new(here(), JsonErrorKind::Missing))?;
        let value = value_from_json(defs, field, json, &here)?;
        out.push((Cow::Owned(field.name.clone()), value));
    }
    Ok(DynMessage {
        id: spec.id,
        name: Some(Cow::Owned(spec.name.clone())),
        fields: out,
        raw: None,
    })
}

fn value_from_json(
    defs: &Definitions,
    field: &FieldSpec,
    json: &Json,
    here: &dyn Fn() -> String,
) -> Result<Value, JsonError> {
    let err = |kind| JsonError::new(here(), kind);
    let int = || integer_from_json(field, json).map_err(err);
    Ok(match field.imc_type {
        ImcType::UInt8 => Value::U8(narrow(int()?, field).map_err(err)?),
        ImcType::UInt16 => Value::U16(narrow(int()?, field).map_err(err)?),
        ImcType::UInt32 => Value::U32(narrow(int()?, field).map_err(err)?),
        ImcType::Int8 => Value::I8(narrow(int()?, field).map_err(err)?),
        ImcType::Int16 => Value::I16(narrow(int()?, field).map_err(err)?),
        ImcType::Int32 => Value::I32(narrow(int()?, field).map_err(err)?),
        ImcType::Int64 => Value::I64(narrow(int()?, field).map_err(err)?),
        ImcType::Fp32 => Value::F32(match json {
            Json::String(s) => nonfinite_f32(s).ok_or_else(|| err(float_expected()))?,
            _ => number_f64(json).ok_or_else(|| err(float_expected()))? as f32,
        }),
        ImcType::Fp64 => Value::F64(float_from_json(json).map_err(err)?),
        ImcType::Plaintext => Value::Plaintext(plaintext_from_json(json).map_err(err)?),
        ImcType::Rawdata => match json {
            Json::String(s) => Value::Rawdata(BASE64.decode(s).map_err(|e| err(e.into()))?),
            _ => {
                return Err(err(JsonErrorKind::WrongType {
                    expected: "a base64 string",
                }));
            }
        },
        ImcType::Message => match json {
            Json::Null => Value::Message(None),
            _ => Value::Message(Some(Box::new(nested_from_json(defs, json, &here())?))),
        },
        ImcType::MessageList => match json {
            Json::Array(items) => {
                if items.len() > usize::from(u16::MAX) {
                    return Err(err(JsonErrorKind::TooLong { len: items.len() }));
                }
                let base = here();
                let mut list = Vec::with_capacity(items.len());
                for (i, item) in items.iter().enumerate() {
                    list.push(nested_from_json(defs, item, &format!("{base}[{i}]"))?);
                }
                Value::MessageList(list)
            }
            _ => {
                return Err(err(JsonErrorKind::WrongType {
                    expected: "an array of messages",
                }));
            }
        },
    })
}

fn float_expected() -> JsonErrorKind {
    JsonErrorKind::WrongType {
        expected: "a number or \"NaN\", \"inf\", \"-inf\", \"NaN:0x<bits>\"",
    }
}

/// `{"msg": name, "fields": {...}}` to a message.
fn nested_from_json(defs: &Definitions, json: &Json, path: &str) -> Result<DynMessage, JsonError> {
    let Json::Object(map) = json else {
        return Err(JsonError::new(
            path,
            JsonErrorKind::WrongType {
                expected: "null or {\"msg\": ..., \"fields\": {...}}",
            },
        ));
    };
    check_keys(map, &["msg", "fields"], path, "inline message form")?;
    let name = match map.get("msg") {
        Some(Json::String(name)) => name,
        Some(_) => {
            return Err(JsonError::new(
                format!("{path}.msg"),
                JsonErrorKind::WrongType {
                    expected: "a message name",
                },
            ));
        }
        None => {
            return Err(JsonError::new(
                format!("{path}.msg"),
                JsonErrorKind::Missing,
            ));
        }
    };
    let spec = defs.by_name(name).ok_or_else(|| {
        JsonError::new(
            format!("{path}.msg"),
            JsonErrorKind::UnknownMessage(name.clone()),
        )
    })?;
    let fields = map
        .get("fields")
        .ok_or_else(|| JsonError::new(format!("{path}.fields"), JsonErrorKind::Missing))?;
    message_from_json(defs, spec, fields, path)
}

/// Fails on the first key of `map` not in `allowed`.
pub(super) fn check_keys(
    map: &Map<String, Json>,
    allowed: &[&str],
    path: &str,
    context: &str,
) -> Result<(), JsonError> {
    match map.keys().find(|k| !allowed.contains(&k.as_str())) {
        Some(key) => Err(JsonError::new(
            if path.is_empty() {
                key.clone()
            } else {
                format!("{path}.{key}")
            },
            JsonErrorKind::UnknownKey {
                context: context.to_owned(),
            },
        )),
        None => Ok(()),
    }
}

/// An integer field: a JSON integer, or (enumerations and bitfields) a value
/// name; bitfields also take names joined by `|`.
fn integer_from_json(field: &FieldSpec, json: &Json) -> Result<i128, JsonErrorKind> {
    match json {
        Json::Number(n) => n
            .as_i64()
            .map(i128::from)
            .or_else(|| n.as_u64().map(i128::from))
            .ok_or_else(|| JsonErrorKind::OutOfRange {
                value: n.to_string(),
                imc_type: field.imc_type.name(),
            }),
        Json::String(name) => {
            let lookup = |values: &[NamedValue], part: &str| {
                values
                    .iter()
                    .find(|v| v.abbrev == part)
                    .map(|v| i128::from(v.value))
                    .ok_or_else(|| JsonErrorKind::UnknownName(part.to_owned()))
            };
            match &field.kind {
                FieldKind::Enum(values) => lookup(values, name),
                FieldKind::Bitfield(values) => name
                    .split('|')
                    .map(str::trim)
                    .try_fold(0i128, |acc, part| Ok(acc | lookup(values, part)?)),
                FieldKind::Plain => Err(JsonErrorKind::WrongType {
                    expected: "an integer",
                }),
            }
        }
        _ => Err(JsonErrorKind::WrongType {
            expected: match field.kind {
                FieldKind::Enum(_) => "a value name or an integer",
                _ => "an integer",
            },
        }),
    }
}

fn narrow<T: TryFrom<i128>>(value: i128, field: &FieldSpec) -> Result<T, JsonErrorKind> {
    T::try_from(value).map_err(|_| JsonErrorKind::OutOfRange {
        value: value.to_string(),
        imc_type: field.imc_type.name(),
    })
}

fn number_f64(json: &Json) -> Option<f64> {
    match json {
        Json::Number(n) => n.as_f64(),
        _ => None,
    }
}

/// An `fp64_t` (also the header timestamp).
pub(super) fn float_from_json(json: &Json) -> Result<f64, JsonErrorKind> {
    match json {
        Json::String(s) => nonfinite_f64(s),
        _ => number_f64(json),
    }
    .ok_or_else(float_expected)
}

fn nonfinite_f32(s: &str) -> Option<f32> {
    match s {
        "NaN" => Some(f32::from_bits(F32_DEFAULT_NAN)),
        "inf" => Some(f32::INFINITY),
        "-inf" => Some(f32::NEG_INFINITY),
        _ => nan_bits(s)
            .and_then(|b| u32::try_from(b).ok())
            .map(f32::from_bits)
            .filter(|x| x.is_nan()),
    }
}

fn nonfinite_f64(s: &str) -> Option<f64> {
    match s {
        "NaN" => Some(f64::from_bits(F64_DEFAULT_NAN)),
        "inf" => Some(f64::INFINITY),
        "-inf" => Some(f64::NEG_INFINITY),
        _ => nan_bits(s).map(f64::from_bits).filter(|x| x.is_nan()),
    }
}

fn nan_bits(s: &str) -> Option<u64> {
    let hex = s.strip_prefix("NaN:0x")?;
    u64::from_str_radix(hex, 16).ok()
}

fn plaintext_from_json(json: &Json) -> Result<Plaintext, JsonErrorKind> {
    match json {
        Json::String(s) => Ok(Plaintext::from(s.as_str())),
        Json::Object(map) if map.len() == 1 => match map.get("bytes_b64") {
            Some(Json::String(b64)) => Ok(Plaintext::from(BASE64.decode(b64)?)),
            _ => Err(plaintext_expected()),
        },
        _ => Err(plaintext_expected()),
    }
}

fn plaintext_expected() -> JsonErrorKind {
    JsonErrorKind::WrongType {
        expected: "a string or {\"bytes_b64\": \"...\"}",
    }
}

/// Serialises `value` as JSON at the end of `out`.
pub(super) fn write_json<T: Serialize>(out: &mut Vec<u8>, value: &T) {
    // Writing into a Vec cannot fail, and our Serialize impls do not fail.
    let _ = serde_json::to_writer(&mut *out, value);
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

    fn f32_roundtrip(x: f32) -> f32 {
        let text = serde_json::to_string(&F32Json(x)).unwrap();
        let json: Json = serde_json::from_str(&text).unwrap();
        match &json {
            Json::String(s) => nonfinite_f32(s).unwrap(),
            _ => number_f64(&json).unwrap() as f32,
        }
    }

    fn f64_roundtrip(x: f64) -> f64 {
        let text = serde_json::to_string(&F64Json(x)).unwrap();
        float_from_json(&serde_json::from_str(&text).unwrap()).unwrap()
    }

    #[test]
    fn floats_keep_every_bit_pattern() {
        let f32s = [
            0.1f32,
            -0.0,
            0.0,
            1.0e-45,
            f32::MAX,
            f32::MIN_POSITIVE,
            f32::NAN,
            -f32::NAN,
            f32::from_bits(0x7fc0_0001),
            f32::from_bits(0xff80_0001),
            f32::INFINITY,
            f32::NEG_INFINITY,
            16_777_217.0,
        ];
        for x in f32s {
            assert_eq!(f32_roundtrip(x).to_bits(), x.to_bits(), "{x:?}");
        }
        let f64s = [
            0.1f64,
            -0.0,
            1_700_000_000.25,
            5e-324,
            f64::MAX,
            f64::NAN,
            f64::from_bits(0x7ff0_0000_0000_0001),
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.718_804_390_425_401_6,
        ];
        for x in f64s {
            assert_eq!(f64_roundtrip(x).to_bits(), x.to_bits(), "{x:?}");
        }
        assert_eq!(serde_json::to_string(&F32Json(0.1)).unwrap(), "0.1");
        assert_eq!(
            serde_json::to_string(&F32Json(f32::NAN)).unwrap(),
            "\"NaN\""
        );
    }

    #[test]
    fn f32_sweep_roundtrips() {
        // A pseudo-random spread of bit patterns over the whole range, subnormals included.
        let mut state = 1u32;
        for _ in 0..100_000 {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let bits = state & 0x7fff_ffff;
            if bits >= 0x7f80_0000 {
                continue;
            }
            let x = f32::from_bits(bits);
            assert_eq!(f32_roundtrip(x).to_bits(), bits);
            assert_eq!(f32_roundtrip(-x).to_bits(), (-x).to_bits());
        }
    }

    #[test]
    fn invalid_utf8_plaintext_roundtrips() {
        let p = Plaintext::from(vec![b'a', 0xff, b'b']);
        let text = serde_json::to_string(&PlaintextJson(&p)).unwrap();
        assert_eq!(text, "{\"bytes_b64\":\"Yf9i\"}");
        let back = plaintext_from_json(&serde_json::from_str(&text).unwrap()).unwrap();
        assert_eq!(back, p);
    }
}
