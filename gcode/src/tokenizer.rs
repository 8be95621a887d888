//! Line tokenizer: one line's bytes to words, line number, checksum, comments; no allocation.
//!
//! Grammar handled (bytes, no UTF-8 validation; column = 1-based byte offset):
//! - words: a letter (either case) and an optional number, with or without spaces between
//!   words (`G1X10Y-2.5`) and optional spaces between letter and number (`X 10`); a letter
//!   with no number is a flag (`G28 X Y`, `M620 M`);
//! - `N<int>` as the first word: line number; `*<int>`: checksum, the XOR of every byte
//!   before the `*`; a wrong checksum is an error, a missing one is fine; anything after it
//!   but spaces and a `;` comment is reported in [`Tokens::after_checksum`];
//! - `;` comment to the end of the line (its text is kept for slicer annotations), `( )`
//!   comments anywhere, nested by depth (Skeinforge's `(... Space_(mm): 2.0 </setting>)`,
//!   [`Tokens::nested_comment`]), `%` program markers (a line starting with `%`);
//! - no exponents: `X1e5` is `X1 E5`, noted in [`Tokens::suspicious_exponent`]; `inf`/`nan`
//!   after a letter is [`ErrorCode::BadNumber`] at that letter;
//! - Klipper extended commands: a first word of two or more letters/underscores
//!   (`SET_VELOCITY_LIMIT ACCEL=500`, `EXCLUDE_OBJECT_START NAME=a`) is a name and raw
//!   `KEY=VALUE` parameters;
//! - commands whose argument is free text (`M117 Hello`, `M23 file.gco`, Bambu's
//!   `M1002 judge_flag ...`): everything after the code up to `;` is kept as raw text.

use crate::diagnostic::ErrorCode;
use crate::number::parse_decimal_at;

/// Most words one line may hold (a G1 has at most ~8; Bambu's longest M-codes 9).
pub const MAX_WORDS: usize = 32;

/// One letter/number word.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Word {
    /// Uppercase ASCII letter.
    pub letter: u8,
    /// The number, `None` for a bare letter (flag).
    pub value: Option<f64>,
    /// 1-based byte column of the letter.
    pub column: u32,
}

/// A Klipper-style extended command: `NAME KEY=VALUE ...`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Extended<'a> {
    /// The name as written (`[A-Za-z0-9_]+`).
    pub name: &'a [u8],
    /// Everything after the name up to the comment, untrimmed.
    pub params: &'a [u8],
    /// 1-based column of the name.
    pub column: u32,
}

impl<'a> Extended<'a> {
    /// The raw value of parameter `key` (case-insensitive), `None` when absent.
    pub fn param(&self, key: &str) -> Option<&'a [u8]> {
        self.param_at(key).map(|(value, _)| value)
    }

    /// [`Self::param`] and the 1-based column of the parameter's key on the line.
    pub fn param_at(&self, key: &str) -> Option<(&'a [u8], u32)> {
        let mut offset = 0; // of `item` in `params`
        for item in self.params.split(|b| b.is_ascii_whitespace()) {
            let at = offset;
            offset += item.len() + 1;
            let Some(eq) = item.iter().position(|&b| b == b'=') else {
                continue;
            };
            if item[..eq].eq_ignore_ascii_case(key.as_bytes()) {
                let column = self
                    .column
                    .saturating_add(u32::try_from(self.name.len() + at).unwrap_or(u32::MAX));
                return Some((&item[eq + 1..], column));
            }
        }
        None
    }
}

/// A tokenizer error: its code, the 1-based column and the letter or byte concerned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TokenError {
    pub code: ErrorCode,
    pub column: u32,
    pub letter: Option<u8>,
    /// Checksum found (for [`ErrorCode::ChecksumMismatch`]).
    pub found: Option<u32>,
    /// Checksum computed.
    pub computed: Option<u8>,
    /// The value concerned: the checksum as written (any size), or ±inf/NaN for an `inf` or
    /// `nan` where a number was expected.
    pub value: Option<f64>,
}

impl TokenError {
    fn new(code: ErrorCode, column: usize, letter: Option<u8>) -> Self {
        TokenError {
            code,
            column: column_of(column),
            letter,
            found: None,
            computed: None,
            value: None,
        }
    }
}

/// The words of one line, in a buffer the caller reuses from line to line.
pub type Words = heapless::Vec<Word, MAX_WORDS>;

/// Everything else found on one line (the words go to a [`Words`] buffer).
#[derive(Debug, Default)]
pub struct Tokens<'a> {
    /// `N` line number.
    pub line_number: Option<f64>,
    /// Checksum given after `*` (already verified to match).
    pub checksum: Option<u8>,
    pub extended: Option<Extended<'a>>,
    /// Free-text argument of a text command (`M117 Hello` → `Hello`), trimmed.
    pub text: Option<&'a [u8]>,
    /// Text after `;`, without the `;`.
    pub comment: Option<&'a [u8]>,
    /// The line is a `%` program marker.
    pub program_marker: bool,
    /// Column of a `(` that is never closed.
    pub unclosed_comment: Option<u32>,
    /// Column of the first `( )` comment that holds parentheses (read to its matching `)`).
    pub nested_comment: Option<u32>,
    /// Column of the first byte after the `*` checksum that is neither space nor comment
    /// (those bytes are not read as words).
    pub after_checksum: Option<u32>,
    /// Column and byte of the first `e`/`E` right after a number and followed by digits
    /// (`X1e5`): read as an E word, but it looks like an exponent.
    pub suspicious_exponent: Option<(u32, u8)>,
}

fn column_of(index: usize) -> u32 {
    u32::try_from(index + 1).unwrap_or(u32::MAX)
}

/// M-codes whose argument is free text rather than words.
fn takes_text(number: f64) -> bool {
    matches!(
        number as u32,
        0 | 1 | 16 | 23 | 28 | 30 | 32 | 117 | 118 | 862 | 928 | 1002
    ) && number >= 0.0
}

fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | b'\n' | 0x0B | 0x0C)
}

/// Tokenizes one line (without its line end; a trailing `\r` is tolerated); `words` is
/// cleared and receives the line's words.
pub fn tokenize<'a>(bytes: &'a [u8], words: &mut Words) -> Result<Tokens<'a>, TokenError> {
    let mut tokens = Tokens::default();
    tokenize_into(bytes, words, &mut tokens)?;
    Ok(tokens)
}

/// [`tokenize`] into a caller's `tokens` (which must be `Tokens::default()`), so that the
/// interpreter's hot path does not move the result around.
pub(crate) fn tokenize_into<'a>(
    bytes: &'a [u8],
    words: &mut Words,
    tokens: &mut Tokens<'a>,
) -> Result<(), TokenError> {
    words.clear();
    let mut i = 0;
    while i < bytes.len() && is_space(bytes[i]) {
        i += 1;
    }
    if bytes.get(i) == Some(&b'%') {
        tokens.program_marker = true;
        return Ok(());
    }
    let mut first_word = true;
    let len = bytes.len();
    while i < len {
        let b = bytes[i];
        // Letters first: most bytes at a word position start a word.
        if b.is_ascii_alphabetic() {
            let next = if i + 1 < len { bytes[i + 1] } else { b' ' };
            if first_word && (next.is_ascii_alphabetic() || next == b'_') {
                i = extended(bytes, i, tokens);
                continue;
            }
            let letter = b.to_ascii_uppercase();
            let column = column_of(i);
            let mut j = i + 1;
            if next == b' ' || next == b'\t' {
                while j < len && matches!(bytes[j], b' ' | b'\t') {
                    j += 1;
                }
            }
            let value = match bytes.get(j) {
                Some(&c) if c.is_ascii_digit() || matches!(c, b'.' | b'-' | b'+') => {
                    let Some((v, n)) = parse_decimal_at(bytes, j) else {
                        let mut e = TokenError::new(ErrorCode::BadNumber, i, Some(letter));
                        e.value = nonfinite(bytes, j);
                        return Err(e);
                    };
                    i = j + n;
                    if matches!(bytes.get(i), Some(b'e' | b'E'))
                        && tokens.suspicious_exponent.is_none()
                    {
                        let digits = match bytes.get(i + 1) {
                            Some(b'+' | b'-') => i + 2,
                            _ => i + 1,
                        };
                        if bytes.get(digits).is_some_and(u8::is_ascii_digit) {
                            tokens.suspicious_exponent = Some((column_of(i), bytes[i]));
                        }
                    }
                    Some(v)
                }
                Some(b'i' | b'I' | b'n' | b'N') if nonfinite(bytes, j).is_some() => {
                    let mut e = TokenError::new(ErrorCode::BadNumber, i, Some(letter));
                    e.value = nonfinite(bytes, j);
                    return Err(e);
                }
                _ => {
                    i += 1;
                    None
                }
            };
            if first_word && letter == b'N' && value.is_some() {
                tokens.line_number = value;
                continue;
            }
            first_word = false;
            words
                .push(Word {
                    letter,
                    value,
                    column,
                })
                .map_err(|_| TokenError::new(ErrorCode::TooManyWords, i, Some(letter)))?;
            if letter == b'M' && value.is_some_and(takes_text) {
                i = text(bytes, i, tokens)?;
            }
            // The usual single space before the next word, without the dispatch below.
            if bytes.get(i) == Some(&b' ') {
                i += 1;
            }
            continue;
        }
        match b {
            b' ' | b'\t' | b'\r' | b'\n' | 0x0B | 0x0C => i += 1,
            b';' => {
                tokens.comment = Some(&bytes[i + 1..]);
                break;
            }
            b'(' => match comment_end(bytes, i) {
                (Some(end), nested) => {
                    if nested && tokens.nested_comment.is_none() {
                        tokens.nested_comment = Some(column_of(i));
                    }
                    i = end;
                }
                (None, _) => {
                    tokens.unclosed_comment = Some(column_of(i));
                    break;
                }
            },
            b'*' => {
                let mut k = check_checksum(bytes, i, tokens)?;
                // Only spaces and a comment may follow; other bytes are not read as words,
                // and the interpreter reports them.
                while k < len && is_space(bytes[k]) {
                    k += 1;
                }
                if k < len && bytes[k] != b';' {
                    tokens.after_checksum = Some(column_of(k));
                }
                if let Some(semi) = bytes[k..].iter().position(|&c| c == b';') {
                    tokens.comment = Some(&bytes[k + semi + 1..]);
                }
                break;
            }
            b'0'..=b'9' | b'.' | b'-' | b'+' => {
                let letter = words.last().map(|w| w.letter);
                return Err(TokenError::new(ErrorCode::BadNumber, i, letter));
            }
            _ => return Err(TokenError::new(ErrorCode::UnknownWordLetter, i, Some(b))),
        }
    }
    Ok(())
}

/// The end (one past the matching `)`) of the `( )` comment opening at `open`, counting the
/// nesting depth (Skeinforge writes `(<setting> ... Space_(mm): 2.0 </setting>)`), and whether
/// it holds parentheses; `None` when it is never closed.
fn comment_end(bytes: &[u8], open: usize) -> (Option<usize>, bool) {
    let mut depth: u32 = 0;
    let mut nested = false;
    for (k, &c) in bytes.iter().enumerate().skip(open) {
        match c {
            b'(' => {
                depth += 1;
                nested |= depth > 1;
            }
            b')' => {
                depth -= 1;
                if depth == 0 {
                    return (Some(k + 1), nested);
                }
            }
            _ => {}
        }
    }
    (None, nested)
}

/// `inf`, `infinity` or `nan` (any case, optionally signed) as a whole word at `at`: the
/// value it would stand for; `None` for anything else. G-code numbers are never these.
fn nonfinite(bytes: &[u8], at: usize) -> Option<f64> {
    let rest = bytes.get(at..)?;
    let (negative, rest) = match rest.first() {
        Some(b'-') => (true, &rest[1..]),
        Some(b'+') => (false, &rest[1..]),
        _ => (false, rest),
    };
    let end = rest
        .iter()
        .position(|b| !b.is_ascii_alphabetic())
        .unwrap_or(rest.len());
    let word = &rest[..end];
    if word.eq_ignore_ascii_case(b"inf") || word.eq_ignore_ascii_case(b"infinity") {
        Some(if negative {
            f64::NEG_INFINITY
        } else {
            f64::INFINITY
        })
    } else if word.eq_ignore_ascii_case(b"nan") {
        Some(f64::NAN)
    } else {
        None
    }
}

/// Verifies the `*` checksum at `star`: the XOR of every byte before it. Returns the index
/// after its digits.
fn check_checksum(bytes: &[u8], star: usize, tokens: &mut Tokens<'_>) -> Result<usize, TokenError> {
    let computed = bytes[..star].iter().fold(0u8, |acc, &b| acc ^ b);
    let mut j = star + 1;
    let mut found: u32 = 0;
    while let Some(&c) = bytes.get(j) {
        if !c.is_ascii_digit() {
            break;
        }
        found = found.saturating_mul(10).saturating_add(u32::from(c - b'0'));
        j += 1;
    }
    if j == star + 1 {
        return Err(TokenError::new(ErrorCode::BadNumber, star, Some(b'*')));
    }
    if found != u32::from(computed) {
        let mut err = TokenError::new(ErrorCode::ChecksumMismatch, star, Some(b'*'));
        err.found = Some(found);
        err.computed = Some(computed);
        // The number as written, beyond `u32` too (correctly rounded past 2^53).
        err.value = crate::number::parse_decimal(&bytes[star + 1..j]).map(|(v, _)| v);
        return Err(err);
    }
    tokens.checksum = Some(computed);
    Ok(j)
}

/// Reads an extended command name and its parameters starting at `start`; returns the end.
fn extended<'a>(bytes: &'a [u8], start: usize, tokens: &mut Tokens<'a>) -> usize {
    let mut end = start;
    while end < bytes.len() && (bytes[end].is_ascii_alphanumeric() || bytes[end] == b'_') {
        end += 1;
    }
    let rest = &bytes[end..];
    let params_len = rest.iter().position(|&c| c == b';').unwrap_or(rest.len());
    tokens.extended = Some(Extended {
        name: &bytes[start..end],
        params: &rest[..params_len],
        column: column_of(start),
    });
    if params_len < rest.len() {
        tokens.comment = Some(&rest[params_len + 1..]);
    }
    bytes.len()
}

/// Takes the rest of the line up to `;` as the free text of a text command.
fn text<'a>(bytes: &'a [u8], start: usize, tokens: &mut Tokens<'a>) -> Result<usize, TokenError> {
    let rest = &bytes[start..];
    let len = rest.iter().position(|&c| c == b';').unwrap_or(rest.len());
    let mut body = &rest[..len];
    if len < rest.len() {
        tokens.comment = Some(&rest[len + 1..]);
    }
    // A trailing `*<digits>` is the checksum of the whole line, not part of the text.
    if let Some(star) = body.iter().rposition(|&c| c == b'*') {
        let tail = &body[star + 1..];
        if !tail.is_empty() && tail.iter().all(|c| c.is_ascii_digit() || is_space(*c)) {
            check_checksum(bytes, start + star, tokens)?;
            body = &body[..star];
        }
    }
    tokens.text = Some(body.trim_ascii());
    Ok(bytes.len())
}
