//! `stepflex steps` end to end on the example programs, checked against hand calculations,
//! plus the CSV output and the error path (soft limit → exit 2 naming file and line).

mod common;
use common::{example, stepflex};
use std::{f64::consts::PI, path::PathBuf};

fn temp_path(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("stepflex-steps-{}-{name}", std::process::id()))
}

fn json_summary(args: &[&str]) -> serde_json::Value {
    common::json_of("steps", args)
}

fn steps_of(v: &serde_json::Value) -> [u64; 4] {
    ["x", "y", "z", "e"].map(|a| v["steps"][a].as_u64().unwrap())
}

/// Fab@home, constant speed. G0 Z0.2 at F300: 0.2/5 s and 1 Z step (0.2/0.15 = 1.33).
/// Travel to (160, 150) at 10 mm/s: hypot(160, 150)/10 s, 1067 X and 1000 Y steps.
/// Ten G2 turns of 158 chords (φ = 2·sqrt(2·0.002/10) = 0.04 rad): 158·20·sin(π/158)/10 s each,
/// 268 X and 268 Y steps each (x, y span 933 … 1067 steps). G0 Z5: 4.8/5 s, 32 Z steps.
/// E: 10 × 2.0898 mm = 20.898 mm → 2090 steps of 0.01 mm.
#[test]
fn circle_example_matches_hand_calculation() {
    let v = json_summary(&[example("circle.gcode").to_str().unwrap()]);
    let expected = 0.2 / 5.0
        + 160f64.hypot(150.0) / 10.0
        + 10.0 * 158.0 * 20.0 * (PI / 158.0).sin() / 10.0
        + 4.8 / 5.0;
    let t = v["print_time_s"].as_f64().unwrap();
    assert!((t - expected).abs() < 1e-6, "{t} vs {expected}");
    assert_eq!(steps_of(&v), [1067 + 2680, 1000 + 2680, 33, 2090]);
    assert_eq!(v["arcs"], 10);
    assert_eq!(v["chords"], 1580);
    assert_eq!(v["blocks"], 1583);
    assert_eq!(v["clamped_blocks"], 0);
    assert!(v["wall_s"].as_f64().unwrap() >= 0.0);
}

/// The 72-chord polygon: the same step counts (vertices every 5° include 0°, 90°, 180°, 270°),
/// 72·20·sin(2.5°)/10 s per turn (vertices rounded to 0.1 µm: within 1 ms over ten turns).
#[test]
fn circle_chords_example() {
    let v = json_summary(&[example("circle-chords.gcode").to_str().unwrap()]);
    let expected = 0.2 / 5.0
        + 160f64.hypot(150.0) / 10.0
        + 10.0 * 72.0 * 20.0 * (PI / 72.0).sin() / 10.0
        + 4.8 / 5.0;
    let t = v["print_time_s"].as_f64().unwrap();
    assert!((t - expected).abs() < 1e-3, "{t} vs {expected}");
    let s = steps_of(&v);
    assert_eq!([s[0], s[1], s[2]], [1067 + 2680, 1000 + 2680, 33]);
    assert_eq!(v["blocks"], 723);
}

/// 40 × 20 mm from (130, 140), three loops at 10 mm/s: hypot(130, 140)/10 + 3·120/10 s.
/// x 130 → 170 is 867 → 1133 steps (266 per side), y 140 → 160 is 933 → 1067 (134 per side).
/// E 3 × 3.99122 mm → 1197 steps. Accelerated (500 mm/s², δ 0.01 mm): every block's time is
/// d/vc + (vc − v0)²/(2·a·vc) + (vc − v1)²/(2·a·vc) with junction speeds
/// sqrt(a·δ·sin(θ/2)/(1 − sin(θ/2))): 3.474 mm/s at the 90° corners.
#[test]
fn rectangle_example_constant_and_accelerated() {
    let file = example("rectangle.gcode");
    let v = json_summary(&[file.to_str().unwrap()]);
    let expected = 0.2 / 5.0 + 130f64.hypot(140.0) / 10.0 + 36.0 + 4.8 / 5.0;
    let t = v["print_time_s"].as_f64().unwrap();
    assert!((t - expected).abs() < 1e-6, "{t} vs {expected}");
    assert_eq!(steps_of(&v), [867 + 6 * 266, 933 + 6 * 134, 33, 1197]);

    // The paper's machine with trapezoids at 500 mm/s² (the firmware crate's
    // `fabathome_model1_accelerated`; no longer a preset name of its own).
    let v = json_summary(&[
        file.to_str().unwrap(),
        "--machine",
        "fabathome-model1",
        "--set",
        "firmware.acceleration=500",
    ]);
    let (a, dev) = (500.0, 0.01);
    // grbl junction speed for cos θ = −u₁·u₂.
    let junction = |cos_theta: f64| {
        let s = (0.5 * (1.0 - cos_theta)).sqrt();
        (a * dev * s / (1.0 - s)).sqrt()
    };
    // A block d long cruising at vc between v0 and v1 (every block here reaches vc).
    let seg = |d: f64, vc: f64, v0: f64, v1: f64| {
        d / vc + (vc - v0).powi(2) / (2.0 * a * vc) + (vc - v1).powi(2) / (2.0 * a * vc)
    };
    let v90 = junction(0.0); // every 90° corner, and Z → XY, XY → Z
    assert!((v90 - 3.4743).abs() < 1e-4);
    let travel = 130f64.hypot(140.0);
    let v_in = junction(-130.0 / travel); // travel → first side (+X)
    let mut expected =
        seg(0.2, 5.0, 0.0, v90) + seg(travel, 10.0, v90, v_in) + seg(40.0, 10.0, v_in, v90);
    for k in 1..12 {
        expected += seg(if k % 2 == 1 { 20.0 } else { 40.0 }, 10.0, v90, v90);
    }
    expected += seg(4.8, 5.0, v90, 0.0);
    let t = v["print_time_s"].as_f64().unwrap();
    assert!((t - expected).abs() < 1e-6, "{t} vs {expected}");
}

#[test]
fn csv_has_one_row_per_step() {
    let out_path = temp_path("rect.csv");
    let out = stepflex()
        .args([
            "steps",
            example("rectangle.gcode").to_str().unwrap(),
            "--json",
            "--out",
        ])
        .arg(&out_path)
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let csv = std::fs::read_to_string(&out_path).unwrap();
    std::fs::remove_file(&out_path).ok();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("time_s,ticks,axis,direction,line"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len() as u64, steps_of(&v).iter().sum::<u64>());
    let mut prev = 0u64;
    for r in &rows {
        assert_eq!(r.len(), 5);
        let ticks: u64 = r[1].parse().unwrap();
        let t: f64 = r[0].parse().unwrap();
        assert!((t - ticks as f64 / 1e6).abs() < 1e-9);
        assert!(ticks >= prev);
        prev = ticks;
        assert!(["x", "y", "z", "e"].contains(&r[2]));
        assert!(r[3] == "1" || r[3] == "-1");
        let line: u32 = r[4].parse().unwrap();
        assert!(line >= 8);
    }
    // The first X step belongs to the travel on line 9.
    assert!(rows.iter().any(|r| r[2] == "x" && r[4] == "9"));

    // `--out -`: CSV on stdout, summary on stderr.
    let out = stepflex()
        .args([
            "steps",
            example("rectangle.gcode").to_str().unwrap(),
            "--out",
            "-",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    assert_eq!(
        out.stdout.iter().filter(|&&b| b == b'\n').count() as u64,
        rows.len() as u64 + 1
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("planned print time"));
}

#[test]
fn soft_limit_is_an_error_naming_file_and_line() {
    let path = temp_path("outside.gcode");
    std::fs::write(&path, "G21\nG90\nG1 X10 Y10 F600\nG1 X250 F600\n").unwrap();
    let out = stepflex().arg("steps").arg(&path).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains(path.file_name().unwrap().to_str().unwrap()),
        "{err}"
    );
    assert!(err.contains("line 4"), "{err}");
    // `--travel-limits clamp` runs it to the end.
    let out = stepflex()
        .arg("steps")
        .arg(&path)
        .args(["--travel-limits", "clamp", "--json"])
        .output()
        .unwrap();
    std::fs::remove_file(&path).ok();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["soft_limit_clamps"], 1);
    // 205 mm is 1366.67 steps → 1367.
    assert_eq!(v["steps"]["x"], 1367);
}

#[test]
fn unknown_machine_and_missing_file_exit_2() {
    let out = stepflex()
        .args(["steps", "/nonexistent.gcode"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = stepflex()
        .args([
            "steps",
            example("circle.gcode").to_str().unwrap(),
            "--machine",
            "no-such-machine",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}
