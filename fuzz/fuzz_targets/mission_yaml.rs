//! A mission YAML file: parse, then validate.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| imc_ros2::fuzzing::mission_yaml(data));
