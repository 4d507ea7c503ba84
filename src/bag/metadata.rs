//! `metadata.yaml` of a rosbag2 bag (`rosbag2_bagfile_information`), written
//! as version 9, the format of the current Jazzy rosbag2. Reading accepts
//! versions 4 to 9 (QoS given as a list or, before 9, a YAML string).

use serde::{Deserialize, Serialize};

use super::qos::OfferedQos;

/// Metadata version written (Jazzy's rosbag2).
pub const METADATA_VERSION: u32 = 9;

/// The file as a whole.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MetadataFile {
    /// Everything is under this one key.
    pub rosbag2_bagfile_information: BagInfo,
}

/// Nanoseconds, as `duration` is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Nanoseconds {
    /// Nanoseconds.
    pub nanoseconds: u64,
}

/// Nanoseconds since the epoch, as `starting_time` is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Instant {
    /// Nanoseconds since 1970-01-01T00:00:00Z.
    pub nanoseconds_since_epoch: u64,
}

/// Offered QoS profiles: a list (version 9) or a YAML string (earlier).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum QosProfiles {
    /// Version 9 and later.
    List(Vec<OfferedQos>),
    /// Versions 4 to 8.
    Text(String),
}

/// One topic.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TopicMetadata {
    /// ROS topic name, e.g. `/lauv_1/fix`.
    pub name: String,
    /// ROS type, e.g. `sensor_msgs/msg/NavSatFix`.
    #[serde(rename = "type")]
    pub type_name: String,
    /// Always `cdr`.
    pub serialization_format: String,
    /// What the publishers offered.
    #[serde(default = "no_qos")]
    pub offered_qos_profiles: QosProfiles,
    /// RIHS01 hash of the type description (empty: RustDDS sends none).
    #[serde(default)]
    pub type_description_hash: String,
}

fn no_qos() -> QosProfiles {
    QosProfiles::List(Vec::new())
}

/// A topic and how many messages it has in the bag.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TopicWithMessageCount {
    /// Messages recorded.
    pub message_count: u64,
    /// The topic.
    pub topic_metadata: TopicMetadata,
}

/// Per storage file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FileInfo {
    /// File name relative to the bag folder.
    pub path: String,
    /// First message time.
    pub starting_time: Instant,
    /// Last minus first message time.
    pub duration: Nanoseconds,
    /// Messages in the file.
    pub message_count: u64,
}

/// `rosbag2_bagfile_information`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BagInfo {
    /// Metadata format version.
    pub version: u32,
    /// Storage plugin, `mcap`.
    pub storage_identifier: String,
    /// Storage files relative to the bag folder.
    pub relative_file_paths: Vec<String>,
    /// Last minus first message time.
    pub duration: Nanoseconds,
    /// First message time.
    pub starting_time: Instant,
    /// Messages in the bag.
    pub message_count: u64,
    /// Topics.
    pub topics_with_message_count: Vec<TopicWithMessageCount>,
    /// Compression format (empty: none).
    #[serde(default)]
    pub compression_format: String,
    /// Compression mode (empty: none).
    #[serde(default)]
    pub compression_mode: String,
    /// Per-file details (version 5 and later).
    #[serde(default)]
    pub files: Vec<FileInfo>,
    /// User key/values (version 6 and later).
    #[serde(default)]
    pub custom_data: Option<std::collections::BTreeMap<String, String>>,
    /// ROS distribution that wrote the bag (version 8 and later).
    #[serde(default)]
    pub ros_distro: Option<String>,
}

impl MetadataFile {
    /// The YAML text.
    pub fn to_yaml(&self) -> Result<String, serde_yaml::Error> {
        serde_yaml::to_string(self)
    }

    /// Parses the YAML text.
    pub fn from_yaml(text: &str) -> Result<MetadataFile, serde_yaml::Error> {
        serde_yaml::from_str(text)
    }
}
