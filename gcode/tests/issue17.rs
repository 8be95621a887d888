//! Regression tests for project issue 17 (bad input) and the lenient arc rule of issue 13.
//! Each test failed before its fix.

mod common;

use common::{moves, run, run_with, strict_error};
use gcode::{
    CommandKind, CommandReader, ErrorCode, Geometry, Interpreter, LineOutput, Options, Summary,
    WarningCode,
};

/// The warnings of `code` in a lenient read.
fn warnings(src: &str, code: WarningCode) -> Vec<gcode::Warning> {
    let (_, d) = run(src);
    assert_eq!(d.errors, 0, "{:?}", d.error_examples);
    d.warning_examples
        .into_iter()
        .filter(|w| w.code == code)
        .collect()
}

/// `line` followed by `*` and its checksum (XOR of the bytes before the `*`).
fn with_checksum(line: &str) -> String {
    let cs = line.bytes().fold(0u8, |a, b| a ^ b);
    format!("{line}*{cs}")
}

// 1. BOM ---------------------------------------------------------------------------------------

#[test]
fn issue17_bom_does_not_drop_the_first_line() {
    let m = moves("\u{FEFF}G1 X5 F600\nG1 X6\n");
    assert_eq!(m.len(), 2);
    assert_eq!(m[0].to.x_mm, 5.0);
    // In memory, both paths.
    let line = b"\xEF\xBB\xBFG1 X5 F600";
    let mut interp = Interpreter::new(Options::strict());
    let mut out = LineOutput::default();
    interp.interpret_line(line, 1, &mut out).unwrap();
    assert_eq!(out.commands.len(), 1);
    let mut interp = Interpreter::new(Options::strict());
    interp.interpret_line_general(line, 1, &mut out).unwrap();
    assert_eq!(out.commands.len(), 1);
    // Also before a line the tokenizer takes apart (the general path).
    let m = moves("\u{FEFF}N1 G1 X7 F600\n");
    assert_eq!(m[0].to.x_mm, 7.0);
}

#[test]
fn fuzz_fast_path_a_bom_is_skipped_once_on_both_paths() {
    // Found by the `fast_path` fuzz target: the fast path's fallback skipped a second BOM.
    let line = b"\xEF\xBB\xBF\xEF\xBB\xBF";
    let mut fast = Interpreter::new(Options::default());
    let mut general = Interpreter::new(Options::default());
    let mut out = LineOutput::default();
    let a = fast.interpret_line(line, 1, &mut out).map_err(|e| e.code);
    let b = general
        .interpret_line_general(line, 1, &mut out)
        .map_err(|e| e.code);
    assert_eq!(a, b);
    assert_eq!(a, Err(ErrorCode::UnknownWordLetter));
}

// 2. Repeated words --------------------------------------------------------------------------

#[test]
fn issue17_repeated_word_is_an_error_in_strict_mode() {
    let e = strict_error("G1 X10 X20 F600\n");
    assert_eq!(
        (e.code, e.line, e.column, e.letter),
        (ErrorCode::RepeatedWord, 1, 8, Some(b'X'))
    );
    assert!(e.to_string().contains("X"), "{e}");
    let e = strict_error("G1 X1 F600\nG92 E0 E5\n");
    assert_eq!((e.code, e.line, e.column), (ErrorCode::RepeatedWord, 2, 8));
}

#[test]
fn issue17_repeated_word_warns_and_the_last_wins_in_lenient_mode() {
    let m = moves("G1 X10 X20 F600\n");
    assert_eq!(m[0].to.x_mm, 20.0, "the last value wins, as in Klipper");
    let w = warnings("G1 X10 X20 F600\n", WarningCode::RepeatedWord);
    assert_eq!((w.len(), w[0].column), (1, 8));
    // Bare axis words continuing the motion mode follow the same rule.
    let m = moves("G1 X1 F600\nY2 Y3\n");
    assert_eq!(m[1].to.y_mm, 3.0);
}

// 3. Text after a checksum -------------------------------------------------------------------

#[test]
fn issue17_text_after_a_checksum_is_not_silently_dropped() {
    let line = format!("{} Y9", with_checksum("N1 G1 X1 F600"));
    let column = line.find('Y').unwrap() as u32 + 1;
    let e = strict_error(&format!("{line}\n"));
    assert_eq!((e.code, e.column), (ErrorCode::TextAfterChecksum, column));
    let w = warnings(&format!("{line}\n"), WarningCode::TextAfterChecksum);
    assert_eq!((w.len(), w[0].column), (1, column));
    // A comment after the checksum is fine.
    let ok = format!("{} ; note\n", with_checksum("N1 G1 X1 F600"));
    let (_, d) = run_with(&ok, Options::strict());
    assert_eq!((d.errors, d.warnings), (0, 0));
}

// 4. max_value after unit conversion ---------------------------------------------------------

#[test]
fn issue17_max_value_applies_in_mm_after_g20() {
    let e = strict_error("G20\nG1 X393700787 F600\n");
    assert_eq!(
        (e.code, e.line, e.column),
        (ErrorCode::NumberOutOfRange, 2, 4)
    );
    let e = strict_error("G20\nG1 X1 F100000000\n");
    assert_eq!((e.code, e.column), (ErrorCode::NumberOutOfRange, 7));
    let e = strict_error("G20\nG92 X100000000\n");
    assert_eq!((e.code, e.column), (ErrorCode::NumberOutOfRange, 5));
    // Just below the limit in mm is fine.
    let m = moves("G20\nG1 X39370078 F600\n");
    assert!(m[0].to.x_mm < 1.0e9);
}

// 5. Exponent-like numbers -------------------------------------------------------------------

#[test]
fn issue17_exponent_like_numbers_are_flagged() {
    for (src, column) in [
        ("G1 X1e5 F600\n", 6),
        ("G1 X1E5 F600\n", 6),
        ("G1 X1.5e-3 F600\n", 8),
    ] {
        let e = strict_error(src);
        assert_eq!(
            (e.code, e.column),
            (ErrorCode::SuspiciousExponent, column),
            "{src}"
        );
        // Lenient: read as two words (X, then E), as Klipper does, with a warning.
        let w = warnings(src, WarningCode::SuspiciousExponent);
        assert_eq!((w.len(), w[0].column), (1, column), "{src}");
    }
    let m = moves("G1 X1e5 F600\n");
    assert_eq!((m[0].to.x_mm, m[0].to.e_mm), (1.0, 5.0));
    // `E` as a word after a space is no exponent.
    assert!(warnings("G1 X1 E5 F600\n", WarningCode::SuspiciousExponent).is_empty());
}

// 6. Nested parentheses ----------------------------------------------------------------------

const SKEINFORGE: &str = "(<setting> comb Running_Jump_Space_(mm): 2.0 </setting>)";

#[test]
fn issue17_skeinforge_nested_parentheses_are_one_comment() {
    let src = format!("{SKEINFORGE}\nG1 X1 F600\n");
    let (commands, d) = run(&src);
    assert_eq!((d.errors, d.warnings), (0, 0), "{:?}", d.error_examples);
    assert_eq!(commands.len(), 1);
    // Strict mode warns (RS274 has no nested comments) and goes on.
    let (commands, d) = run_with(&src, Options::strict());
    assert_eq!(d.errors, 0);
    assert_eq!(
        d.warnings_by_code.get(&WarningCode::NestedComment),
        Some(&1)
    );
    assert_eq!(commands.len(), 1);
    // 101 such lines: no error.
    let many = format!("{}G1 X1 F600\n", format!("{SKEINFORGE}\n").repeat(101));
    assert_eq!(run(&many).1.errors, 0);
}

// 7. Messages --------------------------------------------------------------------------------

#[test]
fn issue17_zero_radius_arcs_have_their_own_messages() {
    let ij = strict_error("G1 X0 Y0 F600\nG2 X10 Y0 I0 J0\n");
    assert_eq!(ij.code, ErrorCode::ArcDegenerate);
    let ij = ij.to_string();
    assert!(!ij.contains("R arc") && ij.contains("zero radius"), "{ij}");
    let r0 = strict_error("G1 X0 Y0 F600\nG2 X10 Y0 R0\n").to_string();
    assert!(
        !r0.contains("ends where it starts") && r0.contains("R0"),
        "{r0}"
    );
    let closed = strict_error("G1 X1 Y1 F600\nG2 X1 Y1 R2\n").to_string();
    assert!(closed.contains("ends where it starts"), "{closed}");
}

#[test]
fn issue17_extended_command_errors_name_the_parameter_and_its_column() {
    let e = strict_error("SET_VELOCITY_LIMIT VELOCITY=100 ACCEL=abc\n");
    assert_eq!((e.code, e.column), (ErrorCode::BadNumber, 33));
    let message = e.to_string();
    assert!(
        message.contains("ACCEL") && !message.contains('?'),
        "{message}"
    );
    let e = strict_error("SET_VELOCITY_LIMIT ACCEL=10000000000\n");
    assert_eq!((e.code, e.column), (ErrorCode::NumberOutOfRange, 20));
    assert!(e.to_string().contains("ACCEL"), "{e}");
}

#[test]
fn issue17_inf_and_nan_are_blamed_on_their_own_word() {
    for (src, letter, column) in [
        ("G1 Xinf F600\n", b'X', 4),
        ("G1 X1 Fnan\n", b'F', 7),
        ("G1 X-inf F600\n", b'X', 4),
        ("G92 ENaN\n", b'E', 5),
        ("M104 Sinfinity\n", b'S', 6),
    ] {
        let e = strict_error(src);
        assert_eq!(
            (e.code, e.letter, e.column),
            (ErrorCode::BadNumber, Some(letter), column),
            "{src}: {e}"
        );
        assert!(e.to_string().contains("not a number"), "{e}");
    }
}

#[test]
fn issue17_numbers_in_messages_are_compact() {
    let src = format!("G1 X1{} F600\n", "0".repeat(300));
    let message = strict_error(&src).to_string();
    assert!(
        message.len() < 120 && message.contains("1e300"),
        "{message}"
    );
    let message = strict_error("G1 X12345678901 F600\n").to_string();
    assert!(
        message.contains("12345678901") && message.len() < 120,
        "{message}"
    );
    let message = strict_error("N1 G28*999999999999999999999\n").to_string();
    assert!(!message.contains("4294967295"), "{message}");
    assert!(
        message.contains("999999999999999999999") || message.contains("too large"),
        "{message}"
    );
}

// 8. Capped name tables, escaped names -------------------------------------------------------

#[test]
fn issue17_feature_and_macro_tables_are_capped() {
    let mut src = String::new();
    for i in 0..2500 {
        src.push_str(&format!(
            ";TYPE:feature {i}\nG1 X{} E{} F600\nMACRO_{i} A=1\n",
            i % 7,
            i
        ));
    }
    let mut reader = CommandReader::new(src.as_bytes(), Options::default());
    let mut summary = Summary::default();
    for c in reader.by_ref() {
        summary.add(&c.unwrap());
    }
    assert!(summary.features.len() <= 1000 && gcode::MAX_NAMES <= 1000);
    assert_eq!(
        summary.feature_names_beyond_cap.names,
        2500 - summary.features.len() as u64
    );
    assert_eq!(
        summary.features.values().map(|t| t.moves).sum::<u64>() + summary.features_beyond_cap.moves,
        2500
    );
    let codes = reader.code_counts();
    let extended = codes
        .to_map()
        .keys()
        .filter(|k| matches!(k, gcode::reader::CodeKey::Extended(_)))
        .count();
    assert!(extended <= 1000);
    assert_eq!(codes.beyond_cap().names, 2500 - extended as u64);
    assert_eq!(codes.total(), 5000, "every command is still counted");
}

#[test]
fn issue17_names_have_an_escaped_display_form() {
    let src = ";TYPE:\x1b[2J\x1b]0;pwned\x07wall\u{9b}\nG1 X1 E1 F600\n";
    let m = moves(src);
    let shown = m[0].feature.display_escaped().to_string();
    assert!(!shown.chars().any(char::is_control), "{shown:?}");
    assert!(shown.contains("wall"), "{shown:?}");
    let name = gcode::display_escaped("a\tb\u{7f}").to_string();
    assert_eq!(name, "a\\tb\\u{7f}");
    assert_eq!(
        gcode::display_escaped("Outer wall").to_string(),
        "Outer wall"
    );
}

// 9. Diagnostic ceiling ----------------------------------------------------------------------

fn looks_like_gcode(bytes: &[u8]) -> bool {
    let mut reader = CommandReader::new(bytes, Options::default());
    reader.by_ref().for_each(drop);
    reader.looks_like_gcode()
}

#[test]
fn issue17_binary_junk_does_not_look_like_gcode() {
    if let Ok(ls) = std::fs::read("/bin/ls") {
        assert!(!looks_like_gcode(&ls), "/bin/ls");
    }
    // Seeded random bytes (xorshift).
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    let bytes: Vec<u8> = (0..200_000)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x as u8
        })
        .collect();
    assert!(!looks_like_gcode(&bytes));
    assert!(looks_like_gcode(b"G1 X1 F600\nG1 X2\n"));
    assert!(looks_like_gcode(b""));
    // Ten percent: 100 lines, 11 bad ones.
    let mut src = "G1 X1 F600\n".repeat(89);
    src.push_str(&"#\n".repeat(11));
    assert!(!looks_like_gcode(src.as_bytes()));
}

// 10. Arc radius mismatch (issue 13) ---------------------------------------------------------

#[test]
fn issue13_arc_radius_mismatch_is_a_warning_in_lenient_mode() {
    let src = "G1 X10 Y0 F600\nG2 X0 Y12 I-10\n";
    let (commands, d) = run(src);
    assert_eq!(d.errors, 0);
    let w: Vec<_> = d
        .warning_examples
        .iter()
        .filter(|w| w.code == WarningCode::ArcRadiusMismatch)
        .collect();
    assert_eq!((w.len(), w[0].line, w[0].column), (1, 2, 1));
    assert!((w[0].value.unwrap() - 2.0).abs() < 1e-9);
    let CommandKind::Move(m) = &commands[1].kind else {
        panic!()
    };
    let Geometry::Arc {
        center_x_mm,
        center_y_mm,
        radius_mm,
        sweep_rad,
        ..
    } = m.geometry
    else {
        panic!()
    };
    // Marlin: the centre from I/J, the start radius, the end as given.
    assert_eq!((center_x_mm, center_y_mm, radius_mm), (0.0, 0.0, 10.0));
    assert_eq!((m.to.x_mm, m.to.y_mm), (0.0, 12.0));
    assert!((sweep_rad + 1.5 * std::f64::consts::PI).abs() < 1e-9);
    // Strict mode keeps the error; an option makes it an error in lenient mode too.
    assert_eq!(strict_error(src).code, ErrorCode::ArcRadiusMismatch);
    let grbl = Options {
        arc_radius_mismatch_error: true,
        arc_radius_tolerance_mm: 0.5,
        arc_radius_tolerance_ratio: 0.001,
        arc_tolerance_rule: gcode::ArcToleranceRule::Both,
        ..Options::default()
    };
    let (_, d) = run_with(src, grbl);
    assert_eq!(
        d.errors_by_code.get(&ErrorCode::ArcRadiusMismatch),
        Some(&1)
    );
    // grbl's rule: an error only beyond 0.5 mm *and* 0.1 % of the radius.
    let (_, d) = run_with("G1 X10 Y0 F600\nG2 X0 Y10.4 I-10\n", grbl);
    assert_eq!(d.errors, 0);
    let (_, d) = run_with("G1 X1000 Y0 F600\nG2 X0 Y1000.9 I-1000\n", grbl);
    assert_eq!(d.errors, 0, "0.9 mm is below 0.1 % of 1000 mm");
}
