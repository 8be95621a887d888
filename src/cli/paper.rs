//! `stepflex paper`: the paper's experiments (Okabe, COBEM 2011, section 3) and the comparison.
use std::{path::PathBuf, process::ExitCode};

use clap::Args;

#[derive(Debug, Args)]
pub struct PaperArgs {
    /// Output directory.
    #[arg(long, default_value = "out/paper")]
    pub out: PathBuf,
}

pub fn run(_args: PaperArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("paper is not implemented yet")
}
