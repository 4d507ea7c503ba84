//! Opening inputs (file or standard input) and finding IMC.xml definitions.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use imc_ros2::imc::lsf::LsfReader;
use imc_ros2::imc::xml::Definitions;

use crate::args::XmlArgs;

/// `-` means standard input.
pub fn is_stdin(file: &str) -> bool {
    file == "-"
}

/// A frame reader over FILE or standard input (gzip detected from content).
pub fn open_frames(file: &str) -> anyhow::Result<LsfReader<'static>> {
    if is_stdin(file) {
        LsfReader::new(std::io::stdin()).context("cannot read standard input")
    } else {
        LsfReader::open(file).with_context(|| format!("cannot open {file}"))
    }
}

/// The IMC.xml definitions asked for: none, a given file, or (`auto`) the
/// `IMC.xml.gz`/`IMC.xml` beside `input`, if any. Says on standard error which
/// file `auto` picked, unless `quiet`.
pub fn load_xml(
    args: &XmlArgs,
    input: Option<&str>,
    quiet: bool,
) -> anyhow::Result<Option<Definitions>> {
    let Some(choice) = args.imc_xml.as_deref() else {
        return Ok(None);
    };
    if choice != "auto" {
        let defs = Definitions::load(choice)
            .with_context(|| format!("cannot load IMC definitions from {choice}"))?;
        return Ok(Some(defs));
    }
    let Some(path) = input.filter(|f| !is_stdin(f)).and_then(auto_xml_path) else {
        if !quiet {
            eprintln!(
                "imc_tool: --imc-xml auto: no IMC.xml(.gz) beside the input, continuing without"
            );
        }
        return Ok(None);
    };
    let defs = Definitions::load(&path)
        .with_context(|| format!("cannot load IMC definitions from {}", path.display()))?;
    if !quiet {
        eprintln!(
            "imc_tool: using {} ({} messages{})",
            path.display(),
            defs.len(),
            defs.version()
                .map(|v| format!(", IMC {v}"))
                .unwrap_or_default()
        );
    }
    Ok(Some(defs))
}

/// `IMC.xml.gz` or `IMC.xml` in the folder of `input` (DUNE's log layout).
fn auto_xml_path(input: &str) -> Option<PathBuf> {
    let dir = Path::new(input).parent().unwrap_or(Path::new("."));
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    ["IMC.xml.gz", "IMC.xml"]
        .iter()
        .map(|name| dir.join(name))
        .find(|p| p.is_file())
}
