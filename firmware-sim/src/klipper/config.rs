//! Klipper printer configuration as plain data: the `[printer]`, `[stepper_*]`, `[extruder]`,
//! `[gcode_arcs]` and `[input_shaper]` values the motion depends on, with Klipper's defaults.
//!
//! Reading a `printer.cfg` into this struct is the host's job; this is what it produces.

use crate::klipper::shaper::ShaperType;

/// `[printer] kinematics:`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KlipperKinematics {
    /// stepper_x = X, stepper_y = Y.
    Cartesian,
    /// stepper_x = A = X + Y, stepper_y = B = X − Y (Klipper's `kin_corexy.c`).
    CoreXy,
}

/// One `[stepper_*]` section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KlipperStepper {
    /// Distance per (micro)step, mm: rotation_distance / (full_steps_per_rotation · microsteps ·
    /// gear_ratio).
    pub step_distance_mm: f64,
    pub position_min_mm: f64,
    pub position_max_mm: f64,
}

impl KlipperStepper {
    /// Step distance as Klipper's `stepper.py` derives it from the config words; `gear_ratio`
    /// is the product of the `gear_ratio` pairs (1 when absent).
    pub fn from_rotation(
        rotation_distance_mm: f64,
        microsteps: u32,
        full_steps_per_rotation: u32,
        gear_ratio: f64,
        position_min_mm: f64,
        position_max_mm: f64,
    ) -> KlipperStepper {
        KlipperStepper {
            step_distance_mm: rotation_distance_mm
                / (full_steps_per_rotation as f64 * microsteps as f64 * gear_ratio),
            position_min_mm,
            position_max_mm,
        }
    }
}

/// The `[extruder]` section (no pressure advance).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KlipperExtruder {
    pub step_distance_mm: f64,
    pub nozzle_diameter_mm: f64,
    pub filament_diameter_mm: f64,
    /// `max_extrude_only_velocity`; `None` = Klipper's default, max_velocity · 4·d_nozzle² / area.
    pub max_extrude_only_velocity_mm_s: Option<f64>,
    /// `max_extrude_only_accel`; `None` = max_accel · the same ratio.
    pub max_extrude_only_accel_mm_s2: Option<f64>,
    /// `max_extrude_only_distance` (Klipper default 50 mm); longer E-only moves are an error.
    pub max_extrude_only_distance_mm: f64,
    /// `max_extrude_cross_section`; `None` = 4 · nozzle_diameter².
    pub max_extrude_cross_section_mm2: Option<f64>,
    /// `instantaneous_corner_velocity` (default 1 mm/s of filament).
    pub instantaneous_corner_velocity_mm_s: f64,
}

impl KlipperExtruder {
    /// Filament cross-section, mm².
    pub fn filament_area_mm2(&self) -> f64 {
        let r = 0.5 * self.filament_diameter_mm;
        core::f64::consts::PI * r * r
    }

    /// Klipper's default extrude ratio: (4 · nozzle²) / filament area.
    pub fn default_extrude_ratio(&self) -> f64 {
        4.0 * self.nozzle_diameter_mm * self.nozzle_diameter_mm / self.filament_area_mm2()
    }

    /// E-only speed limit in force for a printer with `max_velocity_mm_s` (config value).
    pub fn extrude_only_velocity_mm_s(&self, max_velocity_mm_s: f64) -> f64 {
        self.max_extrude_only_velocity_mm_s
            .unwrap_or(max_velocity_mm_s * self.default_extrude_ratio())
    }

    /// E-only acceleration limit for a printer with `max_accel_mm_s2` (config value).
    pub fn extrude_only_accel_mm_s2(&self, max_accel_mm_s2: f64) -> f64 {
        self.max_extrude_only_accel_mm_s2
            .unwrap_or(max_accel_mm_s2 * self.default_extrude_ratio())
    }
}

/// One axis of `[input_shaper]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisShaper {
    pub shaper: ShaperType,
    pub freq_hz: f64,
    /// `damping_ratio_x/y`, default 0.1.
    pub damping_ratio: f64,
}

/// Everything of a Klipper printer config that shapes its motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KlipperConfig {
    pub kinematics: KlipperKinematics,
    pub max_velocity_mm_s: f64,
    pub max_accel_mm_s2: f64,
    /// Default 5 mm/s.
    pub square_corner_velocity_mm_s: f64,
    /// Default 0.5.
    pub minimum_cruise_ratio: f64,
    /// Defaults to max_velocity / max_accel in Klipper.
    pub max_z_velocity_mm_s: f64,
    pub max_z_accel_mm_s2: f64,
    /// stepper_x, stepper_y, stepper_z (for corexy, stepper_x/y move A/B by their step distance).
    pub steppers: [KlipperStepper; 3],
    pub extruder: KlipperExtruder,
    /// `[gcode_arcs] resolution` (default 1 mm).
    pub arc_resolution_mm: f64,
    pub shaper_x: Option<AxisShaper>,
    pub shaper_y: Option<AxisShaper>,
    /// MCU clock: `CLOCK_FREQ` of the data dictionary (50 MHz for the Linux-process MCU).
    pub mcu_clock_hz: u32,
}

impl KlipperConfig {
    /// A cartesian printer with Klipper's defaults for everything not given: `max_velocity`
    /// 300, `max_accel` 3000, 0.0125 mm X/Y steps, 0.0025 mm Z steps, 33.5 mm/16 µsteps
    /// extruder, 0.4 mm nozzle, 1.75 mm filament, no shaper, 50 MHz clock.
    pub fn cartesian_default() -> KlipperConfig {
        let xy = KlipperStepper::from_rotation(40.0, 16, 200, 1.0, 0.0, 300.0);
        KlipperConfig {
            kinematics: KlipperKinematics::Cartesian,
            max_velocity_mm_s: 300.0,
            max_accel_mm_s2: 3000.0,
            square_corner_velocity_mm_s: 5.0,
            minimum_cruise_ratio: 0.5,
            max_z_velocity_mm_s: 15.0,
            max_z_accel_mm_s2: 300.0,
            steppers: [
                xy,
                xy,
                KlipperStepper::from_rotation(8.0, 16, 200, 1.0, 0.0, 200.0),
            ],
            extruder: KlipperExtruder {
                step_distance_mm: 33.5 / (200.0 * 16.0),
                nozzle_diameter_mm: 0.4,
                filament_diameter_mm: 1.75,
                max_extrude_only_velocity_mm_s: None,
                max_extrude_only_accel_mm_s2: None,
                max_extrude_only_distance_mm: 50.0,
                max_extrude_cross_section_mm2: None,
                instantaneous_corner_velocity_mm_s: 1.0,
            },
            arc_resolution_mm: 1.0,
            shaper_x: None,
            shaper_y: None,
            mcu_clock_hz: 50_000_000,
        }
    }

    /// Step distance of each of the four steppers `[stepper_x, stepper_y, stepper_z, extruder]`.
    pub fn step_distances_mm(&self) -> [f64; 4] {
        [
            self.steppers[0].step_distance_mm,
            self.steppers[1].step_distance_mm,
            self.steppers[2].step_distance_mm,
            self.extruder.step_distance_mm,
        ]
    }
}
