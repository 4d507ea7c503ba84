//! Buffered standard output that treats a closed pipe (`imc_tool ... | head`)
//! as "stop quietly" rather than as an error.

use std::io::{self, BufWriter, Write};

/// Whether the consumer still wants output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    /// Keep going.
    Open,
    /// The reader went away (broken pipe): stop without an error.
    Closed,
}

/// Large-buffered writer over standard output (or any writer).
pub struct PipeOutput {
    inner: BufWriter<Box<dyn Write>>,
}

impl PipeOutput {
    /// Standard output, buffered in 256 KiB blocks.
    pub fn stdout() -> Self {
        Self::new(Box::new(io::stdout().lock()))
    }

    /// Any writer, buffered.
    pub fn new(writer: Box<dyn Write>) -> Self {
        PipeOutput {
            inner: BufWriter::with_capacity(256 * 1024, writer),
        }
    }

    /// Writes `bytes`.
    pub fn write(&mut self, bytes: &[u8]) -> io::Result<Flow> {
        closed_is_ok(self.inner.write_all(bytes))
    }

    /// Pushes buffered bytes out (live streams flush after every read).
    pub fn flush(&mut self) -> io::Result<Flow> {
        closed_is_ok(self.inner.flush())
    }
}

fn closed_is_ok(result: io::Result<()>) -> io::Result<Flow> {
    match result {
        Ok(()) => Ok(Flow::Open),
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => Ok(Flow::Closed),
        Err(e) => Err(e),
    }
}
