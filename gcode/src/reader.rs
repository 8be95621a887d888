//! Streaming reader (std): any `BufRead` to a `Command` iterator in constant memory.
//!
//! Lines are read into one reused buffer through `Take`, so at most `max_line_bytes + 2`
//! bytes of a line are ever held: a longer line (even 1 GB without a newline) is skipped
//! chunk by chunk from the `BufRead`'s own buffer and reported as
//! [`ErrorCode::LineTooLong`]. Line ends may be LF, CRLF or mixed; the last line needs none.

use std::collections::BTreeMap;
use std::io::{self, BufRead, Read};

use crate::ceiling::{DiagnosticCeiling, FIRST_LINES};
pub use crate::code_counts::{CodeCounts, CodeKey};
use crate::command::Command;
use crate::diagnostic::{Error, ErrorCode, Warning, WarningCode};
use crate::interpreter::{Interpreter, LineOutput};
use crate::options::{Options, Strictness};

/// Errors and warnings seen so far: counts, counts by code, and the first examples.
#[derive(Debug, Clone, Default)]
pub struct Diagnostics {
    pub errors: u64,
    pub warnings: u64,
    /// The first `Options::max_examples` errors, in file order.
    pub error_examples: Vec<Error>,
    /// The first `Options::max_examples` warnings, in file order.
    pub warning_examples: Vec<Warning>,
    pub errors_by_code: BTreeMap<ErrorCode, u64>,
    /// Errors on the first [`FIRST_LINES`] lines (for [`DiagnosticCeiling`]).
    pub errors_in_first_lines: u32,
    pub warnings_by_code: BTreeMap<WarningCode, u64>,
    max_examples: usize,
}

impl Diagnostics {
    fn new(max_examples: usize) -> Self {
        Diagnostics {
            max_examples,
            ..Diagnostics::default()
        }
    }

    fn error(&mut self, e: Error) {
        self.errors += 1;
        if e.line <= FIRST_LINES {
            self.errors_in_first_lines += 1;
        }
        *self.errors_by_code.entry(e.code).or_default() += 1;
        if self.error_examples.len() < self.max_examples {
            self.error_examples.push(e);
        }
    }

    fn warning(&mut self, w: Warning) {
        self.warnings += 1;
        *self.warnings_by_code.entry(w.code).or_default() += 1;
        if self.warning_examples.len() < self.max_examples {
            self.warning_examples.push(w);
        }
    }
}

/// Streams the commands of a G-code program from any `BufRead`.
///
/// In [`Strictness::Strict`] mode the first error is returned and iteration ends; in
/// [`Strictness::Lenient`] mode erroneous lines are skipped and recorded in
/// [`CommandReader::diagnostics`]. An I/O error is returned as [`ErrorCode::Io`] and ends the
/// iteration in either mode ([`CommandReader::io_error`] keeps it).
#[derive(Debug)]
pub struct CommandReader<R: BufRead> {
    reader: R,
    interpreter: Interpreter,
    strict: bool,
    buf: Vec<u8>,
    /// The current line's commands, reversed so that `pop` yields them in order.
    out: LineOutput,
    lines: u32,
    bytes: u64,
    done: bool,
    diagnostics: Diagnostics,
    codes: CodeCounts,
    io_error: Option<io::Error>,
}

impl<R: BufRead> CommandReader<R> {
    pub fn new(reader: R, options: Options) -> Self {
        CommandReader {
            reader,
            strict: options.strictness == Strictness::Strict,
            buf: Vec::with_capacity(256),
            out: LineOutput::default(),
            lines: 0,
            bytes: 0,
            done: false,
            diagnostics: Diagnostics::new(options.max_examples),
            codes: CodeCounts::default(),
            io_error: None,
            interpreter: Interpreter::new(options),
        }
    }

    pub fn diagnostics(&self) -> &Diagnostics {
        &self.diagnostics
    }

    /// Command codes counted so far.
    pub fn code_counts(&self) -> &CodeCounts {
        &self.codes
    }

    /// The [`DiagnosticCeiling`] verdict on what was read so far: `false` when so many lines
    /// were in error that the input is no G-code (binary junk read leniently).
    pub fn looks_like_gcode(&self) -> bool {
        DiagnosticCeiling::default().check(self.lines, &self.diagnostics)
    }

    /// Lines read so far.
    pub fn lines(&self) -> u32 {
        self.lines
    }

    /// Bytes read so far.
    pub fn bytes(&self) -> u64 {
        self.bytes
    }

    /// The interpreter, for its modal state (position, feed, layer).
    pub fn interpreter(&self) -> &Interpreter {
        &self.interpreter
    }

    /// The I/O error that ended the iteration, if one did.
    pub fn io_error(&self) -> Option<&io::Error> {
        self.io_error.as_ref()
    }

    pub fn take_io_error(&mut self) -> Option<io::Error> {
        self.io_error.take()
    }

    /// Reads one line into `buf` without its line end. `Ok(None)` at the end of input,
    /// `Ok(Some(true))` when the line was longer than the limit (and has been skipped).
    fn read_line(&mut self) -> io::Result<Option<bool>> {
        self.buf.clear();
        let max = self.interpreter.options().max_line_bytes;
        let cap = max as u64 + 2; // room for "\r\n" after a line of exactly `max` bytes
        let n = (&mut self.reader)
            .take(cap)
            .read_until(b'\n', &mut self.buf)?;
        if n == 0 {
            return Ok(None);
        }
        self.bytes += n as u64;
        if self.buf.last() == Some(&b'\n') {
            self.buf.pop();
            if self.buf.last() == Some(&b'\r') {
                self.buf.pop();
            }
        } else if n as u64 == cap {
            self.skip_rest_of_line()?;
            return Ok(Some(true));
        }
        Ok(Some(self.buf.len() > max))
    }

    /// Consumes input up to and including the next `\n`, storing none of it.
    fn skip_rest_of_line(&mut self) -> io::Result<()> {
        loop {
            let chunk = match self.reader.fill_buf() {
                Ok(chunk) => chunk,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(e),
            };
            if chunk.is_empty() {
                return Ok(());
            }
            let (used, found) = match chunk.iter().position(|&b| b == b'\n') {
                Some(p) => (p + 1, true),
                None => (chunk.len(), false),
            };
            self.reader.consume(used);
            self.bytes += used as u64;
            if found {
                return Ok(());
            }
        }
    }
}

/// Index of the first `\n` in `bytes`, eight bytes at a time (SWAR), then byte by byte.
fn find_newline(bytes: &[u8]) -> Option<usize> {
    const LO: u64 = 0x0101_0101_0101_0101;
    const HI: u64 = 0x8080_8080_8080_8080;
    const NL: u64 = LO * b'\n' as u64;
    let mut chunks = bytes.chunks_exact(8);
    let mut base = 0;
    for chunk in chunks.by_ref() {
        let mut word = [0u8; 8];
        word.copy_from_slice(chunk);
        let x = u64::from_le_bytes(word) ^ NL;
        // Exact: the lowest set high bit marks the first zero byte (borrows only go upward).
        let zero = x.wrapping_sub(LO) & !x & HI;
        if zero != 0 {
            return Some(base + (zero.trailing_zeros() / 8) as usize);
        }
        base += 8;
    }
    chunks
        .remainder()
        .iter()
        .position(|&b| b == b'\n')
        .map(|p| base + p)
}

/// The parts of a [`CommandReader`] that handle one line once it is read (borrowed apart
/// from the `BufRead`, so that a line can be interpreted in place in the reader's buffer).
struct LineSink<'a> {
    interpreter: &'a mut Interpreter,
    out: &'a mut LineOutput,
    diagnostics: &'a mut Diagnostics,
    codes: &'a mut CodeCounts,
    strict: bool,
    done: &'a mut bool,
}

impl LineSink<'_> {
    /// Interprets line number `line`; `Some` when the iterator must return an error now.
    #[inline]
    fn line(&mut self, bytes: &[u8], too_long: bool, line: u32) -> Option<Error> {
        let result = if too_long {
            self.out.clear();
            let max = self.interpreter.options().max_line_bytes;
            let column = u32::try_from(max + 1).unwrap_or(u32::MAX);
            let mut e = Error::new(line, column, ErrorCode::LineTooLong);
            e.limit = Some(max as f64);
            Err(e)
        } else {
            self.interpreter.interpret_line(bytes, line, self.out)
        };
        for w in &self.out.warnings {
            self.diagnostics.warning(*w);
        }
        for code in &self.out.codes {
            self.codes.add(code);
        }
        match result {
            Ok(()) => {
                self.out.commands.reverse();
                None
            }
            Err(e) => {
                self.diagnostics.error(e);
                if self.strict {
                    *self.done = true;
                    return Some(e);
                }
                None
            }
        }
    }
}

impl<R: BufRead> Iterator for CommandReader<R> {
    type Item = Result<Command, Error>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(command) = self.out.commands.pop() {
                return Some(Ok(command));
            }
            if self.done {
                return None;
            }
            // Fast path: the whole line, with its `\n`, is in the reader's buffer. It is
            // interpreted in place, with the same limits as `read_line`'s.
            let max = self.interpreter.options().max_line_bytes;
            let found = match self.reader.fill_buf() {
                Ok(chunk) => find_newline(chunk).map(|p| {
                    let mut line = &chunk[..p];
                    if let [rest @ .., b'\r'] = line {
                        line = rest;
                    }
                    let too_long = line.len() > max;
                    self.lines = self.lines.saturating_add(1);
                    let mut sink = LineSink {
                        interpreter: &mut self.interpreter,
                        out: &mut self.out,
                        diagnostics: &mut self.diagnostics,
                        codes: &mut self.codes,
                        strict: self.strict,
                        done: &mut self.done,
                    };
                    (p + 1, sink.line(line, too_long, self.lines))
                }),
                Err(e) if e.kind() == io::ErrorKind::Interrupted => None,
                Err(e) => {
                    self.done = true;
                    self.io_error = Some(e);
                    let err = Error::new(self.lines.saturating_add(1), 0, ErrorCode::Io);
                    self.diagnostics.error(err);
                    return Some(Err(err));
                }
            };
            if let Some((used, error)) = found {
                self.reader.consume(used);
                self.bytes += used as u64;
                if let Some(e) = error {
                    return Some(Err(e));
                }
                continue;
            }
            let too_long = match self.read_line() {
                Ok(Some(too_long)) => too_long,
                Ok(None) => {
                    self.done = true;
                    return None;
                }
                Err(e) => {
                    self.done = true;
                    self.io_error = Some(e);
                    let err = Error::new(self.lines.saturating_add(1), 0, ErrorCode::Io);
                    self.diagnostics.error(err);
                    return Some(Err(err));
                }
            };
            self.lines = self.lines.saturating_add(1);
            let mut sink = LineSink {
                interpreter: &mut self.interpreter,
                out: &mut self.out,
                diagnostics: &mut self.diagnostics,
                codes: &mut self.codes,
                strict: self.strict,
                done: &mut self.done,
            };
            if let Some(e) = sink.line(&self.buf, too_long, self.lines) {
                return Some(Err(e));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::find_newline;

    #[test]
    fn find_newline_agrees_with_position() {
        let mut bytes = [b'a'; 40];
        assert_eq!(find_newline(&bytes), None);
        for at in 0..40 {
            bytes = [b'a'; 40];
            bytes[at] = b'\n';
            bytes[39] = b'\n';
            for start in 0..=at {
                assert_eq!(find_newline(&bytes[start..]), Some(at - start));
            }
            // Bytes that differ from `\n` by one bit or by a borrow are no match.
            bytes[at] = b'\n' ^ 0x80;
            assert_eq!(find_newline(&bytes[..39]), None);
            bytes[at] = b'\x0B';
            assert_eq!(find_newline(&bytes[..39]), None);
        }
    }
}
