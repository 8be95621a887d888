//! Real slicer files through the interpreter and the firmware (`modern-cartesian`, soft limits
//! off, each file's own M201/M203/M204/M205/SET_VELOCITY_LIMIT applied): the planned print
//! time is compared with the estimate the slicer wrote into the file's header, and must stay
//! within 25 %. Every file must run without an error; the per-file ratios are printed
//! (`cargo test --test firmware_corpus -- --nocapture`).
//!
//! The corpus is `$STEPFLEX_CORPUS` (a missing folder is then a failure), else
//! `../shared/gcode` next to the workspace (skipped with a message when absent).

use std::path::PathBuf;

mod common;
use common::corpus_dir;

use firmware_sim::{EventSink, PlannedBlock, StepEvent};
use stepflex::{firmware_only, Input, Machine};

/// "1h 32m 43s", "4m 48s", "1 hour 31 minutes", "2d 3h" → seconds.
fn parse_duration(text: &str) -> Option<f64> {
    let mut total = 0.0;
    let mut number = String::new();
    let mut found = false;
    let mut chars = text.trim().chars().peekable();
    while let Some(c) = chars.next() {
        if c.is_ascii_digit() || c == '.' {
            number.push(c);
            continue;
        }
        if c.is_whitespace()
            && !number.is_empty()
            && chars.peek().is_some_and(|n| n.is_alphabetic())
        {
            continue;
        }
        if c.is_alphabetic() && !number.is_empty() {
            let value: f64 = number.parse().ok()?;
            number.clear();
            let scale = match c {
                'd' => 86400.0,
                'h' => 3600.0,
                'm' => 60.0,
                's' => 1.0,
                _ => return None,
            };
            total += value * scale;
            found = true;
            while chars.peek().is_some_and(|n| n.is_alphabetic()) {
                chars.next();
            }
        }
    }
    if !number.is_empty() {
        total += number.parse::<f64>().ok()?;
        found = true;
    }
    found.then_some(total)
}

/// The slicer's estimate and, when it covers only part of the file, the lines between which
/// it applies (start marker, end marker).
#[derive(Debug)]
struct Estimate {
    seconds: f64,
    section: Option<(&'static str, &'static str)>,
    source: String,
}

fn slicer_estimate(text: &str) -> Option<Estimate> {
    for line in text.lines() {
        let l = line.trim();
        let found = |seconds: f64, section| Estimate {
            seconds,
            section,
            source: l.to_string(),
        };
        if let Some(rest) = l.strip_prefix("; estimated printing time (normal mode) = ") {
            return parse_duration(rest).map(|s| found(s, None));
        }
        if let Some(rest) = l.strip_prefix(";TIME:") {
            return rest.trim().parse().ok().map(|s| found(s, None));
        }
        if let Some(rest) = l.strip_prefix(";Print Time:") {
            return rest.trim().parse().ok().map(|s| found(s, None));
        }
        if let Some(rest) = l.strip_prefix("; total print time (s) = ") {
            return rest.trim().parse().ok().map(|s| found(s, None));
        }
        if let Some(rest) = l.strip_prefix(";Print time:") {
            // Legacy Cura: "h:mm".
            let (h, m) = rest.trim().split_once(':')?;
            let seconds =
                h.trim().parse::<f64>().ok()? * 3600.0 + m.trim().parse::<f64>().ok()? * 60.0;
            return Some(found(seconds, None));
        }
        if let Some(rest) = l.strip_prefix(";   Build time:") {
            return parse_duration(rest).map(|s| found(s, None));
        }
        if let Some(rest) = l.strip_prefix("; model printing time:") {
            // BambuStudio: the model part, between the end of the machine start code and the
            // start of the machine end code (its "total" adds heating and calibration waits,
            // M109/M190/`M400 S`, which the firmware does not simulate).
            let model = rest.split(';').next()?;
            return parse_duration(model).map(|s| {
                found(
                    s,
                    Some(("; MACHINE_START_GCODE_END", "; MACHINE_END_GCODE_START")),
                )
            });
        }
    }
    None
}

/// Records block start times by source line, to time a section of the file.
#[derive(Debug, Default)]
struct Timing {
    section: Option<(u32, u32)>,
    section_start_s: Option<f64>,
    section_end_s: Option<f64>,
}

impl EventSink for Timing {
    fn step(&mut self, _event: StepEvent) {}
    fn block(&mut self, block: &PlannedBlock) {
        if let Some((start, end)) = self.section {
            if block.line >= start && self.section_start_s.is_none() {
                self.section_start_s = Some(block.start_s);
            }
            if block.line >= end && self.section_end_s.is_none() {
                self.section_end_s = Some(block.start_s);
            }
        }
    }
}

fn line_of(text: &str, marker: &str) -> Option<u32> {
    text.lines()
        .position(|l| l.trim() == marker)
        .map(|i| i as u32 + 1)
}

#[test]
fn print_time_within_25_percent_of_slicer_estimates() {
    let Some(dir) = corpus_dir() else {
        return;
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "gcode"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no .gcode files in {}", dir.display());
    let machine =
        Machine::load_with("modern-cartesian", &["firmware.soft_limits=off".into()]).unwrap();
    let mut compared = 0;
    let mut failures = Vec::new();
    println!(
        "{:<58} {:>10} {:>10} {:>7}",
        "file", "planned s", "slicer s", "ratio"
    );
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let text = std::fs::read_to_string(path).unwrap_or_else(|_| {
            String::from_utf8_lossy(&std::fs::read(path).unwrap()).into_owned()
        });
        let estimate = slicer_estimate(&text);
        let mut sink = Timing::default();
        if let Some(Estimate {
            section: Some((a, b)),
            ..
        }) = &estimate
        {
            sink.section = Some((line_of(&text, a).unwrap(), line_of(&text, b).unwrap()));
        }
        let input = Input::open(path).unwrap();
        let outcome = firmware_only(&machine, input, gcode::Options::default(), &mut sink)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let planned = match (sink.section_start_s, sink.section_end_s) {
            (Some(a), Some(b)) if sink.section.is_some() => b - a,
            _ => outcome.stats.print_time_s,
        };
        let Some(est) = estimate else {
            println!("{name:<58} {planned:>10.1} {:>10} {:>7}", "-", "-");
            continue;
        };
        // Legacy Cura (2013) writes "h:mm" with whole minutes from an estimator without
        // acceleration: reported, not held to the 25 % bound.
        let ratio = planned / est.seconds;
        if est.source.starts_with(";Print time:") {
            println!(
                "{name:<58} {planned:>10.1} {:>10.1} {ratio:>7.3} (not held to 25 %)",
                est.seconds
            );
            continue;
        }
        println!(
            "{name:<58} {planned:>10.1} {:>10.1} {ratio:>7.3}",
            est.seconds
        );
        compared += 1;
        if (ratio - 1.0).abs() > 0.25 {
            failures.push(format!(
                "{name}: planned {planned:.1} s, slicer {} s ({})",
                est.seconds, est.source
            ));
        }
    }
    assert!(compared >= 5, "only {compared} files had a usable estimate");
    assert!(
        failures.is_empty(),
        "print time off by more than 25 %:\n{}",
        failures.join("\n")
    );
}

#[test]
fn durations_parse() {
    assert_eq!(parse_duration("1h 32m 43s"), Some(5563.0));
    assert_eq!(parse_duration(" 4m 48s"), Some(288.0));
    assert_eq!(parse_duration(" 1 hour 31 minutes"), Some(5460.0));
    assert_eq!(parse_duration("31m 3s"), Some(1863.0));
}
