//! DUNE logs (`Data.lsf`, `Data.lsf.gz`): a plain concatenation of complete IMC
//! frames, optionally as one gzip stream, with no file header or index.
//!
//! [`LsfReader`] streams packets out of any reader (a file, stdin), detecting
//! gzip by its magic bytes rather than by the file name, and never holds more
//! than one read chunk plus one partial frame in memory. [`LsfWriter`] writes
//! frames (plain or gzip) the way DUNE does.

use std::fs::File;
use std::io::{self, BufWriter, Read, Write};
use std::path::Path;

use flate2::Compression as GzLevel;
use flate2::read::MultiGzDecoder;
use flate2::write::GzEncoder;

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
    while filled < head.len() {
        match reader.read(&mut head[filled..]) {
            Ok(0) => break,
            Ok(n) => filled += n,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    let gzip = is_gzip(&head[..filled]);
    let whole = io::Cursor::new(head).take(filled as u64).chain(reader);
    if gzip {
        Ok(Box::new(MultiGzDecoder::new(whole)))
    } else {
        Ok(Box::new(whole))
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

    /// Appends one complete frame (header + payload + CRC) as bytes.
    pub fn write_frame(&mut self, frame: &[u8]) -> io::Result<()> {
        match &mut self.sink {
            Sink::Plain(w) => w.write_all(frame)?,
            Sink::Gzip(w) => w.write_all(frame)?,
        }
        self.frames += 1;
        self.bytes += frame.len() as u64;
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
