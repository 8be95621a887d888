//! The firmware-dialect seam: one small trait every dialect's firmware implements, and a
//! value that selects one.
//!
//! Each dialect is its own firmware (planner, G-code semantics, step generation) reporting to
//! the same [`EventSink`] under the same order contract, so the plant and the comparison work
//! unchanged. A new dialect adds its firmware, one [`MotionFirmware`] impl and
//! one variant here.

use crate::config::MachineConfig;
use crate::error::FirmwareError;
use crate::events::EventSink;
use crate::firmware::{Firmware, RunStats};
use crate::grbl::{GrblConfig, GrblFirmware};
use crate::klipper::{KlipperConfig, KlipperFirmware};
use crate::marlin::{MarlinConfig, MarlinFirmware};
use gcode::Command;

/// What every dialect's firmware offers the host.
pub trait MotionFirmware {
    /// Frequency of the ticks its step events carry, Hz.
    fn timer_hz(&self) -> u32;
    /// Execute one interpreted command.
    fn process<S: EventSink>(
        &mut self,
        command: &Command,
        sink: &mut S,
    ) -> Result<(), FirmwareError>;
    /// End of program: run everything queued and return the counters.
    fn finish<S: EventSink>(&mut self, sink: &mut S) -> RunStats;
    /// Counters so far.
    fn stats(&self) -> RunStats;
}

impl<const N: usize> MotionFirmware for Firmware<N> {
    fn timer_hz(&self) -> u32 {
        self.config().timer_hz
    }
    fn process<S: EventSink>(
        &mut self,
        command: &Command,
        sink: &mut S,
    ) -> Result<(), FirmwareError> {
        Firmware::process(self, command, sink)
    }
    fn finish<S: EventSink>(&mut self, sink: &mut S) -> RunStats {
        Firmware::finish(self, sink)
    }
    fn stats(&self) -> RunStats {
        Firmware::stats(self)
    }
}

impl<const LA: usize, const TQ: usize> MotionFirmware for KlipperFirmware<LA, TQ> {
    fn timer_hz(&self) -> u32 {
        KlipperFirmware::timer_hz(self)
    }
    fn process<S: EventSink>(
        &mut self,
        command: &Command,
        sink: &mut S,
    ) -> Result<(), FirmwareError> {
        KlipperFirmware::process(self, command, sink)
    }
    fn finish<S: EventSink>(&mut self, sink: &mut S) -> RunStats {
        KlipperFirmware::finish(self, sink)
    }
    fn stats(&self) -> RunStats {
        KlipperFirmware::stats(self)
    }
}

impl<const N: usize> MotionFirmware for MarlinFirmware<N> {
    fn timer_hz(&self) -> u32 {
        MarlinFirmware::timer_hz(self)
    }
    fn process<S: EventSink>(
        &mut self,
        command: &Command,
        sink: &mut S,
    ) -> Result<(), FirmwareError> {
        MarlinFirmware::process(self, command, sink)
    }
    fn finish<S: EventSink>(&mut self, sink: &mut S) -> RunStats {
        MarlinFirmware::finish(self, sink)
    }
    fn stats(&self) -> RunStats {
        MarlinFirmware::stats(self)
    }
}

impl MotionFirmware for GrblFirmware {
    fn timer_hz(&self) -> u32 {
        GrblFirmware::timer_hz(self)
    }
    fn process<S: EventSink>(
        &mut self,
        command: &Command,
        sink: &mut S,
    ) -> Result<(), FirmwareError> {
        GrblFirmware::process(self, command, sink)
    }
    fn finish<S: EventSink>(&mut self, sink: &mut S) -> RunStats {
        GrblFirmware::finish(self, sink)
    }
    fn stats(&self) -> RunStats {
        GrblFirmware::stats(self)
    }
}

/// Which firmware behaviour to simulate (`firmware.dialect` of a machine profile).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Dialect {
    /// stepflex's own firmware ([`Firmware`]).
    #[default]
    Stepflex,
    /// Klipper's host and MCU ([`KlipperFirmware`]).
    Klipper,
    /// Marlin 2.1.x ([`MarlinFirmware`]).
    Marlin,
    /// grbl 1.1 ([`GrblFirmware`]).
    Grbl,
}

/// A dialect with its configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DialectConfig {
    Stepflex(MachineConfig),
    Klipper(KlipperConfig),
    Marlin(MarlinConfig),
    Grbl(GrblConfig),
}

impl DialectConfig {
    pub fn dialect(&self) -> Dialect {
        match self {
            DialectConfig::Stepflex(_) => Dialect::Stepflex,
            DialectConfig::Klipper(_) => Dialect::Klipper,
            DialectConfig::Marlin(_) => Dialect::Marlin,
            DialectConfig::Grbl(_) => Dialect::Grbl,
        }
    }

    /// Travel per motor step, mm, `[x, y, z, e]` (for CoreXY Klipper, per A/B motor step).
    pub fn step_distances_mm(&self) -> crate::PerAxis<f64> {
        match self {
            DialectConfig::Stepflex(c) => c.axes.map(|a| a.step_mm),
            DialectConfig::Klipper(k) => k.step_distances_mm(),
            DialectConfig::Marlin(m) => m.machine.axes.map(|a| a.step_mm),
            DialectConfig::Grbl(g) => g.machine.axes.map(|a| a.step_mm),
        }
    }

    /// Frequency of the step ticks, Hz.
    pub fn timer_hz(&self) -> u32 {
        match self {
            DialectConfig::Stepflex(c) => c.timer_hz,
            DialectConfig::Klipper(k) => k.mcu_clock_hz,
            DialectConfig::Marlin(m) => m.machine.timer_hz,
            DialectConfig::Grbl(g) => g.machine.timer_hz,
        }
    }
}

/// The firmware of the selected dialect. Large (the Klipper queues are inline): keep it in a
/// `Box` or on a thread with a big stack.
// No heap in this crate, so the Klipper queues stay inline; the host boxes the whole value.
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
pub enum DialectFirmware {
    Stepflex(Firmware),
    Klipper(KlipperFirmware),
    Marlin(MarlinFirmware),
    Grbl(GrblFirmware),
}

impl DialectFirmware {
    pub fn new(config: DialectConfig) -> DialectFirmware {
        match config {
            DialectConfig::Stepflex(c) => DialectFirmware::Stepflex(Firmware::new(c)),
            DialectConfig::Klipper(c) => DialectFirmware::Klipper(KlipperFirmware::new(c)),
            DialectConfig::Marlin(c) => DialectFirmware::Marlin(MarlinFirmware::new(c)),
            DialectConfig::Grbl(c) => DialectFirmware::Grbl(GrblFirmware::new(c)),
        }
    }

    pub fn dialect(&self) -> Dialect {
        match self {
            DialectFirmware::Stepflex(_) => Dialect::Stepflex,
            DialectFirmware::Klipper(_) => Dialect::Klipper,
            DialectFirmware::Marlin(_) => Dialect::Marlin,
            DialectFirmware::Grbl(_) => Dialect::Grbl,
        }
    }
}

impl MotionFirmware for DialectFirmware {
    fn timer_hz(&self) -> u32 {
        match self {
            DialectFirmware::Stepflex(f) => f.timer_hz(),
            DialectFirmware::Klipper(f) => f.timer_hz(),
            DialectFirmware::Marlin(f) => f.timer_hz(),
            DialectFirmware::Grbl(f) => f.timer_hz(),
        }
    }
    fn process<S: EventSink>(
        &mut self,
        command: &Command,
        sink: &mut S,
    ) -> Result<(), FirmwareError> {
        match self {
            DialectFirmware::Stepflex(f) => MotionFirmware::process(f, command, sink),
            DialectFirmware::Klipper(f) => MotionFirmware::process(f, command, sink),
            DialectFirmware::Marlin(f) => MotionFirmware::process(f, command, sink),
            DialectFirmware::Grbl(f) => MotionFirmware::process(f, command, sink),
        }
    }
    fn finish<S: EventSink>(&mut self, sink: &mut S) -> RunStats {
        match self {
            DialectFirmware::Stepflex(f) => MotionFirmware::finish(f, sink),
            DialectFirmware::Klipper(f) => MotionFirmware::finish(f, sink),
            DialectFirmware::Marlin(f) => MotionFirmware::finish(f, sink),
            DialectFirmware::Grbl(f) => MotionFirmware::finish(f, sink),
        }
    }
    fn stats(&self) -> RunStats {
        match self {
            DialectFirmware::Stepflex(f) => MotionFirmware::stats(f),
            DialectFirmware::Klipper(f) => MotionFirmware::stats(f),
            DialectFirmware::Marlin(f) => MotionFirmware::stats(f),
            DialectFirmware::Grbl(f) => MotionFirmware::stats(f),
        }
    }
}
