//! [`Feature`]: a slicer feature tag ("Outer wall", "WALL-OUTER", "perimeter") stored inline.
//!
//! Every [`Move`](crate::Move) carries the tag in force, so the tag is copied once per move:
//! it is a plain `Copy` array of [`FEATURE_CAPACITY`] bytes and a length (a copy is a few
//! vector moves, not a byte loop), always valid UTF-8. Longer names are cut at the last
//! character boundary that fits.

use core::fmt;
use core::ops::Deref;

/// Maximum length kept of a slicer feature name (`;TYPE:Outer wall`); longer names are truncated.
pub const FEATURE_CAPACITY: usize = 32;

/// A slicer feature tag, as the slicer wrote it (at most [`FEATURE_CAPACITY`] bytes).
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Feature {
    len: u8,
    bytes: [u8; FEATURE_CAPACITY],
}

/// The name did not fit in [`FEATURE_CAPACITY`] bytes (see [`Feature::truncated`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FeatureTooLong;

impl fmt::Display for FeatureTooLong {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "feature name longer than {FEATURE_CAPACITY} bytes")
    }
}

impl Feature {
    /// The empty tag (no slicer annotation seen).
    pub const fn new() -> Self {
        Feature {
            len: 0,
            bytes: [0; FEATURE_CAPACITY],
        }
    }

    /// `name` cut to the longest prefix of at most [`FEATURE_CAPACITY`] bytes that ends on a
    /// character boundary.
    pub fn truncated(name: &str) -> Self {
        let mut end = name.len().min(FEATURE_CAPACITY);
        while !name.is_char_boundary(end) {
            end -= 1;
        }
        Self::from_prefix(&name.as_bytes()[..end])
    }

    /// The longest valid UTF-8 prefix of `name[..FEATURE_CAPACITY]` (a name cut inside a
    /// multi-byte character keeps the characters before it).
    pub fn from_bytes_lossy(name: &[u8]) -> Self {
        let name = &name[..name.len().min(FEATURE_CAPACITY)];
        let valid = match core::str::from_utf8(name) {
            Ok(s) => s.len(),
            Err(e) => e.valid_up_to(),
        };
        Self::from_prefix(&name[..valid])
    }

    /// `bytes` must be valid UTF-8 of at most [`FEATURE_CAPACITY`] bytes.
    fn from_prefix(bytes: &[u8]) -> Self {
        let mut feature = Feature::new();
        feature.bytes[..bytes.len()].copy_from_slice(bytes);
        feature.len = bytes.len() as u8;
        feature
    }

    /// The name for a terminal, control characters escaped (see
    /// [`display_escaped`](crate::display_escaped)).
    pub fn display_escaped(&self) -> crate::names::Escaped<'_> {
        crate::names::display_escaped(self.as_str())
    }
    /// The name's bytes.
    pub fn as_bytes(&self) -> &[u8] {
        &self.bytes[..usize::from(self.len)]
    }

    pub fn as_str(&self) -> &str {
        // Built only from `&str` prefixes on character boundaries or from the valid prefix of
        // a byte string, so always valid; the empty fallback is never taken.
        core::str::from_utf8(self.as_bytes()).unwrap_or("")
    }
}

impl Default for Feature {
    fn default() -> Self {
        Feature::new()
    }
}

impl Deref for Feature {
    type Target = str;
    fn deref(&self) -> &str {
        self.as_str()
    }
}

impl TryFrom<&str> for Feature {
    type Error = FeatureTooLong;
    /// The whole name, or an error when it is longer than [`FEATURE_CAPACITY`] bytes.
    fn try_from(name: &str) -> Result<Self, FeatureTooLong> {
        if name.len() > FEATURE_CAPACITY {
            return Err(FeatureTooLong);
        }
        Ok(Self::from_prefix(name.as_bytes()))
    }
}

impl PartialEq<str> for Feature {
    fn eq(&self, other: &str) -> bool {
        self.as_bytes() == other.as_bytes()
    }
}

impl PartialEq<&str> for Feature {
    fn eq(&self, other: &&str) -> bool {
        self.as_bytes() == other.as_bytes()
    }
}

impl fmt::Debug for Feature {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.as_str(), f)
    }
}

impl fmt::Display for Feature {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_long_ones_are_cut_on_a_character_boundary() {
        assert_eq!(
            Feature::try_from("Outer wall").unwrap().as_str(),
            "Outer wall"
        );
        assert!(Feature::new().is_empty());
        let long = "é".repeat(20); // 40 bytes
        assert_eq!(Feature::try_from(long.as_str()), Err(FeatureTooLong));
        let cut = Feature::truncated(&long);
        assert_eq!(cut.as_str(), "é".repeat(16));
        // A byte string cut inside a two-byte character keeps the characters before it.
        let mut bytes = b"a".to_vec();
        bytes.extend_from_slice(long.as_bytes());
        assert_eq!(
            Feature::from_bytes_lossy(&bytes).as_str(),
            format!("a{}", "é".repeat(15))
        );
        assert_eq!(Feature::from_bytes_lossy(b"ok\xFFno").as_str(), "ok");
        assert_eq!(Feature::try_from("x").unwrap(), "x");
    }
}
