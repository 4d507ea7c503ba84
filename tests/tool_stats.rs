//! `imc_tool stats`: the table's counts, bytes and rates agree with the frames
//! of the log counted here independently.
#![allow(clippy::unwrap_used)]

mod tool_support;

use std::collections::BTreeMap;

use tool_support::*;

#[test]
fn stats_of_the_real_log() {
    let log = log_path();
    let text = String::from_utf8(run_ok(&["stats", log.to_str().unwrap()], b"")).unwrap();
    let mut expected: BTreeMap<u16, (u64, u64)> = BTreeMap::new();
    for frame in frames_of(&log_bytes()) {
        let id = u16::from_le_bytes([frame[2], frame[3]]);
        let e = expected.entry(id).or_default();
        e.0 += 1;
        e.1 += frame.len() as u64;
    }
    let mut rows = BTreeMap::new();
    for line in text.lines().skip(1) {
        let cols: Vec<&str> = line.split_whitespace().collect();
        let Ok(id) = cols[0].parse::<u16>() else {
            break;
        };
        assert_eq!(cols.len(), 7, "{line}");
        let count: u64 = cols[2].parse().unwrap();
        let bytes: u64 = cols[6].parse().unwrap();
        rows.insert(id, (count, bytes, cols[1].to_owned(), cols[5].to_owned()));
    }
    assert_eq!(rows.len(), expected.len());
    assert_eq!(rows.len(), 55);
    for (id, (count, bytes)) in &expected {
        let row = &rows[id];
        assert_eq!((row.0, row.1), (*count, *bytes), "id {id}");
    }
    let state = &rows[&350];
    assert_eq!(state.2, "EstimatedState");
    let rate: f64 = state.3.parse().unwrap();
    assert!((rate - 20.0).abs() < 0.5, "EstimatedState at {rate} Hz");
    let total: u64 = expected.values().map(|e| e.1).sum();
    assert!(
        text.contains(&format!("total: 60730 packets of 55 ids, {total} bytes")),
        "{text}"
    );
    assert!(
        text.contains("errors: 0 decode errors, 0 CRC errors"),
        "{text}"
    );
}

#[test]
fn stats_counts_corruption() {
    let frames = frames_of(&log_bytes());
    let mut input: Vec<u8> = frames[..10].concat();
    // Flip one payload byte of an 11th frame: its CRC fails.
    let mut bad = frames[10].clone();
    bad[21] ^= 0xFF;
    input.extend_from_slice(&bad);
    input.extend_from_slice(&frames[11]);
    let text = String::from_utf8(run_ok(&["stats", "-"], &input)).unwrap();
    assert!(text.contains("total: 11 packets"), "{text}");
    assert!(text.contains("1 CRC errors"), "{text}");
}
