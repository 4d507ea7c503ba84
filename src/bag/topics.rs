//! Pure helpers of the recorder: ROS <-> DDS names and which discovered
//! topics to record with which QoS.

use super::qos::{Durability, OfferedQos, Reliability};

/// `sensor_msgs::msg::dds_::NavSatFix_` -> `sensor_msgs/msg/NavSatFix`.
pub fn ros_type_from_dds(dds: &str) -> Option<String> {
    let (package, rest) = dds.split_once("::msg::dds_::")?;
    let name = rest.strip_suffix('_')?;
    let ok = |s: &str| !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    (ok(package) && ok(name) && !name.contains("::")).then(|| format!("{package}/msg/{name}"))
}

/// `sensor_msgs/msg/NavSatFix` -> `sensor_msgs::msg::dds_::NavSatFix_`.
pub fn dds_type_from_ros(ros: &str) -> Option<String> {
    let mut parts = ros.split('/');
    match (parts.next(), parts.next(), parts.next(), parts.next()) {
        (Some(p), Some("msg"), Some(n), None) if !p.is_empty() && !n.is_empty() => {
            Some(format!("{p}::msg::dds_::{n}_"))
        }
        _ => None,
    }
}

/// DDS topic `rt/lauv_1/fix` -> ROS topic `/lauv_1/fix` (None for DDS
/// topics that are not ROS topics, e.g. `ros_discovery_info` or services).
pub fn ros_topic_from_dds(dds: &str) -> Option<String> {
    dds.strip_prefix("rt/").map(|rest| format!("/{rest}"))
}

/// ROS topic `/lauv_1/fix` (or `lauv_1/fix`) -> DDS topic `rt/lauv_1/fix`.
pub fn dds_topic_from_ros(ros: &str) -> String {
    format!("rt/{}", ros.trim_start_matches('/'))
}

/// `lauv_1/fix` -> `/lauv_1/fix`.
pub fn absolute_topic(name: &str) -> String {
    if name.starts_with('/') {
        name.to_string()
    } else {
        format!("/{name}")
    }
}

/// What to record.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Selection {
    /// Every ROS topic discovered.
    All,
    /// These ROS topics (absolute names).
    Topics(Vec<String>),
}

impl Selection {
    /// Whether `ros_topic` is to be recorded.
    pub fn wants(&self, ros_topic: &str) -> bool {
        match self {
            Selection::All => true,
            Selection::Topics(list) => list.iter().any(|t| t == ros_topic),
        }
    }
}

/// The QoS a recorder subscribes with to match what a topic's publishers
/// offer (as rosbag2 does): reliable unless they are best effort, transient
/// local only if they are (a transient-local reader would not match a
/// volatile writer).
pub fn recording_qos(
    reliability: Option<Reliability>,
    durability: Option<Durability>,
) -> OfferedQos {
    let base = match durability {
        Some(Durability::TransientLocal) => OfferedQos::latched(),
        _ => OfferedQos::reliable(100),
    };
    match reliability {
        Some(Reliability::BestEffort) => OfferedQos {
            reliability: Reliability::BestEffort,
            ..base
        },
        _ => base,
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn names_convert_both_ways() {
        assert_eq!(
            ros_type_from_dds("sensor_msgs::msg::dds_::NavSatFix_").as_deref(),
            Some("sensor_msgs/msg/NavSatFix")
        );
        assert_eq!(
            dds_type_from_ros("imc_ros_msgs/msg/FormationStatus").as_deref(),
            Some("imc_ros_msgs::msg::dds_::FormationStatus_")
        );
        assert_eq!(
            ros_type_from_dds("std_srvs::srv::dds_::Trigger_Request_"),
            None
        );
        assert_eq!(ros_type_from_dds("NavSatFix"), None);
        assert_eq!(dds_type_from_ros("a/srv/B"), None);
        assert_eq!(
            ros_topic_from_dds("rt/lauv_1/fix").as_deref(),
            Some("/lauv_1/fix")
        );
        assert_eq!(ros_topic_from_dds("rq/x/plan_controlRequest"), None);
        assert_eq!(dds_topic_from_ros("/lauv_1/fix"), "rt/lauv_1/fix");
        assert_eq!(absolute_topic("a/b"), "/a/b");
    }

    #[test]
    fn selection_and_qos() {
        let s = Selection::Topics(vec!["/a".into()]);
        assert!(s.wants("/a") && !s.wants("/b"));
        assert!(Selection::All.wants("/b"));
        assert_eq!(
            recording_qos(None, Some(Durability::TransientLocal)).durability,
            Durability::TransientLocal
        );
        assert_eq!(
            recording_qos(Some(Reliability::BestEffort), None).reliability,
            Reliability::BestEffort
        );
        assert_eq!(recording_qos(None, None), OfferedQos::reliable(100));
    }
}
