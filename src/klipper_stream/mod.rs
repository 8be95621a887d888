//! Klipper's own MCU command stream as a step source: a `.serial` file written by klippy in
//! batch mode, decoded with its data dictionary and mapped to the `printer.cfg` steppers.
//!
//! The decoding itself is `klipper_mcu`'s; this module opens the three inputs, turns their
//! errors into [`Error::KlipperInput`] (a corrupt block names its byte offset) and writes the
//! steps in Klipper's trace format (`stepper,time_s,dir`) or, through [`SerialSteps`], plays
//! them into the plant in place of the klipper dialect's (`run --klipper-serial`).

mod substitute;

pub use substitute::{SerialAgreement, SerialSteps, StepperAgreement};

use std::fs::File;
use std::io::{BufReader, Write};
use std::path::{Path, PathBuf};

use klipper_mcu::{Dictionary, PrinterConfig, StepDecoder, StepperMap, TimeOrderedSteps};

use crate::Error;

/// A data dictionary and the printer.cfg steppers it is read with.
#[derive(Debug)]
pub struct KlipperStream {
    dictionary: Dictionary,
    steppers: StepperMap,
    dictionary_path: PathBuf,
}

/// Steps of one stepper in a stream.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct StepperTotals {
    /// The `printer.cfg` name (`stepper_x`, `extruder`, ...), or `oid<N>` when unmapped.
    pub stepper: String,
    /// Steps in both directions.
    pub total: u64,
    /// Steps towards higher positions minus steps towards lower ones.
    pub net: i64,
}

/// What a stream held.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StreamSummary {
    pub serial: String,
    pub dictionary: String,
    /// The dictionary's version string (the Klipper build the MCU code came from).
    pub dictionary_version: String,
    pub clock_hz: f64,
    pub steps: Vec<StepperTotals>,
    pub steps_total: u64,
    /// First and last step, s of MCU clock.
    pub first_step_s: Option<f64>,
    pub last_step_s: Option<f64>,
}

pub(crate) fn input_error(path: &Path, message: impl std::fmt::Display) -> Error {
    Error::KlipperInput {
        path: path.to_path_buf(),
        message: message.to_string(),
    }
}

impl KlipperStream {
    /// Read the data dictionary (`klipper.dict`) and the steppers of `printer.cfg`.
    pub fn open(dictionary: &Path, printer_cfg: &Path) -> Result<KlipperStream, Error> {
        let dict = Dictionary::from_path(dictionary).map_err(|e| input_error(dictionary, e))?;
        let cfg = PrinterConfig::from_path(printer_cfg).map_err(|e| input_error(printer_cfg, e))?;
        let steppers =
            StepperMap::from_config(&cfg, &dict).map_err(|e| input_error(printer_cfg, e))?;
        Ok(KlipperStream {
            dictionary: dict,
            steppers,
            dictionary_path: dictionary.to_path_buf(),
        })
    }

    /// The MCU clock, Hz (`CLOCK_FREQ` of the dictionary).
    pub fn clock_hz(&self) -> Result<f64, Error> {
        self.dictionary
            .clock_freq_hz()
            .filter(|f| *f > 0.0 && f.fract() == 0.0)
            .ok_or_else(|| {
                input_error(
                    &self.dictionary_path,
                    "the data dictionary has no CLOCK_FREQ",
                )
            })
    }

    /// The data dictionary's path and version string.
    pub fn dictionary(&self) -> (&Path, &str) {
        (&self.dictionary_path, self.dictionary.version())
    }

    /// Every step of `serial` in time order (ties in stepper order), decoded as it is read.
    pub fn ordered_steps(
        &self,
        serial: &Path,
    ) -> Result<TimeOrderedSteps<'_, BufReader<File>>, Error> {
        let file = File::open(serial).map_err(|source| Error::Input {
            what: "Klipper serial file",
            path: serial.to_path_buf(),
            source,
        })?;
        let reader = BufReader::with_capacity(1 << 16, file);
        let decoder = StepDecoder::new(reader, &self.dictionary, self.steppers.clone())
            .map_err(|e| input_error(&self.dictionary_path, e))?;
        Ok(TimeOrderedSteps::new(decoder))
    }

    /// Decode `serial` in constant memory, calling `step(stepper, clock, dir)` for every step
    /// in time order (ties in stepper order), and total the steps per stepper.
    pub fn for_each_step(
        &self,
        serial: &Path,
        mut step: impl FnMut(&str, u64, bool) -> std::io::Result<()>,
    ) -> Result<StreamSummary, Error> {
        let clock_hz = self.clock_hz()?;
        let mut steps = self.ordered_steps(serial)?;
        let (mut first, mut last) = (None, None);
        let mut unnamed;
        let mut write_error = None;
        while let Some(ev) = steps.next() {
            let ev = ev.map_err(|e| input_error(serial, e))?;
            first.get_or_insert(ev.clock);
            last = Some(ev.clock);
            let name = match steps.stepper_name(ev.oid) {
                Some(n) => n,
                None => {
                    unnamed = format!("oid{}", ev.oid);
                    &unnamed
                }
            };
            if let Err(e) = step(name, ev.clock, ev.dir) {
                write_error = Some(e);
                break;
            }
        }
        if let Some(e) = write_error {
            return Err(Error::io("cannot write", "the step CSV", e));
        }
        let decoder = steps.into_decoder();
        let totals: Vec<StepperTotals> = decoder
            .steppers()
            .map(|s| StepperTotals {
                stepper: s
                    .name()
                    .map(str::to_string)
                    .unwrap_or_else(|| format!("oid{}", s.oid())),
                total: s.total_steps(),
                net: s.net_steps(),
            })
            .collect();
        Ok(StreamSummary {
            serial: serial.display().to_string(),
            dictionary: self.dictionary_path.display().to_string(),
            dictionary_version: self.dictionary.version().to_string(),
            clock_hz,
            steps_total: totals.iter().map(|t| t.total).sum(),
            steps: totals,
            first_step_s: first.map(|c| c as f64 / clock_hz),
            last_step_s: last.map(|c| c as f64 / clock_hz),
        })
    }

    /// Decode `serial` and write Klipper's trace (`stepper,time_s,dir`, 8 decimals) to `out`.
    pub fn write_trace(&self, serial: &Path, out: &mut dyn Write) -> Result<StreamSummary, Error> {
        let clock_hz = self.clock_hz()? as u64;
        let mut writer = klipper_mcu::TraceWriter::new(&mut *out, clock_hz)
            .map_err(|e| Error::io("cannot write", "the step CSV", e))?;
        let summary = self.for_each_step(serial, |name, clock, dir| {
            writer.write_step(name, clock, dir)
        })?;
        writer
            .finish()
            .map_err(|e| Error::io("cannot write", "the step CSV", e))?;
        Ok(summary)
    }
}

/// Klipper's steps as the step source of a run: a `.serial` file with the dictionary and
/// `printer.cfg` it is read with (`run --klipper-serial`).
#[derive(Debug, Clone)]
pub struct KlipperSerial {
    stream: std::sync::Arc<KlipperStream>,
    serial: PathBuf,
}

/// Where a run's steps came from when they were Klipper's, and how the dialect compares.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SerialReport {
    /// `klipper-serial`.
    pub source: &'static str,
    pub serial: String,
    pub dictionary: String,
    /// The dictionary's version string (the Klipper build the MCU code came from).
    pub dictionary_version: String,
    /// Per stepper: the klipper dialect's steps next to Klipper's.
    pub agreement: SerialAgreement,
}

impl KlipperSerial {
    /// Check that the three inputs can be read (the dictionary parsed, the printer.cfg
    /// steppers mapped, the serial file opened); decoding happens during the run.
    pub fn open(
        serial: &Path,
        dictionary: &Path,
        printer_cfg: &Path,
    ) -> Result<KlipperSerial, Error> {
        let stream = KlipperStream::open(dictionary, printer_cfg)?;
        stream.clock_hz()?;
        File::open(serial).map_err(|source| Error::Input {
            what: "Klipper serial file",
            path: serial.to_path_buf(),
            source,
        })?;
        Ok(KlipperSerial {
            stream: std::sync::Arc::new(stream),
            serial: serial.to_path_buf(),
        })
    }

    pub fn stream(&self) -> &KlipperStream {
        &self.stream
    }

    pub fn serial_path(&self) -> &Path {
        &self.serial
    }

    /// The report of a run that used these steps.
    pub fn report(&self, agreement: SerialAgreement) -> SerialReport {
        let (dict, version) = self.stream.dictionary();
        SerialReport {
            source: "klipper-serial",
            serial: self.serial.display().to_string(),
            dictionary: dict.display().to_string(),
            dictionary_version: version.to_string(),
            agreement,
        }
    }
}
