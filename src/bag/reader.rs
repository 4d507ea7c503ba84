//! Reading a rosbag2 bag with MCAP storage (a bag folder or one `.mcap`
//! file): its metadata, its raw messages, and messages decoded with the
//! schemas stored in the file.

use std::collections::HashMap;
use std::collections::hash_map::Entry;
use std::path::{Path, PathBuf};

use super::BagError;
use super::cdr;
use super::metadata::MetadataFile;
use super::msgdef::{MessageSchema, parse_schema};
use super::value::BagValue;

/// Largest MCAP file read into memory (a bag of a few hours of a team).
pub const MAX_MCAP_BYTES: u64 = 4 << 30;

/// One recorded message, still serialised.
#[derive(Debug, Clone, PartialEq)]
pub struct RawMessage {
    /// Topic name.
    pub topic: String,
    /// ROS type name (the MCAP schema name).
    pub type_name: String,
    /// Receive (log) time, ns since the epoch.
    pub log_time_ns: u64,
    /// CDR bytes with the encapsulation header.
    pub data: Vec<u8>,
}

/// One recorded message, decoded.
#[derive(Debug, Clone, PartialEq)]
pub struct DecodedMessage {
    /// Topic name.
    pub topic: String,
    /// ROS type name.
    pub type_name: String,
    /// Receive (log) time, ns since the epoch.
    pub log_time_ns: u64,
    /// The message.
    pub value: BagValue,
}

/// An opened bag.
#[derive(Debug)]
pub struct BagReader {
    /// `metadata.yaml`, if the bag is a folder.
    pub metadata: Option<MetadataFile>,
    /// The MCAP files read.
    pub mcap_paths: Vec<PathBuf>,
    files: Vec<Vec<u8>>,
}

impl BagReader {
    /// Opens a bag folder (with `metadata.yaml`) or a single `.mcap` file.
    pub fn open(path: &Path) -> Result<BagReader, BagError> {
        let (metadata, mcap_paths) = if path.is_dir() {
            let meta_path = path.join("metadata.yaml");
            let text =
                std::fs::read_to_string(&meta_path).map_err(|e| BagError::io(&meta_path, e))?;
            let metadata = MetadataFile::from_yaml(&text).map_err(BagError::Yaml)?;
            let info = &metadata.rosbag2_bagfile_information;
            if info.storage_identifier != "mcap" {
                return Err(BagError::Unsupported(format!(
                    "storage {:?} (only mcap)",
                    info.storage_identifier
                )));
            }
            if !info.compression_mode.is_empty() {
                return Err(BagError::Unsupported(format!(
                    "compression mode {:?}",
                    info.compression_mode
                )));
            }
            let paths = info
                .relative_file_paths
                .iter()
                .map(|p| {
                    let rel = Path::new(p);
                    // A metadata file must not point outside its bag folder.
                    if rel.is_absolute() || rel.components().any(|c| c.as_os_str() == "..") {
                        Err(BagError::BadPath(rel.to_path_buf()))
                    } else {
                        Ok(path.join(rel))
                    }
                })
                .collect::<Result<Vec<_>, _>>()?;
            (Some(metadata), paths)
        } else {
            (None, vec![path.to_path_buf()])
        };
        let mut files = Vec::new();
        for p in &mcap_paths {
            let len = std::fs::metadata(p).map_err(|e| BagError::io(p, e))?.len();
            if len > MAX_MCAP_BYTES {
                return Err(BagError::Unsupported(format!(
                    "{} is larger than {MAX_MCAP_BYTES} bytes",
                    p.display()
                )));
            }
            files.push(std::fs::read(p).map_err(|e| BagError::io(p, e))?);
        }
        Ok(BagReader {
            metadata,
            mcap_paths,
            files,
        })
    }

    /// The MCAP bytes of each storage file.
    pub fn mcap_bytes(&self) -> impl Iterator<Item = &[u8]> {
        self.files.iter().map(Vec::as_slice)
    }

    /// Every message in file order.
    pub fn raw_messages(&self) -> Result<Vec<RawMessage>, BagError> {
        let mut out = Vec::new();
        for bytes in &self.files {
            for message in mcap::MessageStream::new(bytes)? {
                let message = message?;
                let type_name = message
                    .channel
                    .schema
                    .as_ref()
                    .map(|s| s.name.clone())
                    .unwrap_or_default();
                out.push(RawMessage {
                    topic: message.channel.topic.clone(),
                    type_name,
                    log_time_ns: message.log_time,
                    data: message.data.into_owned(),
                });
            }
        }
        Ok(out)
    }

    /// Every message decoded with its stored schema, in receive-time order.
    /// A message that does not decode is an error naming its topic.
    pub fn decoded_messages(&self) -> Result<Vec<DecodedMessage>, BagError> {
        let mut schemas: HashMap<(String, String), MessageSchema> = HashMap::new();
        for bytes in &self.files {
            for message in mcap::MessageStream::new(bytes)? {
                let message = message?;
                if let Some(schema) = &message.channel.schema {
                    if schema.encoding != "ros2msg" {
                        return Err(BagError::Unsupported(format!(
                            "schema encoding {:?} on {}",
                            schema.encoding, message.channel.topic
                        )));
                    }
                    let key = (schema.name.clone(), message.channel.topic.clone());
                    if let Entry::Vacant(slot) = schemas.entry(key) {
                        let text = std::str::from_utf8(&schema.data)
                            .map_err(|_| BagError::Cdr("schema text is not UTF-8"))?;
                        slot.insert(parse_schema(&schema.name, text)?);
                    }
                }
            }
        }
        let mut out = Vec::new();
        for raw in self.raw_messages()? {
            let schema = schemas
                .get(&(raw.type_name.clone(), raw.topic.clone()))
                .ok_or_else(|| BagError::UnknownType(raw.type_name.clone()))?;
            let value = cdr::decode(schema, &raw.data).map_err(|e| BagError::Decode {
                topic: raw.topic.clone(),
                reason: e.to_string(),
            })?;
            out.push(DecodedMessage {
                topic: raw.topic,
                type_name: raw.type_name,
                log_time_ns: raw.log_time_ns,
                value,
            });
        }
        out.sort_by_key(|m| m.log_time_ns);
        Ok(out)
    }
}
