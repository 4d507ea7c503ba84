//! `imc_tool encode`: JSON Lines back to frames.

use std::io::{self, BufRead, BufReader, Read};
use std::process::ExitCode;

use anyhow::Context as _;
use imc_ros2::imc::json::Catalogue;
use imc_ros2::imc::lsf::{Compression, LsfWriter, decompressing_reader};

use crate::args::EncodeArgs;
use crate::input::{XmlDefault, is_stdin, load_xml};

/// Longest JSON line accepted (a 65 KB payload of small nested messages is
/// far below this), so a file without newlines cannot exhaust memory.
const MAX_LINE: u64 = 16 * 1024 * 1024;

/// Runs the subcommand.
pub fn run(args: &EncodeArgs) -> anyhow::Result<ExitCode> {
    let catalogue = Catalogue::new(load_xml(
        &args.xml,
        Some(&args.file),
        false,
        XmlDefault::Nothing,
    )?);
    let input: Box<dyn Read> = if is_stdin(&args.file) {
        decompressing_reader(io::stdin())?
    } else {
        let file = std::fs::File::open(&args.file)
            .with_context(|| format!("cannot open {}", args.file))?;
        decompressing_reader(file)?
    };
    let mut input = BufReader::with_capacity(256 * 1024, input);
    let writer: Box<dyn io::Write> = match &args.output {
        Some(path) => Box::new(
            std::fs::File::create(path)
                .with_context(|| format!("cannot create {}", path.display()))?,
        ),
        None => Box::new(io::stdout().lock()),
    };
    let compression = args
        .output
        .as_deref()
        .map_or(Compression::None, Compression::from_path);
    let mut writer = LsfWriter::new(writer, compression);
    let mut raw = Vec::new();
    let mut frame = Vec::with_capacity(1024);
    let (mut lines, mut failed) = (0u64, 0u64);
    loop {
        raw.clear();
        let n = (&mut input)
            .take(MAX_LINE)
            .read_until(b'\n', &mut raw)
            .context("cannot read input")?;
        if n == 0 {
            break;
        }
        lines += 1;
        let result = if raw.last() != Some(&b'\n') && n as u64 == MAX_LINE {
            skip_rest_of_line(&mut input)?;
            Err(format!("(line): longer than {MAX_LINE} bytes"))
        } else {
            match std::str::from_utf8(&raw) {
                Ok(text) if text.trim().is_empty() => continue,
                Ok(text) => {
                    frame.clear();
                    catalogue
                        .encode_line(text, &mut frame)
                        .map_err(|e| e.to_string())
                }
                Err(_) => Err("(line): not valid UTF-8".to_owned()),
            }
        };
        match result {
            Ok(()) => match writer.write_frame(&frame) {
                Ok(()) => {}
                Err(e) if e.kind() == io::ErrorKind::BrokenPipe => return Ok(ExitCode::SUCCESS),
                Err(e) => return Err(anyhow::Error::new(e).context("cannot write output")),
            },
            Err(message) => {
                failed += 1;
                eprintln!("imc_tool encode: line {lines}: {message}");
                if args.stop_on_error {
                    break;
                }
            }
        }
    }
    match writer.finish() {
        Ok(_) => {}
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => {}
        Err(e) => return Err(anyhow::Error::new(e).context("cannot write output")),
    }
    if failed > 0 {
        eprintln!("imc_tool encode: {failed} of {lines} lines failed, nothing written for them");
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}

fn skip_rest_of_line(input: &mut impl BufRead) -> anyhow::Result<()> {
    let mut sink = Vec::new();
    loop {
        sink.clear();
        let n = input
            .take(MAX_LINE)
            .read_until(b'\n', &mut sink)
            .context("cannot read input")?;
        if n == 0 || sink.last() == Some(&b'\n') {
            return Ok(());
        }
    }
}
