//! Property tests: arbitrary bytes never panic, decode(encode(m)) == m for every typed
//! message (messages generated from the reflection definitions), one-shot == chunked.
#![allow(clippy::unwrap_used, clippy::indexing_slicing)]

use std::borrow::Cow;

use imc_ros2::imc::crc::crc16;
use imc_ros2::imc::registry::{self, FieldDef, ImcType, MessageDef};
use imc_ros2::imc::value::{DynMessage, Value};
use imc_ros2::imc::*;
use proptest::prelude::*;

/// Floats without NaN (NaN != NaN would defeat `==`; NaN has its own test).
fn f32s() -> impl Strategy<Value = f32> {
    use prop::num::f32::*;
    NORMAL | SUBNORMAL | ZERO | INFINITE | POSITIVE | NEGATIVE
}

fn f64s() -> impl Strategy<Value = f64> {
    use prop::num::f64::*;
    NORMAL | SUBNORMAL | ZERO | INFINITE | POSITIVE | NEGATIVE
}

fn value(f: &'static FieldDef, depth: u32) -> BoxedStrategy<Value> {
    match f.imc_type {
        ImcType::UInt8 => any::<u8>().prop_map(Value::U8).boxed(),
        ImcType::UInt16 => any::<u16>().prop_map(Value::U16).boxed(),
        ImcType::UInt32 => any::<u32>().prop_map(Value::U32).boxed(),
        ImcType::Int8 => any::<i8>().prop_map(Value::I8).boxed(),
        ImcType::Int16 => any::<i16>().prop_map(Value::I16).boxed(),
        ImcType::Int32 => any::<i32>().prop_map(Value::I32).boxed(),
        ImcType::Int64 => any::<i64>().prop_map(Value::I64).boxed(),
        ImcType::Fp32 => f32s().prop_map(Value::F32).boxed(),
        ImcType::Fp64 => f64s().prop_map(Value::F64).boxed(),
        // Arbitrary bytes: invalid UTF-8 included.
        ImcType::Plaintext => prop::collection::vec(any::<u8>(), 0..24)
            .prop_map(|b| Value::Plaintext(b.into()))
            .boxed(),
        ImcType::Rawdata => prop::collection::vec(any::<u8>(), 0..24)
            .prop_map(Value::Rawdata)
            .boxed(),
        ImcType::Message if depth == 0 => Just(Value::Message(None)).boxed(),
        ImcType::Message => prop::option::of(any_message(depth - 1))
            .prop_map(|m| Value::Message(m.map(Box::new)))
            .boxed(),
        ImcType::MessageList if depth == 0 => Just(Value::MessageList(Vec::new())).boxed(),
        ImcType::MessageList => {
            let elem = match f.message_type {
                Some(name) => message(MessageDef::by_name(name).unwrap(), depth - 1),
                None => any_message(depth - 1),
            };
            prop::collection::vec(elem, 0..3)
                .prop_map(Value::MessageList)
                .boxed()
        }
    }
}

fn message(def: &'static MessageDef, depth: u32) -> BoxedStrategy<DynMessage> {
    let fields: Vec<_> = def.fields.iter().map(|f| value(f, depth)).collect();
    fields
        .prop_map(move |vals| DynMessage {
            id: def.id,
            name: Some(Cow::Borrowed(def.name)),
            fields: def
                .fields
                .iter()
                .map(|f| Cow::Borrowed(f.name))
                .zip(vals)
                .collect(),
            raw: None,
        })
        .boxed()
}

fn any_message(depth: u32) -> BoxedStrategy<DynMessage> {
    prop::sample::select(registry::definitions())
        .prop_flat_map(move |d| message(d, depth))
        .boxed()
}

fn any_header() -> impl Strategy<Value = Header> {
    (f64s(), any::<u16>(), any::<u8>(), any::<u16>(), any::<u8>()).prop_map(
        |(timestamp, src, src_ent, dst, dst_ent)| Header {
            timestamp,
            src,
            src_ent,
            dst,
            dst_ent,
        },
    )
}

/// A small stream: packets with garbage between them.
fn any_stream() -> impl Strategy<Value = Vec<u8>> {
    prop::collection::vec(
        (
            any_header(),
            any_message(2),
            prop::collection::vec(any::<u8>(), 0..8),
        ),
        1..6,
    )
    .prop_map(|items| {
        let mut out = Vec::new();
        for (h, d, garbage) in items {
            Packet::new(h, Message::from_dyn(&d).unwrap())
                .encode(&mut out)
                .unwrap();
            out.extend(garbage);
        }
        out
    })
}

fn drain(dec: &mut StreamDecoder, out: &mut Vec<Result<Packet, DecodeError>>) {
    while let Some(p) = dec.next_packet() {
        out.push(p);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn typed_messages_round_trip(h in any_header(), d in any_message(3)) {
        let m = Message::from_dyn(&d).unwrap();
        let typed = !matches!(m, Message::Unknown { .. });
        prop_assert!(typed);
        prop_assert_eq!(&m.to_dyn(), &d);
        let p = Packet::new(h, m);
        let le = p.to_bytes().unwrap();
        prop_assert_eq!(&decode_datagram(&le).unwrap(), &p);
        let mut be = Vec::new();
        p.encode_in(ByteOrder::Big, &mut be).unwrap();
        prop_assert_eq!(be.len(), le.len());
        prop_assert_eq!(&decode_datagram(&be).unwrap(), &p);
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..512)) {
        let _ = decode_packet(&bytes);
        let _ = decode_datagram(&bytes);
        let mut dec = StreamDecoder::new();
        dec.push(&bytes);
        let mut out = Vec::new();
        drain(&mut dec, &mut out);
        dec.finish();
        drain(&mut dec, &mut out);
        // At the end of input everything was either a frame or skipped.
        let s = dec.stats();
        prop_assert_eq!(dec.buffered(), 0);
        prop_assert_eq!(s.bytes + s.resync_bytes, bytes.len() as u64);
    }

    /// Random payloads for every compiled id, both byte orders: errors, never panics.
    #[test]
    fn arbitrary_payloads_never_panic(
        def in prop::sample::select(registry::definitions()),
        payload in prop::collection::vec(any::<u8>(), 0..256),
    ) {
        for order in [ByteOrder::Little, ByteOrder::Big] {
            if let Ok(m) = Message::decode_payload(def.id, order, &payload) {
                // What decodes re-encodes to the same bytes.
                let p = Packet::new(Header::default(), m);
                let mut out = Vec::new();
                p.encode_in(order, &mut out).unwrap();
                prop_assert_eq!(&out[20..out.len() - 2], &payload[..]);
            }
        }
    }

    /// Valid packets with bytes flipped and the CRC fixed up: the payload decoder
    /// must reject or accept them without panicking.
    #[test]
    fn mutated_payloads_with_valid_crc_never_panic(
        d in any_message(3),
        flips in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6),
    ) {
        let mut bytes = Packet::new(Header::default(), Message::from_dyn(&d).unwrap())
            .to_bytes()
            .unwrap();
        let payload_len = bytes.len() - 22;
        if payload_len > 0 {
            for (i, v) in flips {
                let at = 20 + i.index(payload_len);
                bytes[at] = v;
            }
            let n = bytes.len();
            let crc = crc16(&bytes[..n - 2]);
            bytes[n - 2..].copy_from_slice(&crc.to_le_bytes());
            let _ = decode_datagram(&bytes);
        }
    }

    #[test]
    fn one_shot_equals_chunked(stream in any_stream(), chunk in 1usize..64) {
        let mut one = StreamDecoder::new();
        one.push(&stream);
        one.finish();
        let mut a = Vec::new();
        drain(&mut one, &mut a);
        let mut chunked = StreamDecoder::new();
        let mut b = Vec::new();
        for c in stream.chunks(chunk) {
            chunked.push(c);
            drain(&mut chunked, &mut b);
        }
        chunked.finish();
        drain(&mut chunked, &mut b);
        prop_assert_eq!(a, b);
        prop_assert_eq!(one.stats(), chunked.stats());
    }
}

/// Every chunk size from 1 to the whole length over a stream with garbage between
/// packets gives the same packets and counters as one-shot decoding.
#[test]
fn chunk_sweep_over_mixed_stream() {
    let mut stream = vec![0x54, 0x00, 0xFE, 0xFE];
    let packets = [
        Packet::new(Header::default(), Heartbeat {}),
        Packet::new(
            Header::default(),
            PlanControl {
                op: PlanControlOp::START,
                plan_id: "p".into(),
                arg: Some(Box::new(
                    PlanSpecification {
                        plan_id: "p".into(),
                        maneuvers: vec![PlanManeuver {
                            maneuver_id: "goto1".into(),
                            data: Some(Box::new(Goto::default().into())),
                            ..Default::default()
                        }],
                        ..Default::default()
                    }
                    .into(),
                )),
                ..Default::default()
            },
        ),
        Packet::new(
            Header::default(),
            Message::Unknown {
                id: 9999,
                payload: vec![1, 2, 3],
            },
        ),
        Packet::new(Header::default(), EstimatedState::default()),
    ];
    for (i, p) in packets.iter().enumerate() {
        if i == 2 {
            p.encode_in(ByteOrder::Big, &mut stream).unwrap();
        } else {
            p.encode(&mut stream).unwrap();
        }
        stream.extend_from_slice(&[0xFE, 0x54, 0x01]);
    }
    let mut one = StreamDecoder::new();
    one.push(&stream);
    one.finish();
    let mut expected = Vec::new();
    drain(&mut one, &mut expected);
    assert_eq!(expected.len(), 4);
    assert_eq!(expected[0], Ok(packets[0].clone()));
    assert_eq!(expected[3], Ok(packets[3].clone()));
    for chunk in 1..=stream.len() {
        let mut dec = StreamDecoder::new();
        let mut got = Vec::new();
        for c in stream.chunks(chunk) {
            dec.push(c);
            drain(&mut dec, &mut got);
        }
        dec.finish();
        drain(&mut dec, &mut got);
        assert_eq!(got, expected, "chunk size {chunk}");
        assert_eq!(dec.stats(), one.stats(), "chunk size {chunk}");
    }
}

#[test]
fn nan_and_infinity_are_carried() {
    let es = EstimatedState {
        lat: f64::NAN,
        lon: f64::INFINITY,
        height: f32::NEG_INFINITY,
        x: f32::from_bits(0x7FC0_1234), // a NaN with payload bits
        ..Default::default()
    };
    let bytes = Packet::new(Header::default(), es).to_bytes().unwrap();
    let back = decode_datagram(&bytes).unwrap();
    let Message::EstimatedState(e) = &back.message else {
        panic!("expected EstimatedState, got {back:?}");
    };
    assert!(e.lat.is_nan());
    assert_eq!(e.lon, f64::INFINITY);
    assert_eq!(e.height, f32::NEG_INFINITY);
    assert_eq!(e.x.to_bits(), 0x7FC0_1234);
    assert_eq!(back.to_bytes().unwrap(), bytes);
}
