//! Typed errors of the dictionary and of the stream decoder; each stream error names the byte
//! offset of the message block it was found in.

use std::path::PathBuf;

/// A data dictionary that cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DictionaryError {
    #[error("cannot read data dictionary {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("data dictionary is zlib-compressed; build with the `zlib` feature or decompress it")]
    Compressed,
    #[error("data dictionary is not valid JSON: {0}")]
    Json(#[from] serde_json::Error),
    #[error("data dictionary has no `{0}` object")]
    MissingSection(&'static str),
    #[error("message format `{format}` has {what}")]
    BadFormat { format: String, what: &'static str },
    #[error("message id {id} is used twice (`{first}` and `{second}`)")]
    DuplicateId {
        id: i32,
        first: String,
        second: String,
    },
    #[error("enumeration `{enumeration}` entry `{entry}` is neither a number nor [start, count]")]
    BadEnumeration { enumeration: String, entry: String },
    #[error("data dictionary has no command `{0}`, needed to reconstruct steps")]
    MissingCommand(&'static str),
    #[error("command `{name}` has format `{found}`, the step decoder needs `{expected}`")]
    UnexpectedFormat {
        name: &'static str,
        found: String,
        expected: &'static str,
    },
    #[error("constant `{name}` is `{value}`, not a number")]
    BadConstant { name: String, value: String },
}

/// A fault in the byte stream, at the message block starting at byte `offset`.
#[derive(Debug, thiserror::Error)]
#[error("{kind} (message block at byte offset {offset})")]
pub struct DecodeError {
    /// Byte offset in the stream of the block's length byte.
    pub offset: u64,
    pub kind: DecodeErrorKind,
}

/// What is wrong; see [`DecodeError`] for where.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DecodeErrorKind {
    #[error("read failed: {0}")]
    Io(#[from] std::io::Error),
    #[error("length byte {len} is outside 5..=64")]
    BadLength { len: u8 },
    #[error("sequence byte {seq:#04x} lacks the 0x10 destination bits")]
    BadSequence { seq: u8 },
    #[error("block ends with {found:#04x}, not the sync byte 0x7e")]
    BadSync { found: u8 },
    #[error("CRC in the block is {found:#06x}, computed {computed:#06x}")]
    BadCrc { found: u16, computed: u16 },
    #[error("stream ends inside a block: {have} of its {need} bytes present")]
    Truncated { have: usize, need: usize },
    #[error("message id {id} is not in the data dictionary")]
    UnknownId { id: i32 },
    #[error("message id cannot be read at payload byte {at}")]
    BadId { at: usize },
    #[error("message `{name}` overruns its block (payload byte {at})")]
    Overrun { name: String, at: usize },
    #[error("`{name}` for oid {oid}, which no config_stepper has configured")]
    UnconfiguredStepper { name: &'static str, oid: u32 },
    #[error("`{name}` parameter `{param}` = {value} is out of range")]
    ParamOutOfRange {
        name: &'static str,
        param: &'static str,
        value: i64,
    },
    #[error("queue_step for oid {oid} has an interval below zero within its {count} steps")]
    NegativeInterval { oid: u8, count: u16 },
    #[error("step of oid {oid} at clock {clock} is beyond the 2^48 ticks the merge can order")]
    ClockTooLarge { oid: u8, clock: u64 },
    #[error(
        "step of oid {oid} at clock {clock} comes after clock {emitted} was already emitted: \
         the stream is not ordered by request clock within CLOCK_DIFF_MAX"
    )]
    OutOfOrder { oid: u8, clock: u64, emitted: u64 },
}

impl DecodeError {
    pub(crate) fn new(offset: u64, kind: DecodeErrorKind) -> DecodeError {
        DecodeError { offset, kind }
    }
}
