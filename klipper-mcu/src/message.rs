//! Messages inside a block: the VLQ id, then the parameters its dictionary format lists.
//!
//! A block's payload is a concatenation of messages with no separators; each message is
//! `<VLQ id> <param> …`, an integer parameter a VLQ, a buffer parameter a length byte and
//! that many bytes. The payload must end exactly at the end of a message: a parameter that
//! would run past it means the dictionary does not match the stream.

use std::io::BufRead;

use crate::block::BlockReader;
use crate::dictionary::Dictionary;
use crate::error::{DecodeError, DecodeErrorKind};
use crate::format::{MessageFormat, ParamKind};
use crate::vlq;

/// A decoded parameter value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arg {
    /// An integer, read as `u32` or `i32` according to its kind.
    Int(i64),
    /// A buffer: `len` bytes from byte `start` of the block payload.
    Bytes { start: u8, len: u8 },
}

impl Arg {
    /// The integer, `None` for a buffer.
    pub fn int(self) -> Option<i64> {
        match self {
            Arg::Int(v) => Some(v),
            Arg::Bytes { .. } => None,
        }
    }
}

/// Reads the message id at `payload[*pos]`.
#[inline(always)]
pub(crate) fn read_id(payload: &[u8], pos: &mut usize) -> Result<i32, DecodeErrorKind> {
    let at = *pos;
    vlq::decode(payload, pos)
        .map(|v| v as i32)
        .ok_or(DecodeErrorKind::BadId { at })
}

/// Decodes the parameters of `format` from `payload[*pos..]` into `args` (cleared first),
/// advancing `*pos` past the message.
pub(crate) fn decode_args(
    format: &MessageFormat,
    payload: &[u8],
    pos: &mut usize,
    args: &mut Vec<Arg>,
) -> Result<(), DecodeErrorKind> {
    args.clear();
    for p in &format.params {
        let arg = if p.kind == ParamKind::Bytes {
            let start = *pos;
            let len = usize::from(*payload.get(start).ok_or_else(|| overrun(format, start))?);
            if start + 1 + len > payload.len() {
                return Err(overrun(format, start));
            }
            *pos = start + 1 + len;
            Arg::Bytes {
                start: (start + 1) as u8,
                len: len as u8,
            }
        } else {
            let at = *pos;
            let raw = vlq::decode(payload, pos).ok_or_else(|| overrun(format, at))?;
            Arg::Int(if p.kind.is_signed() {
                i64::from(raw as i32)
            } else {
                i64::from(raw)
            })
        };
        args.push(arg);
    }
    Ok(())
}

fn overrun(format: &MessageFormat, at: usize) -> DecodeErrorKind {
    DecodeErrorKind::Overrun {
        name: format.name.clone(),
        at,
    }
}

/// One decoded message, borrowed from the reader until its next call.
#[derive(Debug, Clone, Copy)]
pub struct Message<'a> {
    pub format: &'a MessageFormat,
    pub args: &'a [Arg],
    /// The payload of the block the message is in (buffer arguments index into it).
    pub payload: &'a [u8],
    /// Byte offset of the block in the stream.
    pub block_offset: u64,
}

impl<'a> Message<'a> {
    /// Integer parameter `name`.
    pub fn int(&self, name: &str) -> Option<i64> {
        self.args.get(self.format.param_index(name)?)?.int()
    }

    /// The bytes of a buffer argument.
    pub fn bytes(&self, arg: Arg) -> Option<&'a [u8]> {
        match arg {
            Arg::Bytes { start, len } => self
                .payload
                .get(usize::from(start)..usize::from(start) + usize::from(len)),
            Arg::Int(_) => None,
        }
    }
}

impl std::fmt::Display for Message<'_> {
    /// `queue_step oid=2 interval=1000 count=3 add=-1`, as `parsedump.py` writes it, except
    /// that enumerated values stay numbers (`step_pin=0`, not `gpio0`) and buffers are
    /// written as escaped byte strings.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.format.name)?;
        for (p, a) in self.format.params.iter().zip(self.args) {
            match *a {
                Arg::Int(v) => write!(f, " {}={v}", p.name)?,
                Arg::Bytes { .. } => {
                    let b = self.bytes(*a).unwrap_or_default();
                    write!(f, " {}=b'{}'", p.name, b.escape_ascii())?
                }
            }
        }
        Ok(())
    }
}

/// Streams every message of a byte stream, in constant memory (one block buffer, one
/// argument vector reused for all messages).
#[derive(Debug)]
pub struct MessageReader<'d, R> {
    blocks: BlockReader<R>,
    dict: &'d Dictionary,
    pos: usize,
    args: Vec<Arg>,
}

impl<'d, R: BufRead> MessageReader<'d, R> {
    pub fn new(reader: R, dict: &'d Dictionary) -> MessageReader<'d, R> {
        MessageReader {
            blocks: BlockReader::new(reader),
            dict,
            pos: 0,
            args: Vec::with_capacity(16),
        }
    }

    /// The next message, `Ok(None)` at the end of the stream.
    #[allow(clippy::should_implement_trait)]
    pub fn next(&mut self) -> Result<Option<Message<'_>>, DecodeError> {
        while self.pos >= self.blocks.payload().len() {
            if !self.blocks.advance()? {
                return Ok(None);
            }
            self.pos = 0;
        }
        let payload = self.blocks.payload();
        let offset = self.blocks.offset();
        let fail = |kind| DecodeError::new(offset, kind);
        let id = read_id(payload, &mut self.pos).map_err(fail)?;
        let format = self
            .dict
            .format_by_id(id)
            .ok_or_else(|| fail(DecodeErrorKind::UnknownId { id }))?;
        decode_args(format, payload, &mut self.pos, &mut self.args).map_err(fail)?;
        Ok(Some(Message {
            format,
            args: &self.args,
            payload,
            block_offset: offset,
        }))
    }

    /// Framing counters so far.
    pub fn block_stats(&self) -> crate::block::BlockStats {
        self.blocks.stats()
    }
}
