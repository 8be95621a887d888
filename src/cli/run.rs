//! `stepflex run FILE`: the main job — G-code through firmware, actuators and structure.
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use stepflex::output_dir::OutputDir;
use stepflex::summary::RunSummary;
use stepflex::{Input, Machine, NutModel, Simulation, StructureModel};

use super::common::{gcode_options, LimitArgs, MachineArgs, ReadArgs};
use super::signals::Signals;

#[derive(Debug, Args, Clone)]
pub struct RunArgs {
    /// G-code file to run (`-` for standard input).
    pub file: PathBuf,
    #[command(flatten)]
    pub machine: MachineArgs,
    #[command(flatten)]
    pub read: ReadArgs,
    #[command(flatten)]
    pub limits: LimitArgs,
    /// Directory for summary.json, trace.csv, plots and report.html (replaced as a whole).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace --out even if it holds files that no stepflex run wrote.
    #[arg(long)]
    pub force: bool,
    /// Simulated seconds per wall second (1 = real time); default as fast as possible.
    #[arg(long, allow_negative_numbers = true)]
    pub pace: Option<f64>,
    /// Nuts follow the planned trajectory exactly (no step quantisation, no actuator dynamics).
    #[arg(long)]
    pub ideal: bool,
    /// Rigid structure (head = nut), to isolate firmware and actuator effects.
    #[arg(long)]
    pub rigid_structure: bool,
    /// Plant time step, s (default: chosen from the actuator dynamics, see the summary).
    #[arg(long, allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// Rows per simulated second in trace.csv.
    #[arg(long, allow_negative_numbers = true, default_value_t = stepflex::simulation::DEFAULT_TRACE_HZ)]
    pub trace_hz: f64,
    /// Feed of every deposition move, mm/s, instead of the file's (a feed override).
    #[arg(long, allow_negative_numbers = true)]
    pub speed: Option<f64>,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

pub fn run(args: RunArgs, signals: &Signals) -> anyhow::Result<ExitCode> {
    let machine: Machine = args.machine.load()?;
    let sim = Simulation::new(&machine)
        .nut_model(if args.ideal {
            NutModel::Ideal
        } else {
            NutModel::Stepped
        })
        .structure(if args.rigid_structure {
            StructureModel::Rigid
        } else {
            StructureModel::Flexible
        })
        .dt_s(args.dt)
        .pace(args.pace)
        .deposition_feed_mm_s(args.speed)
        .gcode_options(gcode_options(&args.read))
        .trace_hz(args.trace_hz)
        .max_simulated_s(args.limits.max_sim_time)
        .max_trace_bytes(args.limits.max_output)
        .cancel_flag(signals.cancel.clone());
    // The output directory is checked (and its staging created) before simulating.
    let out = args
        .out
        .as_deref()
        .map(|dir| OutputDir::create(dir, args.force))
        .transpose()?;
    let input = Input::open(&args.file)?;
    let bar = progress_bar(input.size_bytes(), args.quiet);
    let mut progress = |bytes: u64| {
        if let Some(b) = &bar {
            b.set_position(bytes);
        }
    };
    let run = match out {
        Some(out) => sim
            .run_to_dir(input, out, &mut progress)
            .map(|(run, _)| run),
        None => sim.run_with(input, None, &mut |_| {}, &mut progress),
    };
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let run = run?;
    report_diagnostics(run.summary());
    report_fit(&args.file, &machine, run.summary());
    let mut stdout = std::io::stdout().lock();
    if args.json {
        stdout.write_all(run.summary_json()?.as_bytes())?;
    } else {
        print_summary(&mut stdout, run.summary())?;
    }
    stdout.flush()?;
    Ok(ExitCode::SUCCESS)
}

fn progress_bar(size: Option<u64>, quiet: bool) -> Option<indicatif::ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = match size {
        Some(n) => indicatif::ProgressBar::new(n),
        None => indicatif::ProgressBar::new_spinner(),
    };
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{spinner} [{elapsed_precise}] {wide_bar} {bytes}/{total_bytes} eta {eta}",
    ) {
        bar.set_style(style);
    }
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

/// One line when the machine looks wrong for the file (its slicer hints against the result).
fn report_fit(file: &std::path::Path, machine: &Machine, s: &RunSummary) {
    if file.as_os_str() == "-" {
        return;
    }
    if let Ok(hints) = stepflex::machine::fit::SlicerHints::from_path(file) {
        if let Some(w) = stepflex::machine::fit::looks_wrong(
            &hints,
            machine.name(),
            s.print_time_s,
            s.blocks,
            s.clamped_blocks,
        ) {
            eprintln!("stepflex: warning: {w}");
        }
    }
}

/// Lenient-mode errors and warnings are never silent: say how many and show the first ones.
fn report_diagnostics(s: &RunSummary) {
    if s.contact_clamped_samples > 0 {
        eprintln!(
            "stepflex: warning: at {} sample(s) a nut was beyond a beam end; the contact was held at the end (see frame.origin_x_mm / origin_y_mm)",
            s.contact_clamped_samples
        );
    }
    super::common::report_gcode_diagnostics(&s.gcode);
    if !s.not_modelled.is_empty() {
        let total: u64 = s.not_modelled.values().sum();
        let list: Vec<String> = s
            .not_modelled
            .iter()
            .map(|(name, n)| format!("{name} ×{n}"))
            .collect();
        eprintln!(
            "stepflex: warning: {total} command(s) the firmware would act on are not modelled (not_modelled): {}",
            list.join(", ")
        );
    }
}

fn print_summary(out: &mut dyn Write, s: &RunSummary) -> std::io::Result<()> {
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
        s.nut_model.name(),
        s.structure.name(),
        s.elements_per_beam,
        s.dt_s,
        s.dt_reason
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
        "  G-code: {} lines, {} errors, {} warnings, {} not modelled",
        s.gcode.lines,
        s.gcode.errors,
        s.gcode.warnings,
        s.not_modelled.values().sum::<u64>()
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
