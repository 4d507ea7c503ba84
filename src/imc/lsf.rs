//! DUNE logs (`Data.lsf`, `Data.lsf.gz`): a plain concatenation of complete IMC
//! frames, optionally as one gzip stream, with no file header or index.
//!
//! [`LsfReader`] streams packets out of any reader (a file, stdin), detecting
//! gzip by its magic bytes rather than by the file name, and never holds more
//! than one read chunk plus one partial frame in memory. [`LsfWriter`] writes
//! frames (plain or gzip) the way DUNE does.

// Input-facing code: no panics, indexing or unchecked arithmetic on data.
#![deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::arithmetic_side_effects
)]

use std::fs::File;
use std::io::{self, BufWriter, Read, Write};
use std::ops::ControlFlow;
use std::path::Path;

use flate2::Compression as GzLevel;
use flate2::read::MultiGzDecoder;
use flate2::write::GzEncoder;

use crate::imc::{DecodeError, DecoderStats, Frame, Packet, StreamDecoder};

/// Bytes read from the input per step.
const CHUNK_SIZE: usize = 64 * 1024;

/// The two first bytes of every gzip stream (RFC 1952).
pub const GZIP_MAGIC: [u8; 2] = [0x1f, 0x8b];

/// True when `head` starts like a gzip stream.
pub fn is_gzip(head: &[u8]) -> bool {
    head.starts_with(&GZIP_MAGIC)
}

/// Wraps `reader` so that it yields uncompressed bytes: if the stream starts
/// with the gzip magic it is decompressed (all gzip members in a row, as
/// `gzip -c a b > c` produces), otherwise passed through. Reads at most two
/// bytes ahead.
pub fn decompressing_reader<'a, R: Read + 'a>(mut reader: R) -> io::Result<Box<dyn Read + 'a>> {
    let mut head = [0u8; 2];
    let mut filled = 0;
    while let Some(rest) = head.get_mut(filled..).filter(|r| !r.is_empty()) {
        match reader.read(rest) {
            Ok(0) => break,
            Ok(n) => filled = filled.saturating_add(n).min(head.len()),
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    let gzip = is_gzip(head.get(..filled).unwrap_or_default());
    let whole = io::Cursor::new(head).take(filled as u64).chain(reader);
    if gzip {
        Ok(Box::new(MultiGzDecoder::new(whole)))
    } else {
        Ok(Box::new(whole))
    }
}

/// Why reading a log stopped or a packet in it was skipped.
#[derive(Debug, thiserror::Error)]
pub enum LsfError {
    /// Reading (or decompressing) the input failed; the reader is finished.
    #[error("reading the log failed: {0}")]
    Io(#[from] io::Error),
    /// One CRC-valid frame whose payload does not decode; reading goes on.
    #[error(transparent)]
    Decode(#[from] DecodeError),
}

/// Streams the frames or packets of a DUNE log (or any raw IMC byte stream).
///
/// Two levels: [`LsfReader::for_each_frame`] hands out checked frames without
/// typed decoding (what tools use); the [`Iterator`] implementation yields
/// decoded [`Packet`]s (`Err(LsfError::Decode)` for a frame that does not
/// decode, after which iteration goes on; `Err(LsfError::Io)` ends it).
/// Framing errors (bad CRC, garbage) are skipped and counted in
/// [`LsfReader::stats`].
pub struct LsfReader<'a> {
    input: Box<dyn Read + 'a>,
    decoder: StreamDecoder,
    chunk: Box<[u8]>,
    eof: bool,
    failed: bool,
}

impl std::fmt::Debug for LsfReader<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LsfReader")
            .field("stats", &self.decoder.stats())
            .field("eof", &self.eof)
            .finish_non_exhaustive()
    }
}

impl LsfReader<'static> {
    /// Opens a log file (`Data.lsf`, `Data.lsf.gz`, or raw frames).
    pub fn open(path: impl AsRef<Path>) -> io::Result<Self> {
        Self::new(File::open(path)?)
    }
}

impl<'a> LsfReader<'a> {
    /// A reader over `input`, decompressed if it starts with the gzip magic.
    pub fn new(input: impl Read + 'a) -> io::Result<Self> {
        Ok(LsfReader {
            input: decompressing_reader(input)?,
            decoder: StreamDecoder::new(),
            chunk: vec![0u8; CHUNK_SIZE].into_boxed_slice(),
            eof: false,
            failed: false,
        })
    }

    /// Reads the next chunk of input into the decoder; `false` at the end of
    /// the input. Frames are then pulled from [`LsfReader::decoder`].
    pub fn fill(&mut self) -> io::Result<bool> {
        if self.eof {
            return Ok(false);
        }
        loop {
            match self.input.read(&mut self.chunk) {
                Ok(0) => {
                    // Lets the decoder give up on a frame cut short by the end
                    // and look for frames after a false sync in it.
                    self.eof = true;
                    self.decoder.finish();
                    return Ok(false);
                }
                Ok(n) => {
                    self.decoder.push(self.chunk.get(..n).unwrap_or_default());
                    return Ok(true);
                }
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) => {
                    self.eof = true;
                    return Err(e);
                }
            }
        }
    }

    /// The stream decoder, to pull frames or packets after [`LsfReader::fill`].
    pub fn decoder(&mut self) -> &mut StreamDecoder {
        &mut self.decoder
    }

    /// Calls `visit` with every checked frame until the input ends or `visit`
    /// breaks. An IO error ends the walk and is returned after the frames read
    /// before it were visited.
    pub fn for_each_frame(
        &mut self,
        mut visit: impl FnMut(Frame<'_>) -> ControlFlow<()>,
    ) -> io::Result<()> {
        loop {
            while let Some(frame) = self.decoder.next_frame() {
                if visit(frame).is_break() {
                    return Ok(());
                }
            }
            if self.eof {
                return Ok(());
            }
            self.fill()?;
        }
    }

    /// Decoder counters (packets, bytes, CRC errors, resync bytes...).
    pub fn stats(&self) -> DecoderStats {
        self.decoder.stats()
    }

    /// Bytes left over that do not form a complete frame (non-zero at the end
    /// of a log that was cut short).
    pub fn trailing_bytes(&self) -> usize {
        self.decoder.buffered()
    }
}

impl Iterator for LsfReader<'_> {
    type Item = Result<Packet, LsfError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed {
            return None;
        }
        loop {
            if let Some(result) = self.decoder.next_packet() {
                return Some(result.map_err(LsfError::from));
            }
            if self.eof {
                return None;
            }
            if let Err(e) = self.fill() {
                self.failed = true;
                return Some(Err(e.into()));
            }
        }
    }
}

/// Whether [`LsfWriter`] compresses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compression {
    /// `Data.lsf`: frames as they are.
    None,
    /// `Data.lsf.gz`: one gzip stream of the frames.
    Gzip,
}

impl Compression {
    /// Gzip when the file name ends in `.gz`, plain otherwise.
    pub fn from_path(path: &Path) -> Self {
        match path.extension() {
            Some(ext) if ext.eq_ignore_ascii_case("gz") => Self::Gzip,
            _ => Self::None,
        }
    }
}

enum Sink<W: Write> {
    Plain(BufWriter<W>),
    Gzip(GzEncoder<BufWriter<W>>),
}

/// Writes IMC frames as a DUNE log (plain or gzip). Output is buffered: call
/// [`LsfWriter::flush`] periodically (DUNE flushes every 5 s) and
/// [`LsfWriter::finish`] at the end, which completes the gzip trailer.
pub struct LsfWriter<W: Write> {
    sink: Sink<W>,
    frames: u64,
    bytes: u64,
}

impl LsfWriter<File> {
    /// Creates (truncates) `path`; gzip if its name ends in `.gz`.
    pub fn create(path: impl AsRef<Path>) -> io::Result<Self> {
        let path = path.as_ref();
        Ok(Self::new(File::create(path)?, Compression::from_path(path)))
    }
}

impl<W: Write> LsfWriter<W> {
    /// A writer over `inner`.
    pub fn new(inner: W, compression: Compression) -> Self {
        let buffered = BufWriter::with_capacity(64 * 1024, inner);
        let sink = match compression {
            Compression::None => Sink::Plain(buffered),
            Compression::Gzip => Sink::Gzip(GzEncoder::new(buffered, GzLevel::default())),
        };
        Self {
            sink,
            frames: 0,
            bytes: 0,
        }
    }

    /// Appends `packet`, encoded little-endian as DUNE on x86/ARM writes it.
    /// A packet too large for IMC is refused (`InvalidInput`) and nothing is written.
    pub fn write_packet(&mut self, packet: &Packet) -> io::Result<()> {
        let mut frame = Vec::with_capacity(256);
        packet
            .encode(&mut frame)
            .map_err(|e| io::Error::new(io::ErrorKind::InvalidInput, e))?;
        self.write_frame(&frame)
    }

    /// Appends one complete frame (header + payload + CRC) as bytes.
    pub fn write_frame(&mut self, frame: &[u8]) -> io::Result<()> {
        match &mut self.sink {
            Sink::Plain(w) => w.write_all(frame)?,
            Sink::Gzip(w) => w.write_all(frame)?,
        }
        self.frames = self.frames.saturating_add(1);
        self.bytes = self.bytes.saturating_add(frame.len() as u64);
        Ok(())
    }

    /// Number of frames written so far.
    pub fn frames_written(&self) -> u64 {
        self.frames
    }

    /// Uncompressed bytes written so far.
    pub fn bytes_written(&self) -> u64 {
        self.bytes
    }

    /// Pushes buffered data to the file (a gzip sync flush when compressing),
    /// so that a reader sees every frame written so far.
    pub fn flush(&mut self) -> io::Result<()> {
        match &mut self.sink {
            Sink::Plain(w) => w.flush(),
            Sink::Gzip(w) => w.flush(),
        }
    }

    /// Writes everything out (and the gzip trailer) and returns the inner writer.
    pub fn finish(self) -> io::Result<W> {
        let buffered = match self.sink {
            Sink::Plain(w) => w,
            Sink::Gzip(w) => w.finish()?,
        };
        buffered.into_inner().map_err(|e| e.into_error())
    }
}
