//! CRC-16/ARC ("CRC-16-IBM, reflected"): polynomial 0x8005 (reflected 0xA001), init 0,
//! reflected input and output, no final XOR. Check value for `"123456789"` is 0xBB3D.
//!
//! Computed slice-by-16: sixteen 256-entry tables built at compile time let the loop
//! consume 16 bytes per step with independent table loads, instead of one dependent
//! load per byte; this is what lets the stream decoder check CRCs at memory-like speed.

/// Reflected polynomial of CRC-16/ARC.
const POLY: u16 = 0xA001;

// Built during constant evaluation: an out-of-bounds index here is a compile error,
// never a run-time panic.
#[allow(clippy::indexing_slicing, clippy::arithmetic_side_effects)]
const fn make_tables() -> [[u16; 256]; 16] {
    let mut t = [[0u16; 256]; 16];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u16;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 { (c >> 1) ^ POLY } else { c >> 1 };
            k += 1;
        }
        t[0][i] = c;
        i += 1;
    }
    let mut j = 1;
    while j < 16 {
        let mut i = 0;
        while i < 256 {
            let prev = t[j - 1][i];
            t[j][i] = (prev >> 8) ^ t[0][(prev & 0xFF) as usize];
            i += 1;
        }
        j += 1;
    }
    t
}

static TABLES: [[u16; 256]; 16] = make_tables();

/// Table lookup by a byte: a `u8` index into a 256-entry table is always in bounds.
#[inline(always)]
#[allow(clippy::indexing_slicing)]
fn look(table: &[u16; 256], i: u8) -> u16 {
    table[usize::from(i)]
}

/// CRC-16/ARC of `data`.
#[inline]
pub fn crc16(data: &[u8]) -> u16 {
    crc16_update(0, data)
}

/// Continues a CRC-16/ARC computation over `data` from the running value `crc`.
///
/// Only the first two bytes of each step depend on the running CRC; the other lookups
/// are independent of it and overlap with the previous step. Bytes are loaded one by one
/// on purpose: the encoder checksums bytes it has just stored with narrow stores, and a
/// wide load over them would stall on store-to-load forwarding (measured: +30 ns on an
/// EstimatedState encode).
pub fn crc16_update(mut crc: u16, data: &[u8]) -> u16 {
    let [
        t0,
        t1,
        t2,
        t3,
        t4,
        t5,
        t6,
        t7,
        t8,
        t9,
        t10,
        t11,
        t12,
        t13,
        t14,
        t15,
    ] = &TABLES;
    let (chunks, rest) = data.as_chunks::<16>();
    for chunk in chunks {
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
        ] = *chunk;
        let [lo, hi] = crc.to_le_bytes();
        crc = look(t15, b0 ^ lo)
            ^ look(t14, b1 ^ hi)
            ^ look(t13, b2)
            ^ look(t12, b3)
            ^ look(t11, b4)
            ^ look(t10, b5)
            ^ look(t9, b6)
            ^ look(t8, b7)
            ^ look(t7, b8)
            ^ look(t6, b9)
            ^ look(t5, b10)
            ^ look(t4, b11)
            ^ look(t3, b12)
            ^ look(t2, b13)
            ^ look(t1, b14)
            ^ look(t0, b15);
    }
    // Tail (< 16 bytes): one 8-byte and one 4-byte step before single bytes keep the
    // dependent chain short for typical small frames.
    let mut rest = rest;
    if let Some((c, r)) = rest.split_first_chunk::<8>() {
        let [b0, b1, b2, b3, b4, b5, b6, b7] = *c;
        let [lo, hi] = crc.to_le_bytes();
        crc = look(t7, b0 ^ lo)
            ^ look(t6, b1 ^ hi)
            ^ look(t5, b2)
            ^ look(t4, b3)
            ^ look(t3, b4)
            ^ look(t2, b5)
            ^ look(t1, b6)
            ^ look(t0, b7);
        rest = r;
    }
    if let Some((c, r)) = rest.split_first_chunk::<4>() {
        let [b0, b1, b2, b3] = *c;
        let [lo, hi] = crc.to_le_bytes();
        crc = look(t3, b0 ^ lo) ^ look(t2, b1 ^ hi) ^ look(t1, b2) ^ look(t0, b3);
        rest = r;
    }
    for &b in rest {
        let [lo, _] = crc.to_le_bytes();
        crc = (crc >> 8) ^ look(t0, lo ^ b);
    }
    crc
}

#[cfg(test)]
#[allow(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::arithmetic_side_effects
)]
mod tests {
    use super::*;

    /// Bit-by-bit reference implementation straight from the parameterisation.
    fn reference(data: &[u8]) -> u16 {
        let mut crc = 0u16;
        for &b in data {
            crc ^= u16::from(b);
            for _ in 0..8 {
                crc = if crc & 1 != 0 {
                    (crc >> 1) ^ POLY
                } else {
                    crc >> 1
                };
            }
        }
        crc
    }

    #[test]
    fn check_value() {
        assert_eq!(crc16(b"123456789"), 0xBB3D);
    }

    #[test]
    fn matches_bitwise_reference_for_all_lengths() {
        let data: Vec<u8> = (0..300u32).map(|i| (i * 7 + 3) as u8).collect();
        for n in 0..data.len() {
            assert_eq!(crc16(&data[..n]), reference(&data[..n]), "length {n}");
        }
    }

    #[test]
    fn update_is_incremental() {
        let data = b"the quick brown fox jumps over the lazy dog, twice over";
        for split in 0..data.len() {
            let (a, b) = data.split_at(split);
            assert_eq!(crc16_update(crc16(a), b), crc16(data));
        }
    }
}
