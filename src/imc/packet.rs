//! Packets (header + message) and frames (checked bytes of one packet), with the
//! one-shot decoders and the encoder.

use super::crc::crc16;
use super::error::{DecodeError, EncodeError};
use super::header::{
    ByteOrder, FOOTER_SIZE, HEADER_SIZE, Header, MAX_PACKET_SIZE, MAX_PAYLOAD_SIZE, SYNC,
    SYNC_SWAPPED, parse_header, write_header,
};
use super::message::Message;
use super::wire::{Be, Le, Order, put_u16};

/// One IMC packet: header fields and message.
#[derive(Debug, Clone, PartialEq)]
pub struct Packet {
    /// Header (timestamp and addressing).
    pub header: Header,
    /// The message.
    pub message: Message,
}

impl Packet {
    /// A packet of `message` with `header`.
    pub fn new(header: Header, message: impl Into<Message>) -> Self {
        Packet {
            header,
            message: message.into(),
        }
    }

    /// Appends the encoded packet (little-endian) to `out`. Fails only if the packet
    /// would exceed 65535 bytes; `out` is then left as it was.
    pub fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        encode_with::<Le>(&self.header, &self.message, out)
    }

    /// Appends the encoded packet in byte order `order` (big-endian is for tests and
    /// peers that need it; IMC receivers accept both).
    pub fn encode_in(&self, order: ByteOrder, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        match order {
            ByteOrder::Little => encode_with::<Le>(&self.header, &self.message, out),
            ByteOrder::Big => encode_with::<Be>(&self.header, &self.message, out),
        }
    }

    /// The encoded packet (little-endian).
    pub fn to_bytes(&self) -> Result<Vec<u8>, EncodeError> {
        let mut out = Vec::with_capacity(64);
        self.encode(&mut out)?;
        Ok(out)
    }
}

fn encode_with<O: Order>(h: &Header, m: &Message, out: &mut Vec<u8>) -> Result<(), EncodeError> {
    let start = out.len();
    write_header::<O>(out, m.id(), 0, h);
    m.write_payload::<O>(out);
    let payload_len = out.len().saturating_sub(start).saturating_sub(HEADER_SIZE);
    let size = match u16::try_from(payload_len) {
        Ok(s) if payload_len <= MAX_PAYLOAD_SIZE => s,
        _ => {
            out.truncate(start);
            return Err(EncodeError::TooLarge {
                size: payload_len.saturating_add(HEADER_SIZE + FOOTER_SIZE),
                limit: MAX_PACKET_SIZE,
            });
        }
    };
    let size_bytes = if O::BIG_ENDIAN {
        size.to_be_bytes()
    } else {
        size.to_le_bytes()
    };
    if let Some(s) = out.get_mut(start.saturating_add(4)..start.saturating_add(6)) {
        s.copy_from_slice(&size_bytes);
    }
    let crc = crc16(out.get(start..).unwrap_or_default());
    put_u16::<O>(out, crc);
    Ok(())
}

impl Message {
    /// Encodes only the payload (no header, id or CRC), little-endian. Fails if it
    /// exceeds the largest payload a packet can carry.
    pub fn encode_payload(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let start = out.len();
        self.write_payload::<Le>(out);
        let len = out.len().saturating_sub(start);
        if len > MAX_PAYLOAD_SIZE {
            out.truncate(start);
            return Err(EncodeError::TooLarge {
                size: len,
                limit: MAX_PAYLOAD_SIZE,
            });
        }
        Ok(())
    }

    /// Decodes the payload of a message with id `id` written in byte order `order`.
    /// Ids without a definition give [`Message::Unknown`]; a typed payload must be used
    /// exactly (no missing, no trailing bytes).
    pub fn decode_payload(
        id: u16,
        order: ByteOrder,
        payload: &[u8],
    ) -> Result<Message, DecodeError> {
        match order {
            ByteOrder::Little => Message::decode_payload_in::<Le>(id, payload),
            ByteOrder::Big => Message::decode_payload_in::<Be>(id, payload),
        }
    }
}

/// The checked bytes of one packet (sync, size and CRC verified), not yet decoded into
/// a typed message: what tools and relays use to look at or forward packets cheaply.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame<'a> {
    /// Message id.
    pub id: u16,
    /// Header fields.
    pub header: Header,
    /// Byte order the sender used.
    pub order: ByteOrder,
    /// Payload bytes (in `order`).
    pub payload: &'a [u8],
    /// The whole frame, header to CRC.
    pub bytes: &'a [u8],
}

impl<'a> Frame<'a> {
    /// Checks the frame at the start of `buf` (bytes after it are ignored).
    ///
    /// Errors: [`DecodeError::Truncated`] when `buf` ends before the frame does (a
    /// stream decoder waits for more), [`DecodeError::BadSync`],
    /// [`DecodeError::TooLarge`] and [`DecodeError::BadCrc`].
    #[inline]
    pub fn parse(buf: &'a [u8]) -> Result<Frame<'a>, DecodeError> {
        let Some(sync) = buf.first_chunk::<2>() else {
            return Err(DecodeError::Truncated {
                needed: 2,
                available: buf.len(),
            });
        };
        match u16::from_le_bytes(*sync) {
            SYNC => parse_in::<Le>(buf),
            SYNC_SWAPPED => parse_in::<Be>(buf),
            found => Err(DecodeError::BadSync { found }),
        }
    }

    /// Length of the whole frame in bytes.
    #[inline]
    pub fn len(&self) -> usize {
        self.bytes.len()
    }

    /// Always false: a frame has at least header and CRC.
    pub fn is_empty(&self) -> bool {
        self.bytes.is_empty()
    }

    /// Decodes the payload into a message (unknown ids stay raw).
    pub fn message(&self) -> Result<Message, DecodeError> {
        Message::decode_payload(self.id, self.order, self.payload)
    }

    /// Decodes the frame into a packet; payload failures come back as
    /// [`DecodeError::Payload`] carrying the header.
    pub fn decode(&self) -> Result<Packet, DecodeError> {
        match self.message() {
            Ok(message) => Ok(Packet {
                header: self.header,
                message,
            }),
            Err(e) => Err(DecodeError::Payload {
                id: self.id,
                header: self.header,
                source: Box::new(e),
            }),
        }
    }
}

#[inline]
fn parse_in<O: Order>(buf: &[u8]) -> Result<Frame<'_>, DecodeError> {
    let Some(head) = buf.first_chunk::<HEADER_SIZE>() else {
        return Err(DecodeError::Truncated {
            needed: HEADER_SIZE,
            available: buf.len(),
        });
    };
    let raw = parse_header::<O>(head);
    let size = usize::from(raw.size);
    if size > MAX_PAYLOAD_SIZE {
        return Err(DecodeError::TooLarge {
            size,
            limit: MAX_PAYLOAD_SIZE,
        });
    }
    // Cannot overflow: size <= MAX_PAYLOAD_SIZE.
    let body_len = size.saturating_add(HEADER_SIZE);
    let total = body_len.saturating_add(FOOTER_SIZE);
    let (Some(bytes), Some(body)) = (buf.get(..total), buf.get(..body_len)) else {
        return Err(DecodeError::Truncated {
            needed: total,
            available: buf.len(),
        });
    };
    let stored = match bytes.last_chunk::<2>() {
        Some(b) if O::BIG_ENDIAN => u16::from_be_bytes(*b),
        Some(b) => u16::from_le_bytes(*b),
        None => 0,
    };
    let computed = crc16(body);
    if computed != stored {
        return Err(DecodeError::BadCrc {
            expected: computed,
            found: stored,
        });
    }
    Ok(Frame {
        id: raw.id,
        header: raw.header,
        order: O::ORDER,
        payload: body.get(HEADER_SIZE..).unwrap_or_default(),
        bytes,
    })
}

/// Decodes the packet at the start of `buf`; returns it and the bytes it used.
pub fn decode_packet(buf: &[u8]) -> Result<(Packet, usize), DecodeError> {
    let frame = Frame::parse(buf)?;
    Ok((frame.decode()?, frame.len()))
}

/// Decodes a UDP datagram: exactly one packet, nothing after it.
pub fn decode_datagram(buf: &[u8]) -> Result<Packet, DecodeError> {
    let frame = Frame::parse(buf)?;
    match buf.len().saturating_sub(frame.len()) {
        0 => frame.decode(),
        extra => Err(DecodeError::TrailingDatagramBytes { extra }),
    }
}
