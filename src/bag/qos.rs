//! Offered QoS profiles as rosbag2 records them (per topic, one entry per
//! publisher) in `metadata.yaml` (version 9: a YAML list with lower-case
//! policy names) and, as a YAML string, in each MCAP channel's metadata.

use serde::{Deserialize, Serialize};

/// History policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum History {
    /// Middleware default.
    SystemDefault,
    /// Keep the last `depth` samples.
    KeepLast,
    /// Keep everything.
    KeepAll,
    /// Not known (what rosbag2 records for remote publishers).
    Unknown,
}

/// Reliability policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reliability {
    /// Middleware default.
    SystemDefault,
    /// Retransmit until acknowledged.
    Reliable,
    /// Send once.
    BestEffort,
    /// Not known.
    Unknown,
}

/// Durability policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Durability {
    /// Middleware default.
    SystemDefault,
    /// Late joiners get the last samples ("latched").
    TransientLocal,
    /// Late joiners get nothing old.
    Volatile,
    /// Not known.
    Unknown,
}

/// Liveliness policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Liveliness {
    /// Middleware default.
    SystemDefault,
    /// Asserted by the middleware.
    Automatic,
    /// Asserted by the publisher for its topic.
    ManualByTopic,
    /// Not known.
    Unknown,
}

/// A QoS duration as rosbag2 writes it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct QosDuration {
    /// Seconds.
    pub sec: u64,
    /// Nanoseconds.
    pub nsec: u64,
}

impl QosDuration {
    /// rmw's "infinite" duration, as rosbag2 records unset deadlines.
    pub const INFINITE: QosDuration = QosDuration {
        sec: 9_223_372_036,
        nsec: 854_775_807,
    };
}

/// One publisher's offered QoS.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct OfferedQos {
    /// History.
    pub history: History,
    /// History depth.
    pub depth: u32,
    /// Reliability.
    pub reliability: Reliability,
    /// Durability.
    pub durability: Durability,
    /// Deadline.
    pub deadline: QosDuration,
    /// Lifespan.
    pub lifespan: QosDuration,
    /// Liveliness.
    pub liveliness: Liveliness,
    /// Liveliness lease duration.
    pub liveliness_lease_duration: QosDuration,
    /// Whether ROS name mangling is off.
    pub avoid_ros_namespace_conventions: bool,
}

impl OfferedQos {
    /// Reliable, volatile, keep last `depth`: telemetry topics.
    pub fn reliable(depth: u32) -> OfferedQos {
        OfferedQos {
            history: History::KeepLast,
            depth,
            reliability: Reliability::Reliable,
            durability: Durability::Volatile,
            deadline: QosDuration::INFINITE,
            lifespan: QosDuration::INFINITE,
            liveliness: Liveliness::Automatic,
            liveliness_lease_duration: QosDuration::INFINITE,
            avoid_ros_namespace_conventions: false,
        }
    }

    /// Reliable, transient local, keep last 1: latched state topics, which
    /// `ros2 bag play` then republishes latched.
    pub fn latched() -> OfferedQos {
        OfferedQos {
            depth: 1,
            durability: Durability::TransientLocal,
            ..OfferedQos::reliable(1)
        }
    }

    /// Best effort, volatile, keep last `depth`.
    pub fn best_effort(depth: u32) -> OfferedQos {
        OfferedQos {
            reliability: Reliability::BestEffort,
            ..OfferedQos::reliable(depth)
        }
    }
}

/// The YAML string rosbag2 stores as `offered_qos_profiles` in MCAP channel
/// metadata (empty list: `[]`).
pub fn qos_yaml(profiles: &[OfferedQos]) -> String {
    serde_yaml::to_string(profiles)
        .map(|s| s.trim_end().to_string())
        .unwrap_or_else(|_| "[]".to_string())
}
