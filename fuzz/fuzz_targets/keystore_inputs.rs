//! The SROS2 variables and `imc_tool keystore enclave` arguments: enclave
//! resolution, certificate subject and permissions XML.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| imc_ros2_dev::fuzzing::keystore_inputs(data));
