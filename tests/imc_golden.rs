//! Golden vectors from the protocol notes (section 11), in both byte orders.
#![allow(clippy::unwrap_used, clippy::indexing_slicing)]

use imc_ros2::imc::crc::crc16;
use imc_ros2::imc::*;

fn hex(s: &str) -> Vec<u8> {
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&s[i..i + 2], 16).unwrap())
        .collect()
}

/// Header field sizes after which the payload follows.
const HEADER_LAYOUT: &[usize] = &[2, 2, 2, 8, 2, 1, 2, 1];

/// Builds the big-endian twin of a little-endian frame, independently of the codec:
/// every multi-byte field (sizes listed in wire order) is reversed, the CRC recomputed.
fn to_big_endian(le: &[u8], payload_layout: &[usize]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut at = 0;
    for &n in HEADER_LAYOUT.iter().chain(payload_layout) {
        out.extend(le[at..at + n].iter().rev());
        at += n;
    }
    assert_eq!(at, le.len() - 2, "layout must cover header and payload");
    let crc = crc16(&out);
    out.extend_from_slice(&crc.to_be_bytes());
    out
}

fn header(ts: f64, src: u16, src_ent: u8, dst: u16, dst_ent: u8) -> Header {
    Header {
        timestamp: ts,
        src,
        src_ent,
        dst,
        dst_ent,
    }
}

fn check_both_orders(le_hex: &str, layout: &[usize], expected: &Packet) {
    let le = hex(le_hex);
    // Little-endian: decode, compare, re-encode byte-identically.
    let got = decode_datagram(&le).unwrap();
    assert_eq!(&got, expected);
    assert_eq!(expected.to_bytes().unwrap(), le);
    // Big-endian twin.
    let be = to_big_endian(&le, layout);
    assert_eq!(&be[..2], &[0xFE, 0x54]);
    assert_eq!(&decode_datagram(&be).unwrap(), expected);
    let mut enc = Vec::new();
    expected.encode_in(ByteOrder::Big, &mut enc).unwrap();
    assert_eq!(enc, be);
    let frame = Frame::parse(&be).unwrap();
    assert_eq!(frame.order, ByteOrder::Big);
    assert_eq!(frame.id, expected.message.id());
}

#[test]
fn heartbeat() {
    let p = Packet::new(header(0.0, 0x4001, 0xFF, 0x00D1, 0xFF), Heartbeat {});
    check_both_orders("54fe9600000000000000000000000140ffd100ffc9f3", &[], &p);
}

#[test]
fn plan_control_stop() {
    let pc = PlanControl {
        r#type: PlanControlType::REQUEST,
        op: PlanControlOp::STOP,
        request_id: 8,
        plan_id: "".into(),
        flags: PlanControlFlags::empty(),
        arg: None,
        info: "".into(),
    };
    let p = Packet::new(header(1_700_000_000.0, 0x4001, 0xFF, 0x00D1, 0xFF), pc);
    check_both_orders(
        "54fe2f020c0000000040fc54d9410140ffd100ff0001080000000000ffff0000f96e",
        &[1, 1, 2, 2, 2, 2, 2],
        &p,
    );
}

#[test]
fn announce() {
    let a = Announce {
        sys_name: "ros2-bridge".into(),
        sys_type: SystemType::CCU,
        owner: 0xFFFF,
        lat: 0.0,
        lon: 0.0,
        height: 0.0,
        services: "imc+udp://127.0.0.1:6001/".into(),
    };
    let p = Packet::new(header(1_700_000_000.0, 0x4001, 0xFF, 0xFFFF, 0xFF), a);
    // Plaintext bytes are single bytes: listed as 1-byte "fields".
    let mut layout = vec![2];
    layout.extend(std::iter::repeat_n(1, 11));
    layout.extend([1, 2, 8, 8, 4, 2]);
    layout.extend(std::iter::repeat_n(1, 25));
    check_both_orders(
        "54fe97003f0000000040fc54d9410140ffffffff0b00726f73322d62726964676500ffff00000000000000000000000000000000000000001900696d632b7564703a2f2f3132372e302e302e313a363030312f4e85",
        &layout,
        &p,
    );
}

#[test]
fn estimated_state() {
    let es = EstimatedState {
        lat: 41.1850f64.to_radians(),
        lon: (-8.7062f64).to_radians(),
        x: 100.0,
        y: -50.0,
        z: 2.0,
        psi: 0.5,
        u: 1.2,
        depth: 2.0,
        alt: 10.0,
        ..Default::default()
    };
    let p = Packet::new(header(1_700_000_000.25, 0x00D1, 0x05, 0xFFFF, 0xFF), es);
    let mut layout = vec![8, 8];
    layout.extend(std::iter::repeat_n(4, 18));
    check_both_orders(
        "54fe5e01580000001040fc54d941d10005ffffffdfaf83e88500e73fdda79e8c2873c3bf000000000000c842000048c20000004000000000000000000000003f9a99993f00000000000000000000000000000000000000000000000000000000000000000000004000002041534d",
        &layout,
        &p,
    );
}

#[test]
fn header_default_and_constants() {
    let h = Header::default();
    assert_eq!(h, header(0.0, 0xFFFF, 0xFF, 0xFFFF, 0xFF));
    assert_eq!(addr::ANNOUNCE, 0);
    assert_eq!(addr::BROADCAST, 0xFFF0);
    assert_eq!(addr::NULL, 0xFFFF);
    assert_eq!(ENTITY_ANY, 0xFF);
}
