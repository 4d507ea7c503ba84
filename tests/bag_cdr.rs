//! The schema-driven CDR codec on bad input: arbitrary bytes never panic,
//! truncated samples are errors, huge sequence lengths are refused before
//! allocating, padding is trimmed only when it is padding.
#![allow(clippy::unwrap_used)]

use imc_ros2::bag::msgdef::{MessageSchema, parse_schema};
use imc_ros2::bag::{BagError, BagValue, SchemaRegistry, cdr};
use proptest::prelude::*;

fn schema(ty: &str) -> MessageSchema {
    let registry = SchemaRegistry::with_known_types();
    parse_schema(ty, &registry.schema_text(ty).unwrap()).unwrap()
}

fn sample(ty: &str) -> (MessageSchema, Vec<u8>) {
    let s = schema(ty);
    let mut v = BagValue::zero(&s, ty).unwrap();
    v.set_path("header.frame_id", BagValue::String("map".into()));
    (s.clone(), cdr::encode(&s, &v).unwrap())
}

const TYPES: [&str; 4] = [
    "sensor_msgs/msg/NavSatFix",
    "nav_msgs/msg/Path",
    "diagnostic_msgs/msg/DiagnosticArray",
    "imc_ros_msgs/msg/FormationStatus",
];

proptest! {
    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300), which in 0usize..4) {
        let s = schema(TYPES[which]);
        let _ = cdr::decode(&s, &bytes);
        let _ = cdr::trim_padding(&s, &bytes);
    }

    #[test]
    fn corrupted_samples_never_panic(flip in 0usize..200, value in any::<u8>(), which in 0usize..4) {
        let (s, mut bytes) = sample(TYPES[which]);
        let i = flip % bytes.len();
        bytes[i] = value;
        let _ = cdr::decode(&s, &bytes);
    }
}

#[test]
fn truncated_samples_are_errors() {
    for ty in TYPES {
        let (s, bytes) = sample(ty);
        cdr::decode(&s, &bytes).unwrap();
        for cut in 0..bytes.len() {
            assert!(cdr::decode(&s, &bytes[..cut]).is_err(), "{ty} cut at {cut}");
        }
    }
}

#[test]
fn huge_sequence_length_is_refused() {
    let (s, mut bytes) = sample("nav_msgs/msg/Path");
    // The poses count follows the header: stamp (8) + frame_id "map\0" (4+4).
    let at = 4 + 8 + 8;
    bytes[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(matches!(cdr::decode(&s, &bytes), Err(BagError::Cdr(_))));
}

#[test]
fn big_endian_samples_decode() {
    let s = schema("std_msgs/msg/String");
    let be = [0x00, 0x00, 0x00, 0x00, 0, 0, 0, 3, b'h', b'i', 0];
    let v = cdr::decode(&s, &be).unwrap();
    assert_eq!(v.path("data").unwrap().as_str(), Some("hi"));
    assert!(
        cdr::decode(&s, &[0x00, 0x02, 0, 0, 0, 0, 0, 0]).is_err(),
        "XCDR2 refused"
    );
}

#[test]
fn padding_is_trimmed_only_when_it_is_padding() {
    let (s, bytes) = sample("sensor_msgs/msg/NavSatFix");
    let mut padded = bytes.clone();
    padded.extend_from_slice(&[0, 0, 0]);
    assert_eq!(cdr::trim_padding(&s, &padded), &bytes[..]);
    let mut junk = bytes.clone();
    junk.extend_from_slice(&[0, 7]);
    assert_eq!(
        cdr::trim_padding(&s, &junk),
        &junk[..],
        "non-zero tail kept"
    );
    assert_eq!(
        cdr::trim_padding(&s, &bytes[..10]),
        &bytes[..10],
        "undecodable kept"
    );
}

#[test]
fn encode_refuses_values_that_do_not_fit() {
    let s = schema("sensor_msgs/msg/NavSatFix");
    let mut v = BagValue::zero(&s, "sensor_msgs/msg/NavSatFix").unwrap();
    v.set_path("status.status", BagValue::Int(300));
    assert!(cdr::encode(&s, &v).is_err(), "int8 out of range");
    let mut v = BagValue::zero(&s, "sensor_msgs/msg/NavSatFix").unwrap();
    v.set_path(
        "position_covariance",
        BagValue::Array(vec![BagValue::Float(0.0)]),
    );
    assert!(cdr::encode(&s, &v).is_err(), "float64[9] with one element");
    assert!(
        cdr::encode(&s, &BagValue::Message(vec![])).is_err(),
        "missing fields"
    );
}
