//! A sweep split into 3 shards and merged with `stepflex sweep merge` is byte-for-byte the
//! CSV the unsharded sweep writes. The wall-clock columns (`wall_s`, `realtime_factor`,
//! `steps_per_s`, `pacing.*`) are kept out of `sweep.csv` (they go to `timing.csv`, which
//! merges the same way but differs between runs), so the equality is exact.

use std::path::{Path, PathBuf};
use std::process::Command;

/// A short program: one 10 × 6 mm loop at the machine's centre.
const PROGRAM: &str = "G21\nG90\nM83\nG28\nG0 Z0.2 F300\nG0 X145 Y147 F600\n;TYPE:Outer wall\n\
G1 X155 Y147 E0.3 F600\nG1 X155 Y153 E0.2\nG1 X145 Y153 E0.3\nG1 X145 Y147 E0.2\n";

fn stepflex(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_stepflex"))
        .args(args)
        .output()
        .expect("stepflex runs");
    assert!(
        out.status.success(),
        "stepflex {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("stepflex-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn sweep(program: &Path, out: &Path, shard: Option<&str>) {
    let mut args = vec![
        "sweep",
        program.to_str().expect("utf-8 path"),
        "--ideal",
        "--set",
        "beams.diameter_mm=5,10",
        "--speed",
        "5,10",
        "--jobs",
        "2",
        "--out",
        out.to_str().expect("utf-8 path"),
    ];
    if let Some(s) = shard {
        args.extend(["--shard", s]);
    } else {
        args.extend(["--heatmap", "speed_mm_s,beams.diameter_mm"]);
    }
    stepflex(&args);
}

#[test]
fn three_shards_merge_into_the_unsharded_sweep() {
    let dir = tmp("shards");
    let program = dir.join("loop.gcode");
    std::fs::write(&program, PROGRAM).expect("program");
    let whole = dir.join("whole");
    sweep(&program, &whole, None);
    let mut shard_csvs = Vec::new();
    let mut timing_csvs = Vec::new();
    for i in 1..=3 {
        let d = dir.join(format!("shard{i}"));
        sweep(&program, &d, Some(&format!("{i}/3")));
        shard_csvs.push(d.join("sweep.csv"));
        timing_csvs.push(d.join("timing.csv"));
    }
    let merged = dir.join("merged.csv");
    let mut args = vec!["sweep", "merge"];
    args.extend(shard_csvs.iter().rev().map(|p| p.to_str().expect("utf-8")));
    args.extend(["--out", merged.to_str().expect("utf-8")]);
    stepflex(&args);

    let expected = std::fs::read_to_string(whole.join("sweep.csv")).expect("whole");
    let got = std::fs::read_to_string(&merged).expect("merged");
    assert_eq!(got, expected);

    // Shape: header + 4 cases, the case index first, the default heat-map metric present.
    let lines: Vec<&str> = expected.lines().collect();
    assert_eq!(lines.len(), 5);
    assert!(lines[0].starts_with("case,file,beams.diameter_mm,speed_mm_s,"));
    assert!(lines[0].contains(",contour_error_mm.deposition.head.max,"));
    assert!(
        !lines[0].contains("wall_s"),
        "wall-clock columns must stay out of sweep.csv"
    );
    for (k, l) in lines[1..].iter().enumerate() {
        assert!(l.starts_with(&format!("{k},")), "{l}");
    }
    // Shards are interleaved: shard 1 holds cases 0 and 3.
    let s1 = std::fs::read_to_string(&shard_csvs[0]).expect("shard 1");
    let cases: Vec<&str> = s1
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap_or(""))
        .collect();
    assert_eq!(cases, ["0", "3"]);

    // Timing merges the same way (values differ from run to run, not compared).
    let merged_timing = dir.join("timing.csv");
    let mut args = vec!["sweep", "merge"];
    args.extend(timing_csvs.iter().map(|p| p.to_str().expect("utf-8")));
    args.extend(["--out", merged_timing.to_str().expect("utf-8")]);
    stepflex(&args);
    let t = std::fs::read_to_string(&merged_timing).expect("timing");
    assert_eq!(t.lines().count(), 5);
    assert!(t.lines().next().is_some_and(|h| h.contains("wall_s")));

    let svg = std::fs::read_to_string(whole.join("heatmap.svg")).expect("heatmap.svg");
    roxmltree::Document::parse(&svg).expect("well-formed SVG");

    // Two shards of three do not make the sweep.
    let out = Command::new(env!("CARGO_BIN_EXE_stepflex"))
        .args(["sweep", "merge"])
        .args(&shard_csvs[..2])
        .arg("--out")
        .arg(dir.join("partial.csv"))
        .output()
        .expect("stepflex runs");
    assert!(!out.status.success(), "merging 2 of 3 shards must fail");
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing case"));
    let _ = std::fs::remove_dir_all(&dir);
}
