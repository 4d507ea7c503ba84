//! QoS profiles, chosen per topic (documented in `docs/ros-interface.md`).
//!
//! * [`latched`]: Reliable + TransientLocal, depth 1 - slow-changing state
//!   (`vehicle_state`, `plan_control_state`, `link`, `path`): a late joiner
//!   (rclpy script, `ros2 bag`) gets the current value at once.
//! * [`telemetry`]: Reliable + Volatile, depth 10 - streams (`estimated_state`,
//!   `fix`, `odom`, `/diagnostics`, `/formation/status`); matches rclpy's
//!   default subscription so plain scripts receive it.
//! * [`commands`]: Reliable + Volatile, KeepLast 50 - requests and replies
//!   (`imc/plan_control_request`, `imc/plan_control_reply`, events) must not be lost to
//!   a burst.
//! * [`service`]: Reliable + Volatile, depth 10, as rclpy's services.

use ros2_client::QosProfile;
use ros2_client::qos::{Durability, History, WhenFull};

/// Reliable + TransientLocal, KeepLast(1): "latched" state.
pub fn latched() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 1 })
}

/// Reliable + Volatile, KeepLast(10): periodic telemetry.
pub fn telemetry() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

/// Reliable + Volatile, KeepLast(50): requests, replies, events.
pub fn commands() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 50 })
}

/// Reliable + Volatile, KeepLast(10): service requests and responses.
pub fn service() -> QosProfile {
    telemetry()
}
