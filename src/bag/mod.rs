//! rosbag2 bags with MCAP storage: writing ([`Rosbag2Writer`]), reading
//! ([`BagReader`]), the ros2msg schemas of the project's types
//! ([`SchemaRegistry`]) and a schema-driven CDR codec ([`cdr`]) so any
//! recorded type can be decoded without Rust structs.
//!
//! The layout is what `ros2 bag record -s mcap` (Jazzy) writes: a folder
//! `OUT/` with `OUT/OUT_0.mcap` (profile `ros2`; schema encoding `ros2msg`
//! with the full definition text, dependencies after separator lines;
//! message encoding `cdr`; channel metadata `offered_qos_profiles`) and
//! `OUT/metadata.yaml` (version 9).

pub mod cdr;
pub mod metadata;
pub mod msgdef;
mod own_defs;
pub mod qos;
pub mod reader;
pub mod record;
pub mod schema;
pub mod std_defs;
pub mod topics;
pub mod value;
pub mod writer;

use std::path::{Path, PathBuf};

pub use metadata::MetadataFile;
pub use qos::OfferedQos;
pub use reader::{BagReader, DecodedMessage, RawMessage};
pub use schema::SchemaRegistry;
pub use value::BagValue;
pub use writer::{BagSummary, Rosbag2Writer, TopicId, TopicInfo};

/// Errors of the bag layer.
#[derive(Debug, thiserror::Error)]
pub enum BagError {
    /// A file or folder operation failed.
    #[error("{path}: {source}")]
    Io {
        /// The path concerned.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The bag folder exists already.
    #[error("{0} exists already (a bag is never overwritten)")]
    Exists(PathBuf),
    /// A path that cannot be a bag folder or storage file.
    #[error("invalid bag path {0}")]
    BadPath(PathBuf),
    /// MCAP writing or reading failed.
    #[error("MCAP: {0}")]
    Mcap(#[from] mcap::McapError),
    /// YAML of metadata.yaml.
    #[error("metadata.yaml: {0}")]
    Yaml(serde_yaml::Error),
    /// Not `pkg/msg/Type` (or `pkg/Type`).
    #[error("invalid ROS type name {0:?} (expected pkg/msg/Type)")]
    BadTypeName(String),
    /// Not an absolute ROS topic name.
    #[error("invalid ROS topic name {0:?}")]
    BadTopicName(String),
    /// No definition known for a type.
    #[error("no message definition for {0}")]
    UnknownType(String),
    /// A line of a message definition does not parse.
    #[error("definition of {type_name}, line {line}: {reason}")]
    BadDefinition {
        /// The type being parsed.
        type_name: String,
        /// 1-based line in that type's text (0: the separator structure).
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// Nesting deeper than [`msgdef::MAX_NESTING`] (or a recursive type).
    #[error("message type {0} nests too deep (recursive?)")]
    TooDeep(String),
    /// Bytes that are not valid CDR for the type.
    #[error("CDR: {0}")]
    Cdr(&'static str),
    /// A message on a topic failed to decode.
    #[error("cannot decode a message on {topic}: {reason}")]
    Decode {
        /// The topic.
        topic: String,
        /// Why.
        reason: String,
    },
    /// A value does not fit the schema it is encoded with.
    #[error("value does not match the schema: {0}")]
    ValueMismatch(String),
    /// A topic was added again with another type.
    #[error("topic {topic} is recorded as {recorded}, not {offered}")]
    TypeConflict {
        /// The topic.
        topic: String,
        /// Its recorded type.
        recorded: String,
        /// The type now offered.
        offered: String,
    },
    /// A [`TopicId`] from another writer.
    #[error("unknown topic handle")]
    UnknownTopicId,
    /// A bag feature this reader does not handle.
    #[error("unsupported bag: {0}")]
    Unsupported(String),
}

impl BagError {
    fn io(path: &Path, source: std::io::Error) -> BagError {
        BagError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}
