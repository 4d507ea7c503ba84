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
//! * [`tf`], [`tf_static`]: what tf2_ros's broadcasters and listeners use for
//!   `/tf` (Reliable + Volatile, depth 100) and `/tf_static` (Reliable +
//!   TransientLocal, depth 1: each publisher's one message holds all of its
//!   static transforms).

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

/// Reliable + Volatile, KeepLast(100): `/tf`, as tf2_ros.
pub fn tf() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 100 })
}

/// Reliable + TransientLocal, KeepLast(1): `/tf_static`, as tf2_ros.
pub fn tf_static() -> QosProfile {
    latched()
}
