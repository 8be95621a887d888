//! grbl's settings: the `$` settings in the machine profile ([`MachineConfig`]: `$100–$102`
//! steps/mm, `$110–$112` max rates, `$120–$122` accelerations, `$11` junction deviation,
//! `$12` arc tolerance, `$130–$132` travel) plus the `config.h` constants grbl 1.1 compiles in.
//!
//! Defaults follow grbl 1.1h `config.h` / `defaults.h`: `ACCELERATION_TICKS_PER_SECOND` 100,
//! `N_ARC_CORRECTION` 12, `MINIMUM_JUNCTION_SPEED` 0, `MINIMUM_FEED_RATE` 1 mm/min,
//! `ADAPTIVE_MULTI_AXIS_STEP_SMOOTHING` on (`MAX_AMASS_LEVEL` 3, level thresholds
//! `F_CPU/8000`, `F_CPU/4000`, `F_CPU/2000` cycles), `F_CPU` 16 MHz, `BLOCK_BUFFER_SIZE` 16
//! (15 usable: the ring buffer keeps one slot empty).

use crate::config::MachineConfig;

/// Everything the grbl dialect needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrblConfig {
    /// Axes (`$100–$132`), junction deviation `$11` ([`crate::CornerModel`]), arc tolerance
    /// `$12`, timer and pulse timing, soft limits. grbl has no E axis, and no M201–M205: the
    /// accelerations per move kind and the minimum feeds are not used.
    pub machine: MachineConfig,
    /// `ACCELERATION_TICKS_PER_SECOND`: segments per second the step generator cuts blocks into.
    pub acceleration_ticks_per_second: f64,
    /// `N_ARC_CORRECTION`: exact sin/cos every this many arc segments.
    pub n_arc_correction: u32,
    /// `MINIMUM_JUNCTION_SPEED`, mm/s.
    pub minimum_junction_speed_mm_s: f64,
    /// `MINIMUM_FEED_RATE`, mm/s.
    pub minimum_feed_rate_mm_s: f64,
    /// `F_CPU`, Hz: the step timer counts CPU cycles.
    pub f_cpu_hz: f64,
    /// `ADAPTIVE_MULTI_AXIS_STEP_SMOOTHING`.
    pub amass: bool,
}

impl GrblConfig {
    /// grbl 1.1 defaults on `machine`'s `$` settings.
    pub fn from_machine(machine: MachineConfig) -> GrblConfig {
        GrblConfig {
            machine,
            acceleration_ticks_per_second: 100.0,
            n_arc_correction: 12,
            minimum_junction_speed_mm_s: 0.0,
            minimum_feed_rate_mm_s: 1.0 / 60.0,
            f_cpu_hz: 16e6,
            amass: true,
        }
    }
}
