//! IMC.xml text to [`Definitions`]: a single pass over the document with
//! quick-xml, then resolution of `enum-def`/`bitfield-def` references (global
//! definitions may come after the messages that use them).
//!
//! Value syntax: a `<value id=...>` is decimal or `0x` hexadecimal, with an
//! optional sign (current IMC.xml gives signed fields negative values such as
//! `id="-1"` and unsigned ones hex such as `id="0xFFFF"`). A definition is
//! global (`<enumerations>`/`<bitfields>` under the root) or local to one
//! message (the same sections inside a `<message>`, which win over a global
//! definition of the same name for that message's fields). Every value is
//! checked against the integer type of each field that uses it; only a value
//! that does not fit is an error, and the error names the `<value>`.

// Input-facing code: no panics, indexing or unchecked arithmetic on data.
#![deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::arithmetic_side_effects
)]

use std::collections::HashMap;
use std::sync::Arc;

use quick_xml::Reader;
use quick_xml::events::{BytesStart, Event};

use super::{Definitions, FieldKind, FieldSpec, ImcType, MessageSpec, NamedValue, XmlError};

/// Which global definition table a `<def>` belongs to.
#[derive(Clone, Copy, PartialEq)]
enum Section {
    Other,
    Enumerations,
    Bitfields,
}

/// A named value and where it was read (for error messages).
#[derive(Clone)]
struct PendingValue {
    value: NamedValue,
    position: u64,
}

/// `<def>` tables of one scope (the document, or one message): abbrev to values.
#[derive(Default)]
struct DefTables {
    enums: HashMap<String, Vec<PendingValue>>,
    bitfields: HashMap<String, Vec<PendingValue>>,
}

/// A field whose kind is known only after the whole document was read.
enum PendingKind {
    Plain,
    InlineEnum(Vec<NamedValue>),
    InlineBitfield(Vec<NamedValue>),
    EnumDef(String),
    BitfieldDef(String),
}

struct PendingField {
    spec: FieldSpec,
    kind: PendingKind,
}

struct PendingMessage {
    id: u16,
    name: String,
    fields: Vec<PendingField>,
    /// Definitions local to this message.
    defs: DefTables,
}

/// Parser state: where we are in the element tree.
struct State {
    version: Option<String>,
    section: Section,
    /// Global definitions.
    defs: DefTables,
    def: Option<(String, Vec<PendingValue>)>,
    message: Option<PendingMessage>,
    field: Option<PendingField>,
    messages: Vec<PendingMessage>,
}

pub(super) fn parse(text: &str) -> Result<Definitions, XmlError> {
    let mut reader = Reader::from_str(text);
    let mut state = State {
        version: None,
        section: Section::Other,
        defs: DefTables::default(),
        def: None,
        message: None,
        field: None,
        messages: Vec::new(),
    };
    let mut saw_root = false;
    loop {
        let position = reader.buffer_position();
        let event = reader
            .read_event()
            .map_err(|source| XmlError::Syntax { position, source })?;
        match event {
            Event::Start(e) => {
                if !saw_root {
                    check_root(&e, &mut state, position)?;
                    saw_root = true;
                } else {
                    start(&e, &mut state, position)?;
                }
            }
            Event::Empty(e) => {
                if !saw_root {
                    check_root(&e, &mut state, position)?;
                    saw_root = true;
                } else {
                    start(&e, &mut state, position)?;
                    end(e.name().as_ref(), &mut state);
                }
            }
            Event::End(e) => end(e.name().as_ref(), &mut state),
            Event::Eof => break,
            _ => {}
        }
    }
    if !saw_root {
        return Err(XmlError::NotImcXml);
    }
    resolve(state)
}

fn check_root(e: &BytesStart, state: &mut State, position: u64) -> Result<(), XmlError> {
    if e.name().as_ref() != b"messages" {
        return Err(XmlError::NotImcXml);
    }
    state.version = attr(e, "messages", "version", position)?;
    Ok(())
}

fn start(e: &BytesStart, state: &mut State, position: u64) -> Result<(), XmlError> {
    match e.name().as_ref() {
        b"enumerations" => state.section = Section::Enumerations,
        b"bitfields" => state.section = Section::Bitfields,
        b"def" if state.section != Section::Other => {
            let abbrev = required(e, "def", "abbrev", position)?;
            state.def = Some((abbrev, Vec::new()));
        }
        b"message" if state.field.is_none() => {
            let id_text = required(e, "message", "id", position)?;
            let id = parse_int(&id_text)
                .and_then(|v| u16::try_from(v).ok())
                .ok_or(XmlError::BadAttribute {
                    element: "message",
                    attribute: "id",
                    value: id_text,
                    position,
                })?;
            let name = required(e, "message", "abbrev", position)?;
            state.message = Some(PendingMessage {
                id,
                name,
                fields: Vec::new(),
                defs: DefTables::default(),
            });
        }
        // Fields outside a message (the <header>/<footer> descriptions) are not payload.
        b"field" if state.message.is_some() => state.field = Some(field(e, position)?),
        b"value" => {
            if let Some(field) = state.field.as_mut() {
                match &mut field.kind {
                    PendingKind::InlineEnum(values) | PendingKind::InlineBitfield(values) => {
                        let value = named_value(e, position)?;
                        let message = state.message.as_ref().map_or("", |m| m.name.as_str());
                        check_fits(&value, &field.spec, message, "", position)?;
                        values.push(value)
                    }
                    // Values under a field that is neither Enumerated nor Bitfield
                    // (or that refers to a definition) carry no meaning for the
                    // wire format.
                    _ => {}
                }
            } else if let Some((_, values)) = state.def.as_mut() {
                let value = named_value(e, position)?;
                values.push(PendingValue { value, position });
            }
        }
        _ => {}
    }
    Ok(())
}

fn end(name: &[u8], state: &mut State) {
    match name {
        b"enumerations" | b"bitfields" => state.section = Section::Other,
        b"def" => {
            if let Some((abbrev, values)) = state.def.take() {
                // Inside a message: local to it; elsewhere: global.
                let tables = match state.message.as_mut() {
                    Some(message) => &mut message.defs,
                    None => &mut state.defs,
                };
                match state.section {
                    Section::Enumerations => {
                        tables.enums.insert(abbrev, values);
                    }
                    Section::Bitfields => {
                        tables.bitfields.insert(abbrev, values);
                    }
                    Section::Other => {}
                }
            }
        }
        b"field" => {
            if let (Some(field), Some(message)) = (state.field.take(), state.message.as_mut()) {
                message.fields.push(field);
            }
        }
        b"message" if state.field.is_none() => {
            if let Some(message) = state.message.take() {
                state.messages.push(message);
            }
        }
        _ => {}
    }
}

fn field(e: &BytesStart, position: u64) -> Result<PendingField, XmlError> {
    let name = required(e, "field", "abbrev", position)?;
    let type_text = required(e, "field", "type", position)?;
    let imc_type = ImcType::from_name(&type_text).ok_or(XmlError::BadAttribute {
        element: "field",
        attribute: "type",
        value: type_text,
        position,
    })?;
    let unit = attr(e, "field", "unit", position)?;
    let enum_def = attr(e, "field", "enum-def", position)?;
    let bitfield_def = attr(e, "field", "bitfield-def", position)?;
    let message_type = attr(e, "field", "message-type", position)?;
    let kind = if let Some(def) = enum_def {
        PendingKind::EnumDef(def)
    } else if let Some(def) = bitfield_def {
        PendingKind::BitfieldDef(def)
    } else {
        match unit.as_deref() {
            Some("Enumerated") => PendingKind::InlineEnum(Vec::new()),
            Some("Bitfield") => PendingKind::InlineBitfield(Vec::new()),
            _ => PendingKind::Plain,
        }
    };
    Ok(PendingField {
        spec: FieldSpec {
            name,
            imc_type,
            unit,
            kind: FieldKind::Plain,
            message_type,
        },
        kind,
    })
}

/// Whether `value` is representable in the integer type `imc_type`.
fn fits(imc_type: ImcType, value: i64) -> bool {
    let range = match imc_type {
        ImcType::UInt8 => 0..=i64::from(u8::MAX),
        ImcType::UInt16 => 0..=i64::from(u16::MAX),
        ImcType::UInt32 => 0..=i64::from(u32::MAX),
        ImcType::Int8 => i64::from(i8::MIN)..=i64::from(i8::MAX),
        ImcType::Int16 => i64::from(i16::MIN)..=i64::from(i16::MAX),
        ImcType::Int32 => i64::from(i32::MIN)..=i64::from(i32::MAX),
        ImcType::Int64 => i64::MIN..=i64::MAX,
        // Named values on a float, text, data or message field cannot be encoded.
        _ => return false,
    };
    range.contains(&value)
}

fn check_fits(
    value: &NamedValue,
    field: &FieldSpec,
    message: &str,
    def: &str,
    position: u64,
) -> Result<(), XmlError> {
    if fits(field.imc_type, value.value) {
        return Ok(());
    }
    Err(XmlError::ValueOutOfRange {
        abbrev: value.abbrev.clone(),
        value: value.value,
        imc_type: field.imc_type,
        message: message.to_owned(),
        field: field.name.clone(),
        def: def.to_owned(),
        position,
    })
}

fn named_value(e: &BytesStart, position: u64) -> Result<NamedValue, XmlError> {
    let id_text = required(e, "value", "id", position)?;
    let value = parse_int(&id_text).ok_or(XmlError::BadAttribute {
        element: "value",
        attribute: "id",
        value: id_text,
        position,
    })?;
    let abbrev = required(e, "value", "abbrev", position)?;
    Ok(NamedValue { value, abbrev })
}

/// A `<def>` table shared by the fields that refer to it (one allocation each).
type Shared = HashMap<String, (Arc<[NamedValue]>, Vec<u64>)>;

fn share(table: HashMap<String, Vec<PendingValue>>) -> Shared {
    table
        .into_iter()
        .map(|(abbrev, values)| {
            let positions = values.iter().map(|v| v.position).collect();
            let values: Arc<[NamedValue]> = values.into_iter().map(|v| v.value).collect();
            (abbrev, (values, positions))
        })
        .collect()
}

fn resolve(state: State) -> Result<Definitions, XmlError> {
    let enums = share(state.defs.enums);
    let bitfields = share(state.defs.bitfields);
    let mut messages = Vec::with_capacity(state.messages.len());
    for message in state.messages {
        let local_enums = share(message.defs.enums);
        let local_bitfields = share(message.defs.bitfields);
        let mut fields = Vec::with_capacity(message.fields.len());
        for PendingField { mut spec, kind } in message.fields {
            // The message's own definition first, then the global one; every
            // value must fit this field's type.
            let lookup = |local: &Shared, global: &Shared, what: &str, def: String| {
                let Some((values, positions)) = local.get(&def).or_else(|| global.get(&def)) else {
                    return Err(XmlError::UnknownDef {
                        message: message.name.clone(),
                        field: spec.name.clone(),
                        def,
                    });
                };
                let context = format!(", {what} {def}");
                for (value, &position) in values.iter().zip(positions) {
                    check_fits(value, &spec, &message.name, &context, position)?;
                }
                Ok(values.clone())
            };
            let kind = match kind {
                PendingKind::Plain => FieldKind::Plain,
                PendingKind::InlineEnum(values) => FieldKind::Enum(Arc::from(values)),
                PendingKind::InlineBitfield(values) => FieldKind::Bitfield(Arc::from(values)),
                PendingKind::EnumDef(def) => {
                    FieldKind::Enum(lookup(&local_enums, &enums, "enum-def", def)?)
                }
                PendingKind::BitfieldDef(def) => {
                    FieldKind::Bitfield(lookup(&local_bitfields, &bitfields, "bitfield-def", def)?)
                }
            };
            spec.kind = kind;
            fields.push(spec);
        }
        messages.push(MessageSpec {
            id: message.id,
            name: message.name,
            fields,
        });
    }
    Definitions::from_messages(state.version, messages)
}

/// Decimal or `0x` hexadecimal, with an optional `-` or `+` sign.
fn parse_int(text: &str) -> Option<i64> {
    let text = text.trim();
    let (negative, digits) = match text.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, text.strip_prefix('+').unwrap_or(text)),
    };
    // A second sign ("--1", "-+1") is not a number.
    if digits.starts_with(['-', '+']) {
        return None;
    }
    let magnitude = match digits
        .strip_prefix("0x")
        .or_else(|| digits.strip_prefix("0X"))
    {
        Some(hex) if !hex.starts_with(['-', '+']) => u64::from_str_radix(hex, 16).ok()?,
        Some(_) => return None,
        None => digits.parse::<u64>().ok()?,
    };
    let magnitude = i128::from(magnitude);
    let value = if negative {
        magnitude.checked_neg()?
    } else {
        magnitude
    };
    i64::try_from(value).ok()
}

fn attr(
    e: &BytesStart,
    element: &'static str,
    name: &'static str,
    position: u64,
) -> Result<Option<String>, XmlError> {
    for attribute in e.attributes() {
        let attribute = attribute.map_err(|err| XmlError::Syntax {
            position,
            source: err.into(),
        })?;
        if attribute.key.as_ref() == name.as_bytes() {
            let value = attribute
                .unescape_value()
                .map_err(|_| XmlError::BadAttribute {
                    element,
                    attribute: name,
                    value: String::from_utf8_lossy(&attribute.value).into_owned(),
                    position,
                })?;
            return Ok(Some(value.into_owned()));
        }
    }
    Ok(None)
}

fn required(
    e: &BytesStart,
    element: &'static str,
    name: &'static str,
    position: u64,
) -> Result<String, XmlError> {
    attr(e, element, name, position)?.ok_or(XmlError::MissingAttribute {
        element,
        attribute: name,
        position,
    })
}

#[cfg(test)]
mod tests {
    #![allow(
        clippy::unwrap_used,
        clippy::indexing_slicing,
        clippy::panic,
        clippy::arithmetic_side_effects
    )]
    use super::*;

    const SMALL: &str = r#"<?xml version="1.0"?>
<messages version="9.9.9">
  <header><field name="Sync" abbrev="sync" type="uint16_t"/></header>
  <message id="9001" name="Test" abbrev="TestMsg">
    <description>text</description>
    <field name="Mode" abbrev="mode" type="uint8_t" unit="Enumerated">
      <value id="0" name="Off" abbrev="OFF"/>
      <value id="0x02" name="On" abbrev="ON"/>
    </field>
    <field name="Sys" abbrev="sys" type="uint8_t" unit="Enumerated" enum-def="Kind"/>
    <field name="Mask" abbrev="mask" type="uint16_t" unit="Bitfield" bitfield-def="Bits"/>
    <field name="Arg" abbrev="arg" type="message" message-type="Maneuver"/>
  </message>
  <enumerations><def name="Kind" abbrev="Kind"><value id="3" name="C" abbrev="C"/></def></enumerations>
  <bitfields><def name="Bits" abbrev="Bits"><value id="0x8000" name="T" abbrev="TOP"/></def></bitfields>
</messages>"#;

    #[test]
    fn parses_fields_in_order_with_resolved_definitions() {
        let defs = parse(SMALL).unwrap();
        assert_eq!(defs.version(), Some("9.9.9"));
        assert_eq!(defs.len(), 1);
        let m = defs.by_id(9001).unwrap();
        assert_eq!(m.name, "TestMsg");
        let names: Vec<_> = m.fields.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["mode", "sys", "mask", "arg"]);
        let FieldKind::Enum(values) = &m.fields[0].kind else {
            panic!("mode is an enum")
        };
        assert_eq!(values[1].value, 2);
        assert_eq!(values[1].abbrev, "ON");
        let FieldKind::Enum(values) = &m.fields[1].kind else {
            panic!("sys is an enum")
        };
        assert_eq!(values[0].abbrev, "C");
        let FieldKind::Bitfield(values) = &m.fields[2].kind else {
            panic!("mask is a bitfield")
        };
        assert_eq!(values[0].value, 0x8000);
        assert_eq!(m.fields[3].imc_type, ImcType::Message);
        assert_eq!(m.fields[3].message_type.as_deref(), Some("Maneuver"));
        assert!(defs.by_name("TestMsg").is_some());
    }

    #[test]
    fn reports_unknown_definition_and_bad_type() {
        let text = SMALL.replace("enum-def=\"Kind\"", "enum-def=\"Nope\"");
        assert!(matches!(parse(&text), Err(XmlError::UnknownDef { def, .. }) if def == "Nope"));
        let text = SMALL.replace("uint16_t\" unit=\"Bitfield", "uint128_t\" unit=\"Bitfield");
        assert!(matches!(
            parse(&text),
            Err(XmlError::BadAttribute {
                attribute: "type",
                ..
            })
        ));
        assert!(matches!(parse("<foo/>"), Err(XmlError::NotImcXml)));
        assert!(matches!(parse(""), Err(XmlError::NotImcXml)));
        let text = SMALL.replace("id=\"9001\"", "id=\"70000\"");
        assert!(matches!(
            parse(&text),
            Err(XmlError::BadAttribute {
                attribute: "id",
                ..
            })
        ));
    }

    #[test]
    fn parses_signed_hex_and_decimal_ints() {
        assert_eq!(parse_int("0xFFFFFFFF"), Some(0xFFFF_FFFF));
        assert_eq!(parse_int(" 12 "), Some(12));
        assert_eq!(parse_int("-1"), Some(-1));
        assert_eq!(parse_int("+7"), Some(7));
        assert_eq!(parse_int("-0x80"), Some(-128));
        assert_eq!(parse_int("-9223372036854775808"), Some(i64::MIN));
        assert_eq!(parse_int("9223372036854775808"), None);
        for bad in [
            "x", "", "-", "--1", "-+1", "0x", "0x-1", "1.5", "1e3", "0xG",
        ] {
            assert_eq!(parse_int(bad), None, "{bad:?}");
        }
    }

    #[test]
    fn values_must_fit_the_type_of_each_field_using_them() {
        assert!(fits(ImcType::Int8, -128) && !fits(ImcType::Int8, 128));
        assert!(fits(ImcType::UInt32, 0xFFFF_FFFF) && !fits(ImcType::UInt32, -1));
        assert!(!fits(ImcType::Fp32, 0));
        // The global Kind (value 3) used by an int8 field fits; made -1 it still
        // fits int8 but not the uint8 `sys` field: the error names the value.
        let text = SMALL.replace(
            "<value id=\"3\" name=\"C\" abbrev=\"C\"/>",
            "<value id=\"-1\" name=\"C\" abbrev=\"C\"/>",
        );
        let err = parse(&text).unwrap_err();
        let message = err.to_string();
        assert!(
            matches!(&err, XmlError::ValueOutOfRange { abbrev, value: -1, .. } if abbrev == "C"),
            "{message}"
        );
        assert!(
            message.contains("enum-def Kind") && message.contains("field sys"),
            "{message}"
        );
        let text = text.replace(
            "abbrev=\"sys\" type=\"uint8_t\"",
            "abbrev=\"sys\" type=\"int8_t\"",
        );
        assert!(parse(&text).is_ok());
    }

    #[test]
    fn message_local_definitions_win_over_global_ones() {
        let text = SMALL.replace(
            "<description>text</description>",
            "<enumerations><def name=\"Kind\" abbrev=\"Kind\">\
             <value id=\"9\" name=\"L\" abbrev=\"LOCAL\"/></def></enumerations>",
        );
        let defs = parse(&text).unwrap();
        let m = defs.by_id(9001).unwrap();
        let FieldKind::Enum(values) = &m.fields[1].kind else {
            panic!("sys is an enum")
        };
        assert_eq!(values.len(), 1);
        assert_eq!((values[0].value, values[0].abbrev.as_str()), (9, "LOCAL"));
        // The local def is not a field: the message still has four.
        assert_eq!(m.fields.len(), 4);
    }
}
