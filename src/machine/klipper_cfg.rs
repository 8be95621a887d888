//! A Klipper `printer.cfg` as a machine: its motion sections become the klipper dialect's
//! [`KlipperConfig`], and the axes of the machine profile follow its steppers.
//!
//! Read: `[printer]` (kinematics `cartesian` or `corexy`, velocities, accelerations, square
//! corner velocity, minimum cruise ratio), `[stepper_x|y|z]` and `[extruder]`
//! (`rotation_distance`, `microsteps`, `full_steps_per_rotation`, `gear_ratio`,
//! `position_min/max`, extruder limits, `pressure_advance` read and reported, not simulated),
//! `[stepper_z1]`… (further Z motors: checked to step as `[stepper_z]`, reported),
//! `[input_shaper]`, `[gcode_arcs]`. `[gcode_macro G28]` is taken as what the reference
//! configs make of it (set the position to 0). Every other section is ignored and counted. The
//! structure, actuators and everything else a printer.cfg does not describe come from the
//! default machine and can be changed with `--set`.

use std::path::Path;

use firmware_sim::klipper::{
    AxisShaper, KlipperConfig, KlipperExtruder, KlipperKinematics, KlipperStepper, ShaperType,
};
use klipper_mcu::PrinterConfig;

use super::ProfileError;

/// Sections whose keys shape the motion (the rest of a printer.cfg is ignored and counted).
const READ_SECTIONS: [&str; 7] = [
    "printer",
    "stepper_x",
    "stepper_y",
    "stepper_z",
    "extruder",
    "input_shaper",
    "gcode_arcs",
];

/// MCU clock when no data dictionary says otherwise, Hz (the Linux-process MCU of the
/// reference data; most STM32 boards run 72–180 MHz: the step times are on this grid).
pub const DEFAULT_MCU_CLOCK_HZ: u32 = 50_000_000;

/// What a printer.cfg gave.
#[derive(Debug, Clone, PartialEq)]
pub struct KlipperMachine {
    pub config: KlipperConfig,
    /// `[extruder] pressure_advance`, s (read and reported; its effect on E steps is not
    /// simulated).
    pub pressure_advance_s: f64,
    /// Sections present but not read (`[heater_bed]`, `[fan]`, macros...).
    pub ignored_sections: Vec<String>,
    /// `[stepper_z1]`, `[stepper_z2]`...: further Z motors, which move with `[stepper_z]`
    /// (one Z axis here; their step length must equal stepper_z's).
    pub extra_z_steppers: Vec<String>,
}

/// `stepper_z1`, `stepper_z12`: a further Z motor's section.
fn is_extra_z(name: &str) -> bool {
    name.strip_prefix("stepper_z")
        .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
}

fn err(path: &Path, message: impl Into<String>) -> ProfileError {
    ProfileError::Parse {
        origin: path.display().to_string(),
        message: message.into(),
    }
}

/// Read a printer.cfg (with its `[include]`s).
pub fn read_printer_cfg(path: &Path) -> Result<KlipperMachine, ProfileError> {
    let cfg = PrinterConfig::from_path(path).map_err(|e| err(path, e.to_string()))?;
    let e = |x: klipper_mcu::ConfigError| err(path, x.to_string());
    let f = |section: &str, key: &str| cfg.get_f64(section, key).map_err(e);
    let f_or =
        |section: &str, key: &str, default: f64| cfg.get_f64_or(section, key, default).map_err(e);
    let opt = |section: &str, key: &str| -> Result<Option<f64>, ProfileError> {
        match cfg.get_opt(section, key) {
            Some(_) => Ok(Some(f(section, key)?)),
            None => Ok(None),
        }
    };
    let kinematics = match cfg.get_str("printer", "kinematics").map_err(e)?.trim() {
        "cartesian" => KlipperKinematics::Cartesian,
        "corexy" => KlipperKinematics::CoreXy,
        other => {
            return Err(err(
                path,
                format!("[printer] kinematics: {other} is not supported (cartesian or corexy)"),
            ))
        }
    };
    let max_velocity = f("printer", "max_velocity")?;
    let max_accel = f("printer", "max_accel")?;
    let stepper = |name: &str| -> Result<(f64, f64, f64), ProfileError> {
        let rotation = f(name, "rotation_distance")?;
        let microsteps = f(name, "microsteps")?;
        let full = f_or(name, "full_steps_per_rotation", 200.0)?;
        let gear = match cfg.get_opt(name, "gear_ratio") {
            Some(v) => super::parse_gear_ratio(&v.value).ok_or_else(|| {
                err(
                    path,
                    format!("[{name}] gear_ratio: cannot read '{}'", v.value),
                )
            })?,
            None => 1.0,
        };
        if !(rotation > 0.0 && microsteps >= 1.0 && full >= 1.0 && gear > 0.0) {
            return Err(err(
                path,
                format!("[{name}] rotation_distance, microsteps, full_steps_per_rotation and gear_ratio must be positive"),
            ));
        }
        Ok((rotation, microsteps, full * gear))
    };
    let axis = |name: &str| -> Result<KlipperStepper, ProfileError> {
        let (rotation, microsteps, full) = stepper(name)?;
        Ok(KlipperStepper::from_rotation(
            rotation,
            microsteps as u32,
            1,
            full,
            f_or(name, "position_min", 0.0)?,
            f(name, "position_max")?,
        ))
    };
    let (e_rotation, e_micro, e_full) = stepper("extruder")?;
    let shaper = |axis: &str| -> Result<Option<AxisShaper>, ProfileError> {
        if !cfg.has_section("input_shaper") {
            return Ok(None);
        }
        let freq = f_or("input_shaper", &format!("shaper_freq_{axis}"), 0.0)?;
        if freq <= 0.0 {
            return Ok(None);
        }
        let name = cfg
            .get_opt("input_shaper", &format!("shaper_type_{axis}"))
            .or_else(|| cfg.get_opt("input_shaper", "shaper_type"))
            .map_or("mzv".to_string(), |v| v.value.trim().to_lowercase());
        let shaper = ShaperType::from_name(&name).ok_or_else(|| {
            err(
                path,
                format!("[input_shaper] shaper_type_{axis}: {name} is not one of zv, mzv, zvd, ei, 2hump_ei, 3hump_ei"),
            )
        })?;
        Ok(Some(AxisShaper {
            shaper,
            freq_hz: freq,
            damping_ratio: f_or("input_shaper", &format!("damping_ratio_{axis}"), 0.1)?,
        }))
    };
    let config = KlipperConfig {
        kinematics,
        max_velocity_mm_s: max_velocity,
        max_accel_mm_s2: max_accel,
        square_corner_velocity_mm_s: f_or("printer", "square_corner_velocity", 5.0)?,
        minimum_cruise_ratio: f_or("printer", "minimum_cruise_ratio", 0.5)?,
        max_z_velocity_mm_s: f_or("printer", "max_z_velocity", max_velocity)?,
        max_z_accel_mm_s2: f_or("printer", "max_z_accel", max_accel)?,
        steppers: [axis("stepper_x")?, axis("stepper_y")?, axis("stepper_z")?],
        extruder: KlipperExtruder {
            step_distance_mm: e_rotation / (e_micro * e_full),
            nozzle_diameter_mm: f("extruder", "nozzle_diameter")?,
            filament_diameter_mm: f("extruder", "filament_diameter")?,
            max_extrude_only_velocity_mm_s: opt("extruder", "max_extrude_only_velocity")?,
            max_extrude_only_accel_mm_s2: opt("extruder", "max_extrude_only_accel")?,
            max_extrude_only_distance_mm: f_or("extruder", "max_extrude_only_distance", 50.0)?,
            max_extrude_cross_section_mm2: opt("extruder", "max_extrude_cross_section")?,
            instantaneous_corner_velocity_mm_s: f_or(
                "extruder",
                "instantaneous_corner_velocity",
                1.0,
            )?,
        },
        arc_resolution_mm: f_or("gcode_arcs", "resolution", 1.0)?,
        shaper_x: shaper("x")?,
        shaper_y: shaper("y")?,
        mcu_clock_hz: DEFAULT_MCU_CLOCK_HZ,
    };
    let ignored_sections = cfg
        .sections()
        .iter()
        .map(|s| s.name().to_string())
        .filter(|n| !READ_SECTIONS.contains(&n.as_str()) && !is_extra_z(n))
        .collect();
    let mut extra_z_steppers = Vec::new();
    let z_step_mm = config.steppers[2].step_distance_mm;
    for name in cfg.sections().iter().map(|s| s.name().to_string()) {
        if !is_extra_z(&name) {
            continue;
        }
        let (rotation, microsteps, full) = stepper(&name)?;
        let step_mm = rotation / (microsteps * full);
        if ((step_mm - z_step_mm) / z_step_mm).abs() > 1e-9 {
            return Err(err(
                path,
                format!(
                    "[{name}] moves {step_mm} mm per step but [stepper_z] {z_step_mm} mm: \
                     the Z motors of one axis must step alike"
                ),
            ));
        }
        extra_z_steppers.push(name);
    }
    Ok(KlipperMachine {
        config,
        pressure_advance_s: f_or("extruder", "pressure_advance", 0.0)?,
        ignored_sections,
        extra_z_steppers,
    })
}
