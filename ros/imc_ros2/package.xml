<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>imc_ros2</name>
  <version>0.1.0</version>
  <description>
    The imc_ros2 executables (imc_bridge, formation_coordinator, team_view,
    imc_bag, lauv_sim, imc_tool) as an ament package: an ament_cmake package whose
    CMakeLists.txt drives cargo on the crate two folders up and installs the
    binaries into lib/imc_ros2/, so `ros2 run imc_ros2 imc_bridge` and launch
    files find them.
  </description>
  <maintainer email="imc_ros2@example.invalid">imc_ros2 developers</maintainer>
  <license>MIT OR Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>

  <!-- The executables speak these interfaces (CDR mirrors, no link-time use). -->
  <exec_depend>imc_ros_msgs</exec_depend>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
