//! `stepflex steps FILE`: the firmware alone, every step event to CSV.
//!
//! Runs the G-code interpreter and the firmware as fast as they go (no plant, no pacing),
//! writes one CSV row per step (`time_s,ticks,axis,direction,line`) when `--out` is given, and
//! prints a summary (text, or one JSON object with `--json`). With `--out -` the CSV goes to
//! standard output and the summary to standard error.
use std::{
    fs::File,
    io::{self, BufRead, BufReader, BufWriter, Write},
    path::{Path, PathBuf},
    process::ExitCode,
    time::Instant,
};

use anyhow::Context;
use clap::{Args, ValueEnum};
use firmware_sim::{
    EventSink, Firmware, MachineConfig, RunStats, StepEvent, Ticks, TravelLimitPolicy,
};

#[derive(Debug, Args)]
pub struct StepsArgs {
    /// G-code file to run (`-` for standard input).
    pub file: PathBuf,
    /// Machine: a built-in firmware preset (`fabathome-model1`, `fabathome-model1-accelerated`,
    /// `modern-cartesian`) or a machine profile name or TOML file.
    #[arg(long, default_value = "fabathome-model1")]
    pub machine: String,
    /// Write every step to this CSV file (`-` for standard output).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Override the machine's soft-limit policy (for files sliced for another bed).
    #[arg(long, value_enum)]
    pub travel_limits: Option<TravelLimits>,
}

/// `--travel-limits` values.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum TravelLimits {
    /// Stop with an error naming the line.
    Error,
    /// Move to the nearest point inside the range.
    Clamp,
    /// No check.
    Off,
}

/// The firmware configuration for `--machine`: a built-in preset, else a machine profile.
pub fn machine_config(name: &str) -> anyhow::Result<MachineConfig> {
    if let Some(config) = MachineConfig::preset(name) {
        return Ok(config);
    }
    let profile = crate::machine::load(name, &[]).with_context(|| {
        format!(
            "machine '{name}' (built-in presets: {})",
            MachineConfig::PRESET_NAMES.join(", ")
        )
    })?;
    Ok(profile.firmware_config())
}

pub fn run(args: StepsArgs) -> anyhow::Result<ExitCode> {
    let mut config = machine_config(&args.machine)?;
    if let Some(policy) = args.travel_limits {
        config.travel_limit_policy = match policy {
            TravelLimits::Error => TravelLimitPolicy::Error,
            TravelLimits::Clamp => TravelLimitPolicy::Clamp,
            TravelLimits::Off => TravelLimitPolicy::Off,
        };
    }
    let name = args.file.display().to_string();
    let input: Box<dyn BufRead> = if args.file == Path::new("-") {
        Box::new(BufReader::with_capacity(1 << 18, io::stdin().lock()))
    } else {
        let f = File::open(&args.file).with_context(|| format!("cannot open {name}"))?;
        Box::new(BufReader::with_capacity(1 << 18, f))
    };
    let csv_to_stdout = args.out.as_deref() == Some(Path::new("-"));
    let writer: Option<Box<dyn Write>> = match &args.out {
        None => None,
        Some(p) if p == Path::new("-") => Some(Box::new(io::stdout().lock())),
        Some(p) => Some(Box::new(
            File::create(p).with_context(|| format!("cannot create {}", p.display()))?,
        )),
    };
    let mut sink = CsvSink::new(writer, config.timer_hz);
    sink.header()?;

    let started = Instant::now();
    let outcome = run_firmware(input, &config, &name, &mut sink);
    sink.finish()?;
    let outcome = outcome?;
    let wall_s = started.elapsed().as_secs_f64();

    let summary = Summary {
        file: &name,
        machine: &args.machine,
        lines: outcome.lines,
        stats: &outcome.stats,
        wall_s,
    };
    let mut out: Box<dyn Write> = if csv_to_stdout {
        Box::new(io::stderr().lock())
    } else {
        Box::new(io::stdout().lock())
    };
    if args.json {
        writeln!(out, "{}", summary.json())?;
    } else {
        summary.write_text(&mut out)?;
    }
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}

/// What one run produced.
#[derive(Debug)]
pub struct Outcome {
    pub lines: u32,
    pub stats: RunStats,
}

/// Interpret `input` and run the firmware over it, sending events to `sink`. Errors name the
/// file and line.
pub fn run_firmware<R: BufRead, S: EventSink + SinkStatus>(
    input: R,
    config: &MachineConfig,
    name: &str,
    sink: &mut S,
) -> anyhow::Result<Outcome> {
    let mut reader = gcode::CommandReader::new(input, gcode::Options::default());
    let mut firmware: Firmware = Firmware::new(*config);
    for command in reader.by_ref() {
        let command = command.map_err(|e| anyhow::anyhow!("{name}:{}: {e}", e.line))?;
        firmware
            .process(&command, sink)
            .map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
        sink.check()?;
    }
    if let Some(e) = reader.take_io_error() {
        return Err(anyhow::Error::new(e).context(format!("reading {name}")));
    }
    let stats = firmware.finish(sink);
    sink.check()?;
    Ok(Outcome {
        lines: reader.lines(),
        stats,
    })
}

/// A sink that may have failed on output (checked between commands).
pub trait SinkStatus {
    fn check(&mut self) -> io::Result<()>;
}

/// Writes `time_s,ticks,axis,direction,line` rows; counts nothing (the firmware counts).
pub struct CsvSink {
    writer: Option<BufWriter<Box<dyn Write>>>,
    timer_hz: u64,
    error: Option<io::Error>,
    row: Vec<u8>,
}

impl std::fmt::Debug for CsvSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CsvSink")
            .field("writing", &self.writer.is_some())
            .field("timer_hz", &self.timer_hz)
            .finish()
    }
}

impl CsvSink {
    pub fn new(writer: Option<Box<dyn Write>>, timer_hz: u32) -> CsvSink {
        CsvSink {
            writer: writer.map(|w| BufWriter::with_capacity(1 << 20, w)),
            timer_hz: u64::from(timer_hz.max(1)),
            error: None,
            row: Vec::with_capacity(64),
        }
    }

    fn header(&mut self) -> io::Result<()> {
        if let Some(w) = self.writer.as_mut() {
            w.write_all(b"time_s,ticks,axis,direction,line\n")?;
        }
        Ok(())
    }

    fn finish(&mut self) -> io::Result<()> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        if let Some(w) = self.writer.as_mut() {
            w.flush()?;
        }
        Ok(())
    }
}

impl SinkStatus for CsvSink {
    fn check(&mut self) -> io::Result<()> {
        match self.error.take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// Append the decimal digits of `v`.
fn push_u64(buf: &mut Vec<u8>, mut v: u64) {
    let mut digits = [0u8; 20];
    let mut n = 0;
    loop {
        digits[n] = b'0' + (v % 10) as u8;
        n += 1;
        v /= 10;
        if v == 0 {
            break;
        }
    }
    buf.extend(digits[..n].iter().rev());
}

/// Append `ticks / timer_hz` seconds with nine decimals (exact to the nanosecond, rounded
/// down), using integer arithmetic only.
fn push_seconds(buf: &mut Vec<u8>, ticks: u64, timer_hz: u64) {
    push_u64(buf, ticks / timer_hz);
    buf.push(b'.');
    let nanos = ((ticks % timer_hz) as u128 * 1_000_000_000 / timer_hz as u128) as u64;
    let mut digits = [b'0'; 9];
    let mut v = nanos;
    for d in digits.iter_mut().rev() {
        *d = b'0' + (v % 10) as u8;
        v /= 10;
    }
    buf.extend_from_slice(&digits);
}

impl EventSink for CsvSink {
    #[inline]
    fn step(&mut self, event: StepEvent) {
        let Some(w) = self.writer.as_mut() else {
            return;
        };
        if self.error.is_some() {
            return;
        }
        let row = &mut self.row;
        row.clear();
        push_seconds(row, event.tick.0, self.timer_hz);
        row.push(b',');
        push_u64(row, event.tick.0);
        row.push(b',');
        row.extend_from_slice(event.axis.name().as_bytes());
        row.extend_from_slice(if event.direction.sign() > 0 {
            b",1,"
        } else {
            b",-1,"
        });
        push_u64(row, u64::from(event.line));
        row.push(b'\n');
        if let Err(e) = w.write_all(row) {
            self.error = Some(e);
        }
    }

    #[inline]
    fn step_run(&mut self, template: StepEvent, ticks: &[u64]) {
        // Without a CSV there is nothing to do per step (the firmware counts).
        if self.writer.is_none() {
            return;
        }
        for &tick in ticks {
            self.step(StepEvent {
                tick: Ticks(tick),
                ..template
            });
        }
    }
}

/// The run summary.
#[derive(Debug)]
pub struct Summary<'a> {
    pub file: &'a str,
    pub machine: &'a str,
    pub lines: u32,
    pub stats: &'a RunStats,
    pub wall_s: f64,
}

fn clock(seconds: f64) -> String {
    let total = seconds.max(0.0);
    let h = (total / 3600.0).floor();
    let m = ((total - h * 3600.0) / 60.0).floor();
    let s = total - h * 3600.0 - m * 60.0;
    format!("{h:.0}h {m:02.0}m {s:04.1}s")
}

impl Summary<'_> {
    fn total_steps(&self) -> u64 {
        self.stats.steps.iter().sum()
    }

    pub fn json(&self) -> serde_json::Value {
        let s = self.stats;
        let total = self.total_steps();
        serde_json::json!({
            "file": self.file,
            "machine": self.machine,
            "lines": self.lines,
            "moves": s.moves,
            "blocks": s.blocks,
            "arcs": s.arcs,
            "chords": s.chords,
            "dwells": s.dwells,
            "print_time_s": s.print_time_s,
            "steps": {"x": s.steps[0], "y": s.steps[1], "z": s.steps[2], "e": s.steps[3]},
            "steps_total": total,
            "clamped_blocks": s.clamped_blocks,
            "step_rate_clamped_blocks": s.step_rate_clamped_blocks,
            "held_back_steps": s.held_back_steps,
            "zero_length_moves": s.zero_length_moves,
            "soft_limit_clamps": s.soft_limit_clamps,
            "wall_s": self.wall_s,
            "steps_per_s": if self.wall_s > 0.0 { total as f64 / self.wall_s } else { 0.0 },
        })
    }

    pub fn write_text(&self, out: &mut dyn Write) -> io::Result<()> {
        let s = self.stats;
        let total = self.total_steps();
        writeln!(out, "file:               {}", self.file)?;
        writeln!(out, "machine:            {}", self.machine)?;
        writeln!(out, "lines:              {}", self.lines)?;
        writeln!(out, "moves:              {}", s.moves)?;
        writeln!(out, "blocks:             {}", s.blocks)?;
        writeln!(out, "arcs:               {} ({} chords)", s.arcs, s.chords)?;
        writeln!(
            out,
            "planned print time: {} ({:.3} s)",
            clock(s.print_time_s),
            s.print_time_s
        )?;
        writeln!(
            out,
            "steps:              x {}, y {}, z {}, e {} (total {total})",
            s.steps[0], s.steps[1], s.steps[2], s.steps[3]
        )?;
        writeln!(
            out,
            "clamped blocks:     {} ({} by step rate)",
            s.clamped_blocks, s.step_rate_clamped_blocks
        )?;
        if s.soft_limit_clamps > 0 {
            writeln!(out, "soft-limit clamps:  {}", s.soft_limit_clamps)?;
        }
        let rate = if self.wall_s > 0.0 {
            total as f64 / self.wall_s
        } else {
            0.0
        };
        writeln!(
            out,
            "wall time:          {:.3} s ({:.1} M steps/s)",
            self.wall_s,
            rate / 1e6
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_are_formatted_exactly() {
        let mut b = Vec::new();
        push_seconds(&mut b, 1_234_567, 1_000_000);
        assert_eq!(b, b"1.234567000");
        b.clear();
        push_seconds(&mut b, 7, 3);
        assert_eq!(b, b"2.333333333");
        b.clear();
        push_u64(&mut b, 0);
        assert_eq!(b, b"0");
    }
}
