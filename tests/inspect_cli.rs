//! `stepflex inspect`: text and JSON reports, exit codes, stdin, strict mode, the corpus.

mod common;
use std::path::PathBuf;
use std::process::{Command, Output};

fn stepflex(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stepflex"))
        .args(args)
        .output()
        .expect("stepflex runs")
}

/// A G-code file in a fresh temporary folder (removed when the test's process ends is not
/// needed: each name is unique).
fn temp_gcode(name: &str, body: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stepflex-inspect-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.gcode"));
    std::fs::write(&path, body).unwrap();
    path
}

fn json_of(output: &Output) -> serde_json::Value {
    assert!(
        output.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).expect("one JSON object")
}

const SQUARE: &str = "G21\nG90\nM83\n;LAYER_CHANGE\n;TYPE:Outer wall\nG0 X10 Y10 F6000\n\
G1 X20 E0.5 F1200\nG1 Y20 E0.5\nG1 X10 E0.5\nG1 Y10 E0.5\nG1 E-1\nG2 X10 Y10 I5 J0 E0.5\n\
;LAYER_CHANGE\nG1 Z0.4\nM104 S200\n";

#[test]
fn json_report_has_the_documented_fields() {
    let path = temp_gcode("square", SQUARE);
    let v = json_of(&stepflex(&["inspect", path.to_str().unwrap(), "--json"]));
    for field in [
        "lines",
        "commands",
        "moves",
        "arcs",
        "layers",
        "filament_mm",
        "errors",
        "warnings",
        "moves_by_kind",
        "features",
        "deposition_bounds_mm",
        "path_length_mm",
        "feed_mm_s",
        "commands_by_code",
        "error_examples",
        "warning_examples",
    ] {
        assert!(v.get(field).is_some(), "missing {field}: {v}");
    }
    assert_eq!(v["lines"], 15);
    assert_eq!(v["moves"], 8);
    assert_eq!(v["moves_by_kind"]["deposition"], 5);
    assert_eq!(v["moves_by_kind"]["retract"], 1);
    assert_eq!(v["moves_by_kind"]["travel"], 2);
    assert_eq!(v["arcs"], 1);
    assert_eq!(v["layers"], 2);
    assert_eq!(v["filament_mm"], 1.5);
    assert_eq!(v["errors"], 0);
    assert_eq!(v["commands_by_code"]["G1"], 6);
    assert_eq!(v["deposition_bounds_mm"]["min"][0], 10.0);
    // The full circle (centre 15,10, r 5) reaches X 20, Y 5 and Y 15.
    assert_eq!(v["deposition_bounds_mm"]["min"][1], 5.0);
    assert_eq!(v["feed_mm_s"]["max"], 100.0);
    let features = v["features"].as_array().unwrap();
    assert!(features.iter().any(|f| f["name"] == "Outer wall"));
}

#[test]
fn text_report_names_the_totals() {
    let path = temp_gcode("square-text", SQUARE);
    let out = stepflex(&["inspect", path.to_str().unwrap()]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "lines       15",
        "moves       8",
        "arcs        1",
        "layers      2",
        "1.50 mm net E",
    ] {
        assert!(text.contains(needle), "missing {needle:?} in\n{text}");
    }
}

#[test]
fn lenient_errors_are_counted_and_exit_zero() {
    let path = temp_gcode("lenient", "G1 X1 F600\nG1 X#2\nG18\nG1 X3\n");
    let v = json_of(&stepflex(&["inspect", path.to_str().unwrap(), "--json"]));
    assert_eq!(v["errors"], 2);
    assert_eq!(v["moves"], 2);
    assert_eq!(v["error_examples"][0]["line"], 2);
    assert_eq!(v["error_examples"][0]["column"], 5);
    assert_eq!(v["errors_by_code"]["unsupported_plane"], 1);
}

#[test]
fn strict_error_exits_2_naming_file_line_and_column() {
    let path = temp_gcode("strict", "G1 X1 F600\nG1 X#2\n");
    let out = stepflex(&["inspect", "--strict", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains(path.to_str().unwrap()), "{err}");
    assert!(err.contains("line 2, column 5"), "{err}");
}

#[test]
fn missing_file_exits_2() {
    let out = stepflex(&["inspect", "/nonexistent/stepflex/none.gcode"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("none.gcode"));
}

#[test]
fn reads_standard_input() {
    let out = common::with_stdin(&["inspect", "-", "--json"], b"G1 X1 Y1 E1 F600\r\nG1 X2 E2");
    let v = json_of(&out);
    assert_eq!(v["lines"], 2);
    assert_eq!(v["filament_mm"], 2.0);
}

#[test]
fn warnings_are_listed_with_their_lines() {
    let path = temp_gcode("warn", "M9999\nG1 X1 F600\n");
    let v = json_of(&stepflex(&["inspect", path.to_str().unwrap(), "--json"]));
    assert_eq!(v["warnings"], 1);
    assert_eq!(v["warning_examples"][0]["line"], 1);
    assert_eq!(v["warning_examples"][0]["code"], "unknown_code");
}

#[test]
fn corpus_file_report_matches_its_header() {
    let Some(dir) = common::corpus_dir() else {
        return;
    };
    let path = dir.join("cura-5.9.1-marlin.gcode");
    let v = json_of(&stepflex(&["inspect", path.to_str().unwrap(), "--json"]));
    assert_eq!(v["lines"], 44755);
    assert_eq!(v["errors"], 0);
    let filament = v["filament_mm"].as_f64().unwrap();
    // Header: ";Filament used: 1.67714m".
    assert!((filament - 1677.14).abs() / 1677.14 < 0.005, "{filament}");
    assert_eq!(v["layers"], 25);
}
