//! Names from the file (slicer feature tags, macro names): capped per-name tables and an
//! escaped display form that keeps terminal control bytes out of what the CLI prints.
//!
//! A file can hold any number of distinct names (a generated file with two million macro
//! names took 450 MB in the per-name tables), so every per-name table keeps at most
//! [`MAX_NAMES`] names; the rest are counted in a [`BeyondCap`]: how many distinct names
//! (exactly, by 64-bit hash, up to [`MAX_COUNTED_BEYOND`]; a lower bound after that) and how
//! many occurrences. Memory stays below about 1 MB per table whatever the input.

use core::fmt;
#[cfg(feature = "std")]
use std::collections::HashSet;
#[cfg(feature = "std")]
use std::hash::{Hash, Hasher};

/// Most distinct names a per-name table keeps (features, macro names, other codes).
pub const MAX_NAMES: usize = 1000;

/// Most distinct names beyond the cap that are told apart (by 64-bit hash, 8 bytes each).
pub const MAX_COUNTED_BEYOND: usize = 1 << 16;

/// What a capped table did not keep.
#[cfg(feature = "std")]
#[derive(Debug, Clone, Default)]
pub struct BeyondCap {
    /// Distinct names not kept: exact unless `saturated`, then a lower bound.
    pub names: u64,
    /// More than [`MAX_COUNTED_BEYOND`] names beyond the cap: `names` is a lower bound.
    pub saturated: bool,
    /// Occurrences (moves, commands) under those names.
    pub occurrences: u64,
    seen: HashSet<u64>,
}

#[cfg(feature = "std")]
impl BeyondCap {
    /// Counts one occurrence of a name the table has no room for.
    pub(crate) fn note(&mut self, name: &[u8]) {
        self.occurrences += 1;
        // `DefaultHasher::new()` has fixed keys: the same names give the same count.
        let mut hasher = std::collections::hash_map::DefaultHasher::new();
        name.hash(&mut hasher);
        let hash = hasher.finish();
        if self.seen.contains(&hash) {
            return;
        }
        if self.seen.len() < MAX_COUNTED_BEYOND {
            self.seen.insert(hash);
            self.names += 1;
        } else {
            self.saturated = true;
        }
    }
}

/// `name` for a terminal: control characters (C0, DEL, C1: ESC, BEL, CSI...) and the Unicode
/// bidirectional overrides are written as escapes (`\u{1b}`, `\t`), everything else as is.
/// For every name the CLI prints that came from the file (`;TYPE:` feature tags).
pub fn display_escaped(name: &str) -> Escaped<'_> {
    Escaped(name)
}

/// See [`display_escaped`].
#[derive(Debug, Clone, Copy)]
pub struct Escaped<'a>(&'a str);

impl fmt::Display for Escaped<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use fmt::Write;
        for c in self.0.chars() {
            let bidi = matches!(c, '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}');
            if c.is_control() || bidi {
                for e in c.escape_default() {
                    f.write_char(e)?;
                }
            } else {
                f.write_char(c)?;
            }
        }
        Ok(())
    }
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_escaped() {
        assert_eq!(display_escaped("a\x1b[2Jb").to_string(), "a\\u{1b}[2Jb");
        assert_eq!(display_escaped("\u{202E}x").to_string(), "\\u{202e}x");
        assert_eq!(display_escaped("Outer wall é").to_string(), "Outer wall é");
    }

    #[test]
    fn names_beyond_the_cap_are_counted_once() {
        let mut beyond = BeyondCap::default();
        for name in [&b"a"[..], b"b", b"a"] {
            beyond.note(name);
        }
        assert_eq!(
            (beyond.names, beyond.occurrences, beyond.saturated),
            (2, 3, false)
        );
    }
}
