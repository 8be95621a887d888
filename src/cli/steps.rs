//! `stepflex steps FILE`: the firmware alone, every step event to CSV.
use std::{path::PathBuf, process::ExitCode};

use clap::Args;

#[derive(Debug, Args)]
pub struct StepsArgs {
    /// G-code file to run (`-` for standard input).
    pub file: PathBuf,
}

pub fn run(_args: StepsArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("steps is not implemented yet")
}
