//! Property tests of the JSON layer: any frame (random payload bits, known or
//! unknown id, either byte order) survives decode -> JSON -> encode byte for
//! byte; arbitrary input never panics.
#![allow(clippy::unwrap_used)]

use std::sync::OnceLock;

use imc_ros2::imc::json::Catalogue;
use imc_ros2::imc::lsf::LsfReader;
use imc_ros2::imc::xml::Definitions;
use imc_ros2::imc::*;
use proptest::prelude::*;

fn catalogue() -> &'static Catalogue {
    static CATALOGUE: OnceLock<Catalogue> = OnceLock::new();
    CATALOGUE.get_or_init(|| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/test-imc.xml");
        Catalogue::new(Some(Definitions::load(path).unwrap()))
    })
}

/// (id, payload size that makes a fixed-size message decode), compiled,
/// IMC.xml-only and unknown ids.
const IDS: &[(u16, usize)] = &[
    (350, 88),
    (4, 1),
    (150, 0),
    (458, 12),
    (464, 16),
    (402, 9),
    (1, 4),
    (559, 12),
    (254, 40),
    (253, 56),
    (9003, 7),
    (9002, 6),
    (4321, 10),
];

fn round_trip(frame: &[u8]) -> Vec<u8> {
    let cat = catalogue();
    let parsed = Frame::parse(frame).unwrap();
    let decoded = cat.decode(parsed);
    let mut json = Vec::new();
    cat.write_json(&decoded, &mut json);
    let line = String::from_utf8(json).unwrap();
    let mut out = Vec::new();
    cat.encode_line(&line, &mut out)
        .unwrap_or_else(|e| panic!("{e} for {line}"));
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn any_frame_round_trips(
        pick in 0..IDS.len(),
        exact_size in any::<bool>(),
        mut payload in proptest::collection::vec(any::<u8>(), 0..200),
        timestamp in any::<u64>(),
        src in any::<u16>(),
        src_ent in any::<u8>(),
        big in any::<bool>(),
    ) {
        let (id, size) = IDS[pick];
        if exact_size {
            payload.resize(size, 0x7f);
        }
        let header = Header {
            timestamp: f64::from_bits(timestamp),
            src,
            src_ent,
            dst: 0xFFFF,
            dst_ent: 0xFF,
        };
        let order = if big { ByteOrder::Big } else { ByteOrder::Little };
        let mut frame = Vec::new();
        Packet::new(header, Message::Unknown { id, payload }).encode_in(order, &mut frame).unwrap();
        prop_assert_eq!(round_trip(&frame), frame);
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..2000)) {
        let cat = catalogue();
        let mut reader = LsfReader::new(&bytes[..]).unwrap();
        let mut out = Vec::new();
        let _ = reader.for_each_frame(|frame| {
            let d = cat.decode(frame);
            out.clear();
            cat.write_json(&d, &mut out);
            cat.write_summary(&d, 80, &mut out);
            std::ops::ControlFlow::Continue(())
        });
    }

    #[test]
    fn arbitrary_lines_never_panic(line in "\\PC{0,200}", n in any::<i64>(), f in any::<f64>()) {
        let cat = catalogue();
        let mut out = Vec::new();
        let _ = cat.encode_line(&line, &mut out);
        let template = r#"{"timestamp":T,"src":1,"src_ent":1,"dst":1,"dst_ent":1,"id":9001,"msg":"TestEveryType","fields":{"i8":N,"i16":N,"i32":N,"i64":N,"u8":N,"u16":N,"u32":N,"f32":F,"f64":F,"text":"t","data":"","inner":null,"points":[]}}"#;
        let text = template
            .replace('T', &f.to_string())
            .replace('N', &n.to_string())
            .replace('F', &format!("{f:e}"));
        out.clear();
        if cat.encode_line(&text, &mut out).is_err() {
            prop_assert!(out.is_empty(), "nothing written for a bad line");
        }
    }
}
