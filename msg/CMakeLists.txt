cmake_minimum_required(VERSION 3.8)
project(imc_ros_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)
# Actions (action/*.action) need action_msgs (GoalInfo, GoalStatus) too.
find_package(action_msgs REQUIRED)

# Keep this list in the order the Rust mirror structs (src/ros/msg/) document.
rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/EstimatedState.msg"
  "msg/VehicleState.msg"
  "msg/PlanControlState.msg"
  "msg/Goto.msg"
  "msg/Loiter.msg"
  "msg/StationKeeping.msg"
  "msg/Maneuver.msg"
  "msg/PlanManeuver.msg"
  "msg/PlanTransition.msg"
  "msg/PlanSpecification.msg"
  "msg/PlanControl.msg"
  "msg/LinkState.msg"
  "msg/ImcRaw.msg"
  "msg/FormationMember.msg"
  "msg/FormationStatus.msg"
  "msg/FormationEvent.msg"
  "srv/PlanControl.srv"
  "srv/LoadMission.srv"
  "srv/TeamMember.srv"
  "action/ExecutePlan.action"
  "action/RunMission.action"
  DEPENDENCIES std_msgs builtin_interfaces action_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
