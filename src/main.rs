//! The `stepflex` command line: glue over the library (see `stepflex::cli`).
use std::process::ExitCode;

fn main() -> ExitCode {
    stepflex::cli::main()
}
