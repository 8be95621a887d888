//! Decimal number parsing for G-code words: bytes to correctly rounded `f64`, no allocation.
//!
//! G-code numbers are plain decimals: an optional sign, digits, an optional point and more
//! digits (`10`, `-2.5`, `.5`, `-0.`, `+1`, `100.`). There is no exponent: `E` is the extruder
//! axis, so `X1E5` is two words (the tokenizer flags the form as `suspicious_exponent`).
//!
//! # Algorithm
//! The digits are accumulated into a `u64` mantissa `m` (at most 19 digits, so it cannot
//! overflow) with `k` digits after the point, so that the value is `m / 10^k`. When `m ≤ 2^53`
//! and `k ≤ 22` both `m` and `10^k` are exact `f64`s, and one IEEE division of two exact
//! operands is correctly rounded (Clinger 1990, "How to read floating point numbers
//! accurately", the fast path). Every number a slicer writes (at most 15 significant digits)
//! takes this path. Anything else (more digits) is handed to
//! `core`'s `f64::from_str` on the same, already validated ASCII bytes, which is also correctly
//! rounded; it runs on the number's few bytes, never on the whole line.

/// Exact powers of ten representable in `f64` (10^0 ..= 10^22).
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Largest mantissa for which `m as f64` is exact.
const MAX_EXACT_MANTISSA: u64 = 1 << 53;

/// Significant digits kept in the `u64` mantissa (10^19 < 2^64).
const MAX_MANTISSA_DIGITS: u32 = 19;

/// Parses a decimal number at the start of `bytes`.
///
/// Returns the value and the number of bytes consumed, or `None` when `bytes` does not start
/// with a number (no digit before or after the optional point: `-`, `.`, `+.`).
#[inline]
pub fn parse_decimal(bytes: &[u8]) -> Option<(f64, usize)> {
    parse_decimal_at(bytes, 0)
}

const LO: u64 = 0x0101_0101_0101_0101;
const HI: u64 = 0x8080_8080_8080_8080;

/// High bit set in each byte of `w` that is not an ASCII digit (≥ 0x80, above b'9' or below
/// b'0'). Carries and borrows come only from flagged bytes and go only upward, so the lowest
/// flag is exact (higher ones may not be).
#[inline(always)]
fn non_digits(w: u64) -> u64 {
    (w | w.wrapping_add(LO * 0x46) | w.wrapping_sub(LO * 0x30)) & HI
}

/// The value of the first `n` (0 ..= 8) bytes of `w`, all ASCII digits, first byte most
/// significant; 0 for `n = 0`.
#[inline(always)]
fn swar_value(w: u64, n: u32) -> u64 {
    // The digit values moved to the top, so that the leading positions hold zeros (a shift
    // by 64 for `n = 0` leaves nothing).
    let d = (w.wrapping_sub(LO * 0x30))
        .checked_shl(8 * (8 - n))
        .unwrap_or(0);
    let d = (d.wrapping_mul(10).wrapping_add(d >> 8)) & 0x00FF_00FF_00FF_00FF;
    let d = (d.wrapping_mul(100).wrapping_add(d >> 16)) & 0x0000_FFFF_0000_FFFF;
    (d.wrapping_mul(10_000).wrapping_add(d >> 32)) & 0xFFFF_FFFF
}

/// The eight bytes of `line` from `at` as a little-endian word, zeros past the end of the
/// line (`at <= line.len()`); `None` when the line is shorter than eight bytes.
#[inline(always)]
fn load8(line: &[u8], at: usize) -> Option<u64> {
    let mut word = [0u8; 8];
    if let Some(chunk) = line.get(at..at + 8) {
        word.copy_from_slice(chunk);
        return Some(u64::from_le_bytes(word));
    }
    let tail = line.get(line.len().checked_sub(8)?..)?;
    word.copy_from_slice(tail);
    let missing = (at + 8 - line.len()) as u32; // 1 ..= 8 when `at <= len`
    Some(
        u64::from_le_bytes(word)
            .checked_shr(8 * missing)
            .unwrap_or(0),
    )
}

/// `-magnitude` when `negative` (so that `-0.` is negative zero, as `str::parse` gives).
#[inline(always)]
fn signed(magnitude: f64, negative: bool) -> f64 {
    if negative {
        -magnitude
    } else {
        magnitude
    }
}

/// [`parse_decimal`] of `line[start..]`; the whole line is passed so that a number near its
/// end can still be read with whole-word loads.
///
/// Fast path, without a loop: a number of at most seven digits before the point and seven
/// after it (`132.919`, `-0.3677`, `1760.23456`, `1`), on a line of at least eight bytes. One
/// eight-byte load at the first digit finds the integer digits (the first non-digit byte, from
/// per-byte tests on the whole word) and converts them at once; when that byte is the point,
/// a second load right after it does the same for the fraction. The mantissa `int·10^q +
/// fraction` is below 10^14, so it and `10^q` are exact and the one division is correctly
/// rounded, the same mantissa and division as [`parse_general`]'s, so the result is
/// bit-identical. Past the line's end the loads read zeros, which end the number as the line
/// end does. Anything else goes to the general path.
#[inline(always)]
pub(crate) fn parse_decimal_at(line: &[u8], start: usize) -> Option<(f64, usize)> {
    let first = *line.get(start)?;
    let negative = first == b'-';
    let sign = usize::from(negative || first == b'+');
    let at = start + sign;
    if let Some(w) = load8(line, at) {
        let n1 = non_digits(w).trailing_zeros() / 8; // 8 when all eight are digits
        if n1 < 8 {
            let int = swar_value(w, n1);
            if (w >> (8 * n1)) as u8 != b'.' {
                if n1 == 0 {
                    return None;
                }
                return Some((signed(int as i64 as f64, negative), sign + n1 as usize));
            }
            // The point is a byte of the line, so the fraction starts at most at its end.
            if let Some(w2) = load8(line, at + n1 as usize + 1) {
                let n2 = non_digits(w2).trailing_zeros() / 8;
                if n2 < 8 {
                    if n1 + n2 == 0 {
                        return None;
                    }
                    let mantissa = int * POW10_U64[n2 as usize] + swar_value(w2, n2);
                    // Below 2^53, so the signed conversion (one instruction, where `u64`
                    // takes several) is exact.
                    let magnitude = mantissa as i64 as f64 / POW10[n2 as usize];
                    return Some((signed(magnitude, negative), sign + (n1 + 1 + n2) as usize));
                }
            }
        }
    }
    parse_general(line.get(start..)?)
}

/// The digit-run parser behind [`parse_decimal_at`] for every number its fast path leaves.
fn parse_general(bytes: &[u8]) -> Option<(f64, usize)> {
    let negative = bytes.first() == Some(&b'-');
    let mut i = usize::from(matches!(bytes.first(), Some(b'-' | b'+')));
    // Integer part. Every digit (leading zeros too) is accumulated; more than
    // `MAX_MANTISSA_DIGITS` of them would overflow and send the number to the slow path.
    let (mut mantissa, digits, n) = digit_run(bytes, i, 0);
    i += n;
    // Fraction part: each digit scales the value down by ten.
    let mut fraction_digits: u32 = 0;
    if bytes.get(i) == Some(&b'.') {
        i += 1;
        let (m, f, n) = digit_run(bytes, i, mantissa);
        mantissa = m;
        fraction_digits = f;
        i += n;
    }
    let total = digits + fraction_digits;
    if total == 0 {
        return None;
    }
    let magnitude = if total <= MAX_MANTISSA_DIGITS
        && mantissa <= MAX_EXACT_MANTISSA
        && fraction_digits <= 22
    {
        mantissa as f64 / POW10[fraction_digits as usize]
    } else {
        slow_path(&bytes[..i])?.abs()
    };
    Some((signed(magnitude, negative), i))
}

/// Powers of ten 10^0 ..= 10^8 as integers (a digit run is appended to the mantissa by
/// multiplying by 10^count).
const POW10_U64: [u64; 9] = [
    1,
    10,
    100,
    1_000,
    10_000,
    100_000,
    1_000_000,
    10_000_000,
    100_000_000,
];

/// Appends the ASCII digits starting at `bytes[start]` to `mantissa` (wrapping, as `m * 10 +
/// d` per digit would); returns the new mantissa, the number of digits (saturating) and the
/// number of bytes they take.
///
/// Eight bytes are looked at a time when that many remain (SWAR): the first non-digit's
/// position is found from per-byte tests and the digits before it are combined in three
/// multiply steps; a shorter tail goes digit by digit. Both give the same mantissa.
#[inline(always)]
fn digit_run(bytes: &[u8], start: usize, mut mantissa: u64) -> (u64, u32, usize) {
    let mut i = start;
    let mut count: u32 = 0;
    while let Some(chunk) = bytes.get(i..i + 8) {
        let mut word = [0u8; 8];
        word.copy_from_slice(chunk);
        let w = u64::from_le_bytes(word);
        let n = non_digits(w).trailing_zeros() / 8; // 8 when all eight are digits
        if n == 0 {
            break;
        }
        mantissa = mantissa
            .wrapping_mul(POW10_U64[n as usize])
            .wrapping_add(swar_value(w, n));
        count = count.saturating_add(n);
        i += n as usize;
        if n < 8 {
            return (mantissa, count, i - start);
        }
    }
    while let Some(&b) = bytes.get(i) {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(d));
        count = count.saturating_add(1);
        i += 1;
    }
    (mantissa, count, i - start)
}

/// Correctly rounded conversion of a validated `[+-]digits[.digits]` slice by `core`.
#[cold]
#[inline(never)]
fn slow_path(number: &[u8]) -> Option<f64> {
    // The slice holds only ASCII sign, digits and one point, so it is valid UTF-8; `core`
    // rejects a bare trailing point on some versions, so the forms are normalised first.
    let text = core::str::from_utf8(number).ok()?;
    let text = text.strip_prefix('+').unwrap_or(text);
    let text = text.strip_suffix('.').unwrap_or(text);
    text.parse::<f64>().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Option<(f64, usize)> {
        parse_decimal(s.as_bytes())
    }

    #[test]
    fn forms() {
        assert_eq!(parse("10"), Some((10.0, 2)));
        assert_eq!(parse("-2.5Y"), Some((-2.5, 4)));
        assert_eq!(parse(".5"), Some((0.5, 2)));
        assert_eq!(parse("+1"), Some((1.0, 2)));
        assert_eq!(parse("100."), Some((100.0, 4)));
        let (z, n) = parse("-0.").unwrap();
        assert_eq!((z, n), (0.0, 3));
        assert!(z.is_sign_negative());
        assert_eq!(parse("1.2.3"), Some((1.2, 3)));
        assert_eq!(parse("5E3"), Some((5.0, 1)));
    }

    #[test]
    fn fast_path_agrees_with_the_general_path() {
        // Every string over a small alphabet up to six bytes, alone and inside lines with
        // text before and after it (so that loads near the line's end are covered).
        let alphabet = b"0159.-+X ";
        let mut texts: Vec<Vec<u8>> = vec![Vec::new()];
        let mut frontier: Vec<Vec<u8>> = vec![Vec::new()];
        for _ in 0..6 {
            let mut next = Vec::new();
            for t in &frontier {
                for &c in alphabet {
                    let mut u = t.clone();
                    u.push(c);
                    next.push(u);
                }
            }
            texts.extend(next.iter().cloned());
            frontier = next;
        }
        for extra in [
            "1234567",
            "0.000001",
            "12.345678",
            "99999999",
            "1234567.8",
            "1760.23456",
            "-1234567.1234567",
            "1234567.12345678",
            "12345678.1",
            "1.12345678",
            "0.1234567",
            "+.1234567",
            "-9999999.",
            "00000000.5",
            "7.",
        ] {
            texts.push(extra.as_bytes().to_vec());
        }
        for t in &texts {
            for (before, after) in [("", ""), ("G1 X", ""), ("G1 X", " Y2"), ("ABCDEFGHI", "7")] {
                let mut line = before.as_bytes().to_vec();
                line.extend_from_slice(t);
                line.extend_from_slice(after.as_bytes());
                let start = before.len();
                let fast = parse_decimal_at(&line, start);
                let general = parse_general(&line[start..]);
                assert_eq!(
                    fast.map(|(v, n)| (v.to_bits(), n)),
                    general.map(|(v, n)| (v.to_bits(), n)),
                    "{:?} at {start}",
                    core::str::from_utf8(&line)
                );
            }
        }
    }

    #[test]
    fn not_numbers() {
        assert_eq!(parse(""), None);
        assert_eq!(parse("-"), None);
        assert_eq!(parse("."), None);
        assert_eq!(parse("+."), None);
        assert_eq!(parse("X1"), None);
    }

    #[test]
    fn long_numbers_take_the_slow_path_and_stay_exact() {
        for s in [
            "123456789012345678901234567890",
            "0.1234567890123456789012345",
            "9007199254740993",
            "-0.000000000000000000000000000001",
            "12345678901234567890.5",
            "1.",
        ] {
            let (v, n) = parse(s).unwrap();
            assert_eq!(n, s.len());
            let expected: f64 = s.trim_end_matches('.').parse().unwrap();
            assert_eq!(v.to_bits(), expected.to_bits(), "{s}");
        }
    }
}
