//! ROS 2 side of the crate: message structs mirroring `msg/` (the
//! `imc_ros_msgs` package) and the standard types, QoS profiles, DDS participant
//! setup (domain id, loopback switch) and the nodes.
//!
//! Built on `ros2-client`/`rustdds`: no ROS installation is needed.

pub mod action;
pub mod args;
pub mod backoff;
pub mod bridge;
pub mod cdr;
pub mod console;
pub mod coordinator;
pub mod creation;
pub mod imc_mirror;
pub mod msg;
pub mod param_services;
pub mod params;
pub mod participant;
pub mod qos;
pub mod remap;
pub mod security;
pub mod startup;
pub mod std_types;
pub mod tf;
pub mod view;
pub mod viz_types;

/// A ROS message type: its package and name, e.g. `imc_ros_msgs` /
/// `EstimatedState` (DDS type `imc_ros_msgs::msg::dds_::EstimatedState_`).
pub trait RosType {
    /// ROS package.
    const PACKAGE: &'static str;
    /// Message name.
    const NAME: &'static str;

    /// The `ros2-client` type name.
    fn type_name() -> ros2_client::MessageTypeName {
        ros2_client::MessageTypeName::new(Self::PACKAGE, Self::NAME)
    }
}
