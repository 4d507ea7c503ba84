//! Dynamic value tree of IMC messages: the common ground for JSON output, run-time
//! (IMC.xml) definitions and generic tools. Typed messages convert to and from it with
//! [`crate::imc::Message::to_dyn`] / [`crate::imc::Message::from_dyn`].

use std::borrow::Cow;

use super::plaintext::Plaintext;

/// One field value, tagged with its IMC type.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// `uint8_t` (also enumerations and bitfields over it).
    U8(u8),
    /// `uint16_t`.
    U16(u16),
    /// `uint32_t`.
    U32(u32),
    /// `int8_t`.
    I8(i8),
    /// `int16_t`.
    I16(i16),
    /// `int32_t`.
    I32(i32),
    /// `int64_t`.
    I64(i64),
    /// `fp32_t`.
    F32(f32),
    /// `fp64_t`.
    F64(f64),
    /// `plaintext`.
    Plaintext(Plaintext),
    /// `rawdata`.
    Rawdata(Vec<u8>),
    /// `message` (inline; `None` = null id 0xFFFF).
    Message(Option<Box<DynMessage>>),
    /// `message-list`.
    MessageList(Vec<DynMessage>),
}

impl Value {
    /// The value as an integer, for the integer variants.
    pub fn as_i128(&self) -> Option<i128> {
        Some(match *self {
            Value::U8(v) => v.into(),
            Value::U16(v) => v.into(),
            Value::U32(v) => v.into(),
            Value::I8(v) => v.into(),
            Value::I16(v) => v.into(),
            Value::I32(v) => v.into(),
            Value::I64(v) => v.into(),
            _ => return None,
        })
    }

    /// The value as a float, for every numeric variant.
    pub fn as_f64(&self) -> Option<f64> {
        Some(match *self {
            Value::U8(v) => v.into(),
            Value::U16(v) => v.into(),
            Value::U32(v) => v.into(),
            Value::I8(v) => v.into(),
            Value::I16(v) => v.into(),
            Value::I32(v) => v.into(),
            Value::I64(v) => v as f64,
            Value::F32(v) => v.into(),
            Value::F64(v) => v,
            _ => return None,
        })
    }
}

/// A message as a list of named values in wire order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DynMessage {
    /// IMC message id.
    pub id: u16,
    /// IMC message name, if known.
    pub name: Option<Cow<'static, str>>,
    /// Fields in wire order: (IMC field name, value).
    pub fields: Vec<(Cow<'static, str>, Value)>,
    /// Undecoded payload of a message without a definition (little-endian if it came
    /// from a little-endian frame); `None` for decoded messages.
    pub raw: Option<Vec<u8>>,
}

impl DynMessage {
    /// The value of field `name`.
    pub fn get(&self, name: &str) -> Option<&Value> {
        self.fields
            .iter()
            .find(|(n, _)| n.as_ref() == name)
            .map(|(_, v)| v)
    }
}
