//! Flags that `run`, `steps`, `inspect` and `sweep` share, with one name and one meaning.

use clap::{Args, ValueEnum};
use firmware_sim::TravelLimitPolicy;
use stepflex::cosim::DiagnosticsReport;
use stepflex::machine::DEFAULT_PRESET;
use stepflex::Machine;

/// Which machine, and changes to it.
#[derive(Debug, Args, Clone)]
pub struct MachineArgs {
    /// Machine profile: a built-in name (`stepflex machine list`) or a TOML file.
    #[arg(long = "machine", default_value = DEFAULT_PRESET)]
    pub name: String,
    /// Override a profile value, e.g. `--set beams.diameter_mm=5` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Soft-limit policy for this run (for files sliced for another bed); same as
    /// `--set firmware.soft_limits=...`.
    #[arg(long, value_enum, alias = "travel-limits")]
    pub soft_limits: Option<TravelLimitPolicy>,
}

impl MachineArgs {
    /// The machine with every override applied, validated.
    pub fn load(&self) -> Result<Machine, stepflex::Error> {
        let mut set = self.set.clone();
        if let Some(policy) = self.soft_limits {
            let word = match policy {
                TravelLimitPolicy::Error => "error",
                TravelLimitPolicy::Clamp => "clamp",
                TravelLimitPolicy::Off => "off",
            };
            set.push(format!("firmware.soft_limits={word}"));
        }
        let machine = Machine::load_with(&self.name, &set)?;
        report_imported(&machine);
        Ok(machine)
    }
}

/// What an imported machine (printer.cfg, M503 report) gave that is read but not simulated,
/// on standard error.
fn report_imported(machine: &Machine) {
    if let Some(k) = machine.printer_cfg() {
        if k.pressure_advance_s > 0.0 {
            eprintln!(
                "stepflex: note: [extruder] pressure_advance {} s read, not simulated",
                k.pressure_advance_s
            );
        }
        if !k.extra_z_steppers.is_empty() {
            eprintln!(
                "stepflex: note: {} further Z motor(s) ({}) move with [stepper_z]",
                k.extra_z_steppers.len(),
                k.extra_z_steppers.join(", ")
            );
        }
    }
    if let Some(r) = machine.m503_report() {
        if !r.reported.is_empty() {
            eprintln!(
                "stepflex: note: M503 settings read, not simulated: {}",
                r.reported.join(", ")
            );
        }
    }
}

/// Limits on the work one run may do.
#[derive(Debug, Args, Clone)]
pub struct LimitArgs {
    /// Longest simulated time the program may take, s (default 7 days); the run stops at the
    /// first line past it (exit 2).
    #[arg(long, value_name = "SECONDS", default_value_t = stepflex::firmware_run::DEFAULT_MAX_SIMULATED_S)]
    pub max_sim_time: f64,
    /// Largest output file (trace.csv, the step CSV) the run may write, bytes (default 4 GiB).
    #[arg(long, value_name = "BYTES", default_value_t = stepflex::cosim::DEFAULT_MAX_TRACE_BYTES)]
    pub max_output: u64,
}

/// How the G-code is read.
#[derive(Debug, Args, Clone)]
pub struct ReadArgs {
    /// Stop at the first G-code error (exit 2) instead of skipping and counting bad lines.
    #[arg(long)]
    pub strict: bool,
    /// E mode assumed for files that never state M82/M83.
    #[arg(long, value_enum, default_value_t = EModeArg::Absolute)]
    pub default_e: EModeArg,
}

/// `--default-e` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EModeArg {
    Absolute,
    Relative,
}

/// The reading options the flags ask for.
pub fn gcode_options(read: &ReadArgs) -> gcode::Options {
    gcode::Options {
        strictness: if read.strict {
            gcode::Strictness::Strict
        } else {
            gcode::Strictness::Lenient
        },
        default_e_mode: match read.default_e {
            EModeArg::Absolute => gcode::EMode::Absolute,
            EModeArg::Relative => gcode::EMode::Relative,
        },
        ..gcode::Options::default()
    }
}

/// Lenient-mode errors and warnings are never silent: how many, and the first ones.
pub fn report_gcode_diagnostics(g: &DiagnosticsReport) {
    if g.errors > 0 {
        eprintln!(
            "stepflex: warning: {} G-code line(s) skipped because of errors (lenient mode; --strict stops at the first)",
            g.errors
        );
        for e in g.first_errors.iter().take(3) {
            eprintln!("  {e}");
        }
    }
    if g.warnings > 0 {
        eprintln!("stepflex: {} G-code warning(s)", g.warnings);
        for w in g.first_warnings.iter().take(3) {
            eprintln!("  {w}");
        }
    }
}
