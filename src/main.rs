//! The `stepflex` command line: glue over the library (`stepflex::Simulation` and friends).
use std::process::ExitCode;

mod cli;

fn main() -> ExitCode {
    cli::main()
}
