//! Every value syntax of a current IMC.xml (negative ids on signed fields, hex
//! and decimal, inline / global / message-local enumerations and bitfields),
//! what does not fit a field's type is refused with the `<value>` named, and
//! `imc_tool decode` of a DUNE log folder uses the folder's IMC.xml by default.
#![allow(clippy::unwrap_used)]

mod tool_support;

use std::path::{Path, PathBuf};

use imc_ros2::imc::xml::{Definitions, FieldKind, XmlError};
use tool_support::*;

fn forms_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/imc-value-forms.xml")
}

fn forms_text() -> String {
    std::fs::read_to_string(forms_path()).unwrap()
}

/// The (value, abbrev) pairs of a named-value field.
fn named(defs: &Definitions, message: &str, field: &str) -> Vec<(i64, String)> {
    let spec = defs.by_name(message).unwrap();
    let field = spec.fields.iter().find(|f| f.name == field).unwrap();
    let values = match &field.kind {
        FieldKind::Enum(v) | FieldKind::Bitfield(v) => v,
        FieldKind::Plain => panic!("{field:?} has no named values"),
    };
    values.iter().map(|v| (v.value, v.abbrev.clone())).collect()
}

fn pairs(list: &[(i64, &str)]) -> Vec<(i64, String)> {
    list.iter().map(|&(v, a)| (v, a.to_owned())).collect()
}

#[test]
fn every_value_form_loads_with_its_value() {
    let defs = Definitions::load(forms_path()).unwrap();
    let m = "TestValueForms";
    assert_eq!(
        named(&defs, m, "status"),
        pairs(&[(-1, "UNKNOWN"), (0, "OK"), (127, "MAX"), (-128, "MIN")])
    );
    assert_eq!(
        named(&defs, m, "code"),
        pairs(&[(0, "NONE"), (0xFFFF, "ANY")])
    );
    assert_eq!(
        named(&defs, m, "level"),
        pairs(&[
            (-32768, "LOWEST"),
            (-1, "BELOW"),
            (0, "ZERO"),
            (16, "SIXTEEN")
        ])
    );
    assert_eq!(
        named(&defs, m, "mask"),
        pairs(&[(1, "FIRST"), (0x8000_0000, "TOP")])
    );
    // The message's own TestShadowed wins over the global one ...
    assert_eq!(
        named(&defs, m, "shadowed"),
        pairs(&[(0, "LOCAL_ZERO"), (200, "LOCAL_BIG")])
    );
    // ... which other messages still get.
    assert_eq!(
        named(&defs, "TestGlobalShadowed", "shadowed"),
        pairs(&[(1, "GLOBAL")])
    );
    assert_eq!(
        named(&defs, m, "local_bits"),
        pairs(&[(1, "X"), (0x80, "Y")])
    );
    assert_eq!(
        named(&defs, m, "big"),
        pairs(&[(i64::MIN, "MIN"), (i64::MAX, "MAX")])
    );
    assert_eq!(
        named(&defs, m, "small"),
        pairs(&[(-16, "MINUS_SIXTEEN"), (5, "FIVE")])
    );
    // A <value> under a plain number field means nothing and is not read.
    let scale = defs.by_name(m).unwrap().fields.last().unwrap();
    assert_eq!(
        (scale.name.as_str(), &scale.kind),
        ("scale", &FieldKind::Plain)
    );
    // The message-local <def>s are not fields.
    assert_eq!(defs.by_name(m).unwrap().fields.len(), 9);
}

/// Loads `text` and expects a value refused, naming it and its field.
fn refused(text: &str, abbrev: &str, field: &str) -> String {
    let err = Definitions::from_xml_str(text).unwrap_err();
    let message = err.to_string();
    assert!(
        matches!(&err, XmlError::ValueOutOfRange { abbrev: a, field: f, .. }
            if a == abbrev && f == field),
        "{message}"
    );
    assert!(
        message.contains(&format!("<value abbrev=\"{abbrev}\">")) && message.contains("near byte"),
        "{message}"
    );
    message
}

#[test]
fn what_does_not_fit_the_field_type_is_refused_naming_the_value() {
    let text = forms_text();
    // 0xFFFF on an int16 field.
    let m = refused(
        &text.replace(
            "abbrev=\"code\" type=\"uint16_t\"",
            "abbrev=\"code\" type=\"int16_t\"",
        ),
        "ANY",
        "code",
    );
    assert!(m.contains("65535") && m.contains("int16_t"), "{m}");
    // A negative id on an unsigned field.
    refused(
        &text.replace(
            "<value id=\"0\" name=\"None\"",
            "<value id=\"-1\" name=\"None\"",
        ),
        "NONE",
        "code",
    );
    // 128 on int8.
    refused(&text.replace("id=\"0x7F\"", "id=\"0x80\""), "MAX", "status");
    // A global definition used by a field too narrow for one of its values.
    let m = refused(
        &text.replace(
            "abbrev=\"level\" type=\"int16_t\"",
            "abbrev=\"level\" type=\"int8_t\"",
        ),
        "LOWEST",
        "level",
    );
    assert!(m.contains("enum-def TestLevel"), "{m}");
    // A bitfield mask beyond uint8 in a message-local definition.
    let m = refused(
        &text.replace("id=\"0x80\" name=\"Y\"", "id=\"0x100\" name=\"Y\""),
        "Y",
        "local_bits",
    );
    assert!(m.contains("bitfield-def TestLocalBits"), "{m}");
    // Named values on a float field.
    refused(
        &text.replace(
            "abbrev=\"small\" type=\"int32_t\"",
            "abbrev=\"small\" type=\"fp32_t\"",
        ),
        "MINUS_SIXTEEN",
        "small",
    );
    // Not a number at all: the attribute is named.
    for bad in ["1.5", "--1", "0x", "one"] {
        let err = Definitions::from_xml_str(&text.replace("id=\"+5\"", &format!("id=\"{bad}\"")))
            .unwrap_err();
        assert!(
            matches!(&err, XmlError::BadAttribute { element: "value", attribute: "id", value, .. }
                if value == bad),
            "{bad}: {err}"
        );
    }
}

/// One TestValueForms packet, as JSON with value names.
const FORMS_JSON: &str = r#"{"timestamp": 1700000000.5, "src": 16385, "src_ent": 3, "dst": 65535, "dst_ent": 255, "id": 9101, "msg": "TestValueForms", "fields": {"status": "UNKNOWN", "code": "ANY", "level": "LOWEST", "mask": "FIRST|TOP", "shadowed": "LOCAL_BIG", "local_bits": "X|Y", "big": "MIN", "small": "MINUS_SIXTEEN", "scale": 1.5}}"#;

fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    std::io::Write::write_all(&mut gz, bytes).unwrap();
    gz.finish().unwrap()
}

#[test]
fn named_values_encode_to_the_right_bytes() {
    let xml = forms_path();
    let frame = run_ok(
        &["encode", "--imc-xml", xml.to_str().unwrap()],
        FORMS_JSON.as_bytes(),
    );
    let payload = &frame[20..frame.len() - 2];
    let mut expected = vec![0xFF]; // status -1
    expected.extend_from_slice(&0xFFFFu16.to_le_bytes());
    expected.extend_from_slice(&(-32768i16).to_le_bytes());
    expected.extend_from_slice(&0x8000_0001u32.to_le_bytes());
    expected.push(200);
    expected.push(0x81);
    expected.extend_from_slice(&i64::MIN.to_le_bytes());
    expected.extend_from_slice(&(-16i32).to_le_bytes());
    expected.extend_from_slice(&1.5f32.to_le_bytes());
    assert_eq!(payload, expected.as_slice());
}

#[test]
fn a_log_folder_is_decoded_with_its_own_imc_xml_by_default() {
    let xml = forms_path();
    let frame = run_ok(
        &["encode", "--imc-xml", xml.to_str().unwrap()],
        FORMS_JSON.as_bytes(),
    );
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("Data.lsf.gz");
    std::fs::write(&data, gzip(&frame)).unwrap();
    let data = data.to_str().unwrap();
    let folder = dir.path().to_str().unwrap();

    // Without IMC.xml in the folder: the packet has no definition, no note.
    let out = run(&["decode", data], b"");
    assert!(out.status.success());
    assert!(json_lines(&out.stdout)[0]["msg"].is_null());
    assert!(!String::from_utf8_lossy(&out.stderr).contains("using"));

    std::fs::write(dir.path().join("IMC.xml.gz"), gzip(forms_text().as_bytes())).unwrap();
    for input in [data, folder] {
        let out = run(&["decode", input], b"");
        assert!(out.status.success(), "{input}");
        let note = String::from_utf8_lossy(&out.stderr);
        assert!(
            note.contains("using") && note.contains("IMC.xml.gz") && note.contains("5.4.99-forms"),
            "{input}: {note}"
        );
        let line = &json_lines(&out.stdout)[0];
        assert_eq!(line["msg"], "TestValueForms", "{input}");
        let fields = &line["fields"];
        assert_eq!(fields["status"], "UNKNOWN");
        assert_eq!(fields["code"], "ANY");
        assert_eq!(fields["level"], "LOWEST");
        assert_eq!(fields["shadowed"], "LOCAL_BIG");
        assert_eq!(fields["big"], "MIN");
        assert_eq!(fields["small"], "MINUS_SIXTEEN");
        assert_eq!(fields["mask"], 0x8000_0001u32);
    }
    // --imc-xml overrides: another file (without 9101), or none.
    let other = test_xml_path();
    for choice in [other.to_str().unwrap(), "none"] {
        let out = run(&["decode", "--imc-xml", choice, folder], b"");
        assert!(out.status.success(), "{choice}");
        assert!(json_lines(&out.stdout)[0]["msg"].is_null(), "{choice}");
    }
    // A broken IMC.xml beside the log does not make the log unreadable by default
    // (said on stderr), but an explicit `auto` fails.
    std::fs::write(dir.path().join("IMC.xml.gz"), gzip(b"<messages><message/>")).unwrap();
    let out = run(&["decode", data], b"");
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("not using"));
    assert_eq!(json_lines(&out.stdout).len(), 1);
    assert!(
        !run(&["decode", "--imc-xml", "auto", data], b"")
            .status
            .success()
    );
    // A folder without a log is a clear error.
    let empty = tempfile::tempdir().unwrap();
    let out = run(&["decode", empty.path().to_str().unwrap()], b"");
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a DUNE log folder"));
}
