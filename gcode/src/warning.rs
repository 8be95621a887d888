//! Typed warnings: something suspicious that does not stop interpretation, with its line,
//! column, a stable code and the facts for its message (errors: [`crate::diagnostic`]).

use core::fmt;

use crate::diagnostic::{Byte, Mm};

/// Something suspicious that does not stop interpretation. The numeric value is stable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[non_exhaustive]
pub enum WarningCode {
    /// A G or M code this interpreter does not know; kept as a non-motion command.
    UnknownCode = 1,
    /// The file never states M82/M83 and its E values look like the other E mode.
    EModeSuspect = 2,
    /// Words with no command to act on (`S900` alone, `X10` before any motion mode).
    WordsWithoutCommand = 3,
    /// A `(` comment that is never closed; the rest of the line was taken as comment.
    UnclosedComment = 4,
    /// Lenient mode: an R arc whose end is farther than 2|R| was taken as a half circle on its
    /// chord, as Marlin does (strict mode reports [`ErrorCode::ArcEndTooFar`](crate::ErrorCode::ArcEndTooFar)).
    ArcEndTooFar = 5,
    /// Lenient mode: a word letter given twice in one command; the last value is taken (as
    /// Klipper's parser does). Strict mode reports [`ErrorCode::RepeatedWord`](crate::ErrorCode::RepeatedWord).
    RepeatedWord = 6,
    /// Lenient mode: text after the `*` checksum was ignored (strict mode:
    /// [`ErrorCode::TextAfterChecksum`](crate::ErrorCode::TextAfterChecksum)).
    TextAfterChecksum = 7,
    /// Lenient mode: `X1e5` was read as `X1 E5` (Klipper's reading; strict mode:
    /// [`ErrorCode::SuspiciousExponent`](crate::ErrorCode::SuspiciousExponent)).
    SuspiciousExponent = 8,
    /// Strict mode: a `( )` comment holding parentheses (Skeinforge's `(... Space_(mm): 2.0)`),
    /// read as one comment by nesting depth; RS274 has no nested comments.
    NestedComment = 9,
    /// Lenient mode: an I/J arc whose radius differs at its ends beyond the tolerance was kept
    /// as Marlin draws it (centre from I/J, start radius, end point as given); strict mode and
    /// [`Options::arc_radius_mismatch_error`](crate::Options) report
    /// [`ErrorCode::ArcRadiusMismatch`](crate::ErrorCode::ArcRadiusMismatch).
    ArcRadiusMismatch = 10,
}

impl WarningCode {
    /// Stable number of the code (`W001` is 1).
    pub fn number(self) -> u16 {
        self as u16
    }

    /// Stable snake_case name of the code, as written in JSON reports.
    pub fn name(self) -> &'static str {
        match self {
            WarningCode::UnknownCode => "unknown_code",
            WarningCode::EModeSuspect => "e_mode_suspect",
            WarningCode::WordsWithoutCommand => "words_without_command",
            WarningCode::UnclosedComment => "unclosed_comment",
            WarningCode::ArcEndTooFar => "arc_end_too_far",
            WarningCode::RepeatedWord => "repeated_word",
            WarningCode::TextAfterChecksum => "text_after_checksum",
            WarningCode::SuspiciousExponent => "suspicious_exponent",
            WarningCode::NestedComment => "nested_comment",
            WarningCode::ArcRadiusMismatch => "arc_radius_mismatch",
        }
    }
}

/// A G-code warning: where, what, and the facts needed to explain it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Warning {
    /// 1-based source line.
    pub line: u32,
    /// 1-based byte column (0 when it concerns the whole line).
    pub column: u32,
    pub code: WarningCode,
    /// [`WarningCode::UnknownCode`]: the code's letter, number and subcode (`G`, 5, None);
    /// [`WarningCode::RepeatedWord`]: the letter; [`WarningCode::SuspiciousExponent`]: the
    /// `e` or `E` byte.
    pub letter: Option<u8>,
    pub number: Option<u32>,
    pub subcode: Option<u8>,
    /// [`WarningCode::EModeSuspect`]: true when the values look relative (absolute assumed).
    pub looks_relative: bool,
    /// [`WarningCode::ArcEndTooFar`]: the chord and the diameter 2|R|, mm;
    /// [`WarningCode::ArcRadiusMismatch`]: the radius difference and the tolerance, mm.
    pub value: Option<f64>,
    pub limit: Option<f64>,
}

impl Warning {
    pub(crate) fn new(line: u32, column: u32, code: WarningCode) -> Self {
        Warning {
            line,
            column,
            code,
            letter: None,
            number: None,
            subcode: None,
            looks_relative: false,
            value: None,
            limit: None,
        }
    }
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}, column {}: ", self.line, self.column)?;
        match self.code {
            WarningCode::UnknownCode => {
                write!(f, "unknown code {}", self.letter.unwrap_or(b'?') as char)?;
                write!(f, "{}", self.number.unwrap_or(0))?;
                if let Some(sub) = self.subcode {
                    write!(f, ".{sub}")?;
                }
                write!(f, " (kept as a non-motion command, not interpreted)")
            }
            WarningCode::EModeSuspect => {
                if self.looks_relative {
                    write!(
                        f,
                        "E values look relative (M83) but the file never states M82/M83; \
                         absolute E was assumed"
                    )
                } else {
                    write!(
                        f,
                        "E values look absolute (M82) but the file never states M82/M83; \
                         relative E was assumed"
                    )
                }
            }
            WarningCode::WordsWithoutCommand => {
                write!(f, "words with no command to act on were ignored")
            }
            WarningCode::UnclosedComment => {
                write!(
                    f,
                    "'(' comment is not closed; the rest of the line is a comment"
                )
            }
            WarningCode::ArcEndTooFar => write!(
                f,
                "R arc end is {} mm from the start, farther than the diameter {} mm; \
                 taken as a half circle on the chord (as Marlin does)",
                Mm(self.value.unwrap_or(f64::NAN)),
                Mm(self.limit.unwrap_or(f64::NAN))
            ),
            WarningCode::RepeatedWord => write!(
                f,
                "word {} given twice in one command; the last value was taken",
                Byte(self.letter.unwrap_or(b'?'))
            ),
            WarningCode::TextAfterChecksum => {
                write!(f, "text after the '*' checksum was ignored")
            }
            WarningCode::SuspiciousExponent => write!(
                f,
                "number followed by {} and digits looks like an exponent; read as an E word \
                 (G-code has no exponents)",
                Byte(self.letter.unwrap_or(b'e'))
            ),
            WarningCode::NestedComment => write!(
                f,
                "'(' comment holds parentheses; read to its matching ')' as one comment"
            ),
            WarningCode::ArcRadiusMismatch => write!(
                f,
                "arc radius differs by {} mm between start and end (tolerance {} mm); kept as \
                 Marlin draws it: centre from I/J, start radius, the given end point",
                Mm(self.value.unwrap_or(f64::NAN)),
                Mm(self.limit.unwrap_or(f64::NAN))
            ),
        }
    }
}
