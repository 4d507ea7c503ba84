//! `imc_tool stats`: per-message counts, time span, rate and bytes of a log.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::process::ExitCode;

use imc_ros2::imc::DecoderStats;
use imc_ros2::imc::json::{Catalogue, utc_time};

use crate::args::StatsArgs;
use crate::input::{XmlDefault, load_xml, open_frames};

/// Figures of one message id.
#[derive(Debug, Clone, Copy)]
struct Row {
    count: u64,
    first: f64,
    last: f64,
    bytes: u64,
    decode_errors: u64,
}

/// Accumulated figures of a log (pure: fed frame by frame).
#[derive(Debug, Default)]
pub struct LogStats {
    rows: BTreeMap<u16, Row>,
}

impl LogStats {
    /// Counts one frame of message `id`, sent at `timestamp`, `bytes` long.
    pub fn add(&mut self, id: u16, timestamp: f64, bytes: usize, decode_error: bool) {
        let row = self.rows.entry(id).or_insert(Row {
            count: 0,
            first: timestamp,
            last: timestamp,
            bytes: 0,
            decode_errors: 0,
        });
        row.count += 1;
        row.first = row.first.min(timestamp);
        row.last = row.last.max(timestamp);
        row.bytes += bytes as u64;
        row.decode_errors += u64::from(decode_error);
    }

    /// The table: one row per id, then totals and decoder counters.
    pub fn render(&self, names: &Catalogue, decoder: &DecoderStats) -> String {
        let start = self
            .rows
            .values()
            .map(|r| r.first)
            .fold(f64::INFINITY, f64::min);
        let end = self
            .rows
            .values()
            .map(|r| r.last)
            .fold(f64::NEG_INFINITY, f64::max);
        let mut text = String::new();
        let _ = writeln!(
            text,
            "{:>5}  {:<24} {:>8} {:>10} {:>10} {:>9} {:>10}",
            "id", "name", "count", "first_s", "last_s", "rate_hz", "bytes"
        );
        let (mut count, mut bytes, mut errors) = (0u64, 0u64, 0u64);
        for (id, row) in &self.rows {
            let span = row.last - row.first;
            // A rate over a burst shorter than a second says nothing useful.
            let rate = if row.count > 1 && span >= 1.0 {
                format!("{:.2}", (row.count - 1) as f64 / span)
            } else {
                "-".to_owned()
            };
            let _ = writeln!(
                text,
                "{:>5}  {:<24} {:>8} {:>10.3} {:>10.3} {:>9} {:>10}",
                id,
                names.name_of(*id).unwrap_or("?"),
                row.count,
                row.first - start,
                row.last - start,
                rate,
                row.bytes
            );
            count += row.count;
            bytes += row.bytes;
            errors += row.decode_errors;
        }
        let span = if count > 0 { end - start } else { 0.0 };
        let _ = writeln!(
            text,
            "total: {count} packets of {} ids, {bytes} bytes, {span:.3} s",
            self.rows.len()
        );
        if count > 0 {
            let _ = writeln!(text, "from {} to {}", utc_time(start), utc_time(end));
        }
        let _ = writeln!(
            text,
            "errors: {errors} decode errors, {} CRC errors, {} length errors, {} resync bytes",
            decoder.crc_errors, decoder.length_errors, decoder.resync_bytes
        );
        text
    }
}

/// Runs the subcommand.
pub fn run(args: &StatsArgs) -> anyhow::Result<ExitCode> {
    let catalogue = Catalogue::new(load_xml(
        &args.xml,
        Some(&args.file),
        false,
        XmlDefault::LogFolder,
    )?);
    let mut reader = open_frames(&args.file)?;
    let mut stats = LogStats::default();
    let read = reader.for_each_frame(|frame| {
        let decoded = catalogue.decode(frame);
        stats.add(
            frame.id,
            frame.header.timestamp,
            frame.len(),
            decoded.is_error(),
        );
        std::ops::ControlFlow::Continue(())
    });
    print!("{}", stats.render(&catalogue, &reader.stats()));
    if let Err(e) = read {
        eprintln!("imc_tool stats: input ends with an error: {e}");
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}
