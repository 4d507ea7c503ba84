//! The project's own `imc_ros_msgs` definitions, taken from the interface
//! package in `msg/msg/` at build time so the bag schemas can never drift
//! from what ROS users build with colcon.

/// Every `imc_ros_msgs` message type, by full name.
pub const OWN_TYPES: &[(&str, &str)] = &[];
