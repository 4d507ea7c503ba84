//! ros2msg message definitions: parsing `.msg` text (and the concatenated
//! form rosbag2 stores as an MCAP schema) into field lists.
//!
//! Only what is on the wire matters here: constants are parsed and skipped,
//! default values are ignored, comments are dropped.

use std::collections::BTreeMap;

use super::BagError;

/// Separator rosbag2 puts between a type and each dependency in a schema.
pub const DEPENDENCY_SEPARATOR: &str =
    "================================================================================";

/// Deepest nesting of message types accepted (bounds recursion on input).
pub const MAX_NESTING: usize = 32;

/// A primitive ROS 2 field type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Primitive {
    /// `bool`
    Bool,
    /// `byte` (an octet)
    Byte,
    /// `char` (an octet)
    Char,
    /// `int8`
    Int8,
    /// `uint8`
    Uint8,
    /// `int16`
    Int16,
    /// `uint16`
    Uint16,
    /// `int32`
    Int32,
    /// `uint32`
    Uint32,
    /// `int64`
    Int64,
    /// `uint64`
    Uint64,
    /// `float32`
    Float32,
    /// `float64`
    Float64,
    /// `string` (bounded or not)
    String,
    /// `wstring` (UTF-16 code units)
    WString,
}

impl Primitive {
    /// The primitive named `name` (without any `<=N` bound), if it is one.
    pub fn from_name(name: &str) -> Option<Primitive> {
        Some(match name {
            "bool" => Primitive::Bool,
            "byte" => Primitive::Byte,
            "char" => Primitive::Char,
            "int8" => Primitive::Int8,
            "uint8" => Primitive::Uint8,
            "int16" => Primitive::Int16,
            "uint16" => Primitive::Uint16,
            "int32" => Primitive::Int32,
            "uint32" => Primitive::Uint32,
            "int64" => Primitive::Int64,
            "uint64" => Primitive::Uint64,
            "float32" => Primitive::Float32,
            "float64" => Primitive::Float64,
            "string" => Primitive::String,
            "wstring" => Primitive::WString,
            _ => return None,
        })
    }

    /// Size and CDR alignment in bytes of a fixed-size primitive (strings: 4,
    /// their length prefix).
    pub fn size(self) -> usize {
        match self {
            Primitive::Bool
            | Primitive::Byte
            | Primitive::Char
            | Primitive::Int8
            | Primitive::Uint8 => 1,
            Primitive::Int16 | Primitive::Uint16 => 2,
            Primitive::Int32
            | Primitive::Uint32
            | Primitive::Float32
            | Primitive::String
            | Primitive::WString => 4,
            Primitive::Int64 | Primitive::Uint64 | Primitive::Float64 => 8,
        }
    }
}

/// The element type of a field.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BaseType {
    /// A primitive.
    Primitive(Primitive),
    /// A nested message, by full name `pkg/msg/Type`.
    Message(String),
}

/// Whether a field is a single value, a fixed array or a sequence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arity {
    /// One value.
    Single,
    /// `T[N]`: exactly N values, no length prefix on the wire.
    Fixed(usize),
    /// `T[]` or `T[<=N]`: a u32 count, then the values.
    Sequence,
}

/// One field of a message, in wire order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SchemaField {
    /// Field name.
    pub name: String,
    /// Element type.
    pub base: BaseType,
    /// Single value, array or sequence.
    pub arity: Arity,
}

/// A message type and every type it depends on, parsed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MessageSchema {
    /// Full name of the top-level type, `pkg/msg/Type`.
    pub root: String,
    /// Fields of every known type, by full name.
    pub types: BTreeMap<String, Vec<SchemaField>>,
}

impl MessageSchema {
    /// Fields of `type_name`, or an error naming the missing type.
    pub fn fields(&self, type_name: &str) -> Result<&[SchemaField], BagError> {
        self.types
            .get(type_name)
            .map(Vec::as_slice)
            .ok_or_else(|| BagError::UnknownType(type_name.to_string()))
    }
}

/// Normalises `pkg/Type` or `pkg/msg/Type` to `pkg/msg/Type`.
pub fn full_type_name(name: &str) -> Result<String, BagError> {
    let parts: Vec<&str> = name.split('/').collect();
    let ok_part =
        |p: &str| !p.is_empty() && p.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    match parts.as_slice() {
        [pkg, ty] if ok_part(pkg) && ok_part(ty) => Ok(format!("{pkg}/msg/{ty}")),
        [pkg, "msg", ty] if ok_part(pkg) && ok_part(ty) => Ok(format!("{pkg}/msg/{ty}")),
        _ => Err(BagError::BadTypeName(name.to_string())),
    }
}

/// Package of a full type name `pkg/msg/Type`.
fn package_of(full: &str) -> &str {
    full.split('/').next().unwrap_or("")
}

/// Parses the text of one `.msg` file belonging to type `full_name`
/// (`pkg/msg/Type`): fields in order, constants skipped.
pub fn parse_msg(full_name: &str, text: &str) -> Result<Vec<SchemaField>, BagError> {
    let package = package_of(full_name);
    let mut fields = Vec::new();
    for (index, raw_line) in text.lines().enumerate() {
        let bad = |why: &str| BagError::BadDefinition {
            type_name: full_name.to_string(),
            line: index + 1,
            reason: why.to_string(),
        };
        let line = raw_line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let mut tokens = line.splitn(2, char::is_whitespace);
        let type_token = tokens.next().unwrap_or("");
        let rest = tokens.next().unwrap_or("").trim();
        if rest.is_empty() {
            return Err(bad("a field needs a type and a name"));
        }
        // `TYPE NAME=VALUE` (or `NAME = VALUE`) is a constant: not on the wire.
        let name = rest.split(char::is_whitespace).next().unwrap_or("");
        if name.contains('=') || rest.contains('=') {
            continue;
        }
        if !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(bad("invalid field name"));
        }
        let (base, arity) = parse_type(type_token, package).map_err(|why| bad(&why))?;
        fields.push(SchemaField {
            name: name.to_string(),
            base,
            arity,
        });
    }
    Ok(fields)
}

/// Parses a field type such as `float64[36]`, `string<=8`, `Pose[]` or
/// `std_msgs/Header`, resolving relative names in `package`.
fn parse_type(token: &str, package: &str) -> Result<(BaseType, Arity), String> {
    let (element, arity) = match token.find('[') {
        None => (token, Arity::Single),
        Some(open) => {
            let inner = token
                .get(open + 1..)
                .and_then(|s| s.strip_suffix(']'))
                .ok_or_else(|| format!("bad array type {token:?}"))?;
            let element = token.get(..open).unwrap_or("");
            let arity = if inner.is_empty() || inner.starts_with("<=") {
                Arity::Sequence
            } else {
                let n: usize = inner
                    .parse()
                    .map_err(|_| format!("bad array size in {token:?}"))?;
                Arity::Fixed(n)
            };
            (element, arity)
        }
    };
    // Bounded strings `string<=N`: the bound is not on the wire.
    let element = element.split("<=").next().unwrap_or("");
    if let Some(p) = Primitive::from_name(element) {
        return Ok((BaseType::Primitive(p), arity));
    }
    let full = if element.contains('/') {
        full_type_name(element).map_err(|e| e.to_string())?
    } else {
        full_type_name(&format!("{package}/{element}")).map_err(|e| e.to_string())?
    };
    Ok((BaseType::Message(full), arity))
}

/// Parses a schema as rosbag2 stores it: the root type's text, then for each
/// dependency a separator line, `MSG: pkg/Type` and its text.
pub fn parse_schema(root: &str, text: &str) -> Result<MessageSchema, BagError> {
    let root = full_type_name(root)?;
    let mut types = BTreeMap::new();
    let mut current = root.clone();
    let mut body = String::new();
    let mut flush = |name: &str, body: &mut String| -> Result<(), BagError> {
        let fields = parse_msg(name, body)?;
        types.insert(name.to_string(), fields);
        body.clear();
        Ok(())
    };
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        let trimmed = line.trim();
        if trimmed.len() >= 3 && trimmed.chars().all(|c| c == '=') {
            flush(&current, &mut body)?;
            // Skip blank lines up to the `MSG:` line.
            let mut name_line = None;
            for next in lines.by_ref() {
                if !next.trim().is_empty() {
                    name_line = Some(next.trim());
                    break;
                }
            }
            let name = name_line
                .and_then(|l| l.strip_prefix("MSG:"))
                .map(str::trim)
                .ok_or_else(|| BagError::BadDefinition {
                    type_name: root.clone(),
                    line: 0,
                    reason: "separator not followed by `MSG: pkg/Type`".to_string(),
                })?;
            current = full_type_name(name)?;
            continue;
        }
        body.push_str(line);
        body.push('\n');
    }
    flush(&current, &mut body)?;
    let schema = MessageSchema { root, types };
    check_complete(&schema)?;
    Ok(schema)
}

/// Every referenced message type is defined, and nesting is bounded (no cycles).
fn check_complete(schema: &MessageSchema) -> Result<(), BagError> {
    fn visit(schema: &MessageSchema, name: &str, depth: usize) -> Result<(), BagError> {
        if depth > MAX_NESTING {
            return Err(BagError::TooDeep(name.to_string()));
        }
        for field in schema.fields(name)? {
            if let BaseType::Message(inner) = &field.base {
                visit(schema, inner, depth + 1)?;
            }
        }
        Ok(())
    }
    visit(schema, &schema.root, 0)
}

/// Message types referenced by the fields of a `.msg` text, in order of
/// first use.
pub fn dependencies(full_name: &str, text: &str) -> Result<Vec<String>, BagError> {
    let mut out: Vec<String> = Vec::new();
    for field in parse_msg(full_name, text)? {
        if let BaseType::Message(name) = field.base
            && !out.contains(&name)
        {
            out.push(name);
        }
    }
    Ok(out)
}

/// Constants of a `.msg` text: `(name, value text)` in order, e.g.
/// `("STRATEGY_CS1", "1")`.
pub fn parse_constants(text: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for raw_line in text.lines() {
        let line = raw_line.split('#').next().unwrap_or("").trim();
        let mut tokens = line.splitn(2, char::is_whitespace);
        let (Some(_ty), Some(rest)) = (tokens.next(), tokens.next()) else {
            continue;
        };
        if let Some((name, value)) = rest.split_once('=') {
            out.push((name.trim().to_string(), value.trim().to_string()));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn parses_fields_constants_arrays_and_relative_names() {
        let text = "uint8 A=1\nuint8 B = 2 # c\nstd_msgs/Header header\nNavSatStatus status # x\nfloat64[9] cov\nstring<=5[<=3] names\nint32[] v\nfloat64 w 1\n";
        let f = parse_msg("sensor_msgs/msg/NavSatFix", text).unwrap();
        assert_eq!(f.len(), 6);
        assert_eq!(f[0].base, BaseType::Message("std_msgs/msg/Header".into()));
        assert_eq!(
            f[1].base,
            BaseType::Message("sensor_msgs/msg/NavSatStatus".into())
        );
        assert_eq!(f[2].arity, Arity::Fixed(9));
        assert_eq!(f[3].base, BaseType::Primitive(Primitive::String));
        assert_eq!(f[3].arity, Arity::Sequence);
        assert_eq!(f[4].arity, Arity::Sequence);
        assert_eq!(f[5].name, "w");
    }

    #[test]
    fn rejects_bad_lines_and_missing_types() {
        assert!(parse_msg("a/msg/B", "float64\n").is_err());
        assert!(parse_msg("a/msg/B", "float64[x] y\n").is_err());
        assert!(parse_schema("a/msg/B", "c/D d\n").is_err());
        assert!(full_type_name("nope").is_err());
        assert!(full_type_name("a/srv/B").is_err());
    }

    #[test]
    fn constants_are_listed() {
        let c = parse_constants("uint8 A=1 # x\nint8 B = -2\nuint8 a\n");
        assert_eq!(c, [("A".into(), "1".into()), ("B".into(), "-2".into())]);
    }

    #[test]
    fn rejects_recursive_types() {
        let text = format!("a/B b\n{DEPENDENCY_SEPARATOR}\nMSG: a/B\na/B b\n");
        assert!(matches!(
            parse_schema("a/msg/A", &text),
            Err(BagError::TooDeep(_))
        ));
    }
}
