<?xml version="1.0"?>
<package format="3">
  <name>tf2_msgs</name>
  <version>0.0.0</version>
  <description>
    The two tf2_msgs messages (TFMessage, TF2Error), for an rclpy venv made
    from PyPI wheels only (no ROS install). Not for a ROS 2 workspace.
    The field lists and constants are those of ROS 2's tf2_msgs (geometry2,
    BSD-3-Clause), so that the types are wire-identical; the interface is
    theirs, the packaging ours.
  </description>
  <maintainer email="imc_ros2@example.invalid">imc_ros2 developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>geometry_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
