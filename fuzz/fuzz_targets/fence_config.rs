//! A bridge `fence:` section: parse, resolve, then the geometry on its own points.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| imc_ros2_dev::fuzzing::fence_config(data));
