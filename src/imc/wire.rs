//! Primitive field coding: one [`Field`] trait with a byte-order parameter, implemented
//! for every IMC field type (integers, floats, plaintext, rawdata, inline message,
//! message list). Writing cannot fail; reading fails only on truncation or bad values.

use std::marker::PhantomData;

use super::error::{DecodeError, FromDynError};
use super::header::ByteOrder;
use super::message::Message;
use super::plaintext::Plaintext;
use super::registry::{FieldDefKind, ImcType};
use super::value::{DynMessage, Value};

/// Deepest nesting of inline messages / list elements accepted when decoding (a
/// PlanControl carrying a PlanSpecification whose maneuvers carry actions is 4 deep).
pub const MAX_NESTING_DEPTH: usize = 16;

/// Null message id: an absent inline message.
pub const NULL_ID: u16 = 0xFFFF;

mod sealed {
    pub trait Sealed {}
}

/// A byte order chosen at compile time, so that each field read is a single
/// `from_le_bytes`/`from_be_bytes`.
pub trait Order: sealed::Sealed + Copy + Default + 'static {
    /// Whether multi-byte fields are big-endian.
    const BIG_ENDIAN: bool;
    /// The run-time value of this order.
    const ORDER: ByteOrder;
}

/// Little-endian marker (the order we write, and DUNE's on x86/ARM).
#[derive(Debug, Clone, Copy, Default)]
pub struct Le;
/// Big-endian marker.
#[derive(Debug, Clone, Copy, Default)]
pub struct Be;
impl sealed::Sealed for Le {}
impl sealed::Sealed for Be {}
impl Order for Le {
    const BIG_ENDIAN: bool = false;
    const ORDER: ByteOrder = ByteOrder::Little;
}
impl Order for Be {
    const BIG_ENDIAN: bool = true;
    const ORDER: ByteOrder = ByteOrder::Big;
}

/// A cursor over a payload in byte order `O`. Every read is bounds-checked; nesting
/// depth is tracked so hostile input cannot recurse without limit.
#[derive(Debug)]
pub struct Reader<'a, O: Order> {
    buf: &'a [u8],
    depth: usize,
    _order: PhantomData<O>,
}

impl<'a, O: Order> Reader<'a, O> {
    /// A reader over `buf`, at nesting depth 0.
    pub fn new(buf: &'a [u8]) -> Self {
        Reader {
            buf,
            depth: 0,
            _order: PhantomData,
        }
    }

    /// Bytes not read yet.
    #[inline]
    pub fn remaining(&self) -> usize {
        self.buf.len()
    }

    /// The next `N` bytes.
    #[inline(always)]
    pub fn array<const N: usize>(&mut self) -> Result<[u8; N], DecodeError> {
        match self.buf.split_first_chunk::<N>() {
            Some((head, rest)) => {
                self.buf = rest;
                Ok(*head)
            }
            None => Err(self.truncated(N)),
        }
    }

    /// The next `n` bytes as a slice.
    #[inline]
    pub fn bytes(&mut self, n: usize) -> Result<&'a [u8], DecodeError> {
        match self.buf.split_at_checked(n) {
            Some((head, rest)) => {
                self.buf = rest;
                Ok(head)
            }
            None => Err(self.truncated(n)),
        }
    }

    #[cold]
    fn truncated(&self, needed: usize) -> DecodeError {
        DecodeError::Truncated {
            needed,
            available: self.buf.len(),
        }
    }

    /// Enters one level of message nesting.
    pub(crate) fn enter(&mut self) -> Result<(), DecodeError> {
        if self.depth >= MAX_NESTING_DEPTH {
            return Err(DecodeError::NestingTooDeep {
                limit: MAX_NESTING_DEPTH,
            });
        }
        self.depth = self.depth.saturating_add(1);
        Ok(())
    }

    /// Leaves one level of message nesting.
    pub(crate) fn leave(&mut self) {
        self.depth = self.depth.saturating_sub(1);
    }

    /// A `uint16_t` length/count/id prefix.
    #[inline(always)]
    pub fn u16(&mut self) -> Result<u16, DecodeError> {
        let b = self.array::<2>()?;
        Ok(if O::BIG_ENDIAN {
            u16::from_be_bytes(b)
        } else {
            u16::from_le_bytes(b)
        })
    }
}

/// Appends a `uint16_t` in byte order `O`.
#[inline(always)]
pub fn put_u16<O: Order>(out: &mut Vec<u8>, v: u16) {
    out.extend_from_slice(&if O::BIG_ENDIAN {
        v.to_be_bytes()
    } else {
        v.to_le_bytes()
    });
}

/// Appends a length prefix. A length above 65535 cannot be represented; it is written
/// saturated and the packet-level size check (total <= 65535) rejects the packet.
#[inline]
fn put_len<O: Order>(out: &mut Vec<u8>, n: usize) {
    put_u16::<O>(out, u16::try_from(n).unwrap_or(u16::MAX));
}

/// One IMC field type: how it is read, written and turned into a dynamic [`Value`].
pub trait Field: Sized {
    /// IMC type name of the field.
    const IMC_TYPE: ImcType;
    /// Enumeration / bitfield value names, if any.
    const KIND: FieldDefKind = FieldDefKind::Plain;
    /// Element type of an inline message or message list, when the definition fixes it.
    const MESSAGE_TYPE: Option<&'static str> = None;
    /// Reads the field.
    fn read<O: Order>(r: &mut Reader<'_, O>) -> Result<Self, DecodeError>;
    /// Appends the field.
    fn write<O: Order>(&self, out: &mut Vec<u8>);
    /// The field as a dynamic value.
    fn to_value(&self) -> Value;
    /// The field from a dynamic value (numbers convert when they fit).
    fn from_value(v: &Value) -> Result<Self, FromDynError>;
}

/// A fixed-size number field: read and written in the frame's byte order. Integers
/// and floats differ only in how a dynamic value converts (`$from_value`, with the
/// value bound to `$v`), so that is all `int_field!` and `float_field!` pass in.
macro_rules! number_field {
    ($t:ty, $imc:ident, $var:ident, |$v:ident| $from_value:expr) => {
        impl Field for $t {
            const IMC_TYPE: ImcType = ImcType::$imc;
            #[inline(always)]
            fn read<O: Order>(r: &mut Reader<'_, O>) -> Result<Self, DecodeError> {
                let b = r.array::<{ size_of::<$t>() }>()?;
                Ok(if O::BIG_ENDIAN {
                    <$t>::from_be_bytes(b)
                } else {
                    <$t>::from_le_bytes(b)
                })
            }
            #[inline(always)]
            fn write<O: Order>(&self, out: &mut Vec<u8>) {
                out.extend_from_slice(&if O::BIG_ENDIAN {
                    self.to_be_bytes()
                } else {
                    self.to_le_bytes()
                });
            }
            fn to_value(&self) -> Value {
                Value::$var(*self)
            }
            fn from_value($v: &Value) -> Result<Self, FromDynError> {
                $from_value
            }
        }
    };
}

macro_rules! int_field {
    ($t:ty, $imc:ident, $var:ident) => {
        number_field!($t, $imc, $var, |v| v
            .as_i128()
            .and_then(|i| <$t>::try_from(i).ok())
            .ok_or(FromDynError::wrong_type(Self::IMC_TYPE)));
    };
}

int_field!(u8, UInt8, U8);
int_field!(u16, UInt16, U16);
int_field!(u32, UInt32, U32);
int_field!(i8, Int8, I8);
int_field!(i16, Int16, I16);
int_field!(i32, Int32, I32);
int_field!(i64, Int64, I64);

macro_rules! float_field {
    ($t:ty, $imc:ident, $var:ident) => {
        number_field!($t, $imc, $var, |v| match v {
            Value::$var(x) => Ok(*x),
            // Narrowing fp64 -> fp32 and integers -> float are the conversions a
            // JSON or XML-driven caller needs; precision is the caller's choice.
            other => other
                .as_f64()
                .map(|f| f as $t)
                .ok_or(FromDynError::wrong_type(Self::IMC_TYPE)),
        });
    };
}

float_field!(f32, Fp32, F32);
float_field!(f64, Fp64, F64);

impl Field for Plaintext {
    const IMC_TYPE: ImcType = ImcType::Plaintext;
    fn read<O: Order>(r: &mut Reader<'_, O>) -> Result<Self, DecodeError> {
        let n = r.u16()?;
        Ok(Plaintext::from(r.bytes(usize::from(n))?.to_vec()))
    }
    fn write<O: Order>(&self, out: &mut Vec<u8>) {
        put_len::<O>(out, self.as_bytes().len());
        out.extend_from_slice(self.as_bytes());
    }
    fn to_value(&self) -> Value {
        Value::Plaintext(self.clone())
    }
    fn from_value(v: &Value) -> Result<Self, FromDynError> {
        match v {
            Value::Plaintext(p) => Ok(p.clone()),
            _ => Err(FromDynError::wrong_type(Self::IMC_TYPE)),
        }
    }
}

impl Field for Vec<u8> {
    const IMC_TYPE: ImcType = ImcType::Rawdata;
    fn read<O: Order>(r: &mut Reader<'_, O>) -> Result<Self, DecodeError> {
        let n = r.u16()?;
        Ok(r.bytes(usize::from(n))?.to_vec())
    }
    fn write<O: Order>(&self, out: &mut Vec<u8>) {
        put_len::<O>(out, self.len());
        out.extend_from_slice(self);
    }
    fn to_value(&self) -> Value {
        Value::Rawdata(self.clone())
    }
    fn from_value(v: &Value) -> Result<Self, FromDynError> {
        match v {
            Value::Rawdata(p) => Ok(p.clone()),
            _ => Err(FromDynError::wrong_type(Self::IMC_TYPE)),
        }
    }
}

/// Reads one nested message (id + payload) of any compiled type; `None` for the null id.
pub(crate) fn read_nested<O: Order>(r: &mut Reader<'_, O>) -> Result<Option<Message>, DecodeError> {
    let id = r.u16()?;
    if id == NULL_ID {
        return Ok(None);
    }
    r.enter()?;
    let m = Message::read_nested(id, r);
    r.leave();
    m.map(Some)
}

/// Capacity to reserve for a list of `count` elements: never more than the remaining
/// bytes allow (each element takes at least `min_size` bytes), so a forged count cannot
/// make us allocate more than the payload justifies.
#[inline]
pub(crate) fn list_capacity(count: u16, remaining: usize, min_size: usize) -> usize {
    usize::from(count).min(remaining.checked_div(min_size).unwrap_or(0))
}

impl Field for Option<Box<Message>> {
    const IMC_TYPE: ImcType = ImcType::Message;
    fn read<O: Order>(r: &mut Reader<'_, O>) -> Result<Self, DecodeError> {
        Ok(read_nested(r)?.map(Box::new))
    }
    fn write<O: Order>(&self, out: &mut Vec<u8>) {
        match self {
            Some(m) => {
                put_u16::<O>(out, m.id());
                m.write_payload::<O>(out);
            }
            None => put_u16::<O>(out, NULL_ID),
        }
    }
    fn to_value(&self) -> Value {
        Value::Message(self.as_ref().map(|m| Box::new(m.to_dyn())))
    }
    fn from_value(v: &Value) -> Result<Self, FromDynError> {
        match v {
            Value::Message(None) => Ok(None),
            Value::Message(Some(d)) => Ok(Some(Box::new(Message::from_dyn(d)?))),
            _ => Err(FromDynError::wrong_type(Self::IMC_TYPE)),
        }
    }
}

impl Field for Vec<Message> {
    const IMC_TYPE: ImcType = ImcType::MessageList;
    fn read<O: Order>(r: &mut Reader<'_, O>) -> Result<Self, DecodeError> {
        let count = r.u16()?;
        let mut v = Vec::with_capacity(list_capacity(count, r.remaining(), 2));
        for _ in 0..count {
            match read_nested(r)? {
                Some(m) => v.push(m),
                None => return Err(DecodeError::NullElement { field: "" }),
            }
        }
        Ok(v)
    }
    fn write<O: Order>(&self, out: &mut Vec<u8>) {
        put_len::<O>(out, self.len());
        for m in self {
            put_u16::<O>(out, m.id());
            m.write_payload::<O>(out);
        }
    }
    fn to_value(&self) -> Value {
        Value::MessageList(self.iter().map(Message::to_dyn).collect())
    }
    fn from_value(v: &Value) -> Result<Self, FromDynError> {
        match v {
            Value::MessageList(l) => l.iter().map(Message::from_dyn).collect(),
            _ => Err(FromDynError::wrong_type(Self::IMC_TYPE)),
        }
    }
}

/// A message type with a compiled definition (implemented by `imc_message!`).
pub trait TypedMessage: Sized + Into<Message> {
    /// IMC message id.
    const MSG_ID: u16;
    /// IMC message name.
    const MSG_NAME: &'static str;
    /// Smallest payload size (all variable parts empty).
    const MIN_SIZE: usize;
    /// Reads the payload fields.
    fn read_payload<O: Order>(r: &mut Reader<'_, O>) -> Result<Self, DecodeError>;
    /// Appends the payload fields.
    fn write_payload<O: Order>(&self, out: &mut Vec<u8>);
    /// The message as a dynamic value tree.
    fn to_dyn(&self) -> DynMessage;
    /// The message from a dynamic value tree.
    fn from_dyn(d: &DynMessage) -> Result<Self, FromDynError>;
}

/// Reads a message list whose elements must all be of type `T`.
pub(crate) fn read_typed_list<O: Order, T: TypedMessage>(
    r: &mut Reader<'_, O>,
) -> Result<Vec<T>, DecodeError> {
    let count = r.u16()?;
    let min = T::MIN_SIZE.saturating_add(2);
    let mut v = Vec::with_capacity(list_capacity(count, r.remaining(), min));
    for _ in 0..count {
        let id = r.u16()?;
        if id != T::MSG_ID {
            return Err(DecodeError::WrongElementType {
                field: "",
                expected: T::MSG_NAME,
                found: id,
            });
        }
        r.enter()?;
        let m = T::read_payload(r);
        r.leave();
        v.push(m?);
    }
    Ok(v)
}

/// Appends a message list of `T`.
pub(crate) fn write_typed_list<O: Order, T: TypedMessage>(list: &[T], out: &mut Vec<u8>) {
    put_len::<O>(out, list.len());
    for m in list {
        put_u16::<O>(out, T::MSG_ID);
        m.write_payload::<O>(out);
    }
}

/// Converts a dynamic message list whose elements must all be of type `T`.
pub(crate) fn typed_list_from_value<T: TypedMessage>(v: &Value) -> Result<Vec<T>, FromDynError> {
    match v {
        Value::MessageList(l) => l
            .iter()
            .map(|d| {
                if d.id == T::MSG_ID {
                    T::from_dyn(d)
                } else {
                    Err(FromDynError::WrongElementType {
                        message: "",
                        field: "",
                        expected: T::MSG_NAME,
                        found: d.id,
                    })
                }
            })
            .collect(),
        _ => Err(FromDynError::wrong_type(ImcType::MessageList)),
    }
}
