//! Every error code: where it is reported, what it says, and how strict and lenient mode
//! treat it.

mod common;

use common::{moves, run, strict_error};
use gcode::{CommandKind, CommandReader, ErrorCode, Interpreter, LineOutput, Options};

/// `(source, code, line, column)`: each program's first error.
const CASES: &[(&str, ErrorCode, u32, u32)] = &[
    ("G1 X- F600\n", ErrorCode::BadNumber, 1, 4),
    ("G1 X1.2.3 F600\n", ErrorCode::BadNumber, 1, 8),
    ("G\n", ErrorCode::BadNumber, 1, 1),
    ("G1 X1 F600\nG1 Y\n", ErrorCode::BadNumber, 2, 4),
    ("G1 X1 #5 F600\n", ErrorCode::UnknownWordLetter, 1, 7),
    ("G1 X1 \0\n", ErrorCode::UnknownWordLetter, 1, 7),
    (
        "G1 X10 Y0 F600\nG2 X0 Y12 I-10\n",
        ErrorCode::ArcRadiusMismatch,
        2,
        1,
    ),
    ("G1 X10 F600\nG2 X0 Y10\n", ErrorCode::ArcNoCenter, 2, 1),
    (
        "G1 X0 Y0 F600\nG2 X10 Y0 R2\n",
        ErrorCode::ArcEndTooFar,
        2,
        1,
    ),
    (
        "G1 X1 Y1 F600\nG2 X1 Y1 R2\n",
        ErrorCode::ArcDegenerate,
        2,
        1,
    ),
    ("G28\nG1 X10\n", ErrorCode::FeedMissing, 2, 1),
    ("G21\nG1 X1 F600\nG20\n", ErrorCode::UnitsMixed, 3, 1),
    ("G1 X1 F0\n", ErrorCode::NumberOutOfRange, 1, 7),
    ("G1 X1 F-100\n", ErrorCode::NumberOutOfRange, 1, 7),
    ("M777777777\n", ErrorCode::NumberOutOfRange, 1, 1),
    ("G1 X10000000000 F600\n", ErrorCode::NumberOutOfRange, 1, 4),
    ("G4 P-5\n", ErrorCode::NumberOutOfRange, 1, 1),
    ("T1.5\n", ErrorCode::NumberOutOfRange, 1, 1),
    ("N1 G28*99\n", ErrorCode::ChecksumMismatch, 1, 7),
    ("G18\n", ErrorCode::UnsupportedPlane, 1, 1),
];

#[test]
fn huge_numbers_are_out_of_range_not_infinite() {
    // 1 followed by 400 zeros parses to infinity.
    let src = format!("G1 X1{} F600\n", "0".repeat(400));
    let e = strict_error(&src);
    assert_eq!((e.code, e.column), (ErrorCode::NumberOutOfRange, 4));
    // `X1e99` is not an exponent: E is the extruder axis.
    let m = moves("G1 X1e99 F600\n");
    assert_eq!((m[0].to.x_mm, m[0].to.e_mm), (1.0, 99.0));
}

#[test]
fn each_error_has_its_code_line_and_column() {
    for &(src, code, line, column) in CASES {
        let e = strict_error(src);
        assert_eq!(
            (e.code, e.line, e.column),
            (code, line, column),
            "{src:?}: {e}"
        );
        let message = e.to_string();
        assert!(
            message.starts_with(&format!("line {line}, column {column}: ")),
            "{message}"
        );
        assert!(
            message.len() > 30,
            "a message a person understands: {message}"
        );
    }
}

#[test]
fn r_arc_too_short_is_a_half_circle_with_a_warning_in_lenient_mode() {
    // Marlin's behaviour; strict mode reports ArcEndTooFar (see CASES).
    let (commands, d) = run("G1 X0 Y0 F600\nG2 X10 Y0 R2\n");
    assert_eq!(d.errors, 0);
    assert_eq!(d.warning_examples[0].code, gcode::WarningCode::ArcEndTooFar);
    let CommandKind::Move(m) = &commands[1].kind else {
        panic!()
    };
    let gcode::Geometry::Arc {
        center_x_mm,
        radius_mm,
        sweep_rad,
        ..
    } = m.geometry
    else {
        panic!()
    };
    assert_eq!((center_x_mm, radius_mm), (5.0, 5.0));
    assert!((sweep_rad + std::f64::consts::PI).abs() < 1e-9);
}

#[test]
fn too_many_words_and_commands() {
    let words = format!("G1 {}\n", "X1 ".repeat(40));
    assert_eq!(strict_error(&words).code, ErrorCode::TooManyWords);
    let commands = "G4 G4 G4 G4 G4 G4 G4 G4 G4\n";
    assert_eq!(strict_error(commands).code, ErrorCode::TooManyCommands);
}

#[test]
fn lenient_mode_skips_counts_and_keeps_examples() {
    let src = "G1 X1 F600\nG1 X#\nG1 X2\nG18\nG1 X3\n";
    let (commands, d) = run(src);
    assert_eq!(commands.len(), 3);
    assert_eq!(d.errors, 2);
    assert_eq!(
        d.errors_by_code.get(&ErrorCode::UnknownWordLetter),
        Some(&1)
    );
    assert_eq!(d.errors_by_code.get(&ErrorCode::UnsupportedPlane), Some(&1));
    let lines: Vec<u32> = d.error_examples.iter().map(|e| e.line).collect();
    assert_eq!(lines, [2, 4]);
}

#[test]
fn strict_mode_stops_at_the_first_error() {
    let mut reader = CommandReader::new(&b"G1 X1 F600\nG18\nG1 X2\n"[..], Options::strict());
    assert!(reader.next().unwrap().is_ok());
    assert_eq!(
        reader.next().unwrap().unwrap_err().code,
        ErrorCode::UnsupportedPlane
    );
    assert!(reader.next().is_none());
}

#[test]
fn an_erroneous_line_changes_nothing() {
    // The F on the bad line must not become modal, nor its X the position.
    let mut interp = Interpreter::new(Options::default());
    let mut out = LineOutput::default();
    interp.interpret_line(b"G1 X1 F600", 1, &mut out).unwrap();
    let err = interp
        .interpret_line(b"G1 X5 F1200 G18", 2, &mut out)
        .unwrap_err();
    assert_eq!(err.code, ErrorCode::UnsupportedPlane);
    assert!(out.commands.is_empty());
    assert_eq!(interp.position().x_mm, 1.0);
    assert_eq!(interp.feed_mm_s(), Some(10.0));
}

#[test]
fn long_lines_are_an_error_and_are_never_buffered_whole() {
    let options = Options {
        max_line_bytes: 100,
        ..Options::default()
    };
    let mut src = b"G1 X1 F600\n".to_vec();
    src.extend(std::iter::repeat_n(b'X', 10_000_000));
    src.extend_from_slice(b"\nG1 X2\n");
    let mut reader = CommandReader::new(&src[..], options);
    let commands: Vec<_> = reader.by_ref().filter_map(Result::ok).collect();
    assert_eq!(commands.len(), 2);
    let d = reader.diagnostics();
    assert_eq!(d.errors, 1);
    assert_eq!(
        (d.error_examples[0].code, d.error_examples[0].line),
        (ErrorCode::LineTooLong, 2)
    );
    assert_eq!(reader.lines(), 3);
    // A line of exactly the limit, with CRLF, is fine.
    let exact = format!("G1 F600 X1{}\r\n", " ".repeat(90));
    assert_eq!(exact.len(), 102);
    let (_, d) = common::run_with(&exact, options);
    assert_eq!(d.errors, 0);
}

#[test]
fn feed_missing_only_before_the_first_f() {
    assert_eq!(moves("G1 F600\nG1 X1\n").len(), 1);
}
