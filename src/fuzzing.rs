//! Fuzz entry points: each takes arbitrary bytes and runs one input-facing library
//! function on them. Used by the cargo-fuzz targets in `fuzz/`, by the in-tree random-input
//! driver (`examples/fuzz_driver.rs`, for machines without cargo-fuzz) and by regression
//! tests. None of them may panic, whatever the bytes.

use crate::formation::Mission;
use crate::imc::StreamDecoder;
use crate::imc::json::Catalogue;
use crate::ros::bridge::config::Limits;
use crate::ros::cdr::from_cdr_bytes;
use crate::ros::msg::PlanControl;

/// Bytes into [`StreamDecoder`] in two chunks, drained after each and after `finish`.
pub fn stream_decoder(data: &[u8]) {
    let mut decoder = StreamDecoder::new();
    let (a, b) = data.split_at(data.len() / 2);
    for chunk in [a, b] {
        decoder.push(chunk);
        while decoder.next_packet().is_some() {}
    }
    decoder.finish();
    while decoder.next_packet().is_some() {}
    let _ = decoder.stats();
}

/// Bytes (as UTF-8, lossily) as one JSON line of `imc_tool encode`.
pub fn json_line(data: &[u8]) {
    let line = String::from_utf8_lossy(data);
    let mut out = Vec::new();
    let _ = Catalogue::new(None).encode_line(&line, &mut out);
}

/// Bytes (as UTF-8, lossily) as a formation mission file: parse, then validate.
pub fn mission_yaml(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    if let Ok(mission) = Mission::from_yaml(&text) {
        let _ = mission.validate();
    }
}

/// Bytes as the CDR of a ROS `PlanControl` request, then the bridge's validation.
pub fn ros_request(data: &[u8]) {
    if let Ok(request) = from_cdr_bytes::<PlanControl>(data) {
        let _ = crate::ros::bridge::validate::check_plan_control(&request, &Limits::default());
    }
}
