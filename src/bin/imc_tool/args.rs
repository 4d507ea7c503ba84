//! Command line of `imc_tool` (clap derive).

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

/// IMC streams and DUNE logs for people and scripts.
///
/// Reads raw IMC frame streams, DUNE logs (`Data.lsf`, `Data.lsf.gz`; gzip is
/// detected from the content, not the name) and live TCP streams, and turns
/// them into JSON Lines (one object per packet) and back.
///
/// JSON form of a packet:
///   {"timestamp": 1.7e9, "src": 209, "src_ent": 5, "dst": 65535, "dst_ent": 255,
///    "id": 350, "msg": "EstimatedState", "fields": {"lat": 0.71, ...}}
/// Field keys are IMC field names. Numbers are JSON numbers; floats that JSON
/// cannot hold are the strings "NaN", "inf", "-inf" (a NaN with a non-default
/// bit pattern is "NaN:0x" followed by the bits in hex); plaintext is a JSON string, or
/// {"bytes_b64": "..."} when it is not valid UTF-8; rawdata is base64;
/// enumerations are their IMC value name (a number if the value has no name);
/// bitfields are integers; an inline message is {"msg": ..., "fields": {...}}
/// or null; a message list is an array of those. A packet without a definition
/// has "msg": null and its payload in base64 under "payload". A big-endian frame
/// carries "byte_order": "big". `encode` turns every such line back into the
/// same bytes.
#[derive(Debug, Parser)]
#[command(name = "imc_tool", version, about, long_about, verbatim_doc_comment)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: ToolCommand,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum ToolCommand {
    /// IMC frames (raw stream, .lsf, .lsf.gz) to JSON Lines or a summary.
    ///
    /// Reads FILE (or standard input when FILE is `-` or absent), writes one
    /// line per packet to standard output and a tally (packets, decode errors,
    /// bytes skipped to resynchronise) to standard error at the end.
    Decode(DecodeArgs),
    /// JSON Lines (as `decode` writes them) back to IMC frames.
    ///
    /// Every line is checked completely before anything is written for it; a
    /// bad line is reported on standard error as `line N: FIELD: reason` and
    /// skipped, the other lines are still encoded, and the exit status is
    /// non-zero if any line failed (use --stop-on-error to stop at the first).
    /// Blank lines are ignored.
    Encode(EncodeArgs),
    /// Connects to a live IMC stream and prints its packets.
    ///
    /// URL is `tcp://HOST:PORT` (for instance DUNE's BackSeat server,
    /// tcp://127.0.0.1:6006): the raw frames are printed, byte order
    /// included. Or `udp://HOST:PORT[?local_port=N&discovery=...]` (DUNE's
    /// UDP transport, 6002): the tool then joins as a CCU through the `link`
    /// module (Announce to the discovery ports, Heartbeat every second, see
    /// --imc-id) and prints the packets the vehicle sends, re-encoded
    /// little-endian. Runs until the peer closes (TCP), --count packets or
    /// --duration seconds, whichever comes first.
    Dump(DumpArgs),
    /// Per-message statistics of a log: count, time span, rate and bytes.
    Stats(StatsArgs),
    /// A DUNE log to a rosbag2 (MCAP) bag of the topics imc_bridge publishes.
    ///
    /// /VEHICLE/imc/estimated_state, imc/vehicle_state, imc/plan_control_state,
    /// imc/plan_control_reply, fix, odom (and imc/raw with --raw), translated
    /// exactly as the bridge does; receive time and header.stamp = the IMC
    /// timestamp. Progress and a per-topic summary go to standard error.
    Lsf2bag(crate::lsf2bag::Lsf2BagArgs),
    /// A link-impairment relay (delay, jitter, loss, duplication, reordering,
    /// corruption, stalls, scheduled cuts; seeded) between a vehicle and a client.
    ///
    /// TCP: each client gets its own connection to --to; byte order is kept.
    /// UDP: one socket; datagrams from --to go to the last client seen. DUNE sends to
    /// the port in the client's Announce, not through the relay: such a client must
    /// announce the relay's address. Counters on standard error every --stats-every
    /// seconds and a summary at exit.
    Relay(crate::relay::RelayArgs),
    /// A team's DDS Security keystore (SROS2 layout) made with the openssl CLI.
    ///
    /// `create DIR`: the CA and the signed governance (only authenticated
    /// participants, everything encrypted). `enclave DIR /ENCLAVE --role R`:
    /// a node's key, certificate and signed permissions, R one of coordinator,
    /// operator (both may command the vehicles), bridge (serves its vehicle)
    /// and viewer (reads only). Run a node in it with ROS_SECURITY_ENABLE=true
    /// ROS_SECURITY_STRATEGY=Enforce ROS_SECURITY_KEYSTORE=DIR
    /// ROS_SECURITY_ENCLAVE_OVERRIDE=/ENCLAVE (docs/security.md).
    Keystore(crate::keystore::KeystoreArgs),
}

/// Where definitions for messages without a compiled definition come from.
#[derive(Debug, Clone, Args)]
pub struct XmlArgs {
    /// IMC.xml (or IMC.xml.gz) used to decode messages that have no built-in
    /// definition. `auto` uses IMC.xml.gz or IMC.xml in the input's log folder
    /// if there is one (DUNE writes it into every log folder), and nothing
    /// otherwise; `none` uses no IMC.xml. Default for `decode` and `stats`:
    /// `auto` (said on standard error when a file is used); for the others: none.
    #[arg(long, value_name = "PATH|auto|none")]
    pub imc_xml: Option<String>,
}

/// `decode` options.
#[derive(Debug, Args)]
pub struct DecodeArgs {
    /// Input: raw IMC frames, Data.lsf or Data.lsf.gz, a DUNE log folder
    /// (its Data.lsf.gz or Data.lsf); `-` for standard input.
    #[arg(default_value = "-")]
    pub file: String,
    /// Print one human-readable line per packet instead of JSON: UTC time,
    /// source -> destination (address/entity, hex/decimal), name(id), frame
    /// size and the first fields.
    #[arg(long)]
    pub summary: bool,
    /// Definitions for messages the tool does not know.
    #[command(flatten)]
    pub xml: XmlArgs,
    /// Do not print the tally to standard error at the end.
    #[arg(long, short)]
    pub quiet: bool,
}

/// `encode` options.
#[derive(Debug, Args)]
pub struct EncodeArgs {
    /// JSON Lines input; `-` for standard input.
    #[arg(default_value = "-")]
    pub file: String,
    /// Output file (standard output when absent). A name ending in `.gz`
    /// writes a gzip stream, like DUNE's Data.lsf.gz.
    #[arg(long, short)]
    pub output: Option<PathBuf>,
    /// Stop at the first bad line instead of skipping it.
    #[arg(long)]
    pub stop_on_error: bool,
    /// Definitions for messages the tool does not know.
    #[command(flatten)]
    pub xml: XmlArgs,
}

/// `dump` options.
#[derive(Debug, Args)]
pub struct DumpArgs {
    /// Stream to connect to: tcp://HOST:PORT or udp://HOST:PORT[?local_port=N&discovery=...].
    pub url: String,
    /// Print one human-readable line per packet instead of JSON: UTC time,
    /// source -> destination (address/entity, hex/decimal), name(id), frame
    /// size and the first fields.
    #[arg(long)]
    pub summary: bool,
    /// Stop after this many packets.
    #[arg(long, short = 'n', value_name = "N")]
    pub count: Option<u64>,
    /// Stop after this many seconds.
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    /// Our IMC address on udp:// links (CCU range 0x4000-0x5FFF; decimal or 0x hex).
    #[arg(long, default_value = "0x4F00", value_parser = parse_imc_id)]
    pub imc_id: u16,
    /// Our system name in the Announce of udp:// links.
    #[arg(long, default_value = "imc-tool")]
    pub name: String,
    /// Definitions for messages the tool does not know (PATH only; `auto` has
    /// no log folder to look in).
    #[command(flatten)]
    pub xml: XmlArgs,
    /// Do not print the tally to standard error at the end.
    #[arg(long, short)]
    pub quiet: bool,
}

/// `stats` options.
#[derive(Debug, Args)]
pub struct StatsArgs {
    /// Log, DUNE log folder or raw frame stream; `-` for standard input.
    pub file: String,
    /// Names for message ids without a compiled definition.
    #[command(flatten)]
    pub xml: XmlArgs,
}

/// An IMC address: decimal or `0x` hexadecimal.
fn parse_imc_id(text: &str) -> Result<u16, String> {
    let parsed = match text.strip_prefix("0x").or_else(|| text.strip_prefix("0X")) {
        Some(hex) => u16::from_str_radix(hex, 16),
        None => text.parse::<u16>(),
    };
    parsed.map_err(|e| format!("{text:?} is not an IMC address (0-65535, or 0x0000-0xFFFF): {e}"))
}
