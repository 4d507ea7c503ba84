//! A dynamically typed ROS message value, decoded from CDR with the schema
//! stored in the bag (so any recorded type can be read without Rust structs).

use super::BagError;
use super::msgdef::{Arity, BaseType, MAX_NESTING, MessageSchema, Primitive};

/// One field value.
#[derive(Debug, Clone, PartialEq)]
pub enum BagValue {
    /// `bool`
    Bool(bool),
    /// Any signed integer.
    Int(i64),
    /// Any unsigned integer (`byte`, `char` and `uint*`).
    Uint(u64),
    /// `float32` or `float64`.
    Float(f64),
    /// `string` or `wstring`.
    String(String),
    /// A fixed array or a sequence.
    Array(Vec<BagValue>),
    /// A nested message: fields in wire order.
    Message(Vec<(String, BagValue)>),
}

impl BagValue {
    /// The field `name` of a message value.
    pub fn field(&self, name: &str) -> Option<&BagValue> {
        match self {
            BagValue::Message(fields) => fields.iter().find(|(n, _)| n == name).map(|(_, v)| v),
            _ => None,
        }
    }

    /// The value at a dotted path such as `pose.pose.position.x`.
    pub fn path(&self, dotted: &str) -> Option<&BagValue> {
        dotted
            .split('.')
            .try_fold(self, |value, name| value.field(name))
    }

    /// Numeric value as f64 (integers converted).
    pub fn as_f64(&self) -> Option<f64> {
        match *self {
            BagValue::Float(f) => Some(f),
            // Precision loss above 2^53 is irrelevant for plotting and stamps.
            BagValue::Int(i) => Some(i as f64),
            BagValue::Uint(u) => Some(u as f64),
            _ => None,
        }
    }

    /// Integer value as u64, if non-negative.
    pub fn as_u64(&self) -> Option<u64> {
        match *self {
            BagValue::Uint(u) => Some(u),
            BagValue::Int(i) => u64::try_from(i).ok(),
            _ => None,
        }
    }

    /// String value.
    pub fn as_str(&self) -> Option<&str> {
        match self {
            BagValue::String(s) => Some(s),
            _ => None,
        }
    }

    /// Elements of an array or sequence.
    pub fn as_array(&self) -> Option<&[BagValue]> {
        match self {
            BagValue::Array(items) => Some(items),
            _ => None,
        }
    }

    /// `header.stamp` (or any `builtin_interfaces/Time`) at `dotted` as
    /// nanoseconds since the epoch.
    pub fn stamp_ns(&self, dotted: &str) -> Option<i128> {
        let stamp = self.path(dotted)?;
        let sec = match stamp.field("sec")? {
            BagValue::Int(s) => *s,
            _ => return None,
        };
        let nanosec = stamp.field("nanosec")?.as_u64()?;
        Some(i128::from(sec) * 1_000_000_000 + i128::from(nanosec))
    }
}

impl BagValue {
    /// Sets the value at a dotted path of nested message fields; false if a
    /// field on the path does not exist (nothing changes then).
    pub fn set_path(&mut self, dotted: &str, value: BagValue) -> bool {
        let mut current = self;
        for name in dotted.split('.') {
            let BagValue::Message(fields) = current else {
                return false;
            };
            let Some((_, next)) = fields.iter_mut().find(|(n, _)| n == name) else {
                return false;
            };
            current = next;
        }
        *current = value;
        true
    }

    /// The zero value of message type `type_name` (what rclpy gives for a
    /// message built with no arguments, minus non-zero defaults): numbers 0,
    /// strings empty, sequences empty, fixed arrays filled.
    pub fn zero(schema: &MessageSchema, type_name: &str) -> Result<BagValue, BagError> {
        zero_message(schema, type_name, 0)
    }
}

fn zero_message(schema: &MessageSchema, name: &str, depth: usize) -> Result<BagValue, BagError> {
    if depth > MAX_NESTING {
        return Err(BagError::TooDeep(name.to_string()));
    }
    let mut out = Vec::new();
    for field in schema.fields(name)? {
        let element = || -> Result<BagValue, BagError> {
            Ok(match &field.base {
                BaseType::Message(inner) => zero_message(schema, inner, depth + 1)?,
                BaseType::Primitive(p) => match p {
                    Primitive::Bool => BagValue::Bool(false),
                    Primitive::Int8 | Primitive::Int16 | Primitive::Int32 | Primitive::Int64 => {
                        BagValue::Int(0)
                    }
                    Primitive::Float32 | Primitive::Float64 => BagValue::Float(0.0),
                    Primitive::String | Primitive::WString => BagValue::String(String::new()),
                    _ => BagValue::Uint(0),
                },
            })
        };
        let value = match field.arity {
            Arity::Single => element()?,
            Arity::Sequence => BagValue::Array(Vec::new()),
            Arity::Fixed(n) => {
                BagValue::Array((0..n).map(|_| element()).collect::<Result<_, _>>()?)
            }
        };
        out.push((field.name.clone(), value));
    }
    Ok(BagValue::Message(out))
}
