//! Declarative definition macros: one `imc_message!` per message (id, name, fields in
//! wire order, units), `imc_enum!` / `imc_bitfield!` for named values. Encode, decode,
//! reflection (`registry`) and dynamic values (`value`) are all generated from them.

/// `Some(unit)` or `None`.
macro_rules! imc_unit {
    () => {
        None
    };
    ($u:literal) => {
        Some($u)
    };
}

/// The newtype and its named constants, shared by `imc_enum!` and `imc_bitfield!`,
/// which differ here only in their docs: what an unknown value keeps (`$kept`),
/// what one constant is (`$what`), and what the `VALUES` pairs hold (`$pair`, of
/// `$kind`). Their methods stay in their own macros: those really differ.
macro_rules! imc_newtype_decl {
    (
        $(#[$m:meta])*
        $name:ident : $repr:ty, $kept:literal, $what:literal, $pair:literal, $kind:literal {
            $( $var:ident = $val:literal ),*
        }
    ) => {
        $(#[$m])*
        ///
        #[doc = concat!("Unknown ", $kept, " are kept (the inner number is public).")]
        #[derive(Clone, Copy, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
        pub struct $name(pub $repr);

        impl $name {
            $(
                #[doc = concat!("IMC ", $what, " `", stringify!($var), "` = ", stringify!($val), ".")]
                pub const $var: $name = $name($val);
            )*
            #[doc = concat!("(", $pair, ", IMC name) pairs of the ", $kind, ".")]
            pub const VALUES: &'static [(u64, &'static str)] =
                &[$(($val as u64, stringify!($var))),*];
        }
    };
}

/// The conversions and the `Field` impl shared by `imc_enum!` and `imc_bitfield!`:
/// both are a transparent newtype over `$repr` that codes as `$repr` on the wire and
/// differ only in the `FieldDefKind` variant (`$kind`) their reflection reports.
macro_rules! imc_newtype_field {
    ($name:ident : $repr:ty, $kind:ident) => {
        impl From<$repr> for $name {
            fn from(v: $repr) -> Self {
                $name(v)
            }
        }

        impl From<$name> for $repr {
            fn from(v: $name) -> Self {
                v.0
            }
        }

        impl $crate::imc::wire::Field for $name {
            const IMC_TYPE: $crate::imc::registry::ImcType =
                <$repr as $crate::imc::wire::Field>::IMC_TYPE;
            const KIND: $crate::imc::registry::FieldDefKind =
                $crate::imc::registry::FieldDefKind::$kind(Self::VALUES);
            #[inline(always)]
            fn read<O: $crate::imc::wire::Order>(
                r: &mut $crate::imc::wire::Reader<'_, O>,
            ) -> Result<Self, $crate::imc::DecodeError> {
                <$repr as $crate::imc::wire::Field>::read(r).map($name)
            }
            #[inline(always)]
            fn write<O: $crate::imc::wire::Order>(&self, out: &mut Vec<u8>) {
                $crate::imc::wire::Field::write::<O>(&self.0, out)
            }
            fn to_value(&self) -> $crate::imc::value::Value {
                $crate::imc::wire::Field::to_value(&self.0)
            }
            fn from_value(
                v: &$crate::imc::value::Value,
            ) -> Result<Self, $crate::imc::FromDynError> {
                match v {
                    // A name is accepted where a number is expected (JSON, CLI input).
                    $crate::imc::value::Value::Plaintext(p) => p
                        .as_str()
                        .and_then(Self::from_name)
                        .ok_or($crate::imc::FromDynError::wrong_type(
                            <Self as $crate::imc::wire::Field>::IMC_TYPE,
                        )),
                    _ => <$repr as $crate::imc::wire::Field>::from_value(v).map($name),
                }
            }
        }
    };
}

/// An enumeration as a transparent newtype that keeps unknown values.
macro_rules! imc_enum {
    (
        $(#[$m:meta])*
        $name:ident : $repr:ty {
            $( $var:ident = $val:literal ),* $(,)?
        }
    ) => {
        imc_newtype_decl! {
            $(#[$m])*
            $name: $repr, "values", "value", "value", "enumeration" {
                $( $var = $val ),*
            }
        }

        impl $name {
            /// IMC name of the value, `None` if it is not a defined value.
            pub fn name(self) -> Option<&'static str> {
                match self.0 {
                    $( $val => Some(stringify!($var)), )*
                    _ => None,
                }
            }

            /// The value with IMC name `name`.
            pub fn from_name(name: &str) -> Option<Self> {
                match name {
                    $( stringify!($var) => Some($name($val)), )*
                    _ => None,
                }
            }
        }

        impl ::std::fmt::Debug for $name {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                match self.name() {
                    Some(n) => f.write_str(n),
                    None => write!(f, "{}({})", stringify!($name), self.0),
                }
            }
        }

        imc_newtype_field!($name: $repr, Enum);
    };
}

/// A bitfield as a transparent newtype that keeps unknown bits.
macro_rules! imc_bitfield {
    (
        $(#[$m:meta])*
        $name:ident : $repr:ty {
            $( $var:ident = $val:literal ),* $(,)?
        }
    ) => {
        imc_newtype_decl! {
            $(#[$m])*
            $name: $repr, "bits", "bit(s)", "mask", "bitfield" {
                $( $var = $val ),*
            }
        }

        impl $name {
            /// No bit set.
            pub const fn empty() -> Self {
                $name(0)
            }

            /// The raw bits.
            pub const fn bits(self) -> $repr {
                self.0
            }

            /// Whether every bit of `other` is set in `self`.
            pub const fn contains(self, other: Self) -> bool {
                self.0 & other.0 == other.0
            }

            /// IMC name of exactly this mask (single flags and named combinations).
            pub fn name(self) -> Option<&'static str> {
                Self::VALUES
                    .iter()
                    .find(|(v, _)| *v == self.0 as u64)
                    .map(|(_, n)| *n)
            }

            /// The mask named `name` (an IMC name, or several joined by `|`).
            pub fn from_name(name: &str) -> Option<Self> {
                let mut bits: $repr = 0;
                for part in name.split('|').map(str::trim) {
                    let (v, _) = Self::VALUES.iter().find(|(_, n)| *n == part)?;
                    bits |= <$repr>::try_from(*v).ok()?;
                }
                Some($name(bits))
            }

            /// Names of the single-bit flags that are set, in definition order.
            pub fn flag_names(self) -> Vec<&'static str> {
                Self::VALUES
                    .iter()
                    .filter(|(v, _)| v.count_ones() == 1 && (self.0 as u64) & v == *v)
                    .map(|(_, n)| *n)
                    .collect()
            }

            /// Bits set that no single-bit flag names.
            pub fn unknown_bits(self) -> $repr {
                let known = Self::VALUES
                    .iter()
                    .filter(|(v, _)| v.count_ones() == 1)
                    .fold(0u64, |acc, (v, _)| acc | v);
                self.0 & !(known as $repr)
            }
        }

        impl ::std::fmt::Debug for $name {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                if self.0 == 0 {
                    return match self.name() {
                        Some(n) => f.write_str(n),
                        None => f.write_str("0"),
                    };
                }
                let mut first = true;
                for n in self.flag_names() {
                    if !first {
                        f.write_str(" | ")?;
                    }
                    f.write_str(n)?;
                    first = false;
                }
                let unknown = self.unknown_bits();
                if unknown != 0 {
                    if !first {
                        f.write_str(" | ")?;
                    }
                    write!(f, "{:#x}", unknown)?;
                }
                Ok(())
            }
        }

        impl ::std::ops::BitOr for $name {
            type Output = Self;
            fn bitor(self, rhs: Self) -> Self {
                $name(self.0 | rhs.0)
            }
        }

        impl ::std::ops::BitOrAssign for $name {
            fn bitor_assign(&mut self, rhs: Self) {
                self.0 |= rhs.0;
            }
        }

        impl ::std::ops::BitAnd for $name {
            type Output = Self;
            fn bitand(self, rhs: Self) -> Self {
                $name(self.0 & rhs.0)
            }
        }

        imc_newtype_field!($name: $repr, Bitfield);
    };
}

/// One typed message: struct, constants, definition, payload coding and dynamic values.
macro_rules! imc_message {
    (
        $(#[$m:meta])*
        $name:ident = $id:literal {
            $( $(#[$fm:meta])* $field:ident : $ty:ty $(=> $unit:literal)? ),* $(,)?
        }
    ) => {
        $(#[$m])*
        #[derive(Debug, Clone, PartialEq, Default)]
        pub struct $name {
            $(
                $(#[$fm])*
                #[doc = concat!("\n\nIMC field `", stringify!($field), "`", $(", unit `", $unit, "`",)? ".")]
                pub $field: $ty,
            )*
        }

        impl $name {
            /// IMC message id.
            pub const ID: u16 = $id;
            /// IMC message name.
            pub const NAME: &'static str = stringify!($name);
            /// Field definitions in wire order.
            pub const FIELDS: &'static [$crate::imc::registry::FieldDef] = &[
                $(
                    $crate::imc::registry::FieldDef {
                        name: $crate::imc::registry::imc_name(stringify!($field)),
                        imc_type: <$ty as $crate::imc::wire::Field>::IMC_TYPE,
                        unit: imc_unit!($($unit)?),
                        kind: <$ty as $crate::imc::wire::Field>::KIND,
                        message_type: <$ty as $crate::imc::wire::Field>::MESSAGE_TYPE,
                    },
                )*
            ];
            /// The message definition.
            pub const DEF: $crate::imc::registry::MessageDef = $crate::imc::registry::MessageDef {
                id: $id,
                name: stringify!($name),
                fields: Self::FIELDS,
            };
        }

        impl $crate::imc::wire::TypedMessage for $name {
            const MSG_ID: u16 = $id;
            const MSG_NAME: &'static str = stringify!($name);
            const MIN_SIZE: usize = $crate::imc::registry::min_size_of(&[
                $( <$ty as $crate::imc::wire::Field>::IMC_TYPE, )*
            ]);

            #[inline]
            #[allow(unused_variables)]
            fn read_payload<O: $crate::imc::wire::Order>(
                r: &mut $crate::imc::wire::Reader<'_, O>,
            ) -> Result<Self, $crate::imc::DecodeError> {
                #[inline(always)]
                fn fields<O: $crate::imc::wire::Order>(
                    r: &mut $crate::imc::wire::Reader<'_, O>,
                ) -> Result<$name, $crate::imc::DecodeError> {
                    Ok($name {
                        $(
                            $field: <$ty as $crate::imc::wire::Field>::read(r).map_err(|e| {
                                e.in_field(concat!(stringify!($name), ".", stringify!($field)))
                            })?,
                        )*
                    })
                }
                const FIXED: bool = $crate::imc::registry::all_fixed(&[
                    $( <$ty as $crate::imc::wire::Field>::IMC_TYPE, )*
                ]);
                if FIXED {
                    // One length check for the whole block; the per-field checks on a
                    // slice of known constant length then fold away.
                    let block = r.bytes(<Self as $crate::imc::wire::TypedMessage>::MIN_SIZE)?;
                    fields(&mut $crate::imc::wire::Reader::<O>::new(block))
                } else {
                    fields(r)
                }
            }

            #[inline]
            #[allow(unused_variables)]
            fn write_payload<O: $crate::imc::wire::Order>(&self, out: &mut Vec<u8>) {
                $( $crate::imc::wire::Field::write::<O>(&self.$field, out); )*
            }

            fn to_dyn(&self) -> $crate::imc::value::DynMessage {
                $crate::imc::value::DynMessage {
                    id: $id,
                    name: Some(::std::borrow::Cow::Borrowed(stringify!($name))),
                    fields: vec![
                        $(
                            (
                                ::std::borrow::Cow::Borrowed(
                                    $crate::imc::registry::imc_name(stringify!($field)),
                                ),
                                $crate::imc::wire::Field::to_value(&self.$field),
                            ),
                        )*
                    ],
                    raw: None,
                }
            }

            fn from_dyn(
                d: &$crate::imc::value::DynMessage,
            ) -> Result<Self, $crate::imc::FromDynError> {
                if d.id != $id {
                    return Err($crate::imc::FromDynError::WrongElementType {
                        message: stringify!($name),
                        field: "",
                        expected: stringify!($name),
                        found: d.id,
                    });
                }
                if let Some((n, _)) = d
                    .fields
                    .iter()
                    .find(|(n, _)| !Self::FIELDS.iter().any(|f| f.name == n.as_ref()))
                {
                    return Err($crate::imc::FromDynError::UnexpectedField {
                        message: stringify!($name),
                        field: n.to_string(),
                    });
                }
                Ok($name {
                    $(
                        $field: {
                            let fname = $crate::imc::registry::imc_name(stringify!($field));
                            let v = d.get(fname).ok_or($crate::imc::FromDynError::MissingField {
                                message: stringify!($name),
                                field: fname,
                            })?;
                            <$ty as $crate::imc::wire::Field>::from_value(v)
                                .map_err(|e| e.at(stringify!($name), fname))?
                        },
                    )*
                })
            }
        }

        impl From<$name> for $crate::imc::Message {
            fn from(m: $name) -> Self {
                $crate::imc::Message::$name(m)
            }
        }

        impl $crate::imc::wire::Field for Vec<$name> {
            const IMC_TYPE: $crate::imc::registry::ImcType =
                $crate::imc::registry::ImcType::MessageList;
            const MESSAGE_TYPE: Option<&'static str> = Some(stringify!($name));
            fn read<O: $crate::imc::wire::Order>(
                r: &mut $crate::imc::wire::Reader<'_, O>,
            ) -> Result<Self, $crate::imc::DecodeError> {
                $crate::imc::wire::read_typed_list::<O, $name>(r)
            }
            fn write<O: $crate::imc::wire::Order>(&self, out: &mut Vec<u8>) {
                $crate::imc::wire::write_typed_list::<O, $name>(self, out)
            }
            fn to_value(&self) -> $crate::imc::value::Value {
                $crate::imc::value::Value::MessageList(
                    self.iter().map($crate::imc::wire::TypedMessage::to_dyn).collect(),
                )
            }
            fn from_value(
                v: &$crate::imc::value::Value,
            ) -> Result<Self, $crate::imc::FromDynError> {
                $crate::imc::wire::typed_list_from_value::<$name>(v)
            }
        }
    };
}

/// The `Message` enum over every typed message, with id dispatch and the definition table.
macro_rules! imc_messages {
    ( $( $name:ident ),* $(,)? ) => {
        /// Any IMC message: one variant per compiled definition, plus [`Message::Unknown`]
        /// for every other id (kept raw and re-encoded byte for byte).
        #[derive(Debug, Clone, PartialEq)]
        pub enum Message {
            $(
                #[doc = concat!("The `", stringify!($name), "` message (id ", stringify!($name), "::ID).")]
                $name($name),
            )*
            /// A message without a compiled definition; `payload` is kept verbatim, in the
            /// byte order of the frame it came from.
            Unknown {
                /// Message id.
                id: u16,
                /// Payload bytes.
                payload: Vec<u8>,
            },
        }

        impl Message {
            /// IMC message id.
            pub fn id(&self) -> u16 {
                match self {
                    $( Message::$name(_) => $name::ID, )*
                    Message::Unknown { id, .. } => *id,
                }
            }

            /// IMC message name; `None` for [`Message::Unknown`].
            pub fn name(&self) -> Option<&'static str> {
                match self {
                    $( Message::$name(_) => Some($name::NAME), )*
                    Message::Unknown { .. } => None,
                }
            }

            /// Whether `id` has a compiled definition.
            pub fn is_known_id(id: u16) -> bool {
                matches!(id, $( $name::ID )|*)
            }

            /// Decodes the payload of a nested message with id `id` (its length is implied
            /// by its fields, so an unknown id is an error here).
            pub(crate) fn read_nested<O: $crate::imc::wire::Order>(
                id: u16,
                r: &mut $crate::imc::wire::Reader<'_, O>,
            ) -> Result<Message, $crate::imc::DecodeError> {
                use $crate::imc::wire::TypedMessage;
                match id {
                    $( $name::ID => $name::read_payload(r).map(Message::$name), )*
                    _ => Err($crate::imc::DecodeError::UnknownNestedMessage { id }),
                }
            }

            /// Decodes a whole top-level payload of message `id` in byte order `O`.
            pub(crate) fn decode_payload_in<O: $crate::imc::wire::Order>(
                id: u16,
                payload: &[u8],
            ) -> Result<Message, $crate::imc::DecodeError> {
                use $crate::imc::wire::TypedMessage;
                fn whole<O: $crate::imc::wire::Order, T: TypedMessage>(
                    payload: &[u8],
                ) -> Result<T, $crate::imc::DecodeError> {
                    let mut r = $crate::imc::wire::Reader::<O>::new(payload);
                    let m = T::read_payload(&mut r)?;
                    match r.remaining() {
                        0 => Ok(m),
                        extra => Err($crate::imc::DecodeError::TrailingBytes {
                            id: T::MSG_ID,
                            extra,
                        }),
                    }
                }
                match id {
                    $( $name::ID => whole::<O, $name>(payload).map(Message::$name), )*
                    _ => Ok(Message::Unknown { id, payload: payload.to_vec() }),
                }
            }

            /// Appends the payload (no id, no header) in byte order `O`.
            pub(crate) fn write_payload<O: $crate::imc::wire::Order>(&self, out: &mut Vec<u8>) {
                use $crate::imc::wire::TypedMessage;
                match self {
                    $( Message::$name(m) => m.write_payload::<O>(out), )*
                    Message::Unknown { payload, .. } => out.extend_from_slice(payload),
                }
            }

            /// The message as a dynamic value tree (an unknown message keeps its payload
            /// in [`DynMessage::raw`](crate::imc::value::DynMessage::raw)).
            pub fn to_dyn(&self) -> $crate::imc::value::DynMessage {
                use $crate::imc::wire::TypedMessage;
                match self {
                    $( Message::$name(m) => m.to_dyn(), )*
                    Message::Unknown { id, payload } => $crate::imc::value::DynMessage {
                        id: *id,
                        name: None,
                        fields: Vec::new(),
                        raw: Some(payload.clone()),
                    },
                }
            }

            /// The typed message for a dynamic value tree (dispatch by id; an id without a
            /// definition becomes [`Message::Unknown`] with the `raw` payload).
            pub fn from_dyn(
                d: &$crate::imc::value::DynMessage,
            ) -> Result<Message, $crate::imc::FromDynError> {
                use $crate::imc::wire::TypedMessage;
                match d.id {
                    $( $name::ID => $name::from_dyn(d).map(Message::$name), )*
                    id => Ok(Message::Unknown { id, payload: d.raw.clone().unwrap_or_default() }),
                }
            }
        }

        /// Every compiled definition, in id order.
        pub(crate) static DEFINITIONS: &[&$crate::imc::registry::MessageDef] =
            &[ $( &$name::DEF, )* ];
    };
}
