//! Whether a file read leniently is G-code at all: a ceiling on the lines in error.
//!
//! Lenient mode skips erroneous lines, so binary junk (`stepflex steps /bin/ls`) reads "fine"
//! with most of its lines skipped. [`DiagnosticCeiling`] is the rule a caller applies at the
//! end of a read: the input is not G-code when more than 10 % of its lines are in error (and
//! at least 10 of them, so that one bad line in a short file does not count), or when every
//! one of its first 100 lines (all of them, if fewer) is in error. Every slicer file of the
//! corpus passes; `/bin/ls` and random bytes do not (`gcode/tests/issue17.rs`).

use crate::reader::Diagnostics;

/// Lines at the start of a file that [`Diagnostics::errors_in_first_lines`] covers.
pub const FIRST_LINES: u32 = 100;

/// The rule, with its thresholds; `DiagnosticCeiling::default()` is the one above.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiagnosticCeiling {
    /// Largest share of lines in error (0.10: more than 10 % is not G-code)...
    pub max_error_ratio: f64,
    /// ...once at least this many lines are in error.
    pub min_errors: u64,
    /// The first lines that must not all be errors (at most [`FIRST_LINES`]).
    pub first_lines: u32,
}

impl Default for DiagnosticCeiling {
    fn default() -> Self {
        DiagnosticCeiling {
            max_error_ratio: 0.10,
            min_errors: 10,
            first_lines: FIRST_LINES,
        }
    }
}

impl DiagnosticCeiling {
    /// The verdict on `lines` lines of which `errors` were in error, `errors_in_first` of
    /// them among the first [`FIRST_LINES`]. An empty input passes (it has no errors).
    pub fn looks_like_gcode(&self, lines: u64, errors: u64, errors_in_first: u32) -> bool {
        if lines == 0 {
            return true;
        }
        let first = u64::from(self.first_lines.min(FIRST_LINES)).min(lines);
        let first_all_errors = first > 0 && u64::from(errors_in_first) >= first;
        let too_many =
            errors >= self.min_errors && errors as f64 > self.max_error_ratio * lines as f64;
        !(first_all_errors || too_many)
    }

    /// [`Self::looks_like_gcode`] for a reader's `lines` and `diagnostics`.
    pub fn check(&self, lines: u32, diagnostics: &Diagnostics) -> bool {
        self.looks_like_gcode(
            u64::from(lines),
            diagnostics.errors,
            diagnostics.errors_in_first_lines,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thresholds() {
        let c = DiagnosticCeiling::default();
        assert!(c.looks_like_gcode(0, 0, 0));
        assert!(c.looks_like_gcode(8, 1, 1), "one bad line of eight");
        assert!(!c.looks_like_gcode(3, 3, 3), "every line bad");
        assert!(c.looks_like_gcode(100, 10, 10), "exactly 10 %");
        assert!(!c.looks_like_gcode(100, 11, 11));
        assert!(
            !c.looks_like_gcode(10_000, 100, 100),
            "the first 100 lines all bad"
        );
        assert!(c.looks_like_gcode(10_000, 99, 99));
    }
}
