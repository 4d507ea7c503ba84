//! Dynamic decoding with run-time IMC.xml definitions: our test XML (invented
//! messages covering every type, EulerAngles and GpsFix as DUNE logs them), an
//! XML generated from the compiled definitions (same values as the typed
//! decoder), `--imc-xml auto` in a DUNE-style log folder.
#![allow(clippy::unwrap_used)]

mod tool_support;

use std::fmt::Write as _;

use imc_ros2::imc::json::{Catalogue, Decoded};
use imc_ros2::imc::registry::{self, FieldDefKind};
use imc_ros2::imc::xml::Definitions;
use imc_ros2::imc::*;
use serde_json::json;
use tool_support::*;

fn header() -> Header {
    Header {
        timestamp: 1_700_000_000.5,
        src: 0x4001,
        src_ent: 3,
        dst: 0xFFFF,
        dst_ent: 0xFF,
    }
}

fn frame(id: u16, payload: Vec<u8>) -> Vec<u8> {
    Packet::new(header(), Message::Unknown { id, payload })
        .to_bytes()
        .unwrap()
}

/// TestPoint (9002) as an inline message, written by hand (little-endian).
fn test_point(out: &mut Vec<u8>, x: f32, label: &str) {
    out.extend_from_slice(&9002u16.to_le_bytes());
    out.extend_from_slice(&x.to_le_bytes());
    out.extend_from_slice(&(label.len() as u16).to_le_bytes());
    out.extend_from_slice(label.as_bytes());
}

/// TestEveryType (9001), written by hand field by field.
fn every_type_frame() -> Vec<u8> {
    let mut p = Vec::new();
    p.extend_from_slice(&(-5i8).to_le_bytes());
    p.extend_from_slice(&(-300i16).to_le_bytes());
    p.extend_from_slice(&(-70_000i32).to_le_bytes());
    p.extend_from_slice(&(-5_000_000_000i64).to_le_bytes());
    p.push(200);
    p.extend_from_slice(&60_000u16.to_le_bytes());
    p.extend_from_slice(&4_000_000_000u32.to_le_bytes());
    p.extend_from_slice(&1.5f32.to_le_bytes());
    p.extend_from_slice(&(-2.25f64).to_le_bytes());
    p.extend_from_slice(&[2, 0, b'h', b'i']);
    p.extend_from_slice(&[3, 0, 1, 2, 3]);
    test_point(&mut p, 0.5, "a");
    p.extend_from_slice(&2u16.to_le_bytes());
    test_point(&mut p, 1.0, "");
    test_point(&mut p, -2.0, "b");
    frame(9001, p)
}

fn xml_arg() -> String {
    test_xml_path().to_str().unwrap().to_owned()
}

#[test]
fn invented_message_decodes_like_a_typed_one_and_encodes_back() {
    let input = every_type_frame();
    let xml = xml_arg();
    let lines = json_lines(&run_ok(&["decode", "-q", "--imc-xml", &xml], &input));
    let line = &lines[0];
    assert_eq!(line["msg"], "TestEveryType");
    assert_eq!(line["id"], 9001);
    assert_eq!(
        line["fields"],
        json!({
            "i8": -5, "i16": -300, "i32": -70000, "i64": -5000000000i64,
            "u8": 200, "u16": 60000, "u32": 4000000000u32,
            "f32": 1.5, "f64": -2.25, "text": "hi", "data": "AQID",
            "inner": {"msg": "TestPoint", "fields": {"x": 0.5, "label": "a"}},
            "points": [
                {"msg": "TestPoint", "fields": {"x": 1.0, "label": ""}},
                {"msg": "TestPoint", "fields": {"x": -2.0, "label": "b"}}
            ]
        })
    );
    // Same packet shape as a typed message.
    let typed = Packet::new(header(), Heartbeat {}).to_bytes().unwrap();
    let typed_line = json_lines(&run_ok(&["decode", "-q"], &typed)).remove(0);
    let keys = |v: &serde_json::Value| {
        let mut k: Vec<_> = v.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    };
    assert_eq!(keys(line), keys(&typed_line));

    // Back to the same bytes through the XML definitions.
    let json_text = serde_json::to_vec(line).unwrap();
    assert_eq!(run_ok(&["encode", "--imc-xml", &xml], &json_text), input);
    // Without definitions: raw payload on decode, a clear error on encode.
    let raw = json_lines(&run_ok(&["decode", "-q"], &input)).remove(0);
    assert!(raw["msg"].is_null());
    assert_eq!(
        run_ok(&["encode"], &serde_json::to_vec(&raw).unwrap()),
        input
    );
    let refused = run(&["encode"], &json_text);
    assert!(!refused.status.success());
    let err = String::from_utf8(refused.stderr).unwrap();
    assert!(
        err.contains("line 1: id: no definition for id 9001"),
        "{err}"
    );
}

#[test]
fn enums_bitfields_and_nested_definitions() {
    let xml = xml_arg();
    let mut p = vec![1, 7, 0x03];
    p.extend_from_slice(&0x8001u16.to_le_bytes());
    test_point(&mut p, 3.0, "n");
    let named = frame(9003, p.clone());
    // Unknown enum value, and an inline message IMC.xml does not define.
    let mut q = vec![9, 5, 0x80, 0, 0];
    q.extend_from_slice(&150u16.to_le_bytes());
    let unknown = frame(9003, q);
    let input = [named.clone(), unknown.clone()].concat();
    let stdout = run_ok(&["decode", "-q", "--imc-xml", &xml], &input);
    let lines = json_lines(&stdout);
    assert_eq!(
        lines[0]["fields"],
        json!({"mode": "BUSY", "colour": "BLUE", "flags": 3, "options": 32769,
               "arg": {"msg": "TestPoint", "fields": {"x": 3.0, "label": "n"}}})
    );
    assert!(lines[1]["msg"].is_null());
    let why = lines[1]["decode_error"].as_str().unwrap();
    assert!(why.contains("150"), "{why}");
    assert_eq!(run_ok(&["encode", "--imc-xml", &xml], &stdout), input);
    // Names are accepted for bitfields on the way in.
    let text = serde_json::to_string(&lines[0])
        .unwrap()
        .replace("\"options\":32769", "\"options\":\"FAST|LAST\"");
    assert_eq!(
        run_ok(&["encode", "--imc-xml", &xml], text.as_bytes()),
        named
    );
}

/// IMC.xml text for the compiled definitions (ids shifted by `offset`).
fn xml_of_compiled(offset: u16, only: Option<u16>) -> String {
    let mut text = String::from("<messages version=\"generated\">\n");
    for def in registry::definitions() {
        if only.is_some_and(|id| id != def.id) {
            continue;
        }
        let id = def.id + offset;
        let name = if offset == 0 {
            def.name.to_owned()
        } else {
            format!("{}Copy", def.name)
        };
        writeln!(
            text,
            "<message id=\"{id}\" name=\"{name}\" abbrev=\"{name}\">"
        )
        .unwrap();
        for f in def.fields {
            let (unit, values) = match f.kind {
                FieldDefKind::Plain => (f.unit.map(|u| format!(" unit=\"{u}\"")), &[][..]),
                FieldDefKind::Enum(v) => (Some(" unit=\"Enumerated\"".into()), v),
                FieldDefKind::Bitfield(v) => (Some(" unit=\"Bitfield\"".into()), v),
            };
            writeln!(
                text,
                "  <field name=\"{0}\" abbrev=\"{0}\" type=\"{1}\"{2}>",
                f.name,
                f.imc_type.name(),
                unit.unwrap_or_default()
            )
            .unwrap();
            for (value, abbrev) in values {
                writeln!(
                    text,
                    "    <value id=\"{value}\" name=\"{abbrev}\" abbrev=\"{abbrev}\"/>"
                )
                .unwrap();
            }
            text.push_str("  </field>\n");
        }
        text.push_str("</message>\n");
    }
    text.push_str("</messages>\n");
    text
}

#[test]
fn xml_definitions_give_the_same_values_as_compiled_ones() {
    let defs = Definitions::from_xml_str(&xml_of_compiled(0, None)).unwrap();
    assert_eq!(defs.len(), registry::definitions().len());
    let log = log_bytes();
    let mut decoder = StreamDecoder::new();
    decoder.push(&log);
    let mut compared = 0;
    while let Some(frame) = decoder.next_frame() {
        if !Message::is_known_id(frame.id) {
            continue;
        }
        let typed = Message::decode_payload(frame.id, frame.order, frame.payload)
            .unwrap()
            .to_dyn();
        let dynamic = defs
            .decode_payload(frame.id, frame.order, frame.payload)
            .unwrap();
        assert_eq!(dynamic, typed, "message {}", frame.id);
        let mut again = Vec::new();
        defs.encode_payload(&dynamic, frame.order, &mut again)
            .unwrap();
        assert_eq!(again, frame.payload);
        compared += 1;
    }
    assert!(compared > 4000, "{compared}");
}

#[test]
fn same_json_through_xml_as_through_the_compiled_definition() {
    // EstimatedState's definition under another id, given as IMC.xml.
    let defs = Definitions::from_xml_str(&xml_of_compiled(9000, Some(350))).unwrap();
    let catalogue = Catalogue::new(Some(defs));
    let log = log_bytes();
    let mut decoder = StreamDecoder::new();
    decoder.push(&log);
    let mut checked = 0;
    while let Some(frame) = decoder.next_frame() {
        if frame.id != 350 {
            continue;
        }
        let copy = Packet::new(
            frame.header,
            Message::Unknown {
                id: 9350,
                payload: frame.payload.to_vec(),
            },
        )
        .to_bytes()
        .unwrap();
        let copy_frame = Frame::parse(&copy).unwrap();
        let (typed, dynamic) = (catalogue.decode(frame), catalogue.decode(copy_frame));
        assert!(matches!(typed.decoded, Decoded::Typed(_)));
        assert!(matches!(dynamic.decoded, Decoded::Dynamic(_)));
        let (mut a, mut b) = (Vec::new(), Vec::new());
        catalogue.write_json(&typed, &mut a);
        catalogue.write_json(&dynamic, &mut b);
        let (a, b): (serde_json::Value, serde_json::Value) = (
            serde_json::from_slice(&a).unwrap(),
            serde_json::from_slice(&b).unwrap(),
        );
        assert_eq!(a["fields"], b["fields"]);
        assert_eq!(b["msg"], "EstimatedStateCopy");
        checked += 1;
    }
    assert_eq!(checked, 900);
}

#[test]
fn auto_uses_the_imc_xml_of_the_log_folder() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("Data.lsf.gz");
    std::fs::copy(log_path(), &data).unwrap();
    let data = data.to_str().unwrap();
    // Without IMC.xml.gz beside it: a note, and EulerAngles stay raw.
    let plain = run(&["decode", "--imc-xml", "auto", data], b"");
    assert!(plain.status.success());
    assert!(String::from_utf8_lossy(&plain.stderr).contains("no IMC.xml"));
    let lines = json_lines(&plain.stdout);
    assert!(
        lines
            .iter()
            .filter(|l| l["id"] == 254)
            .all(|l| l["msg"].is_null())
    );

    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    std::io::Write::write_all(&mut gz, &std::fs::read(test_xml_path()).unwrap()).unwrap();
    std::fs::write(dir.path().join("IMC.xml.gz"), gz.finish().unwrap()).unwrap();
    let auto = run(&["decode", "--imc-xml", "auto", data], b"");
    assert!(auto.status.success());
    let note = String::from_utf8_lossy(&auto.stderr);
    assert!(
        note.contains("IMC.xml.gz") && note.contains("5.4.99-test"),
        "{note}"
    );
    let lines = json_lines(&auto.stdout);
    let euler: Vec<_> = lines.iter().filter(|l| l["id"] == 254).collect();
    assert_eq!(euler.len(), 4503);
    assert!(euler.iter().all(|l| l["msg"] == "EulerAngles"));
    let fix = lines.iter().find(|l| l["msg"] == "GpsFix").unwrap();
    assert!(fix["fields"]["type"].is_string(), "{fix}");
    assert!((fix["fields"]["lat"].as_f64().unwrap().to_degrees() - 41.185).abs() < 0.01);
    // And the whole log still encodes back exactly with the same definitions.
    let xml = dir.path().join("IMC.xml.gz");
    let encoded = run_ok(
        &["encode", "--imc-xml", xml.to_str().unwrap()],
        &auto.stdout,
    );
    assert!(encoded == log_bytes());
}

#[test]
fn compiled_message_with_a_nested_xml_only_message_falls_back_to_xml() {
    // PlanControl (compiled) carrying an EulerAngles (only in IMC.xml): the typed
    // decoder cannot know the nested length, the IMC.xml definitions can.
    let mut xml = std::fs::read_to_string(test_xml_path()).unwrap();
    let generated = xml_of_compiled(0, Some(559));
    let plan_control = generated
        .trim_start_matches("<messages version=\"generated\">\n")
        .trim_end_matches("</messages>\n");
    xml = xml.replace("</messages>", &format!("{plan_control}</messages>"));
    let dir = tempfile::tempdir().unwrap();
    let xml_path = dir.path().join("IMC.xml");
    std::fs::write(&xml_path, xml).unwrap();
    let xml_path = xml_path.to_str().unwrap();

    let mut p = vec![0, 0, 8, 0, 0, 0, 0, 0];
    p.extend_from_slice(&254u16.to_le_bytes());
    for v in [12.5f64, 0.1, -0.2, 1.5, 1.4] {
        p.extend_from_slice(&v.to_le_bytes());
    }
    p.extend_from_slice(&[1, 0, b'!']);
    let input = frame(559, p);

    let raw = json_lines(&run_ok(&["decode", "-q"], &input)).remove(0);
    assert!(raw["msg"].is_null());
    assert!(
        raw["decode_error"].as_str().unwrap().contains("254"),
        "{raw}"
    );

    let stdout = run_ok(&["decode", "-q", "--imc-xml", xml_path], &input);
    let line = json_lines(&stdout).remove(0);
    assert_eq!(line["msg"], "PlanControl");
    assert_eq!(line["fields"]["type"], "REQUEST");
    assert_eq!(line["fields"]["arg"]["msg"], "EulerAngles");
    assert_eq!(line["fields"]["arg"]["fields"]["time"], 12.5);
    assert_eq!(line["fields"]["info"], "!");
    assert_eq!(run_ok(&["encode", "--imc-xml", xml_path], &stdout), input);
}
