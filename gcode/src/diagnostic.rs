//! Typed errors and warnings: line, column, a stable code and a message a person understands
//! (the warnings are defined in `warning.rs` and re-exported here).
//!
//! Codes are stable: their numbers (`ErrorCode::number`, `WarningCode::number`) and names
//! (`ErrorCode::name`) may be relied on by other tools, new codes only get new numbers.

use core::fmt;

pub use crate::warning::{Warning, WarningCode};

/// What went wrong on a line. The numeric value (`E001`...) is stable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[non_exhaustive]
pub enum ErrorCode {
    /// A word letter is not followed by a valid number (`X-`, `X1.2.3`, `G` alone).
    BadNumber = 1,
    /// A byte where a word letter was expected is not a letter (`#`, `@`, NUL, non-ASCII).
    UnknownWordLetter = 2,
    /// G2/G3 with I/J whose radius at the start and the end differ beyond the tolerance.
    ArcRadiusMismatch = 3,
    /// G2/G3 with neither I/J nor R.
    ArcNoCenter = 4,
    /// G2/G3 R form whose end is farther than the diameter 2|R| from the start.
    ArcEndTooFar = 5,
    /// G2/G3 R form with the end on the start (a full circle has no R form).
    ArcDegenerate = 6,
    /// A move before any F word set the feed rate.
    FeedMissing = 7,
    /// G20/G21 switching units after moves were made in the other unit.
    UnitsMixed = 8,
    /// A value outside its allowed range (feed ≤ 0, negative dwell, huge code number...).
    NumberOutOfRange = 9,
    /// The line is longer than `Options::max_line_bytes`.
    LineTooLong = 10,
    /// The `*` checksum differs from the XOR of the bytes before it.
    ChecksumMismatch = 11,
    /// G18/G19 (XZ/YZ plane): only the XY plane (G17) is supported.
    UnsupportedPlane = 12,
    /// More words on one line than the interpreter holds (`MAX_WORDS`).
    TooManyWords = 13,
    /// More commands on one line than the interpreter holds (`MAX_COMMANDS_PER_LINE`).
    TooManyCommands = 14,
    /// Reading the input failed (I/O error; the reader keeps the `std::io::Error`).
    Io = 15,
    /// Strict mode: a word letter given twice in one command (`G1 X10 X20`); the column is the
    /// second word's. Lenient mode warns ([`WarningCode::RepeatedWord`]) and the last wins.
    RepeatedWord = 16,
    /// Strict mode: words after the `*NN` checksum (`N1 G1 X1*48 Y9`); the column is the first
    /// byte after it. Lenient mode warns ([`WarningCode::TextAfterChecksum`]) and ignores them.
    TextAfterChecksum = 17,
    /// Strict mode: a number followed at once by `e`/`E` and digits (`X1e5`): G-code has no
    /// exponents, and firmware disagree (Marlin's `strtod` reads 100000, Klipper X1 E5). The
    /// column is the `e`'s. Lenient mode warns ([`WarningCode::SuspiciousExponent`]).
    SuspiciousExponent = 18,
}

impl ErrorCode {
    /// Stable number of the code (`E003` is 3).
    pub fn number(self) -> u16 {
        self as u16
    }

    /// Stable snake_case name of the code, as written in JSON reports.
    pub fn name(self) -> &'static str {
        match self {
            ErrorCode::BadNumber => "bad_number",
            ErrorCode::UnknownWordLetter => "unknown_word_letter",
            ErrorCode::ArcRadiusMismatch => "arc_radius_mismatch",
            ErrorCode::ArcNoCenter => "arc_no_center",
            ErrorCode::ArcEndTooFar => "arc_end_too_far",
            ErrorCode::ArcDegenerate => "arc_degenerate",
            ErrorCode::FeedMissing => "feed_missing",
            ErrorCode::UnitsMixed => "units_mixed",
            ErrorCode::NumberOutOfRange => "number_out_of_range",
            ErrorCode::LineTooLong => "line_too_long",
            ErrorCode::ChecksumMismatch => "checksum_mismatch",
            ErrorCode::UnsupportedPlane => "unsupported_plane",
            ErrorCode::TooManyWords => "too_many_words",
            ErrorCode::TooManyCommands => "too_many_commands",
            ErrorCode::Io => "io",
            ErrorCode::RepeatedWord => "repeated_word",
            ErrorCode::TextAfterChecksum => "text_after_checksum",
            ErrorCode::SuspiciousExponent => "suspicious_exponent",
        }
    }
}

/// A G-code error: where it is, what it is, and the facts needed to explain it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Error {
    /// 1-based source line.
    pub line: u32,
    /// 1-based byte column of the offending word (0 when it concerns the whole line).
    pub column: u32,
    pub code: ErrorCode,
    /// The word letter concerned, uppercase (`b'X'`), or the offending byte for
    /// [`ErrorCode::UnknownWordLetter`].
    pub letter: Option<u8>,
    /// The offending value (radius difference, checksum found, line length...).
    pub value: Option<f64>,
    /// The limit or expected value it was compared with (tolerance, computed checksum...).
    pub limit: Option<f64>,
    /// The parameter concerned when it is not a one-letter word (a Klipper extended
    /// command's `ACCEL`).
    pub parameter: Option<&'static str>,
}

impl Error {
    /// An error with no facts beyond its place and code.
    pub fn new(line: u32, column: u32, code: ErrorCode) -> Self {
        Error {
            line,
            column,
            code,
            letter: None,
            value: None,
            limit: None,
            parameter: None,
        }
    }

    pub(crate) fn parameter(mut self, name: &'static str) -> Self {
        self.parameter = Some(name);
        self
    }

    pub(crate) fn letter(mut self, letter: u8) -> Self {
        self.letter = Some(letter);
        self
    }

    pub(crate) fn value(mut self, value: f64) -> Self {
        self.value = Some(value);
        self
    }

    pub(crate) fn limit(mut self, limit: f64) -> Self {
        self.limit = Some(limit);
        self
    }
}

/// A number in a message, compact: the shortest form that reads back to the same `f64`
/// (`0.1`, `12345678901`), in e-notation beyond 10^16 or below 10^-5 (`1e300`, `1.5e-7`),
/// so that no message carries hundreds of digits.
pub(crate) struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = v.abs();
        if v.is_finite() && a != 0.0 && !(1e-5..1e16).contains(&a) {
            write!(f, "{v:e}")
        } else {
            write!(f, "{v}")
        }
    }
}

/// A length in a message: four decimals, or [`Num`]'s e-notation for huge values.
pub(crate) struct Mm(pub f64);

impl fmt::Display for Mm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.abs() < 1e9 {
            write!(f, "{:.4}", self.0)
        } else {
            Num(self.0).fmt(f)
        }
    }
}

/// Writes a letter or byte readably: `X`, or `0x00` for a non-printable byte.
pub(crate) struct Byte(pub u8);

impl fmt::Display for Byte {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_ascii_graphic() {
            write!(f, "'{}'", self.0 as char)
        } else {
            write!(f, "byte 0x{:02X}", self.0)
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}, column {}: ", self.line, self.column)?;
        let letter = Byte(self.letter.unwrap_or(b'?'));
        let value = Num(self.value.unwrap_or(f64::NAN));
        let limit = Num(self.limit.unwrap_or(f64::NAN));
        let (value_mm, limit_mm) = (
            Mm(self.value.unwrap_or(f64::NAN)),
            Mm(self.limit.unwrap_or(f64::NAN)),
        );
        // The word as written: `X`, or an extended command's parameter `ACCEL=`.
        let word: &dyn fmt::Display = match self.parameter {
            Some(ref name) => name,
            None => &letter,
        };
        let name = self.parameter.unwrap_or_default();
        match self.code {
            ErrorCode::BadNumber => match self.value {
                Some(v) if v.is_nan() => {
                    write!(f, "word {word}: 'nan' is not a number")
                }
                Some(v) if v.is_infinite() => {
                    write!(f, "word {word}: 'inf' is not a number")
                }
                _ if self.parameter.is_some() => {
                    write!(f, "parameter {name} needs a number here")
                }
                _ => write!(f, "word {word} needs a number here"),
            },
            ErrorCode::UnknownWordLetter => {
                write!(f, "{letter} is not a G-code word letter")
            }
            ErrorCode::ArcRadiusMismatch => write!(
                f,
                "arc radius differs by {value_mm} mm between start and end (tolerance {limit_mm} mm)"
            ),
            ErrorCode::ArcNoCenter => write!(f, "arc has no centre: give I/J or R"),
            ErrorCode::ArcEndTooFar => write!(
                f,
                "R arc end is {value_mm} mm from the start, farther than the diameter {limit_mm} mm"
            ),
            ErrorCode::ArcDegenerate => match self.letter {
                Some(b'I' | b'J') => write!(
                    f,
                    "arc centre (I, J) is on the start point: an arc of zero radius"
                ),
                Some(b'R') if self.value == Some(0.0) => {
                    write!(f, "R0 arc: zero radius (give R or I/J)")
                }
                _ => write!(f, "R arc ends where it starts: a full circle needs I/J"),
            },
            ErrorCode::FeedMissing => {
                write!(f, "move before any feed rate was set (add an F word)")
            }
            ErrorCode::UnitsMixed => write!(
                f,
                "units switched (G20/G21) after moves in the other unit; inch and mm mixed"
            ),
            ErrorCode::NumberOutOfRange => {
                let sep = if self.parameter.is_some() { "=" } else { "" };
                let word: &dyn fmt::Display = match self.parameter {
                    Some(ref name) => name,
                    None => &Letter(self.letter.unwrap_or(b'?')),
                };
                match self.limit {
                    Some(_) => write!(f, "{word}{sep}{value} is out of range (limit {limit})"),
                    None => write!(f, "{word}{sep}{value} is out of range"),
                }
            }
            ErrorCode::LineTooLong => {
                write!(f, "line longer than {limit} bytes")
            }
            ErrorCode::ChecksumMismatch => match self.value {
                Some(v) if v > 255.0 => write!(
                    f,
                    "checksum *{value} is too large: a checksum is 0 to 255 (the XOR of the \
                     bytes before '*' is {limit})"
                ),
                _ => write!(
                    f,
                    "checksum *{value} does not match the line (XOR of the bytes before '*' is {limit})"
                ),
            },
            ErrorCode::UnsupportedPlane => write!(
                f,
                "G18/G19 (XZ/YZ arc plane) is not supported; only G17 (XY) arcs are"
            ),
            ErrorCode::TooManyWords => write!(f, "too many words on one line (at most {limit})"),
            ErrorCode::TooManyCommands => {
                write!(f, "too many commands on one line (at most {limit})")
            }
            ErrorCode::Io => write!(f, "input could not be read"),
            ErrorCode::RepeatedWord => write!(
                f,
                "word {letter} given twice in one command (strict mode; lenient mode takes the \
                 last)"
            ),
            ErrorCode::TextAfterChecksum => write!(
                f,
                "text after the '*' checksum (strict mode; lenient mode ignores it)"
            ),
            ErrorCode::SuspiciousExponent => write!(
                f,
                "number followed by {letter} and digits looks like an exponent; G-code has \
                 none (write the E word after a space)"
            ),
        }
    }
}

/// A word letter in a value (`X1e300`): the letter alone, or `0x..` for a non-printable byte.
struct Letter(u8);

impl fmt::Display for Letter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_ascii_graphic() {
            write!(f, "{}", self.0 as char)
        } else {
            write!(f, "byte 0x{:02X} ", self.0)
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for Error {}
