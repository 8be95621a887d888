//! A Marlin `M503` report as a machine: the settings a printer answers with, onto a base
//! profile.
//!
//! `M503` prints the live settings as the G-code that would set them, one per line, usually
//! prefixed `echo:` (`echo:  M92 X80.00 Y80.00 Z400.00 E93.00`). Read here:
//!
//! | code   | words | profile |
//! |--------|-------|---------|
//! | `M92`  | X Y Z E steps/mm | `axes.*.steps_per_mm` |
//! | `M203` | X Y Z E mm/s | `axes.*.max_velocity_mm_s` |
//! | `M201` | X Y Z E mm/s² | `axes.*.max_accel_mm_s2` |
//! | `M204` | P (or S), R, T mm/s² | `firmware.acceleration`, `retract_accel_mm_s2`, `travel_accel_mm_s2` |
//! | `M205` | J mm; B µs; S, T mm/s; X Y Z E mm/s | `firmware.junction_deviation_mm`; `min_segment_time_us`; `min_feedrate_mm_s`, `min_travel_feedrate_mm_s`; `jerk_*_mm_s` |
//! | `M211` | S0/S1 | `firmware.soft_limits` off / error |
//!
//! An `M205` with X or Y jerks and no J is a `CLASSIC_JERK` firmware (`firmware.classic_jerk`).
//! The dialect stays the base profile's (`--set firmware.dialect=marlin` plans as Marlin).
//! Read and reported, not simulated: `M900 K` (linear advance), `M593` (input shaping). Every other line
//! (`M206`, `M851`, `M145`, `M301`, `M420`, comments) is ignored and counted. The structure,
//! drives, travel and everything else come from the base profile ([`M503_BASE`]).

use std::path::Path;

use super::StepDefinition;
use super::{load, validate, Acceleration, MachineProfile, ProfileError, SoftLimits};

/// The profile an M503 report is laid onto.
pub const M503_BASE: &str = "modern-cartesian";

/// What an M503 report gave beyond the profile.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct M503Report {
    /// Settings read but not simulated, as `M900 K0.05`.
    pub reported: Vec<String>,
    /// Lines not read.
    pub ignored_lines: usize,
}

/// Whether `text` looks like an M503 report: `echo:` lines and an `M92` among them.
pub fn looks_like_m503(text: &str) -> bool {
    let mut echo = false;
    let mut m92 = false;
    for line in text.lines().take(400) {
        let l = line.trim_start();
        if l.starts_with("echo:") {
            echo = true;
        }
        if strip(l).starts_with("M92 ") {
            m92 = true;
        }
    }
    echo && m92
}

/// `echo:  M92 X80 ; note` → `M92 X80`.
fn strip(line: &str) -> &str {
    let l = line.trim();
    let l = l.strip_prefix("echo:").unwrap_or(l).trim();
    let l = l.split(';').next().unwrap_or("").trim();
    l
}

/// Read an M503 report file onto [`M503_BASE`].
pub fn read_m503(path: &Path) -> Result<(MachineProfile, M503Report), ProfileError> {
    let text = std::fs::read_to_string(path).map_err(|source| ProfileError::Io {
        path: path.display().to_string(),
        source,
    })?;
    let mut profile = load(M503_BASE, &[])?;
    profile.name = path
        .file_stem()
        .map_or_else(|| "m503".to_string(), |s| s.to_string_lossy().into_owned());
    let report = apply_m503(&mut profile, &text, &path.display().to_string())?;
    profile.description = format!(
        "Marlin M503 report {} on the {M503_BASE} structure",
        path.display()
    );
    validate(&profile)?;
    Ok((profile, report))
}

/// Apply an M503 report's settings to `profile`; `origin` names the text in errors.
pub fn apply_m503(
    profile: &mut MachineProfile,
    text: &str,
    origin: &str,
) -> Result<M503Report, ProfileError> {
    let mut report = M503Report::default();
    for (index, raw) in text.lines().enumerate() {
        let line = strip(raw);
        let mut words = line.split_whitespace();
        let Some(code) = words.next() else {
            report.ignored_lines += 1;
            continue;
        };
        let mut values: Vec<(char, f64)> = Vec::new();
        for w in words {
            let mut chars = w.chars();
            let letter = chars.next().unwrap_or(' ').to_ascii_uppercase();
            let rest = chars.as_str();
            match rest.parse::<f64>() {
                Ok(v) if v.is_finite() => values.push((letter, v)),
                _ => {
                    return Err(ProfileError::Parse {
                        origin: origin.to_string(),
                        message: format!(
                            "line {}: {code}: cannot read '{w}' as a letter and a number",
                            index + 1
                        ),
                    })
                }
            }
        }
        let axes = [
            ('X', &mut profile.axes.x),
            ('Y', &mut profile.axes.y),
            ('Z', &mut profile.axes.z),
            ('E', &mut profile.axes.e),
        ];
        match code.to_ascii_uppercase().as_str() {
            "M92" => {
                for (letter, axis) in axes {
                    if let Some(&(_, n)) = values.iter().find(|(l, _)| *l == letter) {
                        if n <= 0.0 {
                            return Err(ProfileError::Parse {
                                origin: origin.to_string(),
                                message: format!(
                                    "line {}: M92 {letter}{n}: steps per mm must be positive",
                                    index + 1
                                ),
                            });
                        }
                        axis.steps = StepDefinition::StepsPerMm(n);
                        axis.step_mm = 1.0 / n;
                    }
                }
            }
            "M203" | "M201" => {
                let velocity = code.eq_ignore_ascii_case("M203");
                for (letter, axis) in axes {
                    if let Some(&(_, v)) = values.iter().find(|(l, _)| *l == letter) {
                        if velocity {
                            axis.max_velocity_mm_s = v;
                        } else {
                            axis.max_accel_mm_s2 = v;
                        }
                    }
                }
            }
            "M204" => {
                let fw = &mut profile.firmware;
                for &(letter, v) in &values {
                    match letter {
                        'P' | 'S' => fw.acceleration = Acceleration::Value(v),
                        'R' => fw.retract_accel_mm_s2 = v,
                        'T' => fw.travel_accel_mm_s2 = v,
                        _ => report.reported.push(format!("M204 {letter}{v}")),
                    }
                }
            }
            "M205" => {
                let fw = &mut profile.firmware;
                let has = |l: char| values.iter().any(|(x, _)| *x == l);
                if (has('X') || has('Y')) && !has('J') {
                    fw.classic_jerk = true;
                }
                for &(letter, v) in &values {
                    match letter {
                        'J' => fw.junction_deviation_mm = v,
                        'B' if v >= 0.0 && v <= f64::from(u32::MAX) => {
                            fw.min_segment_time_us = v.round() as u32
                        }
                        'S' => fw.min_feedrate_mm_s = v,
                        'T' => fw.min_travel_feedrate_mm_s = v,
                        'X' => fw.jerk_x_mm_s = v,
                        'Y' => fw.jerk_y_mm_s = v,
                        'Z' => fw.jerk_z_mm_s = v,
                        'E' => fw.jerk_e_mm_s = v,
                        _ => report.reported.push(format!("M205 {letter}{v}")),
                    }
                }
            }
            "M211" => {
                if let Some(&(_, s)) = values.iter().find(|(l, _)| *l == 'S') {
                    profile.firmware.soft_limits = if s == 0.0 {
                        SoftLimits::Off
                    } else {
                        SoftLimits::Error
                    };
                }
            }
            "M900" | "M593" => report.reported.push(line.to_string()),
            _ => report.ignored_lines += 1,
        }
    }
    Ok(report)
}
