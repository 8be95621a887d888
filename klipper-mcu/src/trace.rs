//! Writes steps in the reference trace format: CSV `stepper,time_s,dir`, one row per step,
//! `time_s` the clock over `CLOCK_FREQ` with 8 decimals, `dir` 1 for increasing position.

use std::io::{BufRead, Write};

use crate::clock::write_time_s;
use crate::error::DecodeError;
use crate::merge::TimeOrderedSteps;

/// Why a trace could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TraceError {
    #[error(transparent)]
    Decode(#[from] DecodeError),
    #[error("writing the trace failed: {0}")]
    Io(#[from] std::io::Error),
    #[error("the data dictionary has no integer CLOCK_FREQ")]
    NoClockFreq,
}

/// Row writer of the trace format.
#[derive(Debug)]
pub struct TraceWriter<W: Write> {
    out: W,
    clock_freq: u64,
    line: String,
    rows: u64,
}

impl<W: Write> TraceWriter<W> {
    /// Writes the header; `clock_freq` is the MCU clock in Hz.
    pub fn new(mut out: W, clock_freq: u64) -> std::io::Result<Self> {
        assert!(clock_freq > 0, "clock frequency must be positive");
        out.write_all(b"stepper,time_s,dir\n")?;
        Ok(TraceWriter {
            out,
            clock_freq,
            line: String::with_capacity(48),
            rows: 0,
        })
    }

    /// Writes one row.
    pub fn write_step(&mut self, stepper: &str, clock: u64, dir: bool) -> std::io::Result<()> {
        self.line.clear();
        self.line.push_str(stepper);
        self.line.push(',');
        write_time_s(&mut self.line, clock, self.clock_freq).expect("String write");
        self.line.push_str(if dir { ",1\n" } else { ",0\n" });
        self.rows += 1;
        self.out.write_all(self.line.as_bytes())
    }

    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Flushes and returns the writer.
    pub fn finish(mut self) -> std::io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}

/// Writes every step of `steps` (time-ordered) to `out` as a trace; unnamed steppers are
/// written as `oid<N>`. Returns the number of rows.
pub fn write_trace<R: BufRead, W: Write>(
    steps: &mut TimeOrderedSteps<'_, R>,
    out: W,
) -> Result<u64, TraceError> {
    let freq = steps
        .decoder()
        .dictionary()
        .clock_freq_hz()
        .ok_or(TraceError::NoClockFreq)?;
    if freq <= 0.0 || freq.fract() != 0.0 || freq > u64::MAX as f64 {
        return Err(TraceError::NoClockFreq);
    }
    let mut w = TraceWriter::new(out, freq as u64)?;
    let mut unnamed = String::new();
    while let Some(ev) = steps.next() {
        let ev = ev?;
        let name = match steps.stepper_name(ev.oid) {
            Some(n) => n,
            None => {
                unnamed.clear();
                unnamed.push_str("oid");
                unnamed.push_str(&ev.oid.to_string());
                &unnamed
            }
        };
        w.write_step(name, ev.clock, ev.dir)?;
    }
    let rows = w.rows();
    w.finish()?;
    Ok(rows)
}
