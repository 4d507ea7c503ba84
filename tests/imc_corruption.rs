//! One test per class of bad input: each gets a clear error (or is skipped and counted
//! by the stream decoder), never a panic.
#![allow(clippy::unwrap_used, clippy::indexing_slicing)]

use imc_ros2::imc::crc::crc16;
use imc_ros2::imc::*;

/// A little-endian frame built by hand around `payload` (valid sync and CRC).
fn frame(id: u16, payload: &[u8]) -> Vec<u8> {
    let mut f = vec![0x54, 0xFE];
    f.extend(id.to_le_bytes());
    f.extend((payload.len() as u16).to_le_bytes());
    f.extend(1_700_000_000.0f64.to_le_bytes());
    f.extend([0x01, 0x40, 0xFF, 0xD1, 0x00, 0xFF]);
    f.extend(payload);
    let crc = crc16(&f);
    f.extend(crc.to_le_bytes());
    f
}

fn heartbeat() -> Vec<u8> {
    Packet::new(Header::default(), Heartbeat {})
        .to_bytes()
        .unwrap()
}

fn payload_error(bytes: &[u8]) -> DecodeError {
    match decode_datagram(bytes) {
        Err(DecodeError::Payload { source, .. }) => *source,
        other => panic!("expected a payload error, got {other:?}"),
    }
}

fn collect(dec: &mut StreamDecoder) -> Vec<Result<Packet, DecodeError>> {
    std::iter::from_fn(|| dec.next_packet()).collect()
}

#[test]
fn garbage_around_packets_is_skipped_and_counted() {
    let garbage = [0x00, 0x54, 0x13, 0xFE, 0xFE, 0x99, 0x54];
    let mut stream = garbage.to_vec();
    stream.extend(heartbeat());
    stream.extend(garbage);
    stream.extend(heartbeat());
    let mut dec = StreamDecoder::new();
    dec.push(&stream);
    let got = collect(&mut dec);
    assert_eq!(got.len(), 2);
    assert!(got.iter().all(|p| p.is_ok()));
    assert_eq!(dec.stats().resync_bytes, 2 * garbage.len() as u64);
    assert_eq!(dec.stats().packets, 2);
}

#[test]
fn bad_sync_is_reported() {
    let mut f = heartbeat();
    f[0] = 0x55;
    assert_eq!(
        decode_datagram(&f),
        Err(DecodeError::BadSync { found: 0xFE55 })
    );
}

#[test]
fn truncated_frames() {
    let f = heartbeat();
    for cut in 0..f.len() {
        assert!(
            matches!(decode_packet(&f[..cut]), Err(DecodeError::Truncated { .. })),
            "cut at {cut}"
        );
    }
    // A stream waits for the rest, then delivers it.
    let mut dec = StreamDecoder::new();
    dec.push(&f[..10]);
    assert!(dec.next_packet().is_none());
    dec.push(&f[10..]);
    assert!(dec.next_packet().unwrap().is_ok());
    // A cut-off last frame is skipped at the end of input.
    let mut dec = StreamDecoder::new();
    dec.push(&f[..15]);
    assert!(dec.next_packet().is_none());
    dec.finish();
    assert!(dec.next_packet().is_none());
    assert_eq!(dec.buffered(), 0);
    assert_eq!(dec.stats().resync_bytes, 15);
}

#[test]
fn length_past_the_end() {
    let mut f = heartbeat();
    f[4] = 0x10; // size 16, frame only has 0 payload bytes
    assert_eq!(
        decode_datagram(&f),
        Err(DecodeError::Truncated {
            needed: 16 + 22,
            available: 22
        })
    );
}

#[test]
fn impossible_length_is_counted_and_skipped() {
    let mut bad = heartbeat();
    bad[4..6].copy_from_slice(&65_520u16.to_le_bytes());
    assert_eq!(
        decode_packet(&bad),
        Err(DecodeError::TooLarge {
            size: 65_520,
            limit: MAX_PAYLOAD_SIZE
        })
    );
    let mut stream = bad.clone();
    stream.extend(heartbeat());
    let mut dec = StreamDecoder::new();
    dec.push(&stream);
    assert_eq!(collect(&mut dec).len(), 1);
    assert_eq!(dec.stats().length_errors, 1);
    assert_eq!(dec.stats().resync_bytes, bad.len() as u64);
}

#[test]
fn bad_crc_is_counted_and_the_stream_recovers() {
    let mut bad = Packet::new(Header::default(), EstimatedState::default())
        .to_bytes()
        .unwrap();
    bad[30] ^= 0x01;
    assert!(matches!(
        decode_datagram(&bad),
        Err(DecodeError::BadCrc { .. })
    ));
    let mut stream = bad.clone();
    stream.extend(heartbeat());
    let mut dec = StreamDecoder::new();
    dec.push(&stream);
    let got = collect(&mut dec);
    assert_eq!(got.len(), 1);
    assert_eq!(got[0].as_ref().unwrap().message, Heartbeat {}.into());
    assert_eq!(dec.stats().crc_errors, 1);
    assert_eq!(dec.stats().resync_bytes, bad.len() as u64);
}

#[test]
fn nested_message_overrunning_its_parent() {
    // PlanControl whose arg (PlanSpecification) claims a 200-byte plan_id.
    let mut p = vec![0, 0, 1, 0, 0, 0, 0, 0];
    p.extend(PlanSpecification::ID.to_le_bytes());
    p.extend(200u16.to_le_bytes());
    p.extend(b"abc");
    let err = payload_error(&frame(PlanControl::ID, &p));
    assert_eq!(
        err,
        DecodeError::Truncated {
            needed: 200,
            available: 3
        }
    );
}

#[test]
fn count_larger_than_payload() {
    // PlanSpecification: three empty texts, then variables count 65535 and no elements.
    let mut p = vec![0, 0, 0, 0, 0, 0];
    p.extend(u16::MAX.to_le_bytes());
    let err = payload_error(&frame(PlanSpecification::ID, &p));
    assert!(matches!(err, DecodeError::Truncated { .. }), "{err:?}");
    // Same for a generic list (start_actions of PlanManeuver).
    let mut p = vec![0, 0, 0xFF, 0xFF];
    p.extend(u16::MAX.to_le_bytes());
    let err = payload_error(&frame(PlanManeuver::ID, &p));
    assert!(matches!(err, DecodeError::Truncated { .. }), "{err:?}");
}

#[test]
fn invalid_utf8_plaintext_is_kept_losslessly() {
    // EntityState: state NORMAL, flags 0, description "a\xC3(" (invalid UTF-8).
    let bytes2 = frame(EntityState::ID, &[1, 0, 0x03, 0x00, b'a', 0xC3, 0x28]);
    let pkt = decode_datagram(&bytes2).unwrap();
    let Message::EntityState(es) = &pkt.message else {
        panic!("{pkt:?}")
    };
    assert_eq!(es.description.as_bytes(), &[b'a', 0xC3, 0x28]);
    assert_eq!(es.description.as_str(), None);
    assert_eq!(pkt.to_bytes().unwrap(), bytes2);
}

fn nested_plan_controls(levels: usize) -> Packet {
    let mut m: Message = Heartbeat {}.into();
    for _ in 0..levels {
        m = PlanControl {
            arg: Some(Box::new(m)),
            ..Default::default()
        }
        .into();
    }
    Packet::new(Header::default(), m)
}

#[test]
fn nesting_depth_is_bounded() {
    // A top-level message with MAX_NESTING_DEPTH nested levels below it is accepted.
    let ok = nested_plan_controls(MAX_NESTING_DEPTH);
    assert_eq!(decode_datagram(&ok.to_bytes().unwrap()).unwrap(), ok);
    let deep = nested_plan_controls(MAX_NESTING_DEPTH + 1)
        .to_bytes()
        .unwrap();
    assert_eq!(
        payload_error(&deep),
        DecodeError::NestingTooDeep {
            limit: MAX_NESTING_DEPTH
        }
    );
    // Thousands of levels (what a 64 KiB payload allows) do not overflow the stack.
    let mut p = Vec::new();
    for _ in 0..5000 {
        p.extend([0, 0, 0, 0, 0, 0, 0, 0]);
        p.extend(PlanControl::ID.to_le_bytes());
    }
    assert!(matches!(
        payload_error(&frame(PlanControl::ID, &p)),
        DecodeError::NestingTooDeep { .. }
    ));
}

#[test]
fn wrong_element_type_in_typed_list() {
    // PlanSpecification by hand: three empty texts, no variables, empty start_man_id,
    // then a maneuvers list holding a Goto instead of a PlanManeuver.
    let mut goto = Vec::new();
    Message::from(Goto::default())
        .encode_payload(&mut goto)
        .unwrap();
    let mut p = vec![0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0];
    p.extend(Goto::ID.to_le_bytes());
    p.extend(&goto);
    p.extend([0, 0, 0, 0, 0, 0]);
    let bytes = frame(PlanSpecification::ID, &p);
    assert_eq!(
        payload_error(&bytes),
        DecodeError::WrongElementType {
            field: "PlanSpecification.maneuvers",
            expected: "PlanManeuver",
            found: Goto::ID
        }
    );
}

#[test]
fn null_elements_in_lists() {
    // Typed list: FollowPath.points with a null element.
    let mut p = vec![0u8; 2 + 8 + 8 + 4 + 1 + 4 + 1];
    p.extend(1u16.to_le_bytes());
    p.extend(NULL_ID.to_le_bytes());
    p.extend([0, 0]);
    assert_eq!(
        payload_error(&frame(FollowPath::ID, &p)),
        DecodeError::WrongElementType {
            field: "FollowPath.points",
            expected: "PathPoint",
            found: NULL_ID
        }
    );
    // Generic list: PlanTransition.actions with a null element.
    let mut p = vec![0, 0, 0, 0, 0, 0];
    p.extend(1u16.to_le_bytes());
    p.extend(NULL_ID.to_le_bytes());
    assert_eq!(
        payload_error(&frame(PlanTransition::ID, &p)),
        DecodeError::NullElement {
            field: "PlanTransition.actions"
        }
    );
}

#[test]
fn unknown_nested_id_is_an_error_unknown_top_level_is_kept() {
    let mut p = vec![0, 0, 1, 0, 0, 0, 0, 0];
    p.extend(9999u16.to_le_bytes());
    p.extend([0, 0]);
    assert_eq!(
        payload_error(&frame(PlanControl::ID, &p)),
        DecodeError::UnknownNestedMessage { id: 9999 }
    );
    let raw = frame(9999, &[1, 2, 3, 0xFF]);
    let pkt = decode_datagram(&raw).unwrap();
    assert_eq!(
        pkt.message,
        Message::Unknown {
            id: 9999,
            payload: vec![1, 2, 3, 0xFF]
        }
    );
    assert_eq!(pkt.to_bytes().unwrap(), raw);
}

#[test]
fn trailing_bytes() {
    assert_eq!(
        payload_error(&frame(Heartbeat::ID, &[0])),
        DecodeError::TrailingBytes {
            id: Heartbeat::ID,
            extra: 1
        }
    );
    let mut two = heartbeat();
    two.push(0);
    assert_eq!(
        decode_datagram(&two),
        Err(DecodeError::TrailingDatagramBytes { extra: 1 })
    );
}

#[test]
fn crc_valid_frame_with_bad_payload_is_an_error_item_and_the_stream_goes_on() {
    let mut stream = frame(EstimatedState::ID, &[0; 10]);
    stream.extend(heartbeat());
    let mut dec = StreamDecoder::new();
    dec.push(&stream);
    let got = collect(&mut dec);
    assert_eq!(got.len(), 2);
    match &got[0] {
        Err(DecodeError::Payload { id, header, .. }) => {
            assert_eq!(*id, EstimatedState::ID);
            assert_eq!(header.src, 0x4001);
        }
        other => panic!("{other:?}"),
    }
    assert!(got[1].is_ok());
    assert_eq!(dec.stats().decode_errors, 1);
    assert_eq!(dec.stats().packets, 2);
}

#[test]
fn unknown_enum_values_and_bits_are_kept() {
    // PlanControl type 7, op 9, flags 0x8003.
    let mut p = vec![7, 9, 1, 0, 0, 0];
    p.extend(0x8003u16.to_le_bytes());
    p.extend([0xFF, 0xFF, 0, 0]);
    let raw = frame(PlanControl::ID, &p);
    let pkt = decode_datagram(&raw).unwrap();
    let Message::PlanControl(pc) = &pkt.message else {
        panic!("{pkt:?}")
    };
    assert_eq!(pc.r#type, PlanControlType(7));
    assert_eq!(pc.r#type.name(), None);
    assert_eq!(format!("{:?}", pc.r#type), "PlanControlType(7)");
    assert!(
        pc.flags
            .contains(PlanControlFlags::CALIBRATE | PlanControlFlags::IGNORE_ERRORS)
    );
    assert_eq!(pc.flags.unknown_bits(), 0x8000);
    assert_eq!(
        format!("{:?}", pc.flags),
        "CALIBRATE | IGNORE_ERRORS | 0x8000"
    );
    assert_eq!(pkt.to_bytes().unwrap(), raw);
}

#[test]
fn oversized_packet_is_refused_and_out_is_unchanged() {
    let big = EntityState {
        description: vec![b'x'; MAX_PAYLOAD_SIZE].into(),
        ..Default::default()
    };
    let mut out = vec![1, 2, 3];
    let err = Packet::new(Header::default(), big).encode(&mut out);
    assert_eq!(
        err,
        Err(EncodeError::TooLarge {
            size: MAX_PAYLOAD_SIZE + 4 + 22,
            limit: MAX_PACKET_SIZE
        })
    );
    assert_eq!(out, vec![1, 2, 3]);
    // Exactly at the limit is fine.
    let max = EntityState {
        description: vec![b'x'; MAX_PAYLOAD_SIZE - 4].into(),
        ..Default::default()
    };
    let bytes = Packet::new(Header::default(), max).to_bytes().unwrap();
    assert_eq!(bytes.len(), MAX_PACKET_SIZE);
    assert!(decode_datagram(&bytes).is_ok());
}
