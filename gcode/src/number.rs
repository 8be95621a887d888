//! Decimal number parsing for G-code words: bytes to correctly rounded `f64`, no allocation.
//!
//! G-code numbers are plain decimals: an optional sign, digits, an optional point and more
//! digits (`10`, `-2.5`, `.5`, `-0.`, `+1`, `100.`). There is no exponent: `E` is the extruder
//! axis, so `X1E5` is two words.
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
    Some((if negative { -magnitude } else { magnitude }, i))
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
    const LO: u64 = 0x0101_0101_0101_0101;
    const HI: u64 = 0x8080_8080_8080_8080;
    let mut i = start;
    let mut count: u32 = 0;
    while let Some(chunk) = bytes.get(i..i + 8) {
        let mut word = [0u8; 8];
        word.copy_from_slice(chunk);
        let w = u64::from_le_bytes(word);
        // A byte is flagged when it is ≥ 0x80, above b'9' or below b'0'. Carries and borrows
        // only come from flagged bytes and only go upward, so the lowest flag is exact.
        let flags = (w | w.wrapping_add(LO * 0x46) | w.wrapping_sub(LO * 0x30)) & HI;
        let n = if flags == 0 {
            8
        } else {
            flags.trailing_zeros() / 8
        };
        if n == 0 {
            break;
        }
        // The `n` digit values, moved to the top so that leading positions hold zeros; byte
        // 0 (the first digit) is the most significant.
        let d = (w.wrapping_sub(LO * 0x30)) << (8 * (8 - n));
        let d = (d.wrapping_mul(10).wrapping_add(d >> 8)) & 0x00FF_00FF_00FF_00FF;
        let d = (d.wrapping_mul(100).wrapping_add(d >> 16)) & 0x0000_FFFF_0000_FFFF;
        let d = (d.wrapping_mul(10_000).wrapping_add(d >> 32)) & 0xFFFF_FFFF;
        mantissa = mantissa.wrapping_mul(POW10_U64[n as usize]).wrapping_add(d);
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
