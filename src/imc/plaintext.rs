//! `plaintext` fields: text that is kept byte for byte, even when it is not UTF-8.

use std::borrow::Cow;
use std::fmt;

/// An IMC `plaintext` value. IMC does not promise UTF-8, so the bytes are kept as they
/// came (a decode/encode round trip is lossless); text views are offered on top.
#[derive(Clone, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Plaintext(pub Vec<u8>);

impl Plaintext {
    /// An empty text.
    pub fn new() -> Self {
        Plaintext(Vec::new())
    }

    /// The text, if it is valid UTF-8.
    pub fn as_str(&self) -> Option<&str> {
        std::str::from_utf8(&self.0).ok()
    }

    /// The text with invalid UTF-8 sequences replaced by U+FFFD.
    pub fn to_string_lossy(&self) -> Cow<'_, str> {
        String::from_utf8_lossy(&self.0)
    }

    /// The raw bytes.
    pub fn as_bytes(&self) -> &[u8] {
        &self.0
    }

    /// The raw bytes, by value.
    pub fn into_bytes(self) -> Vec<u8> {
        self.0
    }

    /// Whether the text is empty.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Length in bytes.
    pub fn len(&self) -> usize {
        self.0.len()
    }
}

impl From<&str> for Plaintext {
    fn from(s: &str) -> Self {
        Plaintext(s.as_bytes().to_vec())
    }
}

impl From<String> for Plaintext {
    fn from(s: String) -> Self {
        Plaintext(s.into_bytes())
    }
}

impl From<Vec<u8>> for Plaintext {
    fn from(b: Vec<u8>) -> Self {
        Plaintext(b)
    }
}

impl From<&[u8]> for Plaintext {
    fn from(b: &[u8]) -> Self {
        Plaintext(b.to_vec())
    }
}

impl fmt::Display for Plaintext {
    /// Lossy text (invalid UTF-8 shown as U+FFFD).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.to_string_lossy())
    }
}

impl fmt::Debug for Plaintext {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.as_str() {
            Some(s) => fmt::Debug::fmt(s, f),
            None => write!(f, "Plaintext({:?})", self.0),
        }
    }
}

impl PartialEq<&str> for Plaintext {
    fn eq(&self, other: &&str) -> bool {
        self.0 == other.as_bytes()
    }
}

impl PartialEq<str> for Plaintext {
    fn eq(&self, other: &str) -> bool {
        self.0 == other.as_bytes()
    }
}

#[cfg(test)]
#[allow(
    clippy::indexing_slicing,
    clippy::unwrap_used,
    clippy::arithmetic_side_effects
)]
mod tests {
    use super::*;

    #[test]
    fn invalid_utf8_is_kept() {
        let p = Plaintext::from(vec![b'a', 0xFF, b'b']);
        assert_eq!(p.as_str(), None);
        assert_eq!(p.to_string_lossy(), "a\u{FFFD}b");
        assert_eq!(p.as_bytes(), &[b'a', 0xFF, b'b']);
        assert_eq!(format!("{p:?}"), "Plaintext([97, 255, 98])");
    }

    #[test]
    fn text_views() {
        let p = Plaintext::from("goto1");
        assert_eq!(p, "goto1");
        assert_eq!(p.as_str(), Some("goto1"));
        assert_eq!(p.to_string(), "goto1");
        assert_eq!(format!("{p:?}"), "\"goto1\"");
    }
}
