//! `stepflex machine list|show NAME`: the built-in machine profiles, with their sources.
use std::process::ExitCode;

use clap::{Args, Subcommand};

use std::io::Write;

use stepflex::machine;

#[derive(Debug, Args)]
pub struct MachineArgs {
    #[command(subcommand)]
    pub action: MachineAction,
}

#[derive(Debug, Subcommand)]
pub enum MachineAction {
    /// List the built-in machine profiles.
    List,
    /// Print a profile, resolved (its `base` merged in), as TOML with a comment on each key
    /// (readable back with `--machine FILE`).
    Show {
        /// Preset name or TOML file.
        #[arg(default_value = machine::DEFAULT_PRESET)]
        name: String,
        /// Overrides applied before printing, `key=value`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
}

pub fn run(args: MachineArgs) -> anyhow::Result<ExitCode> {
    let mut out = std::io::stdout().lock();
    match args.action {
        MachineAction::List => {
            for name in machine::preset_names() {
                let p = stepflex::Machine::preset(name)?;
                let default = if name == machine::DEFAULT_PRESET {
                    " (default)"
                } else {
                    ""
                };
                writeln!(out, "{name}{default}\n    {}", p.profile().description)?;
                if !p.profile().source.is_empty() {
                    writeln!(out, "    source: {}", p.profile().source)?;
                }
            }
        }
        MachineAction::Show { name, set } => {
            let machine = stepflex::Machine::load_with(&name, &set)?;
            write!(out, "{}", machine.profile().to_commented_toml())?;
        }
    }
    out.flush()?;
    Ok(ExitCode::SUCCESS)
}
