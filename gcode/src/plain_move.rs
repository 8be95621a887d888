//! Fast path for the lines slicers write most: `G0`/`G1`/`G2`/`G3` and a few axis words.
//!
//! Nine lines in ten of a slicer file look like `G1 X151.76 Y121.071 E2.8574` (or, from arc
//! fitting, `G3 X59.352 Y59.547 I6.042 J6.215 E.04661`). The general path tokenizes such a
//! line into a word buffer, splits it into commands, looks each parameter up and validates
//! it; this module recognises the plain form directly from the bytes and hands the numbers to
//! the same [`apply_motion`](crate::interpreter) the general path ends in.
//!
//! # Contract
//! [`parse`] accepts a line only when the general path would read it as exactly these words:
//! - `G0 `, `G1 `, `G2 ` or `G3 ` at byte 0 (uppercase, one digit, a space);
//! - then words `X`, `Y`, `Z`, `E`, `F`, `I` or `J` (uppercase), each letter at most once, the
//!   number right after the letter, each word followed by spaces, a `;` comment or the end of
//!   the line.
//!
//! Anything else (lowercase, tabs, `N`/`*`, `( )` comments, other letters such as `R`, `P` or
//! `K`, a repeated letter, a bare letter, `X 10`, `X1Y2`, a bad number) returns `None`, and the
//! interpreter takes the general path, which is the definition of the language. The
//! interpreter also falls back for a line its fast path does not model (I/J on a G0/G1, an arc
//! without I/J) and when the numbers would be an error (out of range in mm, F ≤ 0, no feed
//! yet, in strict mode an arc whose radius differs at its ends): errors are built in one place
//! only. The forms the general path warns about never pass [`parse`]: a repeated letter, text
//! after a `*` checksum, `X1e5` (a byte other than a space or `;` after a number), `( )`
//! comments. (A BOM on line 1 is removed before either path sees the line.) A differential
//! test holds both paths equal on generated lines and on every corpus line
//! (`gcode/tests/fast_path.rs`), and a fuzz target does the same on arbitrary bytes
//! (`gcode/fuzz/fuzz_targets/fast_path.rs`).

use crate::number::parse_decimal_at;

/// Index of each letter's value in [`PlainMove::values`].
pub(crate) const F: usize = 0;
pub(crate) const X: usize = 1;
pub(crate) const Y: usize = 2;
pub(crate) const Z: usize = 3;
pub(crate) const E: usize = 4;
pub(crate) const I: usize = 5;
pub(crate) const J: usize = 6;

/// A plain motion line, its numbers as written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PlainMove<'a> {
    /// 0, 1, 2 or 3.
    pub code: u8,
    /// F, X, Y, Z, E, I, J (see the index constants); meaningful where `present` has the bit.
    values: [f64; 7],
    /// Bit `1 << slot` set for each word present.
    present: u8,
    /// The largest magnitude among the values present (0 when none is).
    pub max_abs: f64,
    /// Text after `;`, without the `;`.
    pub comment: Option<&'a [u8]>,
}

impl PlainMove<'_> {
    /// The value of the word in `slot` ([`F`], [`X`], ...), `None` when it is absent.
    #[inline]
    pub fn get(&self, slot: usize) -> Option<f64> {
        (self.present & (1 << slot) != 0).then_some(self.values[slot])
    }

    /// The line has an `I` or a `J` word.
    #[inline]
    pub fn has_offsets(&self) -> bool {
        self.present & (1 << I | 1 << J) != 0
    }
}

/// What a byte at a word position is: a slot (0 ..= 6), or one of these. A table rather than
/// a `match`, which compiles to a jump table whose target changes from word to word.
const COMMENT: u8 = 7;
const SPACE: u8 = 8;
const OTHER: u8 = 9;
const CLASS: [u8; 256] = {
    let mut table = [OTHER; 256];
    table[b'F' as usize] = F as u8;
    table[b'X' as usize] = X as u8;
    table[b'Y' as usize] = Y as u8;
    table[b'Z' as usize] = Z as u8;
    table[b'E' as usize] = E as u8;
    table[b'I' as usize] = I as u8;
    table[b'J' as usize] = J as u8;
    table[b';' as usize] = COMMENT;
    table[b' ' as usize] = SPACE;
    table
};

/// Reads `bytes` (one line without its line end) as a plain move; `None` when it is not one.
#[inline]
pub(crate) fn parse(bytes: &[u8]) -> Option<PlainMove<'_>> {
    let code = match bytes {
        [b'G', digit @ b'0'..=b'3', b' ', ..] => digit - b'0',
        _ => return None,
    };
    let mut mv = PlainMove {
        code,
        values: [0.0; 7],
        present: 0,
        max_abs: 0.0,
        comment: None,
    };
    // `i` is at a word position: after the code's space or a word's.
    let mut i = 3;
    loop {
        let Some(&b) = bytes.get(i) else {
            return Some(mv);
        };
        let class = CLASS[usize::from(b)];
        if class >= COMMENT {
            match class {
                COMMENT => {
                    mv.comment = Some(&bytes[i + 1..]);
                    return Some(mv);
                }
                SPACE => {
                    i += 1;
                    continue;
                }
                _ => return None,
            }
        }
        let bit = 1u8 << class;
        if mv.present & bit != 0 {
            return None;
        }
        // `None` for a bare letter, a space before the number or a malformed number.
        let (value, n) = parse_decimal_at(bytes, i + 1)?;
        mv.values[usize::from(class)] = value;
        mv.present |= bit;
        mv.max_abs = mv.max_abs.max(value.abs());
        i += 1 + n;
        // A word ends at a space, a comment or the end of the line.
        match bytes.get(i) {
            None => return Some(mv),
            Some(b' ') => i += 1,
            Some(b';') => {
                mv.comment = Some(&bytes[i + 1..]);
                return Some(mv);
            }
            Some(_) => return None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_forms_are_read() {
        let m = parse(b"G1 X151.760 Y121.071 E2.8574").unwrap();
        assert_eq!(m.code, 1);
        let values: Vec<Option<f64>> = (0..7).map(|slot| m.get(slot)).collect();
        assert_eq!(
            values,
            [
                None,
                Some(151.76),
                Some(121.071),
                None,
                Some(2.8574),
                None,
                None
            ]
        );
        assert!(!m.has_offsets());
        let arc = parse(b"G3 X59.352 Y59.547 I6.042 J-6.215 E.04661").unwrap();
        assert_eq!(
            (arc.code, arc.get(I), arc.get(J)),
            (3, Some(6.042), Some(-6.215))
        );
        assert!(arc.has_offsets());
        // Read here; the interpreter leaves I/J on a line to the word path.
        assert!(parse(b"G1 X1 I2").unwrap().has_offsets());
        assert_eq!(m.comment, None);
        let m = parse(b"G0 F3000 Z.3   ; lift").unwrap();
        assert_eq!((m.code, m.get(F), m.get(Z)), (0, Some(3000.0), Some(0.3)));
        assert_eq!(m.comment, Some(&b" lift"[..]));
        let m = parse(b"G1 E-2;retract").unwrap();
        assert_eq!(m.get(E), Some(-2.0));
        assert_eq!(m.comment, Some(&b"retract"[..]));
        let bare = parse(b"G1 ").unwrap();
        assert_eq!((0..7).filter_map(|slot| bare.get(slot)).count(), 0);
        assert_eq!(parse(b"G1 X-3 Y2").unwrap().max_abs, 3.0);
    }

    #[test]
    fn anything_else_goes_to_the_general_path() {
        for line in [
            &b"G1"[..],
            b"g1 X1",
            b"G4 P100",
            b"G2 X1 Y1 R1",
            b"G2 X1 Y1 I1 K0",
            b"G2 X1 Y1 I1 P2",
            b"G1X1",
            b"G01 X1",
            b"G1.5 X1",
            b"G1\tX1",
            b"G1 x1",
            b"G1 X1 X2",
            b"G1 X",
            b"G1 X 1",
            b"G1 X1Y2",
            b"G1 X1.2.3",
            b"G1 X- Y1",
            b"G1 X1 (c)",
            b"G1 X1*57",
            b"G1 X1\r",
            b"N1 G1 X1",
            b"G1 X1 M400",
        ] {
            assert_eq!(parse(line), None, "{:?}", core::str::from_utf8(line));
        }
    }
}
