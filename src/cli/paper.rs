//! `stepflex paper`: the paper's experiments (Okabe, COBEM 2011, section 3) and the comparison.
use std::io::Write;
use std::{path::PathBuf, process::ExitCode};

use clap::{Args, ValueEnum};
use plant::StartUp;

use paper::{ModelChoice, PaperOptions};
use stepflex::output_dir::OutputDir;

use super::signals::Signals;
use super::usage;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModelArg {
    /// One element per beam (the paper's equations).
    Paper,
    /// N elements per beam, N from a convergence check (or --elements).
    Refined,
    /// Both.
    Both,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum StartArg {
    Abrupt,
    Ramp,
    Both,
}

#[derive(Debug, Args)]
pub struct PaperArgs {
    /// Output directory (fig8.csv, time series, SVG figures, paper.md, paper.html).
    #[arg(long, default_value = "out/paper")]
    pub out: PathBuf,
    /// Structural model(s) to run.
    #[arg(long, value_enum, default_value_t = ModelArg::Both)]
    pub model: ModelArg,
    /// Start-up(s) to run.
    #[arg(long, value_enum, default_value_t = StartArg::Both)]
    pub start: StartArg,
    /// Elements per beam of the refined model (default: chosen by the convergence check).
    #[arg(long)]
    pub elements: Option<usize>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Replace --out even if it holds files that no stepflex run wrote.
    #[arg(long)]
    pub force: bool,
    /// Turns after the start-up (the paper's ten; fewer only for quick looks).
    #[arg(long, default_value_t = 10.0)]
    pub turns: f64,
}

/// Most elements per beam `--elements` accepts (the convergence check settles below 32).
const MAX_ELEMENTS: usize = 64;

pub fn run(args: PaperArgs, signals: &Signals) -> anyhow::Result<ExitCode> {
    if !(args.turns > 0.0 && args.turns <= paper::MAX_TURNS) {
        return Err(usage!(
            "--turns must be in (0, {}], got {}",
            paper::MAX_TURNS,
            args.turns
        ));
    }
    if let Some(n) = args.elements {
        if !(1..=MAX_ELEMENTS).contains(&n) {
            return Err(usage!("--elements must be in [1, {MAX_ELEMENTS}], got {n}"));
        }
    }
    // Written into a staging directory that replaces --out only when everything is there.
    let staging = OutputDir::create(&args.out, args.force)?;
    let opts = PaperOptions {
        out: staging.path().to_path_buf(),
        models: match args.model {
            ModelArg::Paper => ModelChoice::Paper,
            ModelArg::Refined => ModelChoice::Refined,
            ModelArg::Both => ModelChoice::Both,
        },
        starts: match args.start {
            StartArg::Abrupt => vec![StartUp::Abrupt],
            StartArg::Ramp => vec![StartUp::Ramp],
            StartArg::Both => vec![StartUp::Abrupt, StartUp::Ramp],
        },
        turns: args.turns,
        refined_elements: args.elements,
        jobs: args.jobs,
    };
    let outcome = paper::run(&opts).map_err(stepflex::Error::from)?;
    if signals.cancel.load(std::sync::atomic::Ordering::Relaxed) {
        return Err(stepflex::Error::Cancelled.into());
    }
    staging.commit()?;
    let mut out = std::io::stdout().lock();
    if let Some(c) = &outcome.convergence {
        writeln!(
            out,
            "refined model: N = {} elements per beam (convergence check)",
            c.chosen
        )?;
    }
    writeln!(
        out,
        "{} cases on {} threads in {:.1} s; wrote {}/paper.md, paper.html, fig8.csv and figures",
        outcome.results.cases.len(),
        outcome.jobs,
        outcome.wall_s,
        args.out.display()
    )?;
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}
