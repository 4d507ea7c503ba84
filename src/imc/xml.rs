//! Run-time IMC message definitions read from an `IMC.xml` (DUNE writes the
//! definitions it was built with as `IMC.xml.gz` into every log folder).
//!
//! The project does not ship IMC.xml; this module only parses one given at run
//! time. [`Definitions`] holds the messages it describes in wire order, with
//! enumerations and bitfields resolved (inline `<value>` lists as well as
//! global `enum-def`/`bitfield-def` references). In IMC.xml the wire name of a
//! field is its `abbrev` attribute and the name of a message is its `abbrev`;
//! those are the names used here and in JSON.

// Input-facing code: no panics, indexing or unchecked arithmetic on data.
#![deny(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::arithmetic_side_effects
)]

mod codec;
mod parse;

pub use codec::DynCodecError;

use std::collections::HashMap;
use std::io::Read;
use std::path::Path;
use std::sync::Arc;

pub use crate::imc::registry::ImcType;
use crate::imc::registry::{self, FieldDefKind};

/// Largest IMC.xml accepted (uncompressed), so a hostile file cannot exhaust memory.
/// The full IMC 5.4 definition is well below 2 MiB.
pub const MAX_XML_BYTES: u64 = 32 * 1024 * 1024;

/// Errors while reading an IMC.xml.
#[derive(Debug, thiserror::Error)]
pub enum XmlError {
    /// The file could not be read (or decompressed).
    #[error("cannot read IMC.xml: {0}")]
    Io(#[from] std::io::Error),
    /// The file is larger than [`MAX_XML_BYTES`].
    #[error("IMC.xml larger than {MAX_XML_BYTES} bytes")]
    TooLarge,
    /// The file is not UTF-8 text.
    #[error("IMC.xml is not valid UTF-8")]
    NotUtf8,
    /// The XML itself is malformed.
    #[error("malformed XML at byte {position}: {source}")]
    Syntax {
        /// Byte offset in the (uncompressed) document.
        position: u64,
        /// What quick-xml reported.
        source: quick_xml::Error,
    },
    /// An element lacks an attribute the format requires.
    #[error("<{element}> near byte {position} lacks attribute `{attribute}`")]
    MissingAttribute {
        /// Element name.
        element: &'static str,
        /// Attribute name.
        attribute: &'static str,
        /// Byte offset of the element.
        position: u64,
    },
    /// An attribute value could not be interpreted.
    #[error("<{element}> near byte {position}: bad `{attribute}` value {value:?}")]
    BadAttribute {
        /// Element name.
        element: &'static str,
        /// Attribute name.
        attribute: &'static str,
        /// The offending value.
        value: String,
        /// Byte offset of the element.
        position: u64,
    },
    /// A field refers to an `enum-def`/`bitfield-def` that is not defined.
    #[error("message {message}, field {field}: unknown definition `{def}`")]
    UnknownDef {
        /// Message name.
        message: String,
        /// Field name.
        field: String,
        /// The missing definition's abbrev.
        def: String,
    },
    /// Two messages share an id or a name.
    #[error("duplicate message {what} `{value}`")]
    Duplicate {
        /// "id" or "name".
        what: &'static str,
        /// The duplicated value.
        value: String,
    },
    /// A `<value>` whose id does not fit the integer type of the field using it
    /// (a negative id on an unsigned field, 300 on a `uint8_t`, any value on a
    /// non-integer field).
    #[error(
        "<value abbrev={abbrev:?}> near byte {position}: id {value} does not fit \
         {imc_type} (message {message}, field {field}{def})"
    )]
    ValueOutOfRange {
        /// The value's abbrev.
        abbrev: String,
        /// The value, as parsed.
        value: i64,
        /// The type of the field using it.
        imc_type: ImcType,
        /// Message name.
        message: String,
        /// Field name.
        field: String,
        /// `, enum-def X` / `, bitfield-def X` when the value comes from a definition.
        def: String,
        /// Byte offset of the `<value>` element.
        position: u64,
    },
    /// The root element is not `<messages>`.
    #[error("not an IMC.xml: root element is not <messages>")]
    NotImcXml,
}

/// One named value of an enumeration or one bit (mask) of a bitfield.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NamedValue {
    /// Numeric value (enumerations; negative ones occur on signed fields, e.g.
    /// `-1` for "unknown") or mask (bitfields). `i64` holds every IMC integer
    /// type (the widest are `uint32_t` and `int64_t`).
    pub value: i64,
    /// Short name (`abbrev`), the name used in JSON, e.g. `BOOT`.
    pub abbrev: String,
}

/// How the integer value of a field is to be read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FieldKind {
    /// A plain number, text, blob or message.
    Plain,
    /// `unit="Enumerated"`: one of the named values.
    Enum(Arc<[NamedValue]>),
    /// `unit="Bitfield"`: an OR of the named masks.
    Bitfield(Arc<[NamedValue]>),
}

/// One field of a message, in wire order.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldSpec {
    /// Wire name (`abbrev`), e.g. `plan_id`.
    pub name: String,
    /// Wire type.
    pub imc_type: ImcType,
    /// `unit` attribute, if any (`rad`, `Enumerated`, `TupleList`, ...).
    pub unit: Option<String>,
    /// Enumeration/bitfield values.
    pub kind: FieldKind,
    /// For `message`/`message-list`: the `message-type` restriction, if any.
    pub message_type: Option<String>,
}

/// One message definition.
#[derive(Debug, Clone, PartialEq)]
pub struct MessageSpec {
    /// IMC message id.
    pub id: u16,
    /// Message name (`abbrev`), e.g. `EstimatedState`.
    pub name: String,
    /// Fields in wire order.
    pub fields: Vec<FieldSpec>,
}

/// All message definitions of one IMC.xml, looked up by id or by name.
#[derive(Debug, Clone, Default)]
pub struct Definitions {
    version: Option<String>,
    messages: Vec<MessageSpec>,
    by_id: HashMap<u16, usize>,
    by_name: HashMap<String, usize>,
}

impl Definitions {
    /// Builds a catalogue from message definitions (fails on a duplicated id or name).
    pub fn from_messages(
        version: Option<String>,
        messages: Vec<MessageSpec>,
    ) -> Result<Self, XmlError> {
        let mut by_id = HashMap::with_capacity(messages.len());
        let mut by_name = HashMap::with_capacity(messages.len());
        for (index, message) in messages.iter().enumerate() {
            if by_id.insert(message.id, index).is_some() {
                return Err(XmlError::Duplicate {
                    what: "id",
                    value: message.id.to_string(),
                });
            }
            if by_name.insert(message.name.clone(), index).is_some() {
                return Err(XmlError::Duplicate {
                    what: "name",
                    value: message.name.clone(),
                });
            }
        }
        Ok(Self {
            version,
            messages,
            by_id,
            by_name,
        })
    }

    /// The definitions compiled into this crate ([`crate::imc::registry`]), in the
    /// same form, so that typed and run-time definitions share one JSON path.
    pub fn compiled() -> Self {
        let messages = registry::definitions()
            .iter()
            .map(|def| MessageSpec {
                id: def.id,
                name: def.name.to_owned(),
                fields: def
                    .fields
                    .iter()
                    .map(|f| FieldSpec {
                        name: f.name.to_owned(),
                        imc_type: f.imc_type,
                        unit: f.unit.map(str::to_owned),
                        kind: match f.kind {
                            FieldDefKind::Plain => FieldKind::Plain,
                            FieldDefKind::Enum(values) => FieldKind::Enum(named(values)),
                            FieldDefKind::Bitfield(values) => FieldKind::Bitfield(named(values)),
                        },
                        message_type: f.message_type.map(str::to_owned),
                    })
                    .collect(),
            })
            .collect();
        // Compiled ids and names are unique (one enum variant each); should that ever
        // break, an empty catalogue is a visible failure rather than a panic.
        Self::from_messages(None, messages).unwrap_or_default()
    }

    /// Parses IMC.xml text.
    pub fn from_xml_str(text: &str) -> Result<Self, XmlError> {
        parse::parse(text)
    }

    /// Reads an IMC.xml from a reader, gzip-compressed or not (detected by the
    /// gzip magic bytes), at most [`MAX_XML_BYTES`] after decompression.
    pub fn from_reader(reader: impl Read) -> Result<Self, XmlError> {
        let reader = crate::imc::lsf::decompressing_reader(reader)?;
        let mut bytes = Vec::new();
        reader.take(MAX_XML_BYTES + 1).read_to_end(&mut bytes)?;
        if bytes.len() as u64 > MAX_XML_BYTES {
            return Err(XmlError::TooLarge);
        }
        let text = String::from_utf8(bytes).map_err(|_| XmlError::NotUtf8)?;
        Self::from_xml_str(&text)
    }

    /// Reads an `IMC.xml` or `IMC.xml.gz` file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, XmlError> {
        Self::from_reader(std::fs::File::open(path)?)
    }

    /// The `version` attribute of the root element, if present.
    pub fn version(&self) -> Option<&str> {
        self.version.as_deref()
    }

    /// The definition of message `id`.
    pub fn by_id(&self, id: u16) -> Option<&MessageSpec> {
        self.by_id.get(&id).and_then(|&i| self.messages.get(i))
    }

    /// The definition of the message called `name` (its abbrev, e.g. `Goto`).
    pub fn by_name(&self, name: &str) -> Option<&MessageSpec> {
        self.by_name.get(name).and_then(|&i| self.messages.get(i))
    }

    /// All definitions, in document order.
    pub fn messages(&self) -> &[MessageSpec] {
        &self.messages
    }

    /// Number of message definitions.
    pub fn len(&self) -> usize {
        self.messages.len()
    }

    /// True when no message is defined.
    pub fn is_empty(&self) -> bool {
        self.messages.is_empty()
    }
}

fn named(values: &[(u64, &str)]) -> Arc<[NamedValue]> {
    // Compiled values are masks/ids of at most 32 bits, so none is dropped.
    values
        .iter()
        .filter_map(|&(value, abbrev)| {
            Some(NamedValue {
                value: i64::try_from(value).ok()?,
                abbrev: abbrev.to_owned(),
            })
        })
        .collect()
}
