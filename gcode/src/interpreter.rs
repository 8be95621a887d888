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

use heapless::Vec;

use crate::annotation::{parse_annotation, Annotation};
use crate::arc::{self, ArcError};
use crate::codes;
use crate::command::*;
use crate::diagnostic::{Error, ErrorCode, Warning, WarningCode};
use crate::options::{EMode, Options, Strictness};
use crate::plain_move::{self, PlainMove};
use crate::tokenizer::{tokenize_into, Extended, Tokens, Word, Words};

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

/// Evidence for the E-mode warning on files that never state M82/M83.
#[derive(Debug, Clone, Copy, Default)]
struct EModeEvidence {
    /// Extruding-or-retracting XY moves seen under assumed absolute E.
    xy_e_moves: u32,
    /// Of those, moves whose E went backwards (a relative file read as absolute does this on
    /// about every other move; a real absolute file only on wipes).
    backward_moves: u32,
    /// Moves under assumed relative E whose E step is far too big for their length.
    huge_steps: u32,
    warned: bool,
}

/// The modal state carried from line to line (`Copy`: each line works on a copy, which is
/// kept only when the line has no error).
#[derive(Debug, Clone, Copy, Default)]
struct State {
    position: Position,
    inches: bool,
    relative_xyz: bool,
    /// M82/M83 as stated by the file, `None` until then.
    e_mode: Option<EMode>,
    feed_mm_s: Option<f64>,
    /// Motion mode for lines of bare axis words: 0, 1, 2 or 3.
    motion: Option<u8>,
    tool: u32,
    /// Units of the moves made so far, `None` before the first move.
    moves_in_inches: Option<bool>,
    evidence: EModeEvidence,
}

/// Slicer annotations in force, kept apart from [`State`] because they change only on
/// comment lines (and so need no copy per line).
#[derive(Debug, Clone, Default)]
struct Tags {
    feature: Feature,
    layer: u32,
    layer_marker_seen: bool,
}

impl Tags {
    /// Applies a slicer annotation found in a `;` comment.
    fn apply(&mut self, comment: &[u8]) {
        match parse_annotation(comment) {
            Some(Annotation::Feature(name)) => {
                self.feature = Feature::from_bytes_lossy(name);
            }
            Some(Annotation::LayerChange) => {
                self.layer = self.layer.saturating_add(1);
                self.layer_marker_seen = true;
            }
            Some(Annotation::LayerHeight) if !self.layer_marker_seen => {
                self.layer = self.layer.saturating_add(1);
            }
            _ => {}
        }
    }
}

/// Modal G-code interpreter. See the module documentation for the rules.
#[derive(Debug, Clone)]
pub struct Interpreter {
    options: Options,
    state: State,
    tags: Tags,
}

/// The parameter words of one command: its own run of words, plus (rarely) the runs of
/// parameterless mode codes on the same line.
struct Params<'w> {
    own: &'w [Word],
    extra: Vec<&'w [Word], MAX_COMMANDS_PER_LINE>,
}

impl<'w> Params<'w> {
    fn new(own: &'w [Word]) -> Self {
        Params {
            own,
            extra: Vec::new(),
        }
    }

    fn get(&self, letter: u8) -> Option<&'w Word> {
        if let Some(w) = self.own.iter().find(|w| w.letter == letter) {
            return Some(w);
        }
        self.extra
            .iter()
            .flat_map(|run| run.iter())
            .find(|w| w.letter == letter)
    }

    /// `get` for several letters in one pass over the command's own words (the runs of
    /// other codes are searched, as `get` does, only for letters the own words lack).
    fn get_many<const N: usize>(&self, letters: [u8; N]) -> [Option<&'w Word>; N] {
        let mut found: [Option<&'w Word>; N] = [None; N];
        for w in self.own {
            for (slot, &letter) in found.iter_mut().zip(letters.iter()) {
                if w.letter == letter && slot.is_none() {
                    *slot = Some(w);
                }
            }
        }
        if !self.extra.is_empty() {
            for (slot, &letter) in found.iter_mut().zip(letters.iter()) {
                if slot.is_none() {
                    *slot = self.get(letter);
                }
            }
        }
        found
    }

    fn has_any(&self, letters: &[u8]) -> bool {
        letters.iter().any(|&l| self.get(l).is_some())
    }
}

/// Where a G2/G3 finds its centre: the command's words (I, J, R, P, each checked where it is
/// used), or the I and J offsets of a plain arc line, already valid numbers (no R, one turn).
#[derive(Clone, Copy)]
enum ArcWords<'p, 'w> {
    Params(&'p Params<'w>),
    Offsets { i: Option<f64>, j: Option<f64> },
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

    /// Current layer index (0 before the first layer marker).
    pub fn layer(&self) -> u32 {
        self.tags.layer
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
    /// is empty and the state is unchanged.
    pub fn interpret_line(
        &mut self,
        bytes: &[u8],
        line: u32,
        out: &mut LineOutput,
    ) -> Result<(), Error> {
        out.clear();
        if bytes.len() <= self.options.max_line_bytes {
            if let Some(mv) = plain_move::parse(bytes) {
                if self.plain_move(&mv, line, out) {
                    return Ok(());
                }
                out.clear();
            }
        }
        self.interpret_line_general(bytes, line, out)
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
        // The word path's rules for every value (checked once, on the largest) and for F.
        if !self.in_range(mv.max_abs) {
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
            e.value = t.found.map(f64::from);
            e.limit = t.computed.map(f64::from);
            if t.code == ErrorCode::TooManyWords {
                e.limit = Some(crate::tokenizer::MAX_WORDS as f64);
            }
            e
        })?;
        if let Some(column) = tokens.unclosed_comment {
            ctx.warn(Warning::new(ctx.line, column, WarningCode::UnclosedComment));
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

    /// A Klipper extended command.
    fn extended(&self, ext: &Extended<'_>, ctx: &mut Ctx<'_>) -> Result<(), Error> {
        let mut name = heapless::String::<FEATURE_CAPACITY>::new();
        for &b in ext.name.iter().take(FEATURE_CAPACITY) {
            // The name is ASCII alphanumeric or `_`, so every push fits and is valid UTF-8.
            let _ = name.push(b.to_ascii_uppercase() as char);
        }
        let code = Code::Extended(name);
        ctx.count(code.clone());
        if ext.name.eq_ignore_ascii_case(b"SET_VELOCITY_LIMIT") {
            let get = |key: &str| -> Result<Option<f64>, Error> {
                match ext.param(key) {
                    None => Ok(None),
                    Some(raw) => match crate::number::parse_decimal(raw) {
                        Some((v, n)) if n == raw.len() && v.abs() <= self.options.max_value => {
                            Ok(Some(v))
                        }
                        Some((v, n)) if n == raw.len() => Err(ctx
                            .err(ext.column, ErrorCode::NumberOutOfRange)
                            .value(v)
                            .limit(self.options.max_value)),
                        _ => Err(ctx.err(ext.column, ErrorCode::BadNumber)),
                    },
                }
            };
            let limit = LimitChange::VelocityLimit {
                velocity_mm_s: get("VELOCITY")?,
                accel_mm_s2: get("ACCEL")?,
                accel_to_decel_mm_s2: get("ACCEL_TO_DECEL")?,
                square_corner_velocity_mm_s: get("SQUARE_CORNER_VELOCITY")?,
                minimum_cruise_ratio: get("MINIMUM_CRUISE_RATIO")?,
            };
            ctx.emit(ext.column, CommandKind::Limits(limit))
        } else {
            ctx.emit(ext.column, CommandKind::NonMotion { code })
        }
    }

    /// A line of letter/number words: split into commands, then run each in order.
    fn words(&self, st: &mut State, words: &[Word], ctx: &mut Ctx<'_>) -> Result<(), Error> {
        let mut heads: Vec<Head, MAX_COMMANDS_PER_LINE> = Vec::new();
        for (index, w) in words.iter().enumerate() {
            // The words after a code this interpreter does not know are its parameters, even
            // when they look like commands (Bambu's `M1006 A0 ... M60 E37`): only known codes
            // share a line with others (`M05 M30`, `G53 G90 G40`).
            if heads.last().is_some_and(|h| !h.known) {
                break;
            }
            let is_head = match w.letter {
                b'G' | b'M' => w.value.is_some() || index == 0,
                b'T' => heads.is_empty() && w.value.is_some(),
                _ => false,
            };
            if is_head {
                let head = self.head(w, index, ctx)?;
                heads.push(head).map_err(|_| {
                    ctx.err(w.column, ErrorCode::TooManyCommands)
                        .limit(MAX_COMMANDS_PER_LINE as f64)
                })?;
            }
        }
        let run_of = |k: usize| -> &[Word] {
            let start = heads[k].index + 1;
            let end = heads.get(k + 1).map_or(words.len(), |h| h.index);
            &words[start..end]
        };
        let orphans = &words[..heads.first().map_or(words.len(), |h| h.index)];
        let motion_head = heads
            .iter()
            .position(|h| h.letter == b'G' && h.number <= 3 && h.subcode.is_none());

        if heads.is_empty() {
            return self.orphan_line(st, orphans, ctx);
        }
        if !orphans.is_empty() {
            ctx.warn(Warning::new(
                ctx.line,
                orphans[0].column,
                WarningCode::WordsWithoutCommand,
            ));
        }
        for (k, head) in heads.iter().enumerate() {
            let parameterless = head.letter == b'G'
                && head.subcode.is_none()
                && codes::is_parameterless_g(head.number);
            let own = if !parameterless || motion_head.is_none() {
                run_of(k)
            } else {
                &[]
            };
            let mut params = Params::new(own);
            if Some(k) == motion_head && heads.len() > 1 {
                for (j, other) in heads.iter().enumerate() {
                    let other_parameterless = other.letter == b'G'
                        && other.subcode.is_none()
                        && codes::is_parameterless_g(other.number);
                    if j != k && other_parameterless {
                        let _ = params.extra.push(run_of(j));
                    }
                }
            }
            ctx.count(head.code());
            self.command(st, head, &params, ctx)?;
        }
        Ok(())
    }

    /// Validates a G/M/T word as a command code.
    fn head(&self, w: &Word, index: usize, ctx: &Ctx<'_>) -> Result<Head, Error> {
        let value = w
            .value
            .ok_or_else(|| ctx.err(w.column, ErrorCode::BadNumber).letter(w.letter))?;
        let max = if w.letter == b'T' {
            MAX_TOOL
        } else {
            MAX_CODE_NUMBER
        };
        if !(0.0..=max).contains(&value) || (w.letter == b'T' && !is_whole(value)) {
            return Err(ctx
                .err(w.column, ErrorCode::NumberOutOfRange)
                .letter(w.letter)
                .value(value)
                .limit(max));
        }
        let number = value as u32;
        // Round the first decimal to the nearest tenth (values here are in 0..=MAX_CODE_NUMBER).
        let tenths = (((value - f64::from(number)) * 10.0 + 0.5) as u32) as f64;
        let subcode = if tenths > 0.0 {
            Some(tenths.min(9.0) as u8)
        } else {
            None
        };
        let mut head = Head {
            letter: w.letter,
            number,
            subcode,
            column: w.column,
            index,
            known: true,
        };
        head.known = is_known(&head);
        Ok(head)
    }

    /// A line with no command word: bare axis words continue the modal motion (CNC style),
    /// a bare F sets the feed, anything else is a warning.
    fn orphan_line(&self, st: &mut State, words: &[Word], ctx: &mut Ctx<'_>) -> Result<(), Error> {
        let params = Params::new(words);
        if params.has_any(b"XYZEIJR") {
            if let Some(motion) = st.motion {
                let head = Head {
                    letter: b'G',
                    number: u32::from(motion),
                    subcode: None,
                    column: words[0].column,
                    index: 0,
                    known: true,
                };
                return self.motion(st, &head, &params, ctx);
            }
        } else if params.get(b'F').is_some() {
            self.feed(st, &params, ctx)?;
            if words.iter().all(|w| w.letter == b'F') {
                return Ok(());
            }
        }
        ctx.warn(Warning::new(
            ctx.line,
            words[0].column,
            WarningCode::WordsWithoutCommand,
        ));
        Ok(())
    }

    fn command(
        &self,
        st: &mut State,
        head: &Head,
        params: &Params<'_>,
        ctx: &mut Ctx<'_>,
    ) -> Result<(), Error> {
        let column = head.column;
        match (head.letter, head.number, head.subcode) {
            (b'G', 0..=3, None) => self.motion(st, head, params, ctx),
            (b'G', 4, None) => {
                let p_ms = self.opt(params, b'P', ctx)?;
                let seconds = match (self.opt(params, b'S', ctx)?, p_ms) {
                    (Some(s), _) => s,
                    (None, Some(p_ms)) => p_ms / 1000.0,
                    (None, None) => 0.0,
                };
                if seconds < 0.0 {
                    return Err(ctx
                        .err(column, ErrorCode::NumberOutOfRange)
                        .letter(b'P')
                        .value(seconds));
                }
                ctx.emit(
                    column,
                    CommandKind::Dwell {
                        duration_s: seconds,
                        p_ms,
                    },
                )
            }
            (b'G', 17, None) => Ok(()),
            (b'G', 18 | 19, None) => Err(ctx.err(column, ErrorCode::UnsupportedPlane)),
            (b'G', 20 | 21, None) => {
                let inches = head.number == 20;
                if st.moves_in_inches.is_some_and(|was| was != inches) {
                    return Err(ctx.err(column, ErrorCode::UnitsMixed));
                }
                st.inches = inches;
                Ok(())
            }
            (b'G', 28, None) => self.home(st, head, params, ctx),
            (b'G', 90, None) => {
                st.relative_xyz = false;
                Ok(())
            }
            (b'G', 91, None) => {
                st.relative_xyz = true;
                Ok(())
            }
            (b'G', 92, None) => self.set_position(st, head, params, ctx),
            (b'G', _, _) => {
                if !head.known {
                    ctx.warn(unknown(ctx.line, head));
                }
                ctx.emit(column, CommandKind::NonMotion { code: head.code() })
            }
            (b'M', 82, None) => {
                st.e_mode = Some(EMode::Absolute);
                Ok(())
            }
            (b'M', 83, None) => {
                st.e_mode = Some(EMode::Relative);
                Ok(())
            }
            (b'M', 201 | 203 | 204 | 205, None) => self.limits(st, head, params, ctx),
            // A bare `S` (Bambu's `M221 S`: endstop state) is not an override.
            (b'M', 220 | 221, None) if params.get(b'S').is_some_and(|w| w.value.is_none()) => {
                ctx.emit(column, CommandKind::NonMotion { code: head.code() })
            }
            (b'M', 220 | 221, None) => match self.opt(params, b'S', ctx)? {
                Some(percent) if percent >= 0.0 => {
                    let kind = if head.number == 220 {
                        CommandKind::FeedOverride { percent }
                    } else {
                        CommandKind::FlowOverride { percent }
                    };
                    ctx.emit(column, kind)
                }
                Some(percent) => Err(ctx
                    .err(column, ErrorCode::NumberOutOfRange)
                    .letter(b'S')
                    .value(percent)),
                None => ctx.emit(column, CommandKind::NonMotion { code: head.code() }),
            },
            (b'M', _, _) => {
                if !head.known {
                    ctx.warn(unknown(ctx.line, head));
                }
                ctx.emit(column, CommandKind::NonMotion { code: head.code() })
            }
            (_, tool, _) => {
                st.tool = tool;
                ctx.emit(column, CommandKind::ToolChange { tool })
            }
        }
    }

    /// Mm per program unit.
    fn unit(st: &State) -> f64 {
        if st.inches {
            MM_PER_INCH
        } else {
            1.0
        }
    }

    /// The value of an optional parameter; a bare letter is a bad number.
    fn opt(&self, params: &Params<'_>, letter: u8, ctx: &Ctx<'_>) -> Result<Option<f64>, Error> {
        match params.get(letter) {
            None => Ok(None),
            Some(w) => self.value(w, ctx).map(Some),
        }
    }

    /// A number within [`Options::max_value`] (NaN is not).
    fn in_range(&self, v: f64) -> bool {
        v.abs() <= self.options.max_value
    }

    fn value(&self, w: &Word, ctx: &Ctx<'_>) -> Result<f64, Error> {
        let v = w
            .value
            .ok_or_else(|| ctx.err(w.column, ErrorCode::BadNumber).letter(w.letter))?;
        if self.in_range(v) {
            Ok(v)
        } else {
            Err(ctx
                .err(w.column, ErrorCode::NumberOutOfRange)
                .letter(w.letter)
                .value(v)
                .limit(self.options.max_value))
        }
    }

    /// A length parameter in mm (scaled under G20).
    fn opt_mm(
        &self,
        st: &State,
        params: &Params<'_>,
        letter: u8,
        ctx: &Ctx<'_>,
    ) -> Result<Option<f64>, Error> {
        Ok(self.opt(params, letter, ctx)?.map(|v| v * Self::unit(st)))
    }

    /// Sets the modal feed from an F word, if any.
    fn feed(&self, st: &mut State, params: &Params<'_>, ctx: &Ctx<'_>) -> Result<(), Error> {
        self.feed_word(st, params.get(b'F'), ctx)
    }

    /// Sets the modal feed from the F word `word`, if any.
    fn feed_word(&self, st: &mut State, word: Option<&Word>, ctx: &Ctx<'_>) -> Result<(), Error> {
        if let Some(w) = word {
            let f = self.feed_value(w, ctx)?;
            Self::set_feed(st, f);
        }
        Ok(())
    }

    /// The value of an F word: a number within `max_value` and above zero.
    fn feed_value(&self, w: &Word, ctx: &Ctx<'_>) -> Result<f64, Error> {
        let f = self.value(w, ctx)?;
        if !is_valid_feed(f) {
            return Err(ctx
                .err(w.column, ErrorCode::NumberOutOfRange)
                .letter(b'F')
                .value(f)
                .limit(0.0));
        }
        Ok(f)
    }

    /// Sets the modal feed from a valid F value in program units per minute.
    fn set_feed(st: &mut State, f: f64) {
        st.feed_mm_s = Some(f * Self::unit(st) / S_PER_MIN);
    }

    /// G0/G1/G2/G3 from words: validates the F, X, Y, Z, E words, then [`Self::apply_motion`].
    fn motion(
        &self,
        st: &mut State,
        head: &Head,
        params: &Params<'_>,
        ctx: &mut Ctx<'_>,
    ) -> Result<(), Error> {
        let [f_word, x_word, y_word, z_word, e_word] = params.get_many(*b"FXYZE");
        let feed = f_word.map(|w| self.feed_value(w, ctx)).transpose()?;
        let value = |word: Option<&Word>| word.map(|w| self.value(w, ctx)).transpose();
        let axes = AxisValues {
            x: value(x_word)?,
            y: value(y_word)?,
            z: value(z_word)?,
            e: value(e_word)?,
        };
        let arc = (head.number >= 2).then_some(ArcWords::Params(params));
        self.apply_motion(st, head, feed, axes, arc, ctx)
    }

    /// G0/G1/G2/G3 once its words are valid numbers: `feed` is a valid F (program units per
    /// minute), `axes` the X, Y, Z, E values as written (program units, absolute or relative),
    /// `arc` the centre words of a G2/G3 (`None` for G0/G1). Shared by the word path and the
    /// plain-move fast path ([`crate::plain_move`]), so that both make the same move.
    fn apply_motion(
        &self,
        st: &mut State,
        head: &Head,
        feed: Option<f64>,
        axes: AxisValues,
        arc: Option<ArcWords<'_, '_>>,
        ctx: &mut Ctx<'_>,
    ) -> Result<(), Error> {
        let code = head.number as u8;
        st.motion = Some(code);
        if let Some(f) = feed {
            Self::set_feed(st, f);
        }
        let unit = Self::unit(st);
        let from = st.position;
        let e_relative =
            st.relative_xyz || st.e_mode.unwrap_or(self.options.default_e_mode) == EMode::Relative;
        let axis = |value: Option<f64>, current: f64, relative: bool| -> Option<f64> {
            value.map(|v| {
                let mm = v * unit;
                if relative {
                    current + mm
                } else {
                    mm
                }
            })
        };
        let x = axis(axes.x, from.x_mm, st.relative_xyz);
        let y = axis(axes.y, from.y_mm, st.relative_xyz);
        let z = axis(axes.z, from.z_mm, st.relative_xyz);
        let e = axis(axes.e, from.e_mm, e_relative);
        let is_arc = arc.is_some();
        if !is_arc && x.is_none() && y.is_none() && z.is_none() && e.is_none() {
            return Ok(()); // `G1 F1500`: feed only
        }
        let feed_mm_s = st
            .feed_mm_s
            .ok_or_else(|| ctx.err(head.column, ErrorCode::FeedMissing))?;
        let to = Position {
            x_mm: x.unwrap_or(from.x_mm),
            y_mm: y.unwrap_or(from.y_mm),
            z_mm: z.unwrap_or(from.z_mm),
            e_mm: e.unwrap_or(from.e_mm),
        };
        let geometry = match arc {
            Some(words) => self.arc_geometry(st, head, words, from, to, ctx)?,
            None => Geometry::Line,
        };
        let xy_moves = is_arc || to.x_mm != from.x_mm || to.y_mm != from.y_mm;
        let de = to.e_mm - from.e_mm;
        let kind = if de > 0.0 && xy_moves {
            MoveKind::Deposition
        } else if de > 0.0 {
            MoveKind::Prime
        } else if de < 0.0 {
            MoveKind::Retract
        } else {
            MoveKind::Travel
        };
        if e.is_some() && xy_moves && st.e_mode.is_none() && !st.relative_xyz {
            let xy_mm = match geometry {
                Geometry::Arc {
                    radius_mm,
                    sweep_rad,
                    ..
                } => radius_mm * sweep_rad.abs(),
                Geometry::Line => (to.x_mm - from.x_mm).hypot_or(to.y_mm - from.y_mm),
            };
            self.gather_e_evidence(st, de, xy_mm, head.column, ctx);
        }
        st.moves_in_inches = Some(st.inches);
        st.position = to;
        let mv = Move {
            from,
            to,
            geometry,
            feed_mm_s,
            rapid: code == 0,
            kind,
            tool: st.tool,
            feature: self.tags.feature,
            layer: self.tags.layer,
        };
        ctx.emit(head.column, CommandKind::Move(mv))
    }

    fn arc_geometry(
        &self,
        st: &State,
        head: &Head,
        words: ArcWords<'_, '_>,
        from: Position,
        to: Position,
        ctx: &mut Ctx<'_>,
    ) -> Result<Geometry, Error> {
        let clockwise = head.number == 2;
        let (i, j, r, turns) = match words {
            ArcWords::Params(params) => {
                let i = self.opt_mm(st, params, b'I', ctx)?;
                let j = self.opt_mm(st, params, b'J', ctx)?;
                let r = self.opt_mm(st, params, b'R', ctx)?;
                let turns = match params.get(b'P') {
                    None => 1,
                    Some(w) => {
                        let p = self.value(w, ctx)?;
                        if !(0.0..=MAX_TURNS).contains(&p) || !is_whole(p) {
                            return Err(ctx
                                .err(w.column, ErrorCode::NumberOutOfRange)
                                .letter(b'P')
                                .value(p)
                                .limit(MAX_TURNS));
                        }
                        (p as u32).max(1)
                    }
                };
                (i, j, r, turns)
            }
            ArcWords::Offsets { i, j } => {
                let unit = Self::unit(st);
                (i.map(|v| v * unit), j.map(|v| v * unit), None, 1)
            }
        };
        let tol = (
            self.options.arc_radius_tolerance_mm,
            self.options.arc_radius_tolerance_ratio,
        );
        let (start, end) = ((from.x_mm, from.y_mm), (to.x_mm, to.y_mm));
        let result = if i.is_some() || j.is_some() {
            let offset = (i.unwrap_or(0.0), j.unwrap_or(0.0));
            arc::from_center(start, end, offset, clockwise, turns, tol)
        } else if let Some(r) = r {
            match arc::from_radius(start, end, r, clockwise, turns, tol) {
                // Lenient mode does what Marlin does with an R too small for its chord: a half
                // circle on the chord (centre at its midpoint), with a warning. Strict mode
                // reports the error.
                Err(ArcError::EndTooFar {
                    chord_mm,
                    diameter_mm,
                }) if self.options.strictness == Strictness::Lenient => {
                    let mut w = Warning::new(ctx.line, head.column, WarningCode::ArcEndTooFar);
                    w.value = Some(chord_mm);
                    w.limit = Some(diameter_mm);
                    ctx.warn(w);
                    let half = libm_copysign(chord_mm / 2.0, r);
                    arc::from_radius(start, end, half, clockwise, turns, tol)
                }
                other => other,
            }
        } else {
            return Err(ctx.err(head.column, ErrorCode::ArcNoCenter));
        };
        match result {
            Ok(a) => Ok(Geometry::Arc {
                center_x_mm: a.center_x_mm,
                center_y_mm: a.center_y_mm,
                radius_mm: a.radius_mm,
                clockwise,
                sweep_rad: a.sweep_rad,
            }),
            Err(ArcError::RadiusMismatch {
                difference_mm,
                tolerance_mm,
            }) => Err(ctx
                .err(head.column, ErrorCode::ArcRadiusMismatch)
                .value(difference_mm)
                .limit(tolerance_mm)),
            Err(ArcError::EndTooFar {
                chord_mm,
                diameter_mm,
            }) => Err(ctx
                .err(head.column, ErrorCode::ArcEndTooFar)
                .value(chord_mm)
                .limit(diameter_mm)),
            Err(ArcError::Degenerate) => Err(ctx.err(head.column, ErrorCode::ArcDegenerate)),
        }
    }

    /// The E-mode heuristic (files that never state M82/M83), see [`EModeEvidence`].
    fn gather_e_evidence(
        &self,
        st: &mut State,
        de: f64,
        xy_mm: f64,
        column: u32,
        ctx: &mut Ctx<'_>,
    ) {
        let ev = &mut st.evidence;
        if ev.warned {
            return;
        }
        let looks_relative = match self.options.default_e_mode {
            EMode::Absolute => {
                ev.xy_e_moves += 1;
                if de < 0.0 {
                    ev.backward_moves += 1;
                }
                ev.backward_moves >= 8 && ev.backward_moves * 4 >= ev.xy_e_moves
            }
            EMode::Relative => {
                if de > 10.0_f64.max(10.0 * xy_mm) {
                    ev.huge_steps += 1;
                }
                false
            }
        };
        let looks_absolute = ev.huge_steps >= 3;
        if looks_relative || looks_absolute {
            ev.warned = true;
            let mut w = Warning::new(ctx.line, column, WarningCode::EModeSuspect);
            w.looks_relative = looks_relative;
            ctx.warn(w);
        }
    }

    /// G28.
    fn home(
        &self,
        st: &mut State,
        head: &Head,
        params: &Params<'_>,
        ctx: &mut Ctx<'_>,
    ) -> Result<(), Error> {
        let axes = AxisMask {
            x: params.get(b'X').is_some(),
            y: params.get(b'Y').is_some(),
            z: params.get(b'Z').is_some(),
            e: false,
        };
        let all = !(axes.x || axes.y || axes.z);
        if all || axes.x {
            st.position.x_mm = 0.0;
        }
        if all || axes.y {
            st.position.y_mm = 0.0;
        }
        if all || axes.z {
            st.position.z_mm = 0.0;
        }
        ctx.emit(
            head.column,
            CommandKind::Home {
                axes,
                position: st.position,
            },
        )
    }

    /// G92: a bare axis letter (`G92 E`) sets it to 0; no axes sets all four to 0.
    fn set_position(
        &self,
        st: &mut State,
        head: &Head,
        params: &Params<'_>,
        ctx: &mut Ctx<'_>,
    ) -> Result<(), Error> {
        let unit = Self::unit(st);
        let mut axes = AxisMask::default();
        let get = |letter: u8, flag: &mut bool| -> Result<Option<f64>, Error> {
            match params.get(letter) {
                None => Ok(None),
                Some(w) if w.value.is_none() => {
                    *flag = true;
                    Ok(Some(0.0))
                }
                Some(w) => {
                    *flag = true;
                    Ok(Some(self.value(w, ctx)? * unit))
                }
            }
        };
        let x = get(b'X', &mut axes.x)?;
        let y = get(b'Y', &mut axes.y)?;
        let z = get(b'Z', &mut axes.z)?;
        let e = get(b'E', &mut axes.e)?;
        if !(axes.x || axes.y || axes.z || axes.e) {
            axes = AxisMask {
                x: true,
                y: true,
                z: true,
                e: true,
            };
        }
        let p = &mut st.position;
        if axes.x {
            p.x_mm = x.unwrap_or(0.0);
        }
        if axes.y {
            p.y_mm = y.unwrap_or(0.0);
        }
        if axes.z {
            p.z_mm = z.unwrap_or(0.0);
        }
        if axes.e {
            p.e_mm = e.unwrap_or(0.0);
        }
        ctx.emit(head.column, CommandKind::SetPosition { position: *p, axes })
    }

    /// M201/M203/M204/M205.
    fn limits(
        &self,
        st: &State,
        head: &Head,
        params: &Params<'_>,
        ctx: &mut Ctx<'_>,
    ) -> Result<(), Error> {
        let mm = |letter: u8| self.opt_mm(st, params, letter, ctx);
        let axes = || -> Result<AxisValues, Error> {
            Ok(AxisValues {
                x: mm(b'X')?,
                y: mm(b'Y')?,
                z: mm(b'Z')?,
                e: mm(b'E')?,
            })
        };
        let change = match head.number {
            201 => LimitChange::MaxAcceleration(axes()?),
            203 => LimitChange::MaxFeedRate(axes()?),
            204 => {
                let s = mm(b'S')?;
                LimitChange::Acceleration {
                    print_mm_s2: mm(b'P')?.or(s),
                    retract_mm_s2: mm(b'R')?,
                    travel_mm_s2: mm(b'T')?.or(s),
                }
            }
            _ => LimitChange::Jerk {
                jerk_mm_s: axes()?,
                junction_deviation_mm: mm(b'J')?,
                min_feed_mm_s: mm(b'S')?,
                min_travel_feed_mm_s: mm(b'T')?,
            },
        };
        ctx.emit(head.column, CommandKind::Limits(change))
    }
}

/// `hypot` that also builds without std (see `nostd_math`).
trait HypotOr {
    fn hypot_or(self, other: f64) -> f64;
}

impl HypotOr for f64 {
    #[cfg(feature = "std")]
    fn hypot_or(self, other: f64) -> f64 {
        self.hypot(other)
    }
    #[cfg(not(feature = "std"))]
    fn hypot_or(self, other: f64) -> f64 {
        crate::nostd_math::hypot(self, other)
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

/// An F value the interpreter accepts: above zero (NaN is not).
fn is_valid_feed(f: f64) -> bool {
    f > 0.0
}

/// `f64::copysign` without std.
fn libm_copysign(magnitude: f64, sign: f64) -> f64 {
    if sign.is_sign_negative() {
        -magnitude.abs()
    } else {
        magnitude.abs()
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
