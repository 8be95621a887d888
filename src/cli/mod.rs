//! Command-line front end: what the user typed (clap), dispatched to one file per subcommand.
//!
//! Exit codes: 0 success, 1 a run that completed but failed a check, 2 the input could not be
//! used (missing file, strict-mode G-code error, invalid machine profile or override).

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub mod inspect;
pub mod machine;
pub mod paper;
pub mod run;
pub mod steps;
pub mod sweep;

/// Firmware-in-the-loop motion simulator for stepper-driven deposition machines.
#[derive(Debug, Parser)]
#[command(name = "stepflex", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a G-code file through firmware, actuators and structure; compare with the commanded path.
    Run(Box<run::RunArgs>),
    /// Read a G-code file and print what it holds (moves, arcs, layers, filament, warnings).
    Inspect(inspect::InspectArgs),
    /// Run the firmware alone and write every step event (for firmware developers).
    Steps(steps::StepsArgs),
    /// Built-in machine profiles: list them, or print one as TOML.
    Machine(machine::MachineArgs),
    /// Reproduce the paper's experiments and compare with its numbers.
    Paper(paper::PaperArgs),
    /// Sweep machine parameters, speeds and files; one CSV row per case.
    Sweep(sweep::SweepArgs),
}

/// Parse the arguments, run the subcommand, map errors to exit codes.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => run::run(*args),
        Command::Inspect(args) => inspect::run(args),
        Command::Steps(args) => steps::run(args),
        Command::Machine(args) => machine::run(args),
        Command::Paper(args) => paper::run(args),
        Command::Sweep(args) => sweep::run(args),
    };
    match result {
        Ok(code) => code,
        Err(err) => {
            if is_broken_pipe(&err) {
                return ExitCode::SUCCESS;
            }
            eprintln!("stepflex: error: {err:#}");
            ExitCode::from(2)
        }
    }
}

/// A closed stdout (`stepflex steps f.gcode --out - | head`) is a clean exit, not an error.
fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
