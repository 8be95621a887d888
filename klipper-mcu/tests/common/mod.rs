//! Shared helpers of the integration tests: where the Klipper reference data lives and how to
//! read its traces.
#![allow(dead_code)]

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use flate2::read::GzDecoder;

/// The reference data folder (`/work/shared/klipper` layout, see its README).
///
/// `STEPFLEX_KLIPPER` names it (relative paths are taken from the workspace root); when the
/// variable is set the folder must exist, otherwise the test fails. Without the variable the
/// folder `../shared/klipper` next to the workspace is used if it exists; if not, `None` (the
/// caller skips with a notice).
pub fn klipper_dir() -> Option<PathBuf> {
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root");
    match std::env::var_os("STEPFLEX_KLIPPER") {
        Some(v) => {
            let p = PathBuf::from(v);
            let p = if p.is_absolute() {
                p
            } else {
                workspace.join(p)
            };
            assert!(
                p.join("reference.json").is_file(),
                "STEPFLEX_KLIPPER is set to {} but it holds no reference.json",
                p.display()
            );
            Some(p)
        }
        None => {
            let p = workspace.join("../shared/klipper");
            if p.join("reference.json").is_file() {
                Some(p)
            } else {
                eprintln!(
                    "notice: Klipper reference data not found ({}); set STEPFLEX_KLIPPER; test skipped",
                    p.display()
                );
                None
            }
        }
    }
}

pub fn reference(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("reference.json")).expect("reference.json");
    serde_json::from_str(&text).expect("reference.json is JSON")
}

/// One row of a `stepper,time_s,dir` trace, the time turned back into the integer clock.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TraceRow {
    pub stepper: String,
    pub clock: u64,
    pub dir: bool,
}

/// Streams the rows of a `.csv.gz` trace (constant memory).
pub struct TraceRows {
    lines: std::io::Lines<BufReader<GzDecoder<File>>>,
    clock_freq: u64,
    pub line_no: u64,
}

impl TraceRows {
    pub fn open(path: &Path, clock_freq: u64) -> TraceRows {
        let f = File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut lines = BufReader::with_capacity(1 << 16, GzDecoder::new(f)).lines();
        let header = lines.next().expect("header").expect("readable");
        assert_eq!(header, "stepper,time_s,dir", "{}", path.display());
        TraceRows {
            lines,
            clock_freq,
            line_no: 1,
        }
    }
}

/// `s.ffffffff` seconds → clock ticks, exactly (fails on a time that is not a whole tick).
pub fn time_to_clock(time_s: &str, clock_freq: u64) -> u64 {
    let (sec, frac) = time_s.split_once('.').expect("time with decimals");
    assert_eq!(frac.len(), 8, "8 decimals: {time_s}");
    let sec: u64 = sec.parse().expect("seconds");
    let frac: u64 = frac.parse().expect("fraction");
    let num = frac * clock_freq;
    assert_eq!(num % 100_000_000, 0, "{time_s} is not a whole tick");
    sec * clock_freq + num / 100_000_000
}

impl Iterator for TraceRows {
    type Item = TraceRow;
    fn next(&mut self) -> Option<TraceRow> {
        let line = self.lines.next()?.expect("readable trace");
        self.line_no += 1;
        let mut parts = line.split(',');
        let stepper = parts.next().expect("stepper").to_string();
        let clock = time_to_clock(parts.next().expect("time_s"), self.clock_freq);
        let dir = match parts.next().expect("dir") {
            "1" => true,
            "0" => false,
            other => panic!("dir {other:?}"),
        };
        Some(TraceRow {
            stepper,
            clock,
            dir,
        })
    }
}
