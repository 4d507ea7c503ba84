//! The 20-byte IMC packet header and the addressing constants.

use super::wire::Order;

/// Sync number (0xFE = IMC, major 5, minor 4), as read in the sender's byte order.
pub const SYNC: u16 = 0xFE54;
/// Sync number as it reads when the sender used the opposite byte order.
pub const SYNC_SWAPPED: u16 = 0x54FE;
/// Header length in bytes.
pub const HEADER_SIZE: usize = 20;
/// Footer (CRC) length in bytes.
pub const FOOTER_SIZE: usize = 2;
/// Largest total packet size (header + payload + footer) IMC allows.
pub const MAX_PACKET_SIZE: usize = 65535;
/// Largest payload: `MAX_PACKET_SIZE - HEADER_SIZE - FOOTER_SIZE`.
pub const MAX_PAYLOAD_SIZE: usize = 65513;

/// Entity id "unknown / any / manager".
pub const ENTITY_ANY: u8 = 0xFF;

/// Well-known IMC system addresses.
pub mod addr {
    /// Destination of Announce messages.
    pub const ANNOUNCE: u16 = 0x0000;
    /// Broadcast to every system.
    pub const BROADCAST: u16 = 0xFFF0;
    /// Null / invalid / unknown address (also DUNE's default destination).
    pub const NULL: u16 = 0xFFFF;
}

/// Byte order of a frame on the wire.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ByteOrder {
    /// Little-endian (`54 FE` first on the wire); what DUNE on x86/ARM and we write.
    #[default]
    Little,
    /// Big-endian (`FE 54` first on the wire).
    Big,
}

/// Header fields of a packet other than sync, id and size (those are implied by the
/// message and computed when encoding).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Header {
    /// Sender time, seconds since the Unix epoch (UTC), fractional.
    pub timestamp: f64,
    /// Source system address.
    pub src: u16,
    /// Source entity id.
    pub src_ent: u8,
    /// Destination system address.
    pub dst: u16,
    /// Destination entity id.
    pub dst_ent: u8,
}

impl Default for Header {
    /// Timestamp 0, source and destination unknown (0xFFFF / 0xFF).
    fn default() -> Self {
        Header {
            timestamp: 0.0,
            src: addr::NULL,
            src_ent: ENTITY_ANY,
            dst: addr::NULL,
            dst_ent: ENTITY_ANY,
        }
    }
}

/// Header fields as read from a frame, including id and payload size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RawHeader {
    pub id: u16,
    pub size: u16,
    pub header: Header,
}

#[inline(always)]
fn u16_of<O: Order>(b: [u8; 2]) -> u16 {
    if O::BIG_ENDIAN {
        u16::from_be_bytes(b)
    } else {
        u16::from_le_bytes(b)
    }
}

/// Reads the header fields after the sync word, in byte order `O`.
#[inline]
pub(crate) fn parse_header<O: Order>(b: &[u8; HEADER_SIZE]) -> RawHeader {
    let [
        _,
        _,
        i0,
        i1,
        z0,
        z1,
        t0,
        t1,
        t2,
        t3,
        t4,
        t5,
        t6,
        t7,
        s0,
        s1,
        src_ent,
        d0,
        d1,
        dst_ent,
    ] = *b;
    let ts = [t0, t1, t2, t3, t4, t5, t6, t7];
    RawHeader {
        id: u16_of::<O>([i0, i1]),
        size: u16_of::<O>([z0, z1]),
        header: Header {
            timestamp: if O::BIG_ENDIAN {
                f64::from_be_bytes(ts)
            } else {
                f64::from_le_bytes(ts)
            },
            src: u16_of::<O>([s0, s1]),
            src_ent,
            dst: u16_of::<O>([d0, d1]),
            dst_ent,
        },
    }
}

/// Writes a full 20-byte header in byte order `O`.
#[inline]
pub(crate) fn write_header<O: Order>(out: &mut Vec<u8>, id: u16, size: u16, h: &Header) {
    let mut b = [0u8; HEADER_SIZE];
    let (sync, idb, sz, ts, src, dst) = if O::BIG_ENDIAN {
        (
            SYNC.to_be_bytes(),
            id.to_be_bytes(),
            size.to_be_bytes(),
            h.timestamp.to_be_bytes(),
            h.src.to_be_bytes(),
            h.dst.to_be_bytes(),
        )
    } else {
        (
            SYNC.to_le_bytes(),
            id.to_le_bytes(),
            size.to_le_bytes(),
            h.timestamp.to_le_bytes(),
            h.src.to_le_bytes(),
            h.dst.to_le_bytes(),
        )
    };
    let [
        b0,
        b1,
        b2,
        b3,
        b4,
        b5,
        b6,
        b7,
        b8,
        b9,
        b10,
        b11,
        b12,
        b13,
        b14,
        b15,
        b16,
        b17,
        b18,
        b19,
    ] = &mut b;
    [*b0, *b1] = sync;
    [*b2, *b3] = idb;
    [*b4, *b5] = sz;
    [*b6, *b7, *b8, *b9, *b10, *b11, *b12, *b13] = ts;
    [*b14, *b15] = src;
    *b16 = h.src_ent;
    [*b17, *b18] = dst;
    *b19 = h.dst_ent;
    out.extend_from_slice(&b);
}
