//! The plain-move fast path and the general word path are one language: on generated lines and
//! on every line of the corpus, both give the same result, commands, warnings, codes and
//! interpreter state, bit for bit (Debug output, so that `-0.0` and `0.0` differ).

mod common;

use common::{corpus_dir, corpus_files};
use gcode::{EMode, Interpreter, LineOutput, Options, Strictness, WarningCode};
use proptest::prelude::*;

/// Both interpreters, fed the same lines.
struct Pair {
    fast: Interpreter,
    general: Interpreter,
    fast_out: LineOutput,
    general_out: LineOutput,
}

impl Pair {
    fn new(options: Options) -> Self {
        Pair {
            fast: Interpreter::new(options),
            general: Interpreter::new(options),
            fast_out: LineOutput::default(),
            general_out: LineOutput::default(),
        }
    }

    /// Feeds one line to both; a description of the first difference, if any.
    fn line(&mut self, bytes: &[u8], line: u32) -> Result<(), String> {
        let a = self.fast.interpret_line(bytes, line, &mut self.fast_out);
        let b = self
            .general
            .interpret_line_general(bytes, line, &mut self.general_out);
        let (fo, go) = (&self.fast_out, &self.general_out);
        let pairs = [
            (format!("{a:?}"), format!("{b:?}")),
            (format!("{:?}", fo.commands), format!("{:?}", go.commands)),
            (format!("{:?}", fo.warnings), format!("{:?}", go.warnings)),
            (format!("{:?}", fo.codes), format!("{:?}", go.codes)),
            (format!("{:?}", self.fast), format!("{:?}", self.general)),
        ];
        for (fast, general) in pairs {
            if fast != general {
                return Err(format!(
                    "line {line} {:?}:\n fast    {fast}\n general {general}",
                    String::from_utf8_lossy(bytes)
                ));
            }
        }
        Ok(())
    }
}

/// How lines start: mostly the plain form's `G0 `..`G3 `, with every way of leaving it.
#[rustfmt::skip]
const HEADS: &[&str] = &[
    "G1 ", "G1 ", "G1 ", "G1 ", "G0 ", "G0 ", "G2 ", "G3 ", "G2 ", "G3 ", "", "g1 ", "G01 ",
    "G1.5 ", "G1", "G4 ", "G92 ", "N12 G1 ", "M83", "M82", "G91", "G90", "G20", "G21", "T1",
    "M104 S200",
];
/// Word letters, mostly the plain form's.
#[rustfmt::skip]
const LETTERS: &[&str] = &[
    "X", "Y", "Z", "E", "F", "X", "Y", "E", "X", "Y", "E", "F", "I", "J", "I", "J", "R", "P",
    "K", "x", "i", "M", "",
];
/// Numbers, including the forms that leave the fast path or its number fast path.
#[rustfmt::skip]
const NUMBERS: &[&str] = &[
    "10", "-2.5", ".5", "-0.", "+1", "100.", "0", "1760.23456", "-1234567.1234567",
    "12345678.9", "1e3", "-", ".", "0.", "99999999999", "5", "", " 3", "151.760", "2.8574",
];
/// What follows a word.
#[rustfmt::skip]
const SEPARATORS: &[&str] = &[
    " ", " ", " ", " ", "", "  ", "\t", ";", ";TYPE:WALL-OUTER", "; layer 2, Z = 0.4",
    " (note)", "(", "*71", "\r",
];

fn line_strategy() -> impl Strategy<Value = String> {
    let word = (
        prop::sample::select(LETTERS),
        prop::sample::select(NUMBERS),
        prop::sample::select(SEPARATORS),
    )
        .prop_map(|(l, n, s)| format!("{l}{n}{s}"));
    (
        prop::sample::select(HEADS),
        prop::collection::vec(word, 0..7),
    )
        .prop_map(|(head, words)| format!("{head}{}", words.concat()))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]

    /// Programs of generated lines, under each E mode and strictness.
    #[test]
    fn generated_programs_agree(
        lines in prop::collection::vec(line_strategy(), 1..16),
        relative in any::<bool>(),
        strict in any::<bool>(),
        max_value in prop::sample::select(vec![1.0e9, 1000.0]),
    ) {
        let options = Options {
            default_e_mode: if relative { EMode::Relative } else { EMode::Absolute },
            strictness: if strict { Strictness::Strict } else { Strictness::Lenient },
            max_value,
            ..Options::default()
        };
        let mut pair = Pair::new(options);
        for (i, line) in lines.iter().enumerate() {
            if let Err(diff) = pair.line(line.as_bytes(), i as u32 + 1) {
                prop_assert!(false, "{}", diff);
            }
        }
    }
}

/// Hand-picked lines at the edges of the fast path's contract.
#[test]
fn edge_lines_agree() {
    let program: &[&[u8]] = &[
        b"G1 X1 Y1 E1", // no feed yet: an error on both paths
        b"G1 F0 X1",    // F <= 0
        b"G1 F-5 X1",
        b"G1 F1800 X10 Y10 E0.5",
        b"G1 X10 Y10 E0.5 ",
        b"G1 X99999999999",
        b"G1 X1 X2",
        b"G1 E-2;retract",
        b"G1 X0 Y0",
        b"G2 X10 Y0 I5 J0 E1",       // half circle
        b"G3 X10 Y0 I-5 J0 E2 F600", // full circle back to the start
        b"G2 X20 Y0 I5 J0.5",        // radius differs at the ends beyond tolerance: an error
        b"G2 X20 Y0 I5 J0 Z1",       // helical
        b"G3 X10 Y0 J-5",            // only J
        b"G2 X15 Y5 I0 J5 ;TYPE:Arc",
        b"G1 X1 Y1 I2", // I on a line: the word path
        b"G2 X1 Y1 R5",
        b"G3 X1 Y1",                 // no centre: an error
        b"G2 X0 Y0 I0 J0",           // degenerate
        b"G2 X5 Y5 I99999999999 J0", // out of range
        b"G1    X5   ;   spaced",
        b"G1 ",
        b"G0 F3000",
        b"G1 Z.3",
        b"G1 X-0. Y-0.",
        b"G1 X1234567.1234567 Y-9999999.9999999 E1760.23456",
        b"G1 X12345678.5",
        b"G1 X1.",
        b"G1 X.",
        b"G1 X+.5",
        b"G1 X1 ;TYPE:Outer wall",
        b"G1 X2 ;LAYER:1",
        b"G1 X3 ; layer 2, Z = 0.4",
        b"G91",
        b"G1 X1 E1",
        b"G2 X2 Y0 I1 J0 E0.5",
        b"G90",
        b"G20",
        b"G1 X1 F100",
        b"G2 X2 Y0 I0.5 J0",
        b"G21",
        b"G1 X1 F100",
        b"M83",
        b"G1 X2 E0.1",
        b"G1 X3 E-0.1",
    ];
    for options in [
        Options::default(),
        Options {
            default_e_mode: EMode::Relative,
            ..Options::default()
        },
        Options {
            max_line_bytes: 12,
            ..Options::default()
        },
    ] {
        let mut pair = Pair::new(options);
        for (i, line) in program.iter().enumerate() {
            pair.line(line, i as u32 + 1).unwrap();
        }
    }
    // Absolute E that keeps jumping back under an assumed absolute mode: the E-mode
    // warning comes from the fast path's moves too.
    let mut pair = Pair::new(Options::default());
    pair.line(b"G1 F1200", 1).unwrap();
    let mut warned = false;
    for i in 0..40u32 {
        let e = if i % 2 == 0 { 0.5 } else { -0.4 };
        let line = format!("G1 X{} Y1 E{e}", i + 1);
        pair.line(line.as_bytes(), i + 2).unwrap();
        warned |= pair
            .fast_out
            .warnings
            .iter()
            .any(|w| w.code == WarningCode::EModeSuspect);
    }
    assert!(warned, "the E-mode warning is raised on the fast path");
}

/// Every line of every corpus file, through both paths.
#[test]
fn corpus_lines_agree() {
    let Some(dir) = corpus_dir() else { return };
    for path in corpus_files(&dir) {
        let bytes = std::fs::read(&path).unwrap();
        let mut pair = Pair::new(Options::default());
        let mut fast_lines = 0u32;
        let mut lines = 0u32;
        for (i, line) in bytes.split(|&b| b == b'\n').enumerate() {
            let line = line.strip_suffix(b"\r").unwrap_or(line);
            lines += 1;
            if line.starts_with(b"G1 ") || line.starts_with(b"G0 ") {
                fast_lines += 1;
            }
            if let Err(diff) = pair.line(line, i as u32 + 1) {
                panic!("{}: {diff}", path.display());
            }
        }
        eprintln!(
            "{}: {lines} lines agree ({fast_lines} start with G0/G1)",
            path.file_name().unwrap().to_string_lossy()
        );
    }
}
