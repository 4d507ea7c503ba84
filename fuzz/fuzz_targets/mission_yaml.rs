//! A mission YAML file: parse, then validate.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| imc_ros2_dev::fuzzing::mission_yaml(data));
