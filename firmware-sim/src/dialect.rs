//! The firmware-dialect seam: one small trait every dialect's firmware implements, and a
//! value that selects one.
//!
//! Each dialect is its own firmware (planner, G-code semantics, step generation) reporting to
//! the same [`EventSink`] under the same order contract, so the plant and the comparison work
//! unchanged. A new dialect (Marlin, grbl) adds its firmware, one [`MotionFirmware`] impl and
//! one variant here.

use crate::config::MachineConfig;
use crate::error::FirmwareError;
use crate::events::EventSink;
use crate::firmware::{Firmware, RunStats};
use crate::klipper::{KlipperConfig, KlipperFirmware};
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
}

/// A dialect with its configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DialectConfig {
    Stepflex(MachineConfig),
    Klipper(KlipperConfig),
}

impl DialectConfig {
    pub fn dialect(&self) -> Dialect {
        match self {
            DialectConfig::Stepflex(_) => Dialect::Stepflex,
            DialectConfig::Klipper(_) => Dialect::Klipper,
        }
    }

    /// Frequency of the ticks the firmware's step events carry, Hz.
    pub fn timer_hz(&self) -> u32 {
        match self {
            DialectConfig::Stepflex(c) => c.timer_hz,
            DialectConfig::Klipper(k) => k.mcu_clock_hz,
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
}

impl DialectFirmware {
    pub fn new(config: DialectConfig) -> DialectFirmware {
        match config {
            DialectConfig::Stepflex(c) => DialectFirmware::Stepflex(Firmware::new(c)),
            DialectConfig::Klipper(c) => DialectFirmware::Klipper(KlipperFirmware::new(c)),
        }
    }

    pub fn dialect(&self) -> Dialect {
        match self {
            DialectFirmware::Stepflex(_) => Dialect::Stepflex,
            DialectFirmware::Klipper(_) => Dialect::Klipper,
        }
    }
}

impl MotionFirmware for DialectFirmware {
    fn timer_hz(&self) -> u32 {
        match self {
            DialectFirmware::Stepflex(f) => f.timer_hz(),
            DialectFirmware::Klipper(f) => f.timer_hz(),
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
        }
    }
    fn finish<S: EventSink>(&mut self, sink: &mut S) -> RunStats {
        match self {
            DialectFirmware::Stepflex(f) => MotionFirmware::finish(f, sink),
            DialectFirmware::Klipper(f) => MotionFirmware::finish(f, sink),
        }
    }
    fn stats(&self) -> RunStats {
        match self {
            DialectFirmware::Stepflex(f) => MotionFirmware::stats(f),
            DialectFirmware::Klipper(f) => MotionFirmware::stats(f),
        }
    }
}
