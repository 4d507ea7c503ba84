//! What `decode` and `dump` do with each frame: decode it, print it as JSON or
//! as a summary line, and keep the tally printed at the end.

use std::io;
use std::ops::ControlFlow;

use imc_ros2::imc::json::{Catalogue, Decoded};
use imc_ros2::imc::{DecoderStats, Frame};

use crate::output::{Flow, PipeOutput};

/// Width of `--summary` lines.
const SUMMARY_WIDTH: usize = 160;

/// Counts of what was printed.
#[derive(Debug, Default, Clone, Copy)]
pub struct Tally {
    /// Frames printed.
    pub packets: u64,
    /// Decoded with a compiled definition.
    pub typed: u64,
    /// Decoded with the IMC.xml.
    pub dynamic: u64,
    /// Shown raw for lack of a definition.
    pub raw: u64,
    /// Shown raw because the definition did not fit.
    pub decode_errors: u64,
}

/// Decodes and prints frames.
pub struct FrameSink {
    catalogue: Catalogue,
    summary: bool,
    out: PipeOutput,
    line: Vec<u8>,
    limit: Option<u64>,
    /// What was printed so far.
    pub tally: Tally,
    /// Set when a write failed for another reason than a closed pipe.
    pub error: Option<io::Error>,
}

impl FrameSink {
    /// Prints to `out`; stops after `limit` packets if given.
    pub fn new(catalogue: Catalogue, summary: bool, out: PipeOutput, limit: Option<u64>) -> Self {
        FrameSink {
            catalogue,
            summary,
            out,
            line: Vec::with_capacity(4096),
            limit,
            tally: Tally::default(),
            error: None,
        }
    }

    /// Handles one frame; `Break` when output should stop (pipe closed,
    /// write error or packet limit reached).
    pub fn handle(&mut self, frame: Frame<'_>) -> ControlFlow<()> {
        if self.limit.is_some_and(|n| self.tally.packets >= n) {
            return ControlFlow::Break(());
        }
        let d = self.catalogue.decode(frame);
        self.tally.packets += 1;
        match &d.decoded {
            Decoded::Typed(_) => self.tally.typed += 1,
            Decoded::Dynamic(_) => self.tally.dynamic += 1,
            Decoded::Raw(_) if d.is_error() => self.tally.decode_errors += 1,
            Decoded::Raw(_) => self.tally.raw += 1,
        }
        self.line.clear();
        if self.summary {
            self.catalogue
                .write_summary(&d, SUMMARY_WIDTH, &mut self.line);
        } else {
            self.catalogue.write_json(&d, &mut self.line);
        }
        self.line.push(b'\n');
        let flow = self.out.write(&self.line);
        let done = self.limit.is_some_and(|n| self.tally.packets >= n);
        self.keep_going(flow, done)
    }

    /// Flushes the output (after each network read).
    pub fn flush(&mut self) -> ControlFlow<()> {
        let flow = self.out.flush();
        self.keep_going(flow, false)
    }

    fn keep_going(&mut self, flow: io::Result<Flow>, done: bool) -> ControlFlow<()> {
        match flow {
            Ok(Flow::Open) if !done => ControlFlow::Continue(()),
            Ok(_) => ControlFlow::Break(()),
            Err(e) => {
                self.error = Some(e);
                ControlFlow::Break(())
            }
        }
    }

    /// The end-of-run line for standard error.
    pub fn report(&self, command: &str, stats: &DecoderStats) -> String {
        let t = &self.tally;
        let mut text = format!(
            "imc_tool {command}: {} packets ({} typed, {} via IMC.xml, {} without definition), \
             {} decode errors, {} CRC errors, {} length errors, {} resync bytes",
            t.packets,
            t.typed,
            t.dynamic,
            t.raw,
            t.decode_errors,
            stats.crc_errors,
            stats.length_errors,
            stats.resync_bytes
        );
        if t.decode_errors > 0 {
            text.push_str(" (frames with decode errors are printed raw, with \"decode_error\")");
        }
        text
    }
}
