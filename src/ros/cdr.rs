//! CDR (XCDR1, little-endian) encoding of ROS messages, exactly as they travel in
//! a DDS sample and as `rclpy.serialization.serialize_message` returns them: a
//! 4-byte encapsulation header `00 01 00 00` (CDR_LE) and the body.
//!
//! Used to prove the Rust structs match `msg/` byte for byte and by tools that
//! write ROS bags.

use serde::{Serialize, de::DeserializeOwned};

/// Encapsulation header of a little-endian plain-CDR sample.
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Errors of CDR encoding and decoding.
#[derive(Debug, thiserror::Error)]
pub enum CdrError {
    /// The serde data model could not be mapped to CDR.
    #[error("CDR encoding failed: {0}")]
    Encode(String),
    /// The bytes are not a valid sample of the type.
    #[error("CDR decoding failed: {0}")]
    Decode(String),
    /// Shorter than the encapsulation header, or an unsupported encapsulation.
    #[error("unsupported CDR encapsulation {0:02x?}")]
    Encapsulation(Vec<u8>),
}

/// Serialises `value` as a CDR_LE sample (header included).
pub fn to_cdr_bytes<T: Serialize>(value: &T) -> Result<Vec<u8>, CdrError> {
    let body = cdr_encoding::to_vec::<T, byteorder::LittleEndian>(value)
        .map_err(|e| CdrError::Encode(e.to_string()))?;
    let mut out = Vec::with_capacity(body.len().saturating_add(4));
    out.extend_from_slice(&CDR_LE_HEADER);
    out.extend_from_slice(&body);
    Ok(out)
}

/// Deserialises a CDR_LE sample (header included), as rclpy serialises it.
pub fn from_cdr_bytes<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, CdrError> {
    match bytes.split_at_checked(4) {
        Some((header, body)) if header == CDR_LE_HEADER => {
            cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(body)
                .map(|(v, _)| v)
                .map_err(|e| CdrError::Decode(e.to_string()))
        }
        _ => Err(CdrError::Encapsulation(
            bytes.iter().take(4).copied().collect(),
        )),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::ros::msg::{Maneuver, PlanControl, PlanSpecification};
    use crate::ros::std_types::{RosHeader, Time};

    #[test]
    fn header_layout_matches_cdr() {
        let h = RosHeader {
            stamp: Time { sec: 1, nanosec: 2 },
            frame_id: "ab".into(),
        };
        // sec, nanosec, string length 3 (with NUL), "ab\0".
        assert_eq!(
            to_cdr_bytes(&h).unwrap(),
            [
                0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, b'a', b'b', 0
            ]
        );
    }

    #[test]
    fn nested_message_round_trips() {
        let pc = PlanControl {
            plan_id: "p".into(),
            plan_specification: vec![PlanSpecification {
                plan_id: "p".into(),
                ..Default::default()
            }],
            maneuver: vec![Maneuver::default()],
            ..Default::default()
        };
        let back: PlanControl = from_cdr_bytes(&to_cdr_bytes(&pc).unwrap()).unwrap();
        assert_eq!(back, pc);
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(matches!(
            from_cdr_bytes::<RosHeader>(&[0, 1]),
            Err(CdrError::Encapsulation(_))
        ));
        assert!(matches!(
            from_cdr_bytes::<RosHeader>(&[0, 0, 0, 0, 1]),
            Err(CdrError::Encapsulation(_))
        ));
        // A string length beyond the buffer.
        let bytes = [0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 0xff, 0xff, 0xff, 0x7f];
        assert!(matches!(
            from_cdr_bytes::<RosHeader>(&bytes),
            Err(CdrError::Decode(_))
        ));
    }
}
