//! IMC.xml loading: the project's own test definitions, plain and gzip-compressed.
#![allow(clippy::unwrap_used)]

use std::io::Write;

use imc_ros2::imc::xml::{Definitions, FieldKind};

const TEST_XML: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/test-imc.xml");

#[test]
fn test_xml_defines_every_type_and_real_shaped_messages() {
    let defs = Definitions::load(TEST_XML).unwrap();
    assert_eq!(defs.version(), Some("5.4.99-test"));
    let every = defs.by_name("TestEveryType").unwrap();
    assert_eq!(every.id, 9001);
    let mut types: Vec<_> = every.fields.iter().map(|f| f.imc_type.name()).collect();
    types.sort_unstable();
    types.dedup();
    assert_eq!(types.len(), 13, "every IMC type once: {types:?}");
    let euler = defs.by_id(254).unwrap();
    assert_eq!(euler.name, "EulerAngles");
    assert_eq!(euler.fields.len(), 5);
    let named = defs.by_id(9003).unwrap();
    let FieldKind::Enum(colours) = &named.fields[1].kind else {
        panic!("colour is an enum-def reference");
    };
    assert_eq!(colours.iter().map(|v| v.value).max(), Some(7));
    let FieldKind::Bitfield(options) = &named.fields[3].kind else {
        panic!("options is a bitfield-def reference");
    };
    assert_eq!(options.len(), 3);
    // The <header> fields are not a message.
    assert!(defs.by_name("sync").is_none());
    assert_eq!(defs.len(), 5);
}

#[test]
fn gzip_is_detected_by_content_not_name() {
    let text = std::fs::read(TEST_XML).unwrap();
    let dir = tempfile::tempdir().unwrap();
    // A gzip stream under a name without .gz.
    let path = dir.path().join("IMC.xml");
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    gz.write_all(&text).unwrap();
    std::fs::write(&path, gz.finish().unwrap()).unwrap();
    let defs = Definitions::load(&path).unwrap();
    assert!(defs.by_id(9001).is_some());
}

#[test]
fn garbage_is_an_error() {
    assert!(Definitions::from_reader(&b"\x1f\x8bnot gzip"[..]).is_err());
    assert!(Definitions::from_reader(&b"<messages><message id='x'/></messages>"[..]).is_err());
    assert!(Definitions::from_reader(&[0xffu8, 0xfe][..]).is_err());
}
