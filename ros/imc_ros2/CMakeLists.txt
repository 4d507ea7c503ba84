# ament_cmake package that builds the Rust crate with cargo and installs its
# executables the ament way (lib/<package>/, share/<package>/, ament index).
# cargo stays the build system of the crate; this file only drives it.
cmake_minimum_required(VERSION 3.8)
project(imc_ros2 NONE)

find_package(ament_cmake REQUIRED)

get_filename_component(IMC_ROS2_CRATE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
# cargo profile: release for users; CI passes dev to reuse its test build.
set(IMC_ROS2_CARGO_PROFILE "release" CACHE STRING "cargo profile (release or dev)")
# The crate's own target/ by default, so `cargo build` and colcon share work.
set(IMC_ROS2_CARGO_TARGET_DIR "${IMC_ROS2_CRATE_DIR}/target" CACHE PATH "cargo target dir")
# Extra cargo arguments (a CMake list), e.g. "--example;ros_cdr_samples" to keep
# the dev-dependency feature set of an earlier `cargo test` build.
set(IMC_ROS2_CARGO_ARGS "" CACHE STRING "extra cargo build arguments")
find_program(CARGO cargo HINTS "$ENV{HOME}/.cargo/bin" REQUIRED)

if(IMC_ROS2_CARGO_PROFILE STREQUAL "dev")
  set(_profile_dir debug)
else()
  set(_profile_dir "${IMC_ROS2_CARGO_PROFILE}")
endif()
set(_bin_dir "${IMC_ROS2_CARGO_TARGET_DIR}/${_profile_dir}")
set(_executables imc_bridge formation_coordinator team_view imc_bag lauv_sim imc_tool)

add_custom_target(cargo_build ALL
  COMMAND "${CARGO}" build --locked --profile "${IMC_ROS2_CARGO_PROFILE}" --bins
          --target-dir "${IMC_ROS2_CARGO_TARGET_DIR}" ${IMC_ROS2_CARGO_ARGS}
  WORKING_DIRECTORY "${IMC_ROS2_CRATE_DIR}"
  COMMENT "cargo build (${IMC_ROS2_CARGO_PROFILE}) of the imc_ros2 executables"
  USES_TERMINAL
  VERBATIM)

foreach(_exe IN LISTS _executables)
  install(PROGRAMS "${_bin_dir}/${_exe}" DESTINATION "lib/${PROJECT_NAME}")
endforeach()
install(DIRECTORY "${IMC_ROS2_CRATE_DIR}/config/" DESTINATION "share/${PROJECT_NAME}/config")
install(FILES "${IMC_ROS2_CRATE_DIR}/ros/imc_ros2/launch/bridge.launch.py"
        DESTINATION "share/${PROJECT_NAME}/launch")

ament_package()
