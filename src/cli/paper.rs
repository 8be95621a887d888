//! `stepflex paper`: the paper's experiments (Okabe, COBEM 2011, section 3) and the comparison.
use std::{path::PathBuf, process::ExitCode};

use clap::{Args, ValueEnum};
use plant::StartUp;

use crate::paper::{self, ModelChoice, PaperOptions};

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
    /// Turns after the start-up (the paper's ten; fewer only for quick looks).
    #[arg(long, default_value_t = 10.0)]
    pub turns: f64,
}

pub fn run(args: PaperArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(
        args.turns > 0.0 && args.turns.is_finite(),
        "--turns must be > 0"
    );
    if let Some(n) = args.elements {
        anyhow::ensure!(n >= 1, "--elements must be at least 1");
    }
    let opts = PaperOptions {
        out: args.out.clone(),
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
    let outcome = paper::run(&opts)?;
    if let Some(c) = &outcome.convergence {
        println!(
            "refined model: N = {} elements per beam (convergence check)",
            c.chosen
        );
    }
    println!(
        "{} cases on {} threads in {:.1} s; wrote {}/paper.md, paper.html, fig8.csv and figures",
        outcome.results.cases.len(),
        outcome.jobs,
        outcome.wall_s,
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
