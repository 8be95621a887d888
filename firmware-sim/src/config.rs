//! Machine configuration: per-axis motor limits, firmware options, and reference
//! configurations for tests (the user-facing presets are the TOML machine profiles of the
//! root crate, checked equal to these there).
//!
//! Plain data with every field public (the host maps TOML machine profiles onto it); units
//! are in the field names.

use crate::kinematics::PerAxis;

/// What a move outside an axis's travel range does (firmware "soft limits").
///
/// The one soft-limit type of stepflex: machine profiles (`firmware.soft_limits`, feature
/// `serde`) and the command line (`--soft-limits`, feature `clap`) use it as it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum TravelLimitPolicy {
    /// Stop the run with [`crate::FirmwareError::SoftLimit`] naming the source line (default,
    /// as firmware soft endstops do).
    #[default]
    Error,
    /// Move to the nearest point inside the range instead (clamped targets are counted).
    Clamp,
    /// No travel check (files sliced for another bed).
    Off,
}

/// How blocks are given speed profiles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AccelerationMode {
    /// Every block runs at its own (clamped) feed from start to end, speed changing instantly
    /// between blocks, as Fab@home's firmware ran its segments. No look-ahead is needed.
    ConstantSpeed,
    /// Trapezoid profiles with look-ahead and junction deviation (grbl / Marlin).
    Trapezoid,
}

/// How the corner speed between two blocks is found in [`AccelerationMode::Trapezoid`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CornerModel {
    /// grbl/Marlin junction deviation δ, mm (`M205 J`).
    JunctionDeviation { deviation_mm: f64 },
    /// Klipper square corner velocity, mm/s: δ = v²(√2 − 1)/a with the print acceleration,
    /// recomputed whenever the acceleration changes (`SET_VELOCITY_LIMIT`).
    SquareCornerVelocity { velocity_mm_s: f64 },
}

/// Limits and timing of one motor axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisConfig {
    /// Axis travel per motor step, mm (0.150 on the Fab@home X/Y; 1/80 on a modern printer).
    pub step_mm: f64,
    /// Highest step rate the motor/driver accepts, steps/s. The planner keeps every block's
    /// axis speed at or below `step_mm × (timer_hz / ceil(timer_hz / max_step_rate_hz))`.
    pub max_step_rate_hz: f64,
    /// Maximum axis velocity, mm/s (`M203` changes it).
    pub max_velocity_mm_s: f64,
    /// Maximum axis acceleration, mm/s² (`M201` changes it).
    pub max_accel_mm_s2: f64,
    /// Lowest allowed machine position, mm (`f64::NEG_INFINITY` for none).
    pub travel_min_mm: f64,
    /// Highest allowed machine position, mm (`f64::INFINITY` for none).
    pub travel_max_mm: f64,
    /// Minimum STEP high time, ns; also the minimum low time between pulses.
    pub min_pulse_ns: u32,
    /// Minimum time from a DIR change to the next STEP rising edge, ns.
    pub dir_setup_ns: u32,
    /// Drive the DIR pin low for positive motion instead of high.
    pub invert_dir: bool,
}

/// Everything the firmware needs to know about the machine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MachineConfig {
    /// Per-axis configuration, `[x, y, z, e]`.
    pub axes: PerAxis<AxisConfig>,
    /// Step timer frequency, Hz: one tick is `1 / timer_hz` s.
    pub timer_hz: u32,
    /// Constant-speed segments or trapezoids with look-ahead.
    pub acceleration_mode: AccelerationMode,
    /// Acceleration of extruding moves, mm/s² (`M204 P`, `M204 S`, `SET_VELOCITY_LIMIT ACCEL`).
    pub print_accel_mm_s2: f64,
    /// Acceleration of travel moves, mm/s² (`M204 T`, `M204 S`, `SET_VELOCITY_LIMIT ACCEL`).
    pub travel_accel_mm_s2: f64,
    /// Acceleration of extruder-only moves (retract, prime), mm/s² (`M204 R`).
    pub retract_accel_mm_s2: f64,
    /// Corner speed model.
    pub corner: CornerModel,
    /// Toolhead velocity limit along the path, mm/s (`SET_VELOCITY_LIMIT VELOCITY`);
    /// `f64::INFINITY` for none (the axis limits still apply).
    pub max_velocity_mm_s: f64,
    /// Lowest feed of an extruding move, mm/s (`M205 S`).
    pub min_feed_mm_s: f64,
    /// Lowest feed of a travel move, mm/s (`M205 T`).
    pub min_travel_feed_mm_s: f64,
    /// Largest allowed distance (sagitta) between an arc and its chords, mm.
    pub arc_tolerance_mm: f64,
    /// Soft-limit behaviour.
    pub travel_limit_policy: TravelLimitPolicy,
}

impl MachineConfig {
    /// The paper's machine, Fab@home Model 1: X/Y 0.150 mm per step, 10 mm/s, 66.7 steps/s,
    /// 205 mm travel, constant-speed segments, 0.002 mm arc tolerance, 1 MHz timer.
    ///
    /// Z and E are not given by the paper; assumed: Z as X/Y, E a syringe plunger at
    /// 0.01 mm per step and 1000 steps/s (10 mm/s), unlimited travel.
    pub fn fabathome_model1() -> MachineConfig {
        let xy = AxisConfig {
            step_mm: 0.150,
            max_step_rate_hz: 66.7,
            max_velocity_mm_s: 10.0,
            max_accel_mm_s2: 500.0,
            travel_min_mm: 0.0,
            travel_max_mm: 205.0,
            min_pulse_ns: 2_000,
            dir_setup_ns: 1_000,
            invert_dir: false,
        };
        let e = AxisConfig {
            step_mm: 0.01,
            max_step_rate_hz: 1000.0,
            max_accel_mm_s2: 500.0,
            travel_min_mm: f64::NEG_INFINITY,
            travel_max_mm: f64::INFINITY,
            ..xy
        };
        MachineConfig {
            axes: [xy, xy, xy, e],
            timer_hz: 1_000_000,
            acceleration_mode: AccelerationMode::ConstantSpeed,
            print_accel_mm_s2: 500.0,
            travel_accel_mm_s2: 500.0,
            retract_accel_mm_s2: 500.0,
            corner: CornerModel::JunctionDeviation { deviation_mm: 0.01 },
            max_velocity_mm_s: f64::INFINITY,
            min_feed_mm_s: 0.0,
            min_travel_feed_mm_s: 0.0,
            arc_tolerance_mm: 0.002,
            travel_limit_policy: TravelLimitPolicy::Error,
        }
    }

    /// Fab@home Model 1 with the "realistic" acceleration option: trapezoids at 500 mm/s²
    /// with junction deviation 0.01 mm.
    pub fn fabathome_model1_accelerated() -> MachineConfig {
        MachineConfig {
            acceleration_mode: AccelerationMode::Trapezoid,
            ..MachineConfig::fabathome_model1()
        }
    }

    /// A modern Cartesian printer: X/Y 80 steps/mm, Z 400, E 95.52; 300 × 300 × 200 mm;
    /// 300 mm/s and 3000 mm/s² (Z 15 mm/s, 300 mm/s²); junction deviation 0.00345 mm (a
    /// 5 mm/s square corner at 3000 mm/s²). Step-rate caps (assumed): X/Y 100 kHz, Z 20 kHz,
    /// E 50 kHz; E 120 mm/s, 10 000 mm/s².
    pub fn modern_cartesian() -> MachineConfig {
        let xy = AxisConfig {
            step_mm: 1.0 / 80.0,
            max_step_rate_hz: 100_000.0,
            max_velocity_mm_s: 300.0,
            max_accel_mm_s2: 3000.0,
            travel_min_mm: 0.0,
            travel_max_mm: 300.0,
            min_pulse_ns: 2_000,
            dir_setup_ns: 1_000,
            invert_dir: false,
        };
        let z = AxisConfig {
            step_mm: 1.0 / 400.0,
            max_step_rate_hz: 20_000.0,
            max_velocity_mm_s: 15.0,
            max_accel_mm_s2: 300.0,
            travel_max_mm: 200.0,
            ..xy
        };
        let e = AxisConfig {
            step_mm: 1.0 / 95.52,
            max_step_rate_hz: 50_000.0,
            max_velocity_mm_s: 120.0,
            max_accel_mm_s2: 10_000.0,
            travel_min_mm: f64::NEG_INFINITY,
            travel_max_mm: f64::INFINITY,
            ..xy
        };
        MachineConfig {
            axes: [xy, xy, z, e],
            timer_hz: 1_000_000,
            acceleration_mode: AccelerationMode::Trapezoid,
            print_accel_mm_s2: 3000.0,
            travel_accel_mm_s2: 3000.0,
            retract_accel_mm_s2: 3000.0,
            corner: CornerModel::JunctionDeviation {
                deviation_mm: 0.00345,
            },
            max_velocity_mm_s: 300.0,
            min_feed_mm_s: 0.0,
            min_travel_feed_mm_s: 0.0,
            arc_tolerance_mm: 0.002,
            travel_limit_policy: TravelLimitPolicy::Error,
        }
    }
}
