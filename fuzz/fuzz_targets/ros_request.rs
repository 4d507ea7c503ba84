//! CDR bytes of a ROS PlanControl request, then the bridge's validation.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| imc_ros2_dev::fuzzing::ros_request(data));
