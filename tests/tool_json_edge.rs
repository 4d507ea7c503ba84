//! Edge cases of the JSON form that must still round-trip byte for byte:
//! NaN payloads and infinities, invalid UTF-8 text, unknown enum values and
//! bits, big-endian frames, unknown ids, payloads that do not fit their
//! definition.
#![allow(clippy::unwrap_used)]

mod tool_support;

use imc_ros2::imc::*;
use tool_support::*;

fn header(timestamp: f64) -> Header {
    Header {
        timestamp,
        src: 0x4001,
        src_ent: 7,
        dst: 0x00D1,
        dst_ent: 0xFF,
    }
}

fn edge_frames() -> Vec<Vec<u8>> {
    let mut frames = Vec::new();
    let mut push = |packet: Packet, order: ByteOrder| {
        let mut out = Vec::new();
        packet.encode_in(order, &mut out).unwrap();
        frames.push(out);
    };
    let state = EstimatedState {
        lat: f64::NAN,
        lon: f64::from_bits(0x7ff0_0000_0000_0001),
        height: f32::from_bits(0x7fa0_0000),
        x: f32::INFINITY,
        y: f32::NEG_INFINITY,
        z: -0.0,
        phi: f32::from_bits(1),
        theta: 0.1,
        psi: f32::MAX,
        u: -f32::NAN,
        ..Default::default()
    };
    push(
        Packet::new(header(f64::NAN), state.clone()),
        ByteOrder::Little,
    );
    push(Packet::new(header(1.7e9), state), ByteOrder::Big);
    push(
        Packet::new(
            header(f64::INFINITY),
            LogBookEntry {
                r#type: LogBookEntryType(99),
                htime: -1.5,
                context: Plaintext::from("Ünïcödé \"quoted\" \\ \n\t\u{1}"),
                text: Plaintext::from(vec![b'o', b'k', 0xff, 0xfe, 0xc3]),
            },
        ),
        ByteOrder::Little,
    );
    push(
        Packet::new(
            header(0.0),
            EntityState {
                state: EntityStateState(77),
                flags: EntityStateFlags(0xF1),
                description: Plaintext::from(""),
            },
        ),
        ByteOrder::Little,
    );
    let goto = Goto {
        lat: f64::NEG_INFINITY,
        custom: Plaintext::from(vec![0x80]),
        ..Default::default()
    };
    push(
        Packet::new(
            header(1.0),
            PlanControl {
                arg: Some(Box::new(goto.into())),
                info: Plaintext::from("x"),
                ..Default::default()
            },
        ),
        ByteOrder::Big,
    );
    push(Packet::new(header(2.0), Heartbeat {}), ByteOrder::Little);
    let unknown = Message::Unknown {
        id: 4000,
        payload: (0..=255u8).collect(),
    };
    push(Packet::new(header(3.0), unknown.clone()), ByteOrder::Little);
    push(Packet::new(header(3.0), unknown), ByteOrder::Big);
    // A compiled id whose payload does not fit its definition.
    let broken = Message::Unknown {
        id: EstimatedState::ID,
        payload: vec![1, 2, 3],
    };
    push(Packet::new(header(4.0), broken), ByteOrder::Little);
    frames
}

#[test]
fn edge_cases_round_trip_byte_for_byte() {
    let frames = edge_frames();
    let input: Vec<u8> = frames.concat();
    let stdout = run_ok(&["decode", "-q"], &input);
    let lines = json_lines(&stdout);
    assert_eq!(lines.len(), frames.len());

    let le = &lines[0];
    assert_eq!(le["timestamp"], "NaN");
    let f = &le["fields"];
    assert_eq!(f["lat"], "NaN");
    assert_eq!(f["lon"], "NaN:0x7ff0000000000001");
    assert_eq!(f["height"], "NaN:0x7fa00000");
    assert_eq!(f["x"], "inf");
    assert_eq!(f["y"], "-inf");
    assert_eq!(f["u"], "NaN:0xffc00000");
    assert_eq!(f["theta"], 0.1);
    assert!(le.get("byte_order").is_none());
    let be = &lines[1];
    assert_eq!(be["byte_order"], "big");
    assert_eq!(be["msg"], "EstimatedState");
    assert_eq!(be["fields"]["x"], "inf");

    let log = &lines[2]["fields"];
    assert_eq!(lines[2]["timestamp"], "inf");
    assert_eq!(log["type"], 99, "unknown enum value stays a number");
    assert_eq!(log["context"], "Ünïcödé \"quoted\" \\ \n\t\u{1}");
    assert_eq!(log["text"]["bytes_b64"], "b2v//sM=");
    let entity = &lines[3]["fields"];
    assert_eq!(entity["state"], 77);
    assert_eq!(entity["flags"], 0xF1);
    let pc = &lines[4];
    assert_eq!(pc["byte_order"], "big");
    assert_eq!(pc["fields"]["type"], "REQUEST");
    assert_eq!(pc["fields"]["arg"]["msg"], "Goto");
    assert_eq!(pc["fields"]["arg"]["fields"]["lat"], "-inf");
    assert_eq!(lines[5]["msg"], "Heartbeat");
    assert_eq!(lines[5]["fields"], serde_json::json!({}));
    assert!(lines[6]["msg"].is_null());
    assert_eq!(lines[6]["payload"].as_str().unwrap().len(), 344);
    assert_eq!(lines[7]["byte_order"], "big");
    let broken = &lines[8];
    assert!(broken["msg"].is_null());
    assert_eq!(broken["payload"], "AQID");
    assert!(
        broken["decode_error"]
            .as_str()
            .unwrap()
            .contains("truncated")
    );

    let encoded = run_ok(&["encode"], &stdout);
    assert_eq!(frames_of(&encoded), frames);
    assert_eq!(encoded, input);
}

#[test]
fn hand_written_json_with_names_and_numbers_encodes() {
    // Enumerations by name or number, bitfields by number or `A|B` names.
    let by_name = r#"{"timestamp": 1700000000.0, "src": 16385, "src_ent": 255, "dst": 209, "dst_ent": 255, "id": 559, "msg": "PlanControl", "fields": {"type": "REQUEST", "op": "STOP", "request_id": 8, "plan_id": "", "flags": 0, "arg": null, "info": ""}}"#;
    let by_number = by_name.replace("\"REQUEST\"", "0").replace("\"STOP\"", "1");
    let a = run_ok(&["encode"], by_name.as_bytes());
    let b = run_ok(&["encode"], by_number.as_bytes());
    // Golden frame of the protocol notes (section 11).
    let golden = "54fe2f020c0000000040fc54d9410140ffd100ff0001080000000000ffff0000f96e";
    let hex: String = a.iter().map(|b| format!("{b:02x}")).collect();
    assert_eq!(hex, golden);
    assert_eq!(a, b);
    let flags = by_name.replace("\"flags\": 0", "\"flags\": \"CALIBRATE|IGNORE_ERRORS\"");
    let c = run_ok(&["encode"], flags.as_bytes());
    let line = json_lines(&run_ok(&["decode"], &c)).remove(0);
    assert_eq!(line["fields"]["flags"], 3);
}
