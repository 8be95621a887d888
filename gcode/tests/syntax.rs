//! Syntax forms: words, numbers, comments, markers, line numbers, checksums, line ends,
//! extended commands, several commands per line.

mod common;

use common::{close, moves, run, strict_error};
use gcode::{Code, CommandKind, ErrorCode, LimitChange};

#[test]
fn words_with_and_without_spaces_and_in_lower_case() {
    let a = moves("G1 X10 Y-2.5 F600\n");
    let b = moves("G1X10Y-2.5F600\n");
    let c = moves("g1 x10 y-2.5 f600\n");
    let d = moves("G1 X 10 Y -2.5 F 600\n");
    assert_eq!(a, b);
    assert_eq!(a, c);
    assert_eq!(a, d);
    assert_eq!((a[0].to.x_mm, a[0].to.y_mm), (10.0, -2.5));
}

#[test]
fn number_forms() {
    let m = moves("G1 X.5 Y-0. Z+1 F100.\n");
    assert_eq!((m[0].to.x_mm, m[0].to.y_mm, m[0].to.z_mm), (0.5, 0.0, 1.0));
    assert!(close(m[0].feed_mm_s, 100.0 / 60.0));
}

#[test]
fn comments_of_both_kinds_and_program_markers() {
    let m = moves("%\nG1 (first move) X5 F600 ; a comment X99\n(whole line)\n;only\n%\n");
    assert_eq!(m.len(), 1);
    assert_eq!(m[0].to.x_mm, 5.0);
}

#[test]
fn unclosed_paren_comment_is_a_warning() {
    let (commands, d) = run("G1 X5 F600 (never closed X9\n");
    assert_eq!(commands.len(), 1);
    assert_eq!(d.warnings, 1);
    assert_eq!(
        d.warning_examples[0].code,
        gcode::WarningCode::UnclosedComment
    );
}

#[test]
fn line_numbers_and_checksums() {
    // "N3 T0": N ^ '3' ^ ' ' ^ 'T' ^ '0' = 57.
    let (commands, d) = run("N3 T0*57\nN4 G92 E0*67\nN5 G28\n");
    assert_eq!(d.errors, 0);
    assert_eq!(commands.len(), 3);
    let e = strict_error("N1 G28\nN3 T0*58\n");
    assert_eq!(
        (e.code, e.line, e.column),
        (ErrorCode::ChecksumMismatch, 2, 6)
    );
    assert_eq!((e.value, e.limit), (Some(58.0), Some(57.0)));
    assert!(e.to_string().contains("line 2, column 6"), "{e}");
}

#[test]
fn checksum_with_a_comment_after_it() {
    let (commands, d) = run("N3 T0*57 ; fine\n");
    assert_eq!((commands.len(), d.errors), (1, 0));
}

#[test]
fn line_endings_blank_lines_and_no_final_newline() {
    let lf = moves("G1 X1 F600\n\nG1 X2\nG1 X3");
    let crlf = moves("G1 X1 F600\r\n\r\nG1 X2\r\nG1 X3");
    let mixed = moves("G1 X1 F600\r\n\nG1 X2\nG1 X3\r\n");
    assert_eq!(lf, crlf);
    assert_eq!(lf, mixed);
    assert_eq!(lf.len(), 3);
}

#[test]
fn source_line_numbers_are_kept() {
    let (commands, _) = run("\n; c\nG28\n\nG1 X1 F600\n");
    let lines: Vec<u32> = commands.iter().map(|c| c.line).collect();
    assert_eq!(lines, [3, 5]);
}

#[test]
fn klipper_extended_commands() {
    let (commands, d) = run(
        "SET_VELOCITY_LIMIT ACCEL=500 ACCEL_TO_DECEL=250 SQUARE_CORNER_VELOCITY=5 ; c\n\
         EXCLUDE_OBJECT_START NAME=cube_id_0\nset_velocity_limit velocity=120\n",
    );
    assert_eq!(d.errors + d.warnings, 0);
    assert_eq!(
        commands[0].kind,
        CommandKind::Limits(LimitChange::VelocityLimit {
            velocity_mm_s: None,
            accel_mm_s2: Some(500.0),
            accel_to_decel_mm_s2: Some(250.0),
            square_corner_velocity_mm_s: Some(5.0),
            minimum_cruise_ratio: None,
        })
    );
    match &commands[1].kind {
        CommandKind::NonMotion {
            code: Code::Extended(name),
        } => {
            assert_eq!(name.as_str(), "EXCLUDE_OBJECT_START")
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        commands[2].kind,
        CommandKind::Limits(LimitChange::VelocityLimit { velocity_mm_s: Some(v), .. }) if v == 120.0
    ));
}

#[test]
fn text_commands_keep_their_text_out_of_the_words() {
    let (commands, d) =
        run("M117 Hello X99 world\nM1002 judge_flag g29_before_print_flag\nM23 file.gco\n");
    assert_eq!((d.errors, d.warnings), (0, 1), "{:?}", d.warning_examples); // M1002 is unknown
    assert_eq!(commands.len(), 3);
    assert!(commands
        .iter()
        .all(|c| matches!(c.kind, CommandKind::NonMotion { .. })));
}

#[test]
fn several_commands_on_one_line() {
    let (commands, d) = run("M05 M30\nG21 G90 G1 X10 F600\nG91 G1 X5\n");
    assert_eq!(d.errors, 0);
    assert_eq!(commands.len(), 4);
    let xs: Vec<f64> = commands
        .iter()
        .filter_map(|c| match &c.kind {
            CommandKind::Move(m) => Some(m.to.x_mm),
            _ => None,
        })
        .collect();
    assert_eq!(xs, [10.0, 15.0]);
}

#[test]
fn words_after_an_unknown_code_are_its_parameters() {
    // Bambu: `M60` and `N60` here are parameters of M1006, not commands or line numbers.
    let (commands, d) = run("M1006 A0 B10 L100 C37 D10 M60 E37 F10 N60\n");
    assert_eq!(commands.len(), 1);
    assert_eq!(d.warnings, 1);
    assert_eq!(d.warning_examples[0].number, Some(1006));
}

#[test]
fn tool_word_is_a_parameter_after_a_command() {
    let (commands, _) = run("M104 T1 S200\nT1\n");
    assert!(matches!(commands[0].kind, CommandKind::NonMotion { .. }));
    assert_eq!(commands[1].kind, CommandKind::ToolChange { tool: 1 });
}

#[test]
fn subcodes_are_kept() {
    let (commands, _) = run("G29.2 S0\n");
    assert_eq!(
        commands[0].kind,
        CommandKind::NonMotion {
            code: Code::Word {
                letter: b'G',
                number: 29,
                subcode: Some(2)
            }
        }
    );
}

#[test]
fn bare_axis_words_continue_the_motion_mode() {
    let m = moves("G1 X1 F600\nX2 Y3\n");
    assert_eq!((m[1].to.x_mm, m[1].to.y_mm), (2.0, 3.0));
    let (_, d) = run("S900\n");
    assert_eq!(
        d.warning_examples[0].code,
        gcode::WarningCode::WordsWithoutCommand
    );
}
