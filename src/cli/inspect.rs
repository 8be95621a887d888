//! `stepflex inspect FILE [--json]`: what a G-code file holds.
use std::{path::PathBuf, process::ExitCode};

use clap::Args;

#[derive(Debug, Args)]
pub struct InspectArgs {
    /// G-code file to read (`-` for standard input).
    pub file: PathBuf,
    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
}

pub fn run(_args: InspectArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("inspect is not implemented yet")
}
