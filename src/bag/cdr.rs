//! CDR (XCDR1, as ROS 2 uses it) encoding and decoding of [`BagValue`]s driven
//! by a [`MessageSchema`]: the 4-byte encapsulation header, alignment of each
//! primitive to its size relative to the payload start, u32-prefixed strings
//! (with a NUL) and sequences, fixed arrays without prefix. `wstring` is
//! refused (no project type uses it).
//!
//! Decoding is bounded: every read is checked, sequence lengths are checked
//! against the bytes left before anything is allocated, nesting is limited.

use super::BagError;
use super::msgdef::{Arity, BaseType, MAX_NESTING, MessageSchema, Primitive, SchemaField};
use super::value::BagValue;

/// Encapsulation header of little-endian plain CDR.
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Decodes a serialised message (with its encapsulation header) of the
/// schema's root type.
pub fn decode(schema: &MessageSchema, bytes: &[u8]) -> Result<BagValue, BagError> {
    let (header, payload) = bytes
        .split_at_checked(4)
        .ok_or(BagError::Cdr("shorter than the encapsulation header"))?;
    let little = match header {
        [0x00, 0x01, _, _] => true,
        [0x00, 0x00, _, _] => false,
        _ => return Err(BagError::Cdr("not a plain CDR encapsulation")),
    };
    let mut reader = Reader {
        data: payload,
        pos: 0,
        little,
    };
    reader.message(schema, &schema.root, 0)
}

/// The sample without the trailing padding some DDS implementations
/// (RustDDS) add to round the payload to 4 bytes: the length a decoder
/// consumes, if what follows is at most 3 zero bytes. A sample that does
/// not decode is returned whole (it is recorded as it came).
pub fn trim_padding<'a>(schema: &MessageSchema, bytes: &'a [u8]) -> &'a [u8] {
    let Some(payload) = bytes.get(4..) else {
        return bytes;
    };
    let little = matches!(bytes.get(..2), Some([0x00, 0x01]));
    let mut reader = Reader {
        data: payload,
        pos: 0,
        little,
    };
    if reader.message(schema, &schema.root, 0).is_err() {
        return bytes;
    }
    let rest = payload.get(reader.pos..).unwrap_or_default();
    if rest.len() < 4 && rest.iter().all(|b| *b == 0) {
        bytes.get(..4 + reader.pos).unwrap_or(bytes)
    } else {
        bytes
    }
}

/// Encodes `value` (a message of the schema's root type) as little-endian
/// CDR with its encapsulation header.
pub fn encode(schema: &MessageSchema, value: &BagValue) -> Result<Vec<u8>, BagError> {
    let mut writer = Writer { out: Vec::new() };
    writer.message(schema, &schema.root, value, 0)?;
    let mut bytes = CDR_LE_HEADER.to_vec();
    bytes.extend_from_slice(&writer.out);
    Ok(bytes)
}

struct Reader<'a> {
    data: &'a [u8],
    pos: usize,
    little: bool,
}

impl Reader<'_> {
    fn align(&mut self, n: usize) -> Result<(), BagError> {
        let pad = (n - self.pos % n) % n;
        self.take(pad).map(|_| ())
    }

    fn take(&mut self, n: usize) -> Result<&[u8], BagError> {
        let end = self
            .pos
            .checked_add(n)
            .ok_or(BagError::Cdr("length overflow"))?;
        let slice = self
            .data
            .get(self.pos..end)
            .ok_or(BagError::Cdr("truncated message"))?;
        self.pos = end;
        Ok(slice)
    }

    fn fixed<const N: usize>(&mut self) -> Result<[u8; N], BagError> {
        self.align(N)?;
        let mut out = [0u8; N];
        out.copy_from_slice(self.take(N)?);
        if !self.little {
            out.reverse();
        }
        Ok(out)
    }

    fn u32(&mut self) -> Result<u32, BagError> {
        Ok(u32::from_le_bytes(self.fixed::<4>()?))
    }

    fn remaining(&self) -> usize {
        self.data.len().saturating_sub(self.pos)
    }

    fn message(
        &mut self,
        schema: &MessageSchema,
        name: &str,
        depth: usize,
    ) -> Result<BagValue, BagError> {
        if depth > MAX_NESTING {
            return Err(BagError::TooDeep(name.to_string()));
        }
        let mut out = Vec::new();
        for field in schema.fields(name)? {
            let value = self.field(schema, field, depth)?;
            out.push((field.name.clone(), value));
        }
        Ok(BagValue::Message(out))
    }

    fn field(
        &mut self,
        schema: &MessageSchema,
        field: &SchemaField,
        depth: usize,
    ) -> Result<BagValue, BagError> {
        let count = match field.arity {
            Arity::Single => return self.element(schema, &field.base, depth),
            Arity::Fixed(n) => n,
            Arity::Sequence => usize::try_from(self.u32()?).unwrap_or(usize::MAX),
        };
        // Every element takes at least one byte, except empty messages, which
        // ROS forbids (rosidl adds a dummy member), so this bounds allocation.
        if count > self.remaining() {
            return Err(BagError::Cdr("array longer than the message"));
        }
        let mut items = Vec::with_capacity(count);
        for _ in 0..count {
            items.push(self.element(schema, &field.base, depth)?);
        }
        Ok(BagValue::Array(items))
    }

    fn element(
        &mut self,
        schema: &MessageSchema,
        base: &BaseType,
        depth: usize,
    ) -> Result<BagValue, BagError> {
        let p = match base {
            BaseType::Message(name) => return self.message(schema, name, depth + 1),
            BaseType::Primitive(p) => *p,
        };
        Ok(match p {
            Primitive::Bool => BagValue::Bool(self.fixed::<1>()?[0] != 0),
            Primitive::Byte | Primitive::Char | Primitive::Uint8 => {
                BagValue::Uint(u64::from(self.fixed::<1>()?[0]))
            }
            Primitive::Int8 => BagValue::Int(i64::from(i8::from_le_bytes(self.fixed::<1>()?))),
            Primitive::Int16 => BagValue::Int(i64::from(i16::from_le_bytes(self.fixed::<2>()?))),
            Primitive::Uint16 => BagValue::Uint(u64::from(u16::from_le_bytes(self.fixed::<2>()?))),
            Primitive::Int32 => BagValue::Int(i64::from(i32::from_le_bytes(self.fixed::<4>()?))),
            Primitive::Uint32 => BagValue::Uint(u64::from(self.u32()?)),
            Primitive::Int64 => BagValue::Int(i64::from_le_bytes(self.fixed::<8>()?)),
            Primitive::Uint64 => BagValue::Uint(u64::from_le_bytes(self.fixed::<8>()?)),
            Primitive::Float32 => {
                BagValue::Float(f64::from(f32::from_le_bytes(self.fixed::<4>()?)))
            }
            Primitive::Float64 => BagValue::Float(f64::from_le_bytes(self.fixed::<8>()?)),
            Primitive::String => {
                let len = usize::try_from(self.u32()?).unwrap_or(usize::MAX);
                let bytes = self.take(len)?;
                // The length counts the terminating NUL.
                let text = bytes.strip_suffix(&[0]).unwrap_or(bytes);
                BagValue::String(
                    String::from_utf8(text.to_vec())
                        .map_err(|_| BagError::Cdr("string is not UTF-8"))?,
                )
            }
            // No project type uses wstring, and DDS vendors disagree on
            // its width; refuse rather than guess.
            Primitive::WString => return Err(BagError::Cdr("wstring is not supported")),
        })
    }
}

struct Writer {
    out: Vec<u8>,
}

impl Writer {
    fn align(&mut self, n: usize) {
        while !self.out.len().is_multiple_of(n) {
            self.out.push(0);
        }
    }

    fn put(&mut self, bytes: &[u8]) {
        self.align(bytes.len());
        self.out.extend_from_slice(bytes);
    }

    fn len_prefix(&mut self, n: usize) -> Result<(), BagError> {
        let n = u32::try_from(n).map_err(|_| BagError::Cdr("length does not fit in u32"))?;
        self.put(&n.to_le_bytes());
        Ok(())
    }

    fn message(
        &mut self,
        schema: &MessageSchema,
        name: &str,
        value: &BagValue,
        depth: usize,
    ) -> Result<(), BagError> {
        if depth > MAX_NESTING {
            return Err(BagError::TooDeep(name.to_string()));
        }
        for field in schema.fields(name)? {
            let v = value.field(&field.name).ok_or_else(|| {
                BagError::ValueMismatch(format!("{name}: missing {}", field.name))
            })?;
            match field.arity {
                Arity::Single => self.element(schema, &field.base, v, depth)?,
                Arity::Fixed(_) | Arity::Sequence => {
                    let items = v.as_array().ok_or_else(|| {
                        BagError::ValueMismatch(format!("{name}.{} is not an array", field.name))
                    })?;
                    if let Arity::Fixed(n) = field.arity {
                        if items.len() != n {
                            return Err(BagError::ValueMismatch(format!(
                                "{name}.{} needs {n} elements, has {}",
                                field.name,
                                items.len()
                            )));
                        }
                    } else {
                        self.len_prefix(items.len())?;
                    }
                    for item in items {
                        self.element(schema, &field.base, item, depth)?;
                    }
                }
            }
        }
        Ok(())
    }

    fn element(
        &mut self,
        schema: &MessageSchema,
        base: &BaseType,
        value: &BagValue,
        depth: usize,
    ) -> Result<(), BagError> {
        let p = match base {
            BaseType::Message(name) => return self.message(schema, name, value, depth + 1),
            BaseType::Primitive(p) => *p,
        };
        let mismatch = || BagError::ValueMismatch(format!("{value:?} is not a {p:?}"));
        let int = || -> Result<i128, BagError> {
            match *value {
                BagValue::Int(i) => Ok(i128::from(i)),
                BagValue::Uint(u) => Ok(i128::from(u)),
                BagValue::Bool(b) => Ok(i128::from(b)),
                _ => Err(mismatch()),
            }
        };
        let range = |_| mismatch();
        match p {
            Primitive::Bool => match value {
                BagValue::Bool(b) => self.put(&[u8::from(*b)]),
                _ => return Err(mismatch()),
            },
            Primitive::Byte | Primitive::Char | Primitive::Uint8 => {
                self.put(&u8::try_from(int()?).map_err(range)?.to_le_bytes())
            }
            Primitive::Int8 => self.put(&i8::try_from(int()?).map_err(range)?.to_le_bytes()),
            Primitive::Int16 => self.put(&i16::try_from(int()?).map_err(range)?.to_le_bytes()),
            Primitive::Uint16 => self.put(&u16::try_from(int()?).map_err(range)?.to_le_bytes()),
            Primitive::Int32 => self.put(&i32::try_from(int()?).map_err(range)?.to_le_bytes()),
            Primitive::Uint32 => self.put(&u32::try_from(int()?).map_err(range)?.to_le_bytes()),
            Primitive::Int64 => self.put(&i64::try_from(int()?).map_err(range)?.to_le_bytes()),
            Primitive::Uint64 => self.put(&u64::try_from(int()?).map_err(range)?.to_le_bytes()),
            // Narrowing to f32 is what a float32 field means.
            Primitive::Float32 => {
                self.put(&(value.as_f64().ok_or_else(mismatch)? as f32).to_le_bytes())
            }
            Primitive::Float64 => self.put(&value.as_f64().ok_or_else(mismatch)?.to_le_bytes()),
            Primitive::String => {
                let s = value.as_str().ok_or_else(mismatch)?;
                self.len_prefix(s.len().saturating_add(1))?;
                self.out.extend_from_slice(s.as_bytes());
                self.out.push(0);
            }
            Primitive::WString => return Err(BagError::Cdr("wstring is not supported")),
        }
        Ok(())
    }
}
