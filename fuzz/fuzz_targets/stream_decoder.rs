//! Arbitrary bytes into the IMC stream decoder: never panics, always drains.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| imc_ros2::fuzzing::stream_decoder(data));
