//! Shared helpers of the Klipper reference tests: where the reference data is, the four
//! reference configs read from their `cfg/*.cfg` files, trace reading, a recording sink and
//! the step-by-step comparison.
#![allow(dead_code)]

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use firmware_sim::klipper::{
    AxisShaper, KlipperConfig, KlipperExtruder, KlipperKinematics, KlipperStepper, ShaperType,
};
use firmware_sim::{EventSink, KlipperFirmware, RunStats, StepEvent};

/// A data folder from `var`, else `fallback` (relative to the workspace root) when it exists.
/// A set variable naming a missing folder fails the test; no folder at all skips it (None).
pub fn data_dir(var: &str, fallback: &str) -> Option<PathBuf> {
    match std::env::var_os(var) {
        Some(v) => {
            let p = PathBuf::from(v);
            let p = if p.is_relative() {
                workspace_root().join(p)
            } else {
                p
            };
            assert!(
                p.is_dir(),
                "{var} is set to {} but that folder is missing",
                p.display()
            );
            Some(p)
        }
        None => {
            let p = workspace_root().join(fallback);
            if p.is_dir() {
                Some(p)
            } else {
                println!("skipped: no {var} and no {} ", p.display());
                None
            }
        }
    }
}

pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// `[section] key: value` of a Klipper config file (comments and gcode blocks ignored).
pub fn parse_cfg(text: &str) -> HashMap<String, HashMap<String, String>> {
    let mut out: HashMap<String, HashMap<String, String>> = HashMap::new();
    let mut section = String::new();
    for raw in text.lines() {
        let line = raw.split('#').next().unwrap_or("");
        if line.starts_with(char::is_whitespace) || line.trim().is_empty() {
            continue;
        }
        let line = line.trim();
        if let Some(s) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            section = s.to_string();
            continue;
        }
        if let Some((k, v)) = line.split_once(':') {
            out.entry(section.clone())
                .or_default()
                .insert(k.trim().to_string(), v.trim().to_string());
        }
    }
    out
}

/// The config of `cfg/printer-NAME.cfg` as a [`KlipperConfig`], with Klipper's defaults for
/// what the file leaves out.
pub fn reference_config(klipper_dir: &Path, name: &str) -> KlipperConfig {
    let path = klipper_dir.join(format!("cfg/printer-{name}.cfg"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let cfg = parse_cfg(&text);
    let get = |s: &str, k: &str| -> Option<f64> {
        cfg.get(s)
            .and_then(|m| m.get(k))
            .map(|v| v.parse().unwrap())
    };
    let req = |s: &str, k: &str| get(s, k).unwrap_or_else(|| panic!("{name}: [{s}] {k}"));
    let stepper = |s: &str| {
        KlipperStepper::from_rotation(
            req(s, "rotation_distance"),
            req(s, "microsteps") as u32,
            get(s, "full_steps_per_rotation").unwrap_or(200.0) as u32,
            1.0,
            get(s, "position_min").unwrap_or(0.0),
            req(s, "position_max"),
        )
    };
    let max_velocity = req("printer", "max_velocity");
    let max_accel = req("printer", "max_accel");
    let kinematics = match cfg["printer"]["kinematics"].as_str() {
        "cartesian" => KlipperKinematics::Cartesian,
        "corexy" => KlipperKinematics::CoreXy,
        k => panic!("kinematics {k}"),
    };
    let e = "extruder";
    let shaper = |axis: &str| -> Option<AxisShaper> {
        let sec = cfg.get("input_shaper")?;
        let freq: f64 = sec.get(&format!("shaper_freq_{axis}"))?.parse().unwrap();
        let ty = sec
            .get(&format!("shaper_type_{axis}"))
            .or_else(|| sec.get("shaper_type"))
            .map(|s| s.as_str())
            .unwrap_or("mzv");
        let damping = sec
            .get(&format!("damping_ratio_{axis}"))
            .map(|v| v.parse().unwrap())
            .unwrap_or(0.1);
        (freq > 0.0).then(|| AxisShaper {
            shaper: ShaperType::from_name(ty).unwrap(),
            freq_hz: freq,
            damping_ratio: damping,
        })
    };
    KlipperConfig {
        kinematics,
        max_velocity_mm_s: max_velocity,
        max_accel_mm_s2: max_accel,
        square_corner_velocity_mm_s: get("printer", "square_corner_velocity").unwrap_or(5.0),
        minimum_cruise_ratio: get("printer", "minimum_cruise_ratio").unwrap_or(0.5),
        max_z_velocity_mm_s: get("printer", "max_z_velocity").unwrap_or(max_velocity),
        max_z_accel_mm_s2: get("printer", "max_z_accel").unwrap_or(max_accel),
        steppers: [
            stepper("stepper_x"),
            stepper("stepper_y"),
            stepper("stepper_z"),
        ],
        extruder: KlipperExtruder {
            step_distance_mm: req(e, "rotation_distance")
                / (get(e, "full_steps_per_rotation").unwrap_or(200.0) * req(e, "microsteps")),
            nozzle_diameter_mm: req(e, "nozzle_diameter"),
            filament_diameter_mm: req(e, "filament_diameter"),
            max_extrude_only_velocity_mm_s: get(e, "max_extrude_only_velocity"),
            max_extrude_only_accel_mm_s2: get(e, "max_extrude_only_accel"),
            max_extrude_only_distance_mm: get(e, "max_extrude_only_distance").unwrap_or(50.0),
            max_extrude_cross_section_mm2: get(e, "max_extrude_cross_section"),
            instantaneous_corner_velocity_mm_s: get(e, "instantaneous_corner_velocity")
                .unwrap_or(1.0),
        },
        arc_resolution_mm: get("gcode_arcs", "resolution").unwrap_or(1.0),
        shaper_x: shaper("x"),
        shaper_y: shaper("y"),
        mcu_clock_hz: 50_000_000,
    }
}

pub const STEPPERS: [&str; 4] = ["stepper_x", "stepper_y", "stepper_z", "extruder"];

/// One step: MCU clock, direction (+1/−1), G-code line (0 when unknown).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Step {
    pub tick: u64,
    pub dir: i8,
    pub line: u32,
}

/// Klipper's trace (`stepper,time_s,dir`, gzip) per stepper, steps with clock ≤ `cut`.
pub fn read_trace(path: &Path, cut: u64) -> [Vec<Step>; 4] {
    let out = std::process::Command::new("gzip")
        .arg("-dc")
        .arg(path)
        .output()
        .unwrap_or_else(|e| panic!("gzip -dc {}: {e}", path.display()));
    assert!(out.status.success(), "gzip -dc {}", path.display());
    let text = String::from_utf8(out.stdout).unwrap();
    let mut steps: [Vec<Step>; 4] = Default::default();
    for row in text.lines().skip(1) {
        let mut f = row.split(',');
        let (name, time, dir) = (f.next().unwrap(), f.next().unwrap(), f.next().unwrap());
        let i = STEPPERS.iter().position(|s| *s == name).unwrap();
        // 8 decimals of a 50 MHz clock: ticks = seconds · 5e7 = whole · 5e7 + frac8 / 2.
        let (whole, frac) = time.split_once('.').unwrap();
        let tick = whole.parse::<u64>().unwrap() * 50_000_000 + frac.parse::<u64>().unwrap() / 2;
        if tick <= cut {
            steps[i].push(Step {
                tick,
                dir: if dir == "1" { 1 } else { -1 },
                line: 0,
            });
        }
    }
    steps
}

/// Keeps every step per stepper.
#[derive(Default)]
pub struct StepRecorder {
    pub steps: [Vec<Step>; 4],
    pub last_tick: u64,
    pub order_violations: u64,
}

impl EventSink for StepRecorder {
    fn step(&mut self, e: StepEvent) {
        self.step_run(e, &[e.tick.0]);
    }
    fn step_run(&mut self, t: StepEvent, ticks: &[u64]) {
        let v = &mut self.steps[t.axis.index()];
        for &tick in ticks {
            if tick < self.last_tick {
                self.order_violations += 1;
            }
            self.last_tick = tick;
            v.push(Step {
                tick,
                dir: t.direction.sign() as i8,
                line: t.line,
            });
        }
    }
}

/// Run a G-code file through the Klipper dialect on a thread with a big stack. Commands stop
/// once the released print time passes `stop_after_s` (the rest cannot change earlier steps).
pub fn run_klipper<S: EventSink + Send + 'static>(
    text: Vec<u8>,
    config: KlipperConfig,
    stop_after_s: f64,
    sink: S,
) -> (S, RunStats, firmware_sim::klipper::KlipperStats) {
    std::thread::Builder::new()
        .stack_size(256 << 20)
        .spawn(move || {
            let mut sink = sink;
            let mut fw: Box<KlipperFirmware> = Box::new(KlipperFirmware::new(config));
            let reader = gcode::CommandReader::new(&text[..], gcode::Options::default());
            for command in reader.flatten() {
                fw.process(&command, &mut sink).expect("firmware error");
                if fw.stats().print_time_s > stop_after_s {
                    break;
                }
            }
            let stats = fw.finish(&mut sink);
            (sink, stats, fw.klipper_stats())
        })
        .unwrap()
        .join()
        .unwrap()
}

/// Result of comparing one stepper's steps with Klipper's.
#[derive(Debug, Clone, Default)]
pub struct StepperComparison {
    pub ours: usize,
    pub theirs: usize,
    pub paired: usize,
    /// Step+dir+step pairs only one side has (Klipper's SDS filter drops such pairs).
    pub pairs_only_ours: usize,
    pub pairs_only_theirs: usize,
    /// Steps that could not be aligned (direction disagrees).
    pub direction_mismatches: usize,
    /// Klipper minus ours, ticks, per paired step.
    pub errors: Vec<i64>,
    pub lines: Vec<u32>,
}

/// Align two step sequences of one stepper by position: equal directions pair up; where they
/// differ, a reversal pair (a step and its immediate undoing) on one side is what
/// stepcompress's step+dir+step filter removes, so it is skipped on that side. Anything else
/// counts as a direction mismatch (and both sides move on).
pub fn compare_stepper(ours: &[Step], theirs: &[Step]) -> StepperComparison {
    let mut c = StepperComparison {
        ours: ours.len(),
        theirs: theirs.len(),
        ..Default::default()
    };
    let (mut i, mut j) = (0, 0);
    let reversal = |s: &[Step], k: usize| k + 1 < s.len() && s[k].dir != s[k + 1].dir;
    while i < ours.len() && j < theirs.len() {
        if ours[i].dir == theirs[j].dir {
            c.errors.push(theirs[j].tick as i64 - ours[i].tick as i64);
            c.lines.push(ours[i].line);
            c.paired += 1;
            i += 1;
            j += 1;
        } else if reversal(ours, i) {
            c.pairs_only_ours += 1;
            i += 2;
        } else if reversal(theirs, j) {
            c.pairs_only_theirs += 1;
            j += 2;
        } else {
            c.direction_mismatches += 1;
            i += 1;
            j += 1;
        }
    }
    c
}

/// Timing figures after removing one constant offset (the median error) from a run.
#[derive(Debug, Clone, Copy)]
pub struct Timing {
    pub offset_ticks: i64,
    pub within_30us: f64,
    pub beyond_100us: usize,
    /// Worst |error − offset|, µs, and its G-code line.
    pub worst_us: f64,
    pub worst_line: u32,
}

pub fn median_offset(all: &[&StepperComparison]) -> i64 {
    let mut e: Vec<i64> = all.iter().flat_map(|c| c.errors.iter().copied()).collect();
    if e.is_empty() {
        return 0;
    }
    e.sort_unstable();
    e[e.len() / 2]
}

pub fn timing(c: &StepperComparison, offset_ticks: i64, hz: f64) -> Timing {
    let us = |t: i64| (t - offset_ticks) as f64 / hz * 1e6;
    let mut within = 0;
    let mut beyond = 0;
    let (mut worst, mut worst_line) = (0.0f64, 0);
    for (k, &e) in c.errors.iter().enumerate() {
        let d = us(e).abs();
        if d <= 30.0 {
            within += 1;
        }
        if d > 100.0 {
            beyond += 1;
        }
        if d > worst {
            worst = d;
            worst_line = c.lines[k];
        }
    }
    Timing {
        offset_ticks,
        within_30us: if c.errors.is_empty() {
            1.0
        } else {
            within as f64 / c.errors.len() as f64
        },
        beyond_100us: beyond,
        worst_us: worst,
        worst_line,
    }
}

/// reference.json.
pub fn reference(klipper_dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(klipper_dir.join("reference.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}
