//! Sans-IO stream decoder: bytes in (any chunking), frames / packets out.
//!
//! Invariants: `pos <= buf.len()`; bytes before `pos` are consumed. Framing errors (bad
//! sync, bad CRC, impossible length) never reach the caller: the decoder skips one byte,
//! searches the next sync pair (`54 FE` or `FE 54`), counts what it skipped and goes on.
//! A frame whose CRC holds but whose payload does not decode is handed out as an error
//! item (counted in [`DecoderStats::decode_errors`]); the stream continues after it.
//!
//! A false sync (sync bytes inside garbage) whose size field points past the bytes
//! received so far makes the decoder wait for up to 65535 bytes before the CRC check
//! rejects it and the frames behind it come out, as in DUNE's parser; at the end of
//! input call [`StreamDecoder::finish`] to flush them.
//!
//! Memory: the buffer holds what the caller pushed and has not drained, plus at most
//! one incomplete frame (< 64 KiB) carried over between pushes. Consumed bytes are
//! dropped lazily (when they are at least half of the buffer), so no per-packet copy.

use super::error::DecodeError;
use super::packet::{Frame, Packet};

/// Counters of a [`StreamDecoder`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DecoderStats {
    /// Frames with a valid CRC handed out (decoded or not).
    pub packets: u64,
    /// Bytes of those frames.
    pub bytes: u64,
    /// Bytes pushed in total.
    pub bytes_pushed: u64,
    /// Candidate frames rejected for a bad CRC.
    pub crc_errors: u64,
    /// Candidate frames rejected for an impossible payload size.
    pub length_errors: u64,
    /// Bytes skipped while resynchronising (garbage, corrupted frames).
    pub resync_bytes: u64,
    /// CRC-valid frames whose payload failed to decode (from [`StreamDecoder::next_packet`]).
    pub decode_errors: u64,
}

/// Incremental IMC stream decoder (TCP streams, log files): push bytes, pull frames.
#[derive(Debug, Default, Clone)]
pub struct StreamDecoder {
    buf: Vec<u8>,
    pos: usize,
    stats: DecoderStats,
    /// Set by [`StreamDecoder::finish`]: an incomplete candidate frame will never be
    /// completed, so it is skipped like a corrupt one.
    eof: bool,
}

#[inline]
fn add(counter: &mut u64, n: usize) {
    *counter = counter.saturating_add(u64::try_from(n).unwrap_or(u64::MAX));
}

/// Offset of the first sync pair in `b`; if there is none, how many bytes can be
/// dropped for sure (a trailing `54`/`FE` may be the first half of a sync).
#[inline]
fn sync_offset(b: &[u8]) -> usize {
    match b
        .windows(2)
        .position(|w| matches!(w, [0x54, 0xFE] | [0xFE, 0x54]))
    {
        Some(i) => i,
        None => match b.last() {
            Some(0x54 | 0xFE) => b.len().saturating_sub(1),
            _ => b.len(),
        },
    }
}

impl StreamDecoder {
    /// An empty decoder.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends received bytes.
    pub fn push(&mut self, bytes: &[u8]) {
        add(&mut self.stats.bytes_pushed, bytes.len());
        self.eof = false;
        if self.pos >= self.buf.len() {
            self.buf.clear();
            self.pos = 0;
        } else if self.pos > self.buf.len() / 2 {
            // What stays is smaller than what was consumed: the copy is amortised.
            self.buf.drain(..self.pos);
            self.pos = 0;
        }
        self.buf.extend_from_slice(bytes);
    }

    /// The next frame with a valid CRC, without typed decoding; `None` when more bytes
    /// are needed.
    pub fn next_frame(&mut self) -> Option<Frame<'_>> {
        // Field-wise borrows: the returned frame borrows `buf` while `pos` and `stats`
        // are updated.
        let buf = &self.buf;
        let pos = &mut self.pos;
        let stats = &mut self.stats;
        let eof = self.eof;
        let mut skip = |pos: &mut usize, n: usize| {
            *pos = pos.saturating_add(n).min(buf.len());
            add(&mut stats.resync_bytes, n);
        };
        loop {
            let avail = buf.get(*pos..).unwrap_or_default();
            let skip_n = sync_offset(avail);
            if skip_n > 0 {
                skip(pos, skip_n);
                continue;
            }
            match Frame::parse(avail) {
                Ok(frame) => {
                    let n = frame.len();
                    *pos = pos.saturating_add(n);
                    add(&mut stats.packets, 1);
                    add(&mut stats.bytes, n);
                    return Some(frame);
                }
                Err(DecodeError::Truncated { .. }) if !eof || avail.is_empty() => return None,
                Err(DecodeError::BadCrc { .. }) => {
                    add(&mut stats.crc_errors, 1);
                    skip(pos, 1);
                }
                Err(DecodeError::TooLarge { .. }) => {
                    add(&mut stats.length_errors, 1);
                    skip(pos, 1);
                }
                Err(_) => skip(pos, 1),
            }
        }
    }

    /// The next packet: `Some(Ok)` decoded, `Some(Err(DecodeError::Payload {..}))` for a
    /// CRC-valid frame whose payload does not decode (skip it and call again), `None`
    /// when more bytes are needed.
    pub fn next_packet(&mut self) -> Option<Result<Packet, DecodeError>> {
        let result = self.next_frame()?.decode();
        if result.is_err() {
            add(&mut self.stats.decode_errors, 1);
        }
        Some(result)
    }

    /// Declares the end of input (end of a log file, connection closed): a candidate
    /// frame that is still incomplete (a false sync whose size field points past the end,
    /// or a cut-off last frame) is then skipped byte by byte, so the frames behind it
    /// come out. Pushing more bytes clears this again.
    pub fn finish(&mut self) {
        self.eof = true;
    }

    /// Counters so far.
    pub fn stats(&self) -> DecoderStats {
        self.stats
    }

    /// Bytes pushed but not yet consumed (an incomplete frame, or not yet pulled).
    pub fn buffered(&self) -> usize {
        self.buf.len().saturating_sub(self.pos)
    }
}
