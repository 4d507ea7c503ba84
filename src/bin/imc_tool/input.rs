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
/// A folder stands for the DUNE log in it (`Data.lsf.gz` or `Data.lsf`).
pub fn open_frames(file: &str) -> anyhow::Result<LsfReader<'static>> {
    if is_stdin(file) {
        return LsfReader::new(std::io::stdin()).context("cannot read standard input");
    }
    let path = log_file(Path::new(file))?;
    LsfReader::open(&path).with_context(|| format!("cannot open {}", path.display()))
}

/// `path` itself, or for a folder (a DUNE log folder) the `Data.lsf.gz` or
/// `Data.lsf` in it.
fn log_file(path: &Path) -> anyhow::Result<PathBuf> {
    if !path.is_dir() {
        return Ok(path.to_owned());
    }
    ["Data.lsf.gz", "Data.lsf"]
        .iter()
        .map(|name| path.join(name))
        .find(|p| p.is_file())
        .with_context(|| {
            format!(
                "{} is a folder without Data.lsf.gz or Data.lsf (not a DUNE log folder)",
                path.display()
            )
        })
}

/// Where the definitions for messages without a compiled definition come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum XmlDefault {
    /// No `--imc-xml`: the IMC.xml of the log folder, if there is one (how
    /// LSTS's own log tools read a log), otherwise none.
    LogFolder,
    /// No `--imc-xml`: none (inputs that are not logs).
    Nothing,
}

/// The IMC.xml definitions asked for: none, a given file, or (`auto`, and the
/// default for logs) the `IMC.xml.gz`/`IMC.xml` in the log folder of `input`,
/// if any. Says on standard error which file the folder gave, unless `quiet`.
pub fn load_xml(
    args: &XmlArgs,
    input: Option<&str>,
    quiet: bool,
    default: XmlDefault,
) -> anyhow::Result<Option<Definitions>> {
    let explicit_auto = match args.imc_xml.as_deref() {
        Some("none") => return Ok(None),
        Some("auto") => true,
        Some(choice) => {
            let defs = Definitions::load(choice)
                .with_context(|| format!("cannot load IMC definitions from {choice}"))?;
            return Ok(Some(defs));
        }
        None if default == XmlDefault::LogFolder => false,
        None => return Ok(None),
    };
    let Some(path) = input.filter(|f| !is_stdin(f)).and_then(auto_xml_path) else {
        if explicit_auto && !quiet {
            eprintln!(
                "imc_tool: --imc-xml auto: no IMC.xml(.gz) beside the input, continuing without"
            );
        }
        return Ok(None);
    };
    let defs = match Definitions::load(&path) {
        Ok(defs) => defs,
        Err(e) if !explicit_auto => {
            // The default must not make a readable log unreadable: say why the
            // folder's definitions are not used and go on with the compiled ones.
            eprintln!(
                "imc_tool: not using {}: {e}; continuing with the built-in definitions \
                 (--imc-xml PATH|none to choose)",
                path.display()
            );
            return Ok(None);
        }
        Err(e) => {
            return Err(anyhow::Error::new(e).context(format!(
                "cannot load IMC definitions from {}",
                path.display()
            )));
        }
    };
    if !quiet {
        eprintln!(
            "imc_tool: using {} ({} messages{}) for messages without a built-in definition \
             (--imc-xml PATH|none overrides)",
            path.display(),
            defs.len(),
            defs.version()
                .map(|v| format!(", IMC {v}"))
                .unwrap_or_default()
        );
    }
    Ok(Some(defs))
}

/// `IMC.xml.gz` or `IMC.xml` in the log folder of `input` (the folder itself,
/// or the folder of a file: DUNE's log layout).
fn auto_xml_path(input: &str) -> Option<PathBuf> {
    let input = Path::new(input);
    let dir = if input.is_dir() {
        input
    } else {
        input.parent().unwrap_or(Path::new("."))
    };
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
