//! Modal interpreter: tokenized lines to [`Command`]s, tracking position, units, modes, feed.
//!
//! One call to [`Interpreter::interpret_line`] handles one line and is atomic: on error the
//! modal state is left as it was before the line, and no command from that line is emitted,
//! so a lenient reader can skip the line and go on.
//!
//! Modal rules (Marlin/Klipper semantics where they agree, noted where they do not):
//! - G90/G91 set XYZ absolute/relative; E is relative when G91 is in force *or* M83 was given
//!   (Klipper's rule; Marlin lets M82 override G91, but slicers write `G91` + `G1 E-2` meaning
//!   a relative retract).
//! - Until M82/M83 appears, E follows [`Options::default_e_mode`], and a heuristic warns when
//!   the E values look like the other mode.
//! - F is modal, mm/min (in/min under G20), converted to mm/s; the first move needs one.
//! - Several commands may share a line (`M05 M30`, `G90 G1 X10`); words belong to the command
//!   before them, except that words after a parameterless mode code (`G90`, `G21`, ...) go to
//!   the line's motion command.
//! - `T<n>` is a tool change when it is the line's first command; elsewhere (`M104 T0 S200`)
//!   it is a parameter.

//!
//! The module is split along its concepts: `state` (the modal state carried from line to
//! line), `dispatch` (splitting a line's words into commands and running each),
//! `values` (word values: range, units, feed), `motion` (G0–G3 and arcs) and `setup`
//! (units, dwell, homing, G92, limits, overrides).

mod dispatch;
mod motion;
mod setup;
mod state;
mod values;

use heapless::Vec;

use crate::codes;
use crate::command::*;
use crate::diagnostic::{Error, ErrorCode, Warning, WarningCode};
use crate::options::{EMode, Options, Strictness};
use crate::plain_move::{self, PlainMove};
use crate::tokenizer::{tokenize_into, Tokens, Words};

use motion::{is_valid_feed, ArcWords};
use state::{State, Tags};

/// Most commands one line may produce.
pub const MAX_COMMANDS_PER_LINE: usize = 8;
/// Most warnings kept per line (further ones on the same line are dropped).
pub const MAX_WARNINGS_PER_LINE: usize = 4;

const MM_PER_INCH: f64 = 25.4;
const S_PER_MIN: f64 = 60.0;

/// Largest G/M code number accepted; larger ones are [`ErrorCode::NumberOutOfRange`].
const MAX_CODE_NUMBER: f64 = 99_999.0;
/// Largest tool number and arc turn count accepted.
const MAX_TOOL: f64 = 1_000_000.0;
const MAX_TURNS: f64 = 1_000.0;

/// What one line produced; reused across lines by the caller (no allocation).
#[derive(Debug, Default)]
pub struct LineOutput {
    /// Commands in program order.
    pub commands: Vec<Command, MAX_COMMANDS_PER_LINE>,
    pub warnings: Vec<Warning, MAX_WARNINGS_PER_LINE>,
    /// Every command code on the line, modal ones (G90, M82, G21) included, for statistics.
    pub codes: Vec<Code, MAX_COMMANDS_PER_LINE>,
    /// The line's words (reused buffer, so that no line copies them around).
    words: Words,
}

impl LineOutput {
    pub fn clear(&mut self) {
        self.commands.clear();
        self.warnings.clear();
        self.codes.clear();
    }
}
/// Modal G-code interpreter. See the module documentation for the rules.
#[derive(Debug, Clone)]
pub struct Interpreter {
    options: Options,
    state: State,
    tags: Tags,
}
/// Which G-code a command word is, after validation.
#[derive(Debug, Clone, Copy)]
struct Head {
    letter: u8,
    number: u32,
    subcode: Option<u8>,
    column: u32,
    /// Index of the word in the line.
    index: usize,
    /// Interpreted or recognised (see [`is_known`]).
    known: bool,
}

impl Head {
    fn code(&self) -> Code {
        Code::Word {
            letter: self.letter,
            number: self.number,
            subcode: self.subcode,
        }
    }
}

/// Per-line context: where errors point and where output goes.
struct Ctx<'o> {
    line: u32,
    /// Strict mode: suspicious input is an error rather than a warning.
    strict: bool,
    commands: &'o mut Vec<Command, MAX_COMMANDS_PER_LINE>,
    warnings: &'o mut Vec<Warning, MAX_WARNINGS_PER_LINE>,
    codes: &'o mut Vec<Code, MAX_COMMANDS_PER_LINE>,
}

impl Ctx<'_> {
    fn err(&self, column: u32, code: ErrorCode) -> Error {
        Error::new(self.line, column, code)
    }

    fn emit(&mut self, column: u32, kind: CommandKind) -> Result<(), Error> {
        let command = Command {
            line: self.line,
            kind,
        };
        self.commands.push(command).map_err(|_| {
            self.err(column, ErrorCode::TooManyCommands)
                .limit(MAX_COMMANDS_PER_LINE as f64)
        })
    }

    fn warn(&mut self, warning: Warning) {
        // A line with more warnings than the buffer holds loses the extra ones.
        let _ = self.warnings.push(warning);
    }

    fn count(&mut self, code: Code) {
        let _ = self.codes.push(code);
    }
}

impl Interpreter {
    pub fn new(options: Options) -> Self {
        Interpreter {
            options,
            state: State::default(),
            tags: Tags::default(),
        }
    }

    pub fn options(&self) -> &Options {
        &self.options
    }

    /// Current logical position (absolute mm).
    pub fn position(&self) -> Position {
        self.state.position
    }

    /// Modal feed rate, mm/s, `None` before the first F word.
    pub fn feed_mm_s(&self) -> Option<f64> {
        self.state.feed_mm_s
    }

    /// The slicer's estimate of the print's duration, s, if the file stated one so far.
    pub fn slicer_time_estimate_s(&self) -> Option<f64> {
        self.tags.time_estimate_s
    }

    /// Current layer index (see [`crate::Move::layer`]).
    pub fn layer(&self) -> u32 {
        if self.tags.marked() {
            self.tags.layer
        } else {
            self.state.z_layers.layer
        }
    }

    /// Active tool.
    pub fn tool(&self) -> u32 {
        self.state.tool
    }

    /// E mode the file stated (M82/M83), `None` if it has not (yet).
    pub fn stated_e_mode(&self) -> Option<EMode> {
        self.state.e_mode
    }

    /// Interprets one line (`bytes` without the line end, `line` 1-based). `out` is cleared
    /// first, then receives the line's commands, warnings and codes. On error `out.commands`
    /// is empty and the state is unchanged. A UTF-8 byte order mark at the start of line 1
    /// is skipped (columns count from after it).
    pub fn interpret_line(
        &mut self,
        bytes: &[u8],
        line: u32,
        out: &mut LineOutput,
    ) -> Result<(), Error> {
        out.clear();
        let bytes = skip_bom(bytes, line);
        if bytes.len() <= self.options.max_line_bytes {
            if let Some(mv) = plain_move::parse(bytes) {
                if self.plain_move(&mv, line, out) {
                    return Ok(());
                }
                out.clear();
            }
        }
        self.general(bytes, line, out)
    }

    /// [`Self::interpret_line`] without the plain-move fast path: every line through the
    /// tokenizer and the word interpreter. For the differential tests that hold the two
    /// paths equal; not part of the supported API.
    #[doc(hidden)]
    pub fn interpret_line_general(
        &mut self,
        bytes: &[u8],
        line: u32,
        out: &mut LineOutput,
    ) -> Result<(), Error> {
        self.general(skip_bom(bytes, line), line, out)
    }

    /// The general path on a line whose BOM, if any, is already skipped (so that it is
    /// skipped once only: a second BOM is an error on both paths).
    fn general(&mut self, bytes: &[u8], line: u32, out: &mut LineOutput) -> Result<(), Error> {
        out.clear();
        let LineOutput {
            commands,
            warnings,
            codes,
            words,
        } = out;
        let mut state = self.state;
        let mut ctx = Ctx {
            line,
            strict: self.options.strictness == Strictness::Strict,
            commands,
            warnings,
            codes,
        };
        match self.run_line(&mut state, bytes, words, &mut ctx) {
            Ok(comment) => {
                self.state = state;
                if let Some(comment) = comment {
                    self.tags.apply(comment);
                }
                Ok(())
            }
            Err(e) => {
                ctx.commands.clear();
                ctx.codes.clear();
                Err(e)
            }
        }
    }

    /// The fast path for a plain motion line ([`plain_move`]); `false` (with `out` to be
    /// cleared) when the line is outside what it models or its numbers would be an error,
    /// which the general path then reports.
    fn plain_move(&mut self, mv: &PlainMove<'_>, line: u32, out: &mut LineOutput) -> bool {
        // The word path's rules for every value (checked once, on the largest, in mm: every
        // word here is a length or a feed) and for F.
        if !self.in_range(mv.max_abs * Self::unit(&self.state)) {
            return false;
        }
        let feed = mv.get(plain_move::F);
        if feed.is_some_and(|f| !is_valid_feed(f)) {
            return false;
        }
        let LineOutput {
            commands,
            warnings,
            codes,
            ..
        } = out;
        let mut ctx = Ctx {
            line,
            strict: self.options.strictness == Strictness::Strict,
            commands,
            warnings,
            codes,
        };
        let head = Head {
            letter: b'G',
            number: u32::from(mv.code),
            subcode: None,
            column: 1,
            index: 0,
            known: true,
        };
        let axes = AxisValues {
            x: mv.get(plain_move::X),
            y: mv.get(plain_move::Y),
            z: mv.get(plain_move::Z),
            e: mv.get(plain_move::E),
        };
        // Arcs here are the I/J form; I/J on a line and the R form are left to the word path.
        let arc = if mv.code >= 2 {
            if !mv.has_offsets() {
                return false;
            }
            Some(ArcWords::Offsets {
                i: mv.get(plain_move::I),
                j: mv.get(plain_move::J),
            })
        } else if mv.has_offsets() {
            return false;
        } else {
            None
        };
        let mut state = self.state;
        ctx.count(head.code());
        match self.apply_motion(&mut state, &head, feed, axes, arc, &mut ctx) {
            Ok(()) => {
                self.state = state;
                if let Some(comment) = mv.comment {
                    self.tags.apply(comment);
                }
                true
            }
            Err(_) => false,
        }
    }

    /// Runs one line on `st`; returns its `;` comment for the annotations.
    fn run_line<'b>(
        &self,
        st: &mut State,
        bytes: &'b [u8],
        words: &mut Words,
        ctx: &mut Ctx<'_>,
    ) -> Result<Option<&'b [u8]>, Error> {
        if bytes.len() > self.options.max_line_bytes {
            let column = u32::try_from(self.options.max_line_bytes + 1).unwrap_or(u32::MAX);
            return Err(ctx
                .err(column, ErrorCode::LineTooLong)
                .value(bytes.len() as f64)
                .limit(self.options.max_line_bytes as f64));
        }
        let mut tokens = Tokens::default();
        tokenize_into(bytes, words, &mut tokens).map_err(|t| {
            let mut e = ctx.err(t.column, t.code);
            e.letter = t.letter;
            e.value = t.value.or(t.found.map(f64::from));
            e.limit = t.computed.map(f64::from);
            if t.code == ErrorCode::TooManyWords {
                e.limit = Some(crate::tokenizer::MAX_WORDS as f64);
            }
            e
        })?;
        if let Some(column) = tokens.unclosed_comment {
            ctx.warn(Warning::new(ctx.line, column, WarningCode::UnclosedComment));
        }
        if let Some(column) = tokens.nested_comment {
            // Read as one comment either way; RS274 has no nesting, so strict mode says so.
            if ctx.strict {
                ctx.warn(Warning::new(ctx.line, column, WarningCode::NestedComment));
            }
        }
        if let Some(column) = tokens.after_checksum {
            if ctx.strict {
                return Err(ctx.err(column, ErrorCode::TextAfterChecksum));
            }
            ctx.warn(Warning::new(
                ctx.line,
                column,
                WarningCode::TextAfterChecksum,
            ));
        }
        if let Some((column, letter)) = tokens.suspicious_exponent {
            if ctx.strict {
                return Err(ctx
                    .err(column, ErrorCode::SuspiciousExponent)
                    .letter(letter));
            }
            let mut w = Warning::new(ctx.line, column, WarningCode::SuspiciousExponent);
            w.letter = Some(letter);
            ctx.warn(w);
        }
        if let Some(n) = tokens.line_number {
            if !(0.0..=f64::from(u32::MAX)).contains(&n) || !is_whole(n) {
                return Err(ctx
                    .err(1, ErrorCode::NumberOutOfRange)
                    .letter(b'N')
                    .value(n));
            }
        }
        if let Some(ext) = tokens.extended {
            self.extended(&ext, ctx)?;
        } else if !words.is_empty() {
            self.words(st, words, ctx)?;
        }
        Ok(tokens.comment)
    }
}

/// The UTF-8 byte order mark some editors put at the start of a file.
const BOM: &[u8] = b"\xEF\xBB\xBF";

/// `bytes` without a leading byte order mark when it is the file's first line.
#[inline(always)]
fn skip_bom(bytes: &[u8], line: u32) -> &[u8] {
    if line == 1 {
        bytes.strip_prefix(BOM).unwrap_or(bytes)
    } else {
        bytes
    }
}

/// True when the code is interpreted or recognised (no unknown-code warning).
fn is_known(head: &Head) -> bool {
    match head.letter {
        b'G' => {
            matches!(
                (head.number, head.subcode),
                (0..=4 | 17..=21 | 28 | 90..=92, None)
            ) || codes::is_known_nonmotion_g(head.number)
        }
        b'M' => codes::is_known_m(head.number),
        _ => true,
    }
}

/// True for an integral value (`core` has no `f64::fract` without std); `v` is range-checked
/// by the caller so the cast is exact for integers.
fn is_whole(v: f64) -> bool {
    v == (v as i64) as f64
}

fn unknown(line: u32, head: &Head) -> Warning {
    let mut w = Warning::new(line, head.column, WarningCode::UnknownCode);
    w.letter = Some(head.letter);
    w.number = Some(head.number);
    w.subcode = head.subcode;
    w
}
