//! `stepflex run FILE`: the main job — G-code through firmware, actuators and structure.
use std::io::{BufRead, BufReader, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use crate::compare::ComparisonOptions;
use crate::cosim::{self, NutModel, Recorder, RecorderOptions, RunOptions};
use crate::machine::{self, MachineProfile};
use crate::report;
use crate::summary::{RunSetup, RunSummary};

#[derive(Debug, Args, Clone)]
pub struct RunArgs {
    /// G-code file to run (`-` for standard input).
    pub file: PathBuf,
    /// Machine profile: a built-in name (`stepflex machine list`) or a TOML file.
    #[arg(long, default_value = machine::DEFAULT_PRESET)]
    pub machine: String,
    /// Override a profile value, e.g. `--set beams.diameter_mm=5` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Directory for summary.json, trace.csv, plots and report.html.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Simulated seconds per wall second (1 = real time); default as fast as possible.
    #[arg(long)]
    pub pace: Option<f64>,
    /// Nuts follow the planned trajectory exactly (no step quantisation, no actuator dynamics).
    #[arg(long)]
    pub ideal: bool,
    /// Rigid structure (head = nut), to isolate firmware and actuator effects.
    #[arg(long)]
    pub rigid_structure: bool,
    /// Plant time step, s (default: chosen from the actuator dynamics, see the summary).
    #[arg(long)]
    pub dt: Option<f64>,
    /// Rows per simulated second in trace.csv.
    #[arg(long, default_value_t = 200.0)]
    pub trace_hz: f64,
    /// Feed of every deposition move, mm/s, instead of the file's (a feed override).
    #[arg(long)]
    pub speed: Option<f64>,
    /// Stop at the first G-code error instead of skipping and counting it.
    #[arg(long)]
    pub strict: bool,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Everything a run produced, for callers that are not the CLI (sweeps, tests).
#[derive(Debug)]
pub struct RunResult {
    pub summary: RunSummary,
    pub comparison: crate::compare::ComparisonOutput,
}

pub fn run(args: RunArgs) -> anyhow::Result<ExitCode> {
    let profile = machine::load(&args.machine, &args.set)?;
    if let Some(pace) = args.pace {
        anyhow::ensure!(
            pace > 0.0 && pace.is_finite(),
            "--pace must be > 0, got {pace}"
        );
    }
    let staging = args.out.as_deref().map(Staging::new).transpose()?;
    let result = execute(&args, &profile, staging.as_ref().map(|s| s.dir.as_path()));
    let result = match result {
        Ok(r) => r,
        Err(e) => {
            if let Some(s) = staging {
                s.abandon();
            }
            return Err(e);
        }
    };
    if let Some(s) = staging {
        write_outputs(&s.dir, &result)?;
        s.commit()?;
    }
    report_diagnostics(&result.summary);
    if args.json {
        let mut out = std::io::stdout().lock();
        out.write_all(summary_document(&result)?.as_bytes())?;
    } else {
        print_summary(&result.summary)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Run the pipeline; the trace goes to `trace_dir/trace.csv` when given.
pub fn execute(
    args: &RunArgs,
    profile: &MachineProfile,
    trace_dir: Option<&Path>,
) -> anyhow::Result<RunResult> {
    let (input, source_name, size) = open_input(&args.file)?;
    let nut_model = if args.ideal {
        NutModel::Ideal
    } else {
        NutModel::Stepped
    };
    let (dt_s, dt_reason) = match args.dt {
        Some(dt) => {
            anyhow::ensure!(dt > 0.0 && dt < 1.0, "--dt must be in (0, 1) s, got {dt}");
            (dt, "set by --dt".to_string())
        }
        None => {
            let (dt, why) = cosim::choose_dt_s(nut_model, profile.actuator.natural_frequency_hz);
            (dt, why.to_string())
        }
    };
    let (actuator_x, actuator_y) = profile.actuator_params();
    let mut gcode_options = gcode::Options::default();
    if args.strict {
        gcode_options = gcode::Options::strict();
    }
    let opts = RunOptions {
        firmware: cosim::FirmwareStageConfig {
            machine: profile.firmware_config(),
            gcode_options,
            deposition_feed_mm_s: args.speed,
            source_name: source_name.clone(),
        },
        plant: cosim::PlantStageConfig {
            dt_s,
            timer_hz: u32::try_from(profile.firmware.timer_hz).unwrap_or(u32::MAX),
            nut_model,
            actuator_x,
            actuator_y,
            origin_x_mm: profile.frame.origin_x_mm,
            origin_y_mm: profile.frame.origin_y_mm,
            start_x_mm: 0.0,
            start_y_mm: 0.0,
        },
        mechanism: (!args.rigid_structure).then(|| profile.mechanism_spec()),
        pace: args.pace,
        settle_s: 0.05,
        channel_batches: 8,
    };
    let trace: Option<Box<dyn Write + Send>> = match trace_dir {
        Some(dir) => {
            let path = dir.join("trace.csv");
            let file = std::fs::File::create(&path)
                .with_context(|| format!("cannot create {}", path.display()))?;
            Some(Box::new(std::io::BufWriter::with_capacity(1 << 16, file)))
        }
        None => None,
    };
    let trace_every = ((1.0 / args.trace_hz.max(1e-3)) / dt_s).round().max(1.0) as u64;
    let mut recorder = Recorder::new(
        RecorderOptions {
            comparison: ComparisonOptions::default(),
            trace_every,
        },
        trace,
    )?;
    let bar = progress_bar(size, args.quiet);
    let outcome = cosim::run(input, opts, &mut recorder, |bytes| {
        if let Some(b) = &bar {
            b.set_position(bytes);
        }
    });
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let outcome = outcome?;
    if let Some(err) = &outcome.firmware.error {
        anyhow::bail!("{err}");
    }
    let received: u64 = outcome.steps_received.iter().sum();
    anyhow::ensure!(
        received == outcome.firmware.steps_sent,
        "internal error: {} steps sent but {received} received",
        outcome.firmware.steps_sent
    );
    let comparison = recorder.finish()?;
    let setup = RunSetup {
        input: source_name,
        machine: profile.name.clone(),
        nut_model: match nut_model {
            NutModel::Stepped => "stepped",
            NutModel::Ideal => "ideal",
        },
        structure: if args.rigid_structure {
            "rigid"
        } else {
            "flexible"
        },
        elements_per_beam: profile.beams.elements_per_beam,
        dt_s,
        dt_reason,
        pace: args.pace,
    };
    let summary = RunSummary::new(setup, &outcome, comparison.summary.clone());
    Ok(RunResult {
        summary,
        comparison,
    })
}

fn open_input(path: &Path) -> anyhow::Result<(Box<dyn BufRead + Send>, String, Option<u64>)> {
    if path.as_os_str() == "-" {
        let stdin = std::io::stdin();
        return Ok((Box::new(BufReader::new(stdin)), "<stdin>".into(), None));
    }
    let file = std::fs::File::open(path)
        .with_context(|| format!("cannot open G-code file {}", path.display()))?;
    let size = file.metadata().ok().map(|m| m.len());
    Ok((
        Box::new(BufReader::with_capacity(1 << 16, file)),
        path.display().to_string(),
        size,
    ))
}

fn progress_bar(size: Option<u64>, quiet: bool) -> Option<indicatif::ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = match size {
        Some(n) => indicatif::ProgressBar::new(n),
        None => indicatif::ProgressBar::new_spinner(),
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {bytes}/{total_bytes} eta {eta}",
        )
        .expect("valid template"),
    );
    // Shown only for runs longer than a second.
    bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    let shown = bar.clone();
    std::thread::spawn(move || {
        std::thread::sleep(std::time::Duration::from_secs(1));
        if !shown.is_finished() {
            shown.set_draw_target(indicatif::ProgressDrawTarget::stderr());
        }
    });
    Some(bar)
}

/// The run's sections of `summary.json` (input, machine, firmware and plant statistics) beside
/// the comparison's.
fn run_sections(
    summary: &RunSummary,
) -> anyhow::Result<serde_json::Map<String, serde_json::Value>> {
    match serde_json::to_value(summary)? {
        serde_json::Value::Object(map) => Ok(map),
        _ => anyhow::bail!("internal error: the run summary is not a JSON object"),
    }
}

/// `summary.json` as text: the same document `--json` prints.
pub fn summary_document(result: &RunResult) -> anyhow::Result<String> {
    Ok(report::summary_json(
        &result.comparison.summary,
        &run_sections(&result.summary)?,
    )?)
}

fn write_outputs(dir: &Path, result: &RunResult) -> anyhow::Result<()> {
    let opts = report::ReportOptions {
        title: result.summary.input.clone(),
        amplification: None,
        path_deviation: report::PathDeviation::Total,
        extra: run_sections(&result.summary)?,
    };
    report::write_all(
        dir,
        &result.comparison.summary,
        &result.comparison.plot_data,
        &opts,
    )?;
    Ok(())
}

/// Lenient-mode errors and warnings are never silent: say how many and show the first ones.
fn report_diagnostics(s: &RunSummary) {
    if s.contact_clamped_samples > 0 {
        eprintln!(
            "stepflex: warning: at {} sample(s) a nut was beyond a beam end; the contact was held at the end (see frame.origin_x_mm / origin_y_mm)",
            s.contact_clamped_samples
        );
    }
    let g = &s.gcode;
    if g.errors > 0 {
        eprintln!(
            "stepflex: warning: {} G-code line(s) skipped because of errors (lenient mode; --strict stops at the first)",
            g.errors
        );
        for e in g.first_errors.iter().take(3) {
            eprintln!("  {e}");
        }
    }
    if g.warnings > 0 {
        eprintln!("stepflex: {} G-code warning(s)", g.warnings);
        for w in g.first_warnings.iter().take(3) {
            eprintln!("  {w}");
        }
    }
}

fn print_summary(s: &RunSummary) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    let dep = &s.comparison.contour_error_mm.deposition;
    let um = |mm: Option<f64>| match mm {
        Some(v) => format!("{:.3}", v * 1e3),
        None => "n/a".to_string(),
    };
    writeln!(out, "stepflex run {} on {}", s.input, s.machine)?;
    writeln!(
        out,
        "  moves {} ({} arcs → {} chords), blocks {}, clamped blocks {} ({} by step rate)",
        s.moves, s.arcs, s.chords, s.blocks, s.clamped_blocks, s.step_rate_clamped_blocks
    )?;
    writeln!(
        out,
        "  print time {:.3} s; steps x {} y {} z {} e {}; sent {} received {}",
        s.print_time_s, s.steps.x, s.steps.y, s.steps.z, s.steps.e, s.steps_sent, s.steps_received
    )?;
    writeln!(
        out,
        "  plant: {} nuts, {} structure ({} element(s)/beam), dt {:.3e} s ({})",
        s.nut_model, s.structure, s.elements_per_beam, s.dt_s, s.dt_reason
    )?;
    writeln!(
        out,
        "  head contour error on deposition: max {} µm, RMS {} µm, p99 {} µm",
        um(dep.head.max),
        um(dep.head.rms),
        um(dep.head.p99)
    )?;
    let b = &s.comparison.budget_mm;
    writeln!(
        out,
        "  budget (max / RMS, µm): planner {} / {}, quantisation {} / {}, actuator {} / {}, structure {} / {}",
        um(b.planner.max), um(b.planner.rms),
        um(b.quantisation.max), um(b.quantisation.rms),
        um(b.actuator.max), um(b.actuator.rms),
        um(b.structure.max), um(b.structure.rms)
    )?;
    if let Some(r) = &s.comparison.radial_deviation_mm {
        writeln!(
            out,
            "  radial deviation (eq. 14) about ({:.3}, {:.3}) mm, R {:.3} mm: head max {} µm, RMS {} µm; stepped max {} µm",
            r.center.x_mm,
            r.center.y_mm,
            r.radius_mm,
            um(r.stages.head.max),
            um(r.stages.head.rms),
            um(r.stages.stepped.max)
        )?;
    }
    writeln!(
        out,
        "  G-code: {} lines, {} errors, {} warnings",
        s.gcode.lines, s.gcode.errors, s.gcode.warnings
    )?;
    writeln!(
        out,
        "  wall {:.3} s, real-time factor {:.1}×, {:.0} steps/s through the channel",
        s.wall_s, s.realtime_factor, s.steps_per_s
    )?;
    if s.pacing.pace.is_some() {
        writeln!(
            out,
            "  pacing: {} late samples, worst lateness {:.3} ms",
            s.pacing.late_samples,
            s.pacing.worst_lateness_s * 1e3
        )?;
    }
    Ok(())
}

/// Outputs are written to a staging directory and moved into place only when the run
/// succeeded, so a failed run leaves nothing half-written in DIR.
struct Staging {
    dir: PathBuf,
    target: PathBuf,
}

impl Staging {
    fn new(target: &Path) -> anyhow::Result<Self> {
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let parent = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        std::fs::create_dir_all(parent)
            .with_context(|| format!("cannot create {}", parent.display()))?;
        let dir = parent.join(format!(".{name}.partial-{}", std::process::id()));
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create {}", dir.display()))?;
        Ok(Self {
            dir,
            target: target.to_path_buf(),
        })
    }

    fn abandon(self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }

    fn commit(self) -> anyhow::Result<()> {
        std::fs::create_dir_all(&self.target)
            .with_context(|| format!("cannot create {}", self.target.display()))?;
        for entry in std::fs::read_dir(&self.dir)? {
            let entry = entry?;
            let to = self.target.join(entry.file_name());
            if to.is_dir() {
                std::fs::remove_dir_all(&to)?;
            }
            std::fs::rename(entry.path(), &to)
                .with_context(|| format!("cannot move output into {}", to.display()))?;
        }
        std::fs::remove_dir_all(&self.dir)?;
        Ok(())
    }
}
