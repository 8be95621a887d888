//! The one G-code → firmware driver loop: read commands, hand them to the firmware, stop on
//! the first error that stops any mode.
//!
//! Used by the co-simulation's firmware thread and by [`crate::firmware_only`] (`stepflex
//! steps`), so that both plan a given machine identically.

use std::io::BufRead;
use std::ops::ControlFlow;

use firmware_sim::{EventSink, Firmware, MachineConfig, RunStats};
use gcode::{Command, CommandKind, CommandReader, MoveKind};

use crate::cosim::DiagnosticsReport;
use crate::Error;

/// What a firmware run over one input produced, up to its end or to the error that stopped it.
#[derive(Debug)]
pub struct FirmwareRun {
    /// Firmware counters, steps per axis and the planned print time.
    pub stats: RunStats,
    /// Move commands read (G0–G3).
    pub moves: u64,
    /// Lines read.
    pub lines: u32,
    /// Errors and warnings of lenient reading.
    pub diagnostics: DiagnosticsReport,
    /// The G-code, firmware or read error that stopped the run early, naming the input.
    pub error: Option<Error>,
}

impl FirmwareRun {
    /// The run, or the error that stopped it.
    pub fn into_result(self) -> Result<FirmwareRun, Error> {
        match self.error {
            Some(e) => Err(e),
            None => Ok(self),
        }
    }
}

/// How the loop reads and changes the program.
#[derive(Debug, Clone)]
pub struct DriverSettings {
    /// Lenient or strict reading, E mode when the file states none, limits.
    pub gcode: gcode::Options,
    /// Absolute feed for every deposition move, mm/s (a feed override), instead of the file's.
    pub deposition_feed_mm_s: Option<f64>,
    /// The input's name in messages.
    pub source_name: String,
}

/// Run `input` through a firmware for `machine`, events to `sink`.
///
/// `before` sees every command (after the feed override) before the firmware does; it may stop
/// the run early with `ControlFlow::Break` (a consumer that went away). The counters and
/// diagnostics are returned whatever happened, with the G-code, firmware or read error that
/// stopped the run, if one did. The firmware's queue is flushed at the end of the input and
/// after a stop by `before`, not after an error.
pub fn drive<R: BufRead, S: EventSink>(
    input: R,
    machine: &MachineConfig,
    settings: &DriverSettings,
    sink: &mut S,
    mut before: impl FnMut(&Command, &mut S) -> ControlFlow<()>,
) -> FirmwareRun {
    let mut reader = CommandReader::new(input, settings.gcode);
    let mut firmware: Box<Firmware> = Box::new(Firmware::new(*machine));
    let mut moves = 0u64;
    let name = &settings.source_name;
    let mut error = None;
    for item in reader.by_ref() {
        let mut command = match item {
            Ok(c) => c,
            Err(e) => {
                error = Some(Error::Gcode {
                    source_name: name.clone(),
                    error: e,
                });
                break;
            }
        };
        if let CommandKind::Move(mv) = &mut command.kind {
            moves += 1;
            if let (Some(feed), MoveKind::Deposition) = (settings.deposition_feed_mm_s, mv.kind) {
                mv.feed_mm_s = feed;
            }
        }
        if before(&command, sink).is_break() {
            break;
        }
        if let Err(e) = firmware.process(&command, sink) {
            error = Some(Error::Firmware {
                source_name: name.clone(),
                error: e,
            });
            break;
        }
    }
    if let Some(e) = reader.take_io_error() {
        error = Some(Error::io("cannot read", name.as_str(), e));
    }
    let stats = if error.is_none() {
        firmware.finish(sink)
    } else {
        firmware.stats()
    };
    FirmwareRun {
        stats,
        moves,
        lines: reader.lines(),
        diagnostics: DiagnosticsReport::from_reader(&reader, name),
        error,
    }
}

/// The firmware alone on `machine`: every planned block, step and dwell of `input` to `sink`
/// (what `stepflex steps` writes), with no plant. The same planning as a full run.
pub fn firmware_only<S: EventSink>(
    machine: &crate::Machine,
    input: crate::Input,
    gcode: gcode::Options,
    sink: &mut S,
) -> Result<FirmwareRun, Error> {
    let settings = DriverSettings {
        gcode,
        deposition_feed_mm_s: None,
        source_name: input.name().to_string(),
    };
    drive(
        input.into_reader(),
        &machine.firmware_config(),
        &settings,
        sink,
        |_, _| ControlFlow::Continue(()),
    )
    .into_result()
}
