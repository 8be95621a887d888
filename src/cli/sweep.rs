//! `stepflex sweep`: a design sweep over machine parameters, speeds and files.
use std::{path::PathBuf, process::ExitCode};

use clap::Args;

#[derive(Debug, Args)]
pub struct SweepArgs {
    /// G-code files.
    pub files: Vec<PathBuf>,
}

pub fn run(_args: SweepArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("sweep is not implemented yet")
}
