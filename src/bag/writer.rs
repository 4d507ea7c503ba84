//! [`Rosbag2Writer`]: a rosbag2 bag folder `OUT/` holding `OUT_0.mcap` (MCAP,
//! profile `ros2`, `ros2msg` schemas, `cdr` messages) and `metadata.yaml`.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use super::BagError;
use super::metadata::{
    BagInfo, FileInfo, Instant, METADATA_VERSION, MetadataFile, Nanoseconds, QosProfiles,
    TopicMetadata, TopicWithMessageCount,
};
use super::msgdef::{full_type_name, parse_schema};
use super::qos::{OfferedQos, qos_yaml};

/// ROS distribution written into the metadata (the project's target).
pub const ROS_DISTRO: &str = "jazzy";

/// A topic to record.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicInfo {
    /// ROS topic name, absolute (`/lauv_1/fix`).
    pub name: String,
    /// ROS type name, `pkg/msg/Type`.
    pub type_name: String,
    /// Full ros2msg definition, dependencies included (see
    /// [`SchemaRegistry::schema_text`](super::SchemaRegistry::schema_text)).
    pub schema_text: String,
    /// What the publishers offered (may be empty).
    pub offered_qos: Vec<OfferedQos>,
}

/// Handle of a topic added to a writer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct TopicId(usize);

struct TopicState {
    info: TopicInfo,
    channel_id: u16,
    count: u64,
    sequence: u32,
}

/// What a finished bag holds.
#[derive(Debug, Clone, PartialEq)]
pub struct BagSummary {
    /// The bag folder.
    pub dir: PathBuf,
    /// Messages in the bag.
    pub message_count: u64,
    /// Messages per topic name.
    pub per_topic: BTreeMap<String, u64>,
    /// First and last receive time (ns since the epoch), if any message.
    pub time_range_ns: Option<(u64, u64)>,
}

/// Writes one rosbag2 bag (MCAP storage, one file).
///
/// Create, add topics, write serialised messages with their receive time,
/// then [`finish`](Rosbag2Writer::finish): that writes the MCAP summary and
/// index and `metadata.yaml`. A writer dropped without `finish` still closes
/// the MCAP file, but leaves no `metadata.yaml`.
pub struct Rosbag2Writer {
    dir: PathBuf,
    file_name: String,
    mcap: mcap::Writer<BufWriter<File>>,
    topics: Vec<TopicState>,
    by_name: HashMap<String, TopicId>,
    schema_ids: HashMap<String, u16>,
    time_range: Option<(u64, u64)>,
}

impl Rosbag2Writer {
    /// Creates the bag folder `dir` (which must not exist, as with
    /// `ros2 bag record -o`) and its MCAP file `<dir name>_0.mcap`.
    pub fn create(dir: &Path) -> Result<Rosbag2Writer, BagError> {
        let stem = dir
            .file_name()
            .and_then(|n| n.to_str())
            .filter(|n| !n.is_empty())
            .ok_or_else(|| BagError::BadPath(dir.to_path_buf()))?
            .to_string();
        if dir.exists() {
            return Err(BagError::Exists(dir.to_path_buf()));
        }
        std::fs::create_dir_all(dir).map_err(|e| BagError::io(dir, e))?;
        let file_name = format!("{stem}_0.mcap");
        let path = dir.join(&file_name);
        let file = File::create_new(&path).map_err(|e| BagError::io(&path, e))?;
        let options = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("imc_ros2 ", env!("CARGO_PKG_VERSION")))
            .compression(None);
        let mcap = options.create(BufWriter::new(file))?;
        Ok(Rosbag2Writer {
            dir: dir.to_path_buf(),
            file_name,
            mcap,
            topics: Vec::new(),
            by_name: HashMap::new(),
            schema_ids: HashMap::new(),
            time_range: None,
        })
    }

    /// The bag folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Adds a topic. Adding the same topic again with the same type returns
    /// the same handle; with another type it is an error (rosbag2 keeps one
    /// type per topic).
    pub fn add_topic(&mut self, info: TopicInfo) -> Result<TopicId, BagError> {
        if !valid_topic_name(&info.name) {
            return Err(BagError::BadTopicName(info.name));
        }
        let type_name = full_type_name(&info.type_name)?;
        if let Some(&id) = self.by_name.get(&info.name) {
            let existing = &self.topics[id.0].info.type_name;
            if *existing == type_name {
                return Ok(id);
            }
            return Err(BagError::TypeConflict {
                topic: info.name,
                recorded: existing.clone(),
                offered: type_name,
            });
        }
        // A schema readers cannot parse would make the bag unreadable.
        parse_schema(&type_name, &info.schema_text)?;
        let schema_id = match self.schema_ids.get(&type_name) {
            Some(&id) => id,
            None => {
                let id =
                    self.mcap
                        .add_schema(&type_name, "ros2msg", info.schema_text.as_bytes())?;
                self.schema_ids.insert(type_name.clone(), id);
                id
            }
        };
        let mut channel_metadata = BTreeMap::new();
        channel_metadata.insert(
            "offered_qos_profiles".to_string(),
            qos_yaml(&info.offered_qos),
        );
        let channel_id = self
            .mcap
            .add_channel(schema_id, &info.name, "cdr", &channel_metadata)?;
        let id = TopicId(self.topics.len());
        self.by_name.insert(info.name.clone(), id);
        self.topics.push(TopicState {
            info: TopicInfo { type_name, ..info },
            channel_id,
            count: 0,
            sequence: 0,
        });
        Ok(id)
    }

    /// Writes one serialised message (CDR with its 4-byte encapsulation
    /// header, as it came off DDS) received at `receive_time_ns` (ns since
    /// the epoch).
    pub fn write(
        &mut self,
        topic: TopicId,
        cdr: &[u8],
        receive_time_ns: u64,
    ) -> Result<(), BagError> {
        let state = self
            .topics
            .get_mut(topic.0)
            .ok_or(BagError::UnknownTopicId)?;
        if cdr.len() < 4 {
            return Err(BagError::Cdr("shorter than the encapsulation header"));
        }
        let header = mcap::records::MessageHeader {
            channel_id: state.channel_id,
            sequence: state.sequence,
            log_time: receive_time_ns,
            publish_time: receive_time_ns,
        };
        self.mcap.write_to_known_channel(&header, cdr)?;
        state.sequence = state.sequence.wrapping_add(1);
        state.count = state.count.saturating_add(1);
        self.time_range = Some(match self.time_range {
            None => (receive_time_ns, receive_time_ns),
            Some((a, b)) => (a.min(receive_time_ns), b.max(receive_time_ns)),
        });
        Ok(())
    }

    /// One-call form for converters (e.g. a DUNE log to a bag): adds the
    /// topic on first use, then writes the message.
    pub fn write_message(
        &mut self,
        topic: &str,
        type_name: &str,
        schema_text: &str,
        cdr: &[u8],
        receive_time_ns: u64,
    ) -> Result<(), BagError> {
        let id = match self.by_name.get(topic) {
            Some(&id) => id,
            None => self.add_topic(TopicInfo {
                name: topic.to_string(),
                type_name: type_name.to_string(),
                schema_text: schema_text.to_string(),
                offered_qos: vec![OfferedQos::reliable(10)],
            })?,
        };
        let recorded = &self.topics[id.0].info.type_name;
        if *recorded != full_type_name(type_name)? {
            return Err(BagError::TypeConflict {
                topic: topic.to_string(),
                recorded: recorded.clone(),
                offered: type_name.to_string(),
            });
        }
        self.write(id, cdr, receive_time_ns)
    }

    /// Messages written so far, per topic handle.
    pub fn message_count(&self, topic: TopicId) -> u64 {
        self.topics.get(topic.0).map_or(0, |t| t.count)
    }

    /// Ends the current chunk and flushes it to disk, so a crash loses at
    /// most what came after.
    pub fn flush(&mut self) -> Result<(), BagError> {
        self.mcap.flush()?;
        Ok(())
    }

    /// The metadata as it stands now.
    pub fn metadata(&self) -> MetadataFile {
        let (start, end) = self.time_range.unwrap_or((0, 0));
        let duration = Nanoseconds {
            nanoseconds: end.saturating_sub(start),
        };
        let starting_time = Instant {
            nanoseconds_since_epoch: start,
        };
        let message_count = self.topics.iter().map(|t| t.count).sum();
        MetadataFile {
            rosbag2_bagfile_information: BagInfo {
                version: METADATA_VERSION,
                storage_identifier: "mcap".to_string(),
                relative_file_paths: vec![self.file_name.clone()],
                duration,
                starting_time,
                message_count,
                topics_with_message_count: self
                    .topics
                    .iter()
                    .map(|t| TopicWithMessageCount {
                        message_count: t.count,
                        topic_metadata: TopicMetadata {
                            name: t.info.name.clone(),
                            type_name: t.info.type_name.clone(),
                            serialization_format: "cdr".to_string(),
                            offered_qos_profiles: QosProfiles::List(t.info.offered_qos.clone()),
                            type_description_hash: String::new(),
                        },
                    })
                    .collect(),
                compression_format: String::new(),
                compression_mode: String::new(),
                files: vec![FileInfo {
                    path: self.file_name.clone(),
                    starting_time,
                    duration,
                    message_count,
                }],
                custom_data: Some(BTreeMap::new()),
                ros_distro: Some(ROS_DISTRO.to_string()),
            },
        }
    }

    /// Writes the MCAP summary, index and footer, then `metadata.yaml`.
    pub fn finish(mut self) -> Result<BagSummary, BagError> {
        let metadata = self.metadata();
        let info_yaml =
            serde_yaml::to_string(&metadata.rosbag2_bagfile_information).map_err(BagError::Yaml)?;
        // rosbag2's MCAP plugin also stores the metadata inside the file.
        let mut record = BTreeMap::new();
        record.insert("serialized_metadata".to_string(), info_yaml);
        record.insert("ROS_DISTRO".to_string(), ROS_DISTRO.to_string());
        self.mcap.write_metadata(&mcap::records::Metadata {
            name: "rosbag2".to_string(),
            metadata: record,
        })?;
        self.mcap.finish()?;
        let yaml = metadata.to_yaml().map_err(BagError::Yaml)?;
        let path = self.dir.join("metadata.yaml");
        let tmp = self.dir.join("metadata.yaml.tmp");
        std::fs::write(&tmp, yaml).map_err(|e| BagError::io(&tmp, e))?;
        std::fs::rename(&tmp, &path).map_err(|e| BagError::io(&path, e))?;
        Ok(BagSummary {
            dir: self.dir.clone(),
            message_count: metadata.rosbag2_bagfile_information.message_count,
            per_topic: self
                .topics
                .iter()
                .map(|t| (t.info.name.clone(), t.count))
                .collect(),
            time_range_ns: self.time_range,
        })
    }
}

/// A fully qualified ROS topic name: `/`-separated tokens of letters,
/// digits and `_`, not starting with a digit.
pub fn valid_topic_name(name: &str) -> bool {
    let Some(rest) = name.strip_prefix('/') else {
        return false;
    };
    !rest.is_empty()
        && rest.split('/').all(|token| {
            !token.is_empty()
                && !token.starts_with(|c: char| c.is_ascii_digit())
                && token.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        })
}
