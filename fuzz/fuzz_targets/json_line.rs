//! One JSON line into the `imc_tool encode` path (Catalogue::encode_line).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| imc_ros2_dev::fuzzing::json_line(data));
