<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>imc_ros_msgs</name>
  <version>0.1.0</version>
  <description>
    ROS 2 interfaces of imc_ros2: LSTS IMC vehicle telemetry and commands
    (EstimatedState, VehicleState, PlanControlState, PlanControl, ...) as published
    by the imc_bridge node, and the formation coordinator's status, events and
    LoadMission service.
  </description>
  <maintainer email="imc_ros2@example.invalid">imc_ros2 developers</maintainer>
  <license>MIT OR Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>std_msgs</depend>
  <depend>builtin_interfaces</depend>
  <depend>action_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
