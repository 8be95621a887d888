//! The firmware thread: G-code → interpreter → firmware → batches of events on the channel.

use std::io::BufRead;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Instant;

use crossbeam_channel::Sender;
use firmware_sim::{DwellEvent, EventSink, Firmware, MachineConfig, PlannedBlock, StepEvent};
use gcode::{CommandKind, MoveKind};

use super::batch::{Batch, FirmwareMessage, MarkEvent};
use super::FirmwareReport;

/// Steps per channel message: large enough that channel overhead vanishes per step, small
/// enough that the plant thread never waits long.
pub const BATCH_STEPS: usize = 8192;

/// Marks (blocks, moves, dwells) per channel message: a program of many short moves with few
/// steps must not pile its blocks into one unbounded batch.
pub const BATCH_MARKS: usize = 256;

/// What the firmware thread needs.
#[derive(Debug, Clone)]
pub struct FirmwareStageConfig {
    pub machine: MachineConfig,
    pub gcode_options: gcode::Options,
    /// Absolute feed for every deposition move, mm/s (`--speed`), instead of the file's.
    pub deposition_feed_mm_s: Option<f64>,
    /// Name of the input for messages.
    pub source_name: String,
}

/// Collects firmware output into batches and sends them (blocking when the channel is full).
struct BatchSink {
    tx: Sender<FirmwareMessage>,
    batch: Batch,
    steps_sent: u64,
    disconnected: bool,
}

impl BatchSink {
    fn flush(&mut self) {
        if self.batch.is_empty() || self.disconnected {
            return;
        }
        let batch = std::mem::replace(&mut self.batch, Batch::with_capacity(BATCH_STEPS));
        let n = batch.steps.len() as u64;
        if self.tx.send(FirmwareMessage::Batch(batch)).is_err() {
            self.disconnected = true;
        } else {
            self.steps_sent += n;
        }
    }
}

impl BatchSink {
    fn push_mark(&mut self, event: MarkEvent) {
        self.batch.push_mark(event);
        if self.batch.marks.len() >= BATCH_MARKS {
            self.flush();
        }
    }
}

impl EventSink for BatchSink {
    #[inline]
    fn step(&mut self, event: StepEvent) {
        self.batch.steps.push(event);
        if self.batch.steps.len() >= BATCH_STEPS {
            self.flush();
        }
    }
    fn block(&mut self, block: &PlannedBlock) {
        self.push_mark(MarkEvent::Block(Box::new(*block)));
    }
    fn dwell(&mut self, dwell: &DwellEvent) {
        self.push_mark(MarkEvent::Dwell(*dwell));
    }
}

/// Run the whole program; the last message is always `End` (unless the receiver is gone).
pub fn run_firmware(
    input: Box<dyn BufRead + Send>,
    cfg: FirmwareStageConfig,
    tx: Sender<FirmwareMessage>,
    bytes_read: Arc<AtomicU64>,
) {
    let started = Instant::now();
    let mut sink = BatchSink {
        tx: tx.clone(),
        batch: Batch::with_capacity(BATCH_STEPS),
        steps_sent: 0,
        disconnected: false,
    };
    let mut fw: Box<Firmware> = Box::new(Firmware::new(cfg.machine));
    let counting = CountingReader {
        inner: input,
        bytes: bytes_read,
    };
    let mut reader = gcode::CommandReader::new(counting, cfg.gcode_options);
    let mut error: Option<String> = None;
    let mut moves = 0u64;
    for item in reader.by_ref() {
        let mut command = match item {
            Ok(c) => c,
            Err(e) => {
                error = Some(format!("{}: {e}", cfg.source_name));
                break;
            }
        };
        if let CommandKind::Move(mv) = &mut command.kind {
            moves += 1;
            if let (Some(feed), MoveKind::Deposition) = (cfg.deposition_feed_mm_s, mv.kind) {
                mv.feed_mm_s = feed;
            }
            sink.push_mark(MarkEvent::Move(Box::new(*mv), command.line));
        }
        if let Err(e) = fw.process(&command, &mut sink) {
            error = Some(format!("{}: {e}", cfg.source_name));
            break;
        }
        if sink.disconnected {
            return;
        }
    }
    let stats = fw.finish(&mut sink);
    sink.flush();
    let diagnostics = super::DiagnosticsReport::from_reader(&reader, &cfg.source_name);
    let report = FirmwareReport {
        stats,
        steps_sent: sink.steps_sent,
        moves,
        error,
        diagnostics,
        wall_s: started.elapsed().as_secs_f64(),
    };
    let _ = tx.send(FirmwareMessage::End(Box::new(report)));
}

/// Counts the bytes the interpreter has consumed, for the progress bar.
struct CountingReader {
    inner: Box<dyn BufRead + Send>,
    bytes: Arc<AtomicU64>,
}

impl std::io::Read for CountingReader {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.bytes.fetch_add(n as u64, Ordering::Relaxed);
        Ok(n)
    }
}

impl BufRead for CountingReader {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        self.inner.fill_buf()
    }
    fn consume(&mut self, amt: usize) {
        self.bytes.fetch_add(amt as u64, Ordering::Relaxed);
        self.inner.consume(amt)
    }
}
